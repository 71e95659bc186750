"""The compiled code in a fresh process: it loads from numba's cache where the cache folder
can be written, and compiles in memory, without a warning, where it cannot."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from ..reference import TOL, PRINTED_bTe

FIRST_ANSWER = """
import json, os, sys
if sys.argv[1] == "no-cache":  # as for a user who may write nowhere (e.g. a container's)
    os.access = lambda path, mode, **kw: False
import kinematics as K
from kinematics import _compiled
arm = K.assignment_arm()
kin = K.forward_kinematics(arm.chain, arm.q, jacobian_of="e")
print(json.dumps({"cache": _compiled.CACHE, "bTe": kin.pose("e").tolist()}))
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


def test_without_a_writable_cache_it_compiles_in_memory_silently():
    answer = first_answer("no-cache")
    assert answer["cache"] is False
    np.testing.assert_allclose(answer["bTe"], PRINTED_bTe, atol=TOL)
