"""The compiled code in a fresh process: it loads from numba's cache where the cache folder
can be written, reads the installed cache where it can only be read (a read-only image), and
compiles in memory, without a warning, where it can do neither."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from ..reference import TOL, PRINTED_bTe

FIRST_ANSWER = """
import json, os, sys
access = os.access
if sys.argv[1] == "no-cache":  # as for a user who may write nowhere (e.g. a container's)
    os.access = lambda path, mode, **kw: False
if sys.argv[1] == "read-only":  # a read-only root filesystem holding the installed cache
    os.access = lambda path, mode, **kw: not mode & os.W_OK and access(path, mode)
import kinematics as K
from kinematics import _compiled, _kernel
arm = K.assignment_arm()
kin = K.forward_kinematics(arm.chain, arm.q, jacobian_of="e")
stats = _kernel._fused_single.stats  # the kernel of one configuration, fused
print(json.dumps({"cache": _compiled.CACHE, "read_only": _compiled.READ_ONLY_CACHE,
                  "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values()), "bTe": kin.pose("e").tolist()}))
"""


def first_answer(mode: str) -> dict:
    result = subprocess.run([sys.executable, "-W", "error", "-c", FIRST_ANSWER, mode],
                            capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # no warning of any kind
    return json.loads(result.stdout)


def test_a_fresh_process_uses_the_cache_where_it_can():
    answer = first_answer("cache")
    assert answer["cache"] is True
    np.testing.assert_allclose(answer["bTe"], PRINTED_bTe, atol=TOL)


def test_a_read_only_cache_is_read_not_written():
    first_answer("cache")  # the cache exists, as after installation
    answer = first_answer("read-only")
    assert (answer["cache"], answer["read_only"]) == (False, True)
    assert answer["hits"] >= 1 and answer["misses"] == 0
    np.testing.assert_allclose(answer["bTe"], PRINTED_bTe, atol=TOL)


def test_without_a_writable_cache_it_compiles_in_memory_silently():
    answer = first_answer("no-cache")
    assert (answer["cache"], answer["read_only"]) == (False, False)
    assert answer["hits"] == 0
    np.testing.assert_allclose(answer["bTe"], PRINTED_bTe, atol=TOL)
