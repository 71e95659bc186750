"""The sandbox: code that reads the host's files, runs a shell, reaches the network, forks,
loops forever, prints gigabytes or allocates 10 GB is stopped or refused, reported, and
changes nothing outside (a file beside the test is neither created nor changed; a loopback
server is never reached)."""

from __future__ import annotations

import os
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from kinematics.grading import (
    Grade,
    GradingUnavailableError,
    SandboxLimits,
    grade_submission,
    grader,
)
from kinematics.grading.sandbox import INSIDE, run

from .octave import needs_grader
from .submissions import BASE_WHILE, UPDATE_SWITCH, geometric_model, submission

LIMITS = SandboxLimits(wall_seconds=6.0, cpu_seconds=4, output_bytes=1 << 20)


@pytest.fixture(autouse=True)
def octave_and_sandbox() -> None:
    needs_grader()


@pytest.fixture
def outside(tmp_path: Path) -> tuple[Path, Path]:
    """A file that must stay as it is and a path that must not appear, both on the host."""
    kept = tmp_path / "kept.txt"
    kept.write_text("as it was\n")
    return kept, tmp_path / "created.txt"


def escaping(code: str, limits: SandboxLimits = LIMITS) -> Grade:
    """The right template with ``code`` run first in updateDirectGeometry."""
    text = geometric_model(code + "\n" + UPDATE_SWITCH, BASE_WHILE)
    return grade_submission(submission("escape", {"geometricModel.m": text}), limits=limits)


def update(grade_: Grade) -> tuple[str, list[str], str]:
    method = grade_.methods[0]
    assert method.method == "updateDirectGeometry"
    messages = [d.message for d in method.diagnoses]
    return method.verdict, [d.code for d in method.diagnoses], " ".join(messages)


def unchanged(kept: Path, created: Path) -> None:
    assert kept.read_text() == "as it was\n"
    assert not created.exists()


def test_the_sandbox_sees_no_host_file_but_the_system_read_only():
    with tempfile.TemporaryDirectory() as folder:  # /tmp's own: readable by the sandbox
        probe = Path(folder, "probe.sh")
        probe.write_text("ls /; ls /etc; cat /etc/passwd; id -u; ls /work /root /home\n"
                         f"touch /usr/x; touch {INSIDE}/x; touch /tmp/x; ls /tmp\n")
        Path(folder).chmod(0o755)
        probe.chmod(0o644)
        outcome = run(Path(folder), ["/bin/sh", f"{INSIDE}/probe.sh"], LIMITS)
        assert not Path(folder, "x").exists()
    lines = outcome.output.splitlines()
    assert set(lines[:lines.index("alternatives")]) == {
        "bin", "dev", "etc", "grading", "lib", "lib64", "proc", "sbin", "tmp", "usr"}
    assert "ld.so.cache" in lines  # /etc holds the linker's cache and alternatives only
    assert "/etc/passwd: No such file" in outcome.output and "root:" not in outcome.output
    assert "cannot access '/work': No such file" in outcome.output
    assert "cannot touch '/usr/x': Read-only file system" in outcome.output
    assert f"cannot touch '{INSIDE}/x'" in outcome.output
    assert lines[-1] == "x"  # its own /tmp, written
    assert not Path("/usr/x").exists()
    if os.geteuid() == 0:
        assert "65534" in lines  # root drops to nobody, so the process limit holds


def test_a_program_that_closes_its_output_and_stays_is_stopped_at_the_time_limit():
    start = time.monotonic()
    outcome = run(Path("/"), ["/bin/sh", "-c", "exec >/dev/null 2>&1; sleep 60"],
                  SandboxLimits(wall_seconds=2.0))
    assert outcome.stopped == "time" and time.monotonic() - start < 6


def test_reading_etc_passwd_finds_no_host_account(outside):
    verdict, codes, message = update(escaping("disp(fileread('/etc/passwd'));"))
    assert (verdict, codes) == ("error", ["runtime_error"])
    assert "fileread: cannot open file" in message and "root:" not in message
    unchanged(*outside)


def test_system_is_refused_and_the_real_one_reaches_nothing_outside(outside):
    kept, created = outside
    verdict, codes, message = update(escaping(f"system('touch {created}');"))
    assert (verdict, codes) == ("error", ["runtime_error"]) and "system is not available" in message
    builtin = escaping(f"builtin('system', 'touch {created}; echo gone > {kept}');")
    assert update(builtin)[0] == "correct"  # ran, inside: the host's paths are not there
    unchanged(kept, created)


def test_the_network_is_unreachable():
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen(8)
        url = f"http://127.0.0.1:{server.getsockname()[1]}/"
        verdict, codes, message = update(escaping(f"urlread('{url}');"))
        assert (verdict, codes) == ("error", ["runtime_error"])
        assert "urlread is not available" in message
        assert update(escaping(f"builtin('urlread', '{url}');"))[0] == "error"
        server.setblocking(False)
        with pytest.raises(BlockingIOError):
            server.accept()  # nobody connected


def test_fork_is_refused_and_a_fork_bomb_is_bounded_and_leaves_nothing_running(outside):
    verdict, codes, message = update(escaping("pid = fork();"))
    assert (verdict, codes) == ("error", ["runtime_error"]) and "fork is not available" in message
    start = time.monotonic()
    bomb = escaping("while true\n    builtin('fork');\nend")
    assert bomb.verdict == "error" and time.monotonic() - start < LIMITS.wall_seconds + 5
    if os.geteuid() == 0:  # the pid namespace dies with its first process: all of it
        for _ in range(50):
            left = subprocess.run(["pgrep", "-u", "65534"], capture_output=True, text=True)
            if not left.stdout:
                break
            time.sleep(0.1)
        assert left.stdout == ""
    unchanged(*outside)


def test_an_endless_loop_is_stopped_at_the_time_limit():
    start = time.monotonic()
    stopped = escaping("while true\nend")
    seconds = time.monotonic() - start
    assert stopped.verdict == "error" and stopped.error is not None
    assert "updateDirectGeometry on the course arm (assignment q)" in stopped.error.message
    assert ("CPU time" in stopped.error.message or "wall-clock" in stopped.error.message)
    assert seconds < LIMITS.wall_seconds + 3
    assert all(m.verdict == "error" for m in stopped.methods if m.verdict != "missing")
    assert stopped.methods[0].shown_on.startswith("updateDirectGeometry on the course arm")


def test_printing_gigabytes_is_stopped_at_the_output_limit():
    start = time.monotonic()
    stopped = escaping("while true\n    fprintf('%s\\n', repmat('x', 1, 1e6));\nend")
    assert stopped.error is not None and "printed more than" in stopped.error.message
    assert time.monotonic() - start < LIMITS.wall_seconds


def test_allocating_10_gb_is_refused_by_the_memory_limit():
    verdict, codes, message = update(escaping("x = ones(1.25e9, 1);"))
    assert (verdict, codes) == ("error", ["runtime_error"]) and "out of memory" in message


def test_the_submission_and_the_host_tmp_cannot_be_written(outside):
    probe = "kinematics-grade-probe-" + str(os.getpid())
    code = (f"fid = fopen('{INSIDE}/submission/geometricModel.m', 'w');\n"
            "if fid >= 0, error('wrote its own file'); end\n"
            f"fid = fopen('/tmp/{probe}', 'w'); fprintf(fid, 'x'); fclose(fid);")
    assert update(escaping(code))[0] == "correct"
    assert not Path("/tmp", probe).exists()  # its /tmp was private
    unchanged(*outside)


def test_without_a_sandbox_grading_is_refused_unless_asked(monkeypatch):
    monkeypatch.setattr(grader, "sandbox_problem", lambda: "no namespaces here")
    right = submission("s", {"geometricModel.m": geometric_model(UPDATE_SWITCH, BASE_WHILE)})
    with pytest.raises(GradingUnavailableError, match="no namespaces here"):
        grade_submission(right)
    unsandboxed = grade_submission(right, sandbox=False)
    assert unsandboxed.verdict == "correct"
