"""ThreadSanitizer on the real-time hand-off (issue 9): the paced loop, its ring, status and speed
hand-offs and the CAN bridge, in the tests that run them on several threads (test/tsan, built by
`make test` in build-tsan, VT_TSAN_BUILD). Any report fails; a race planted on purpose must be
reported (the build is instrumented)."""
import os
import pathlib
import subprocess

import pytest

BUILD = os.environ.get("VT_TSAN_BUILD", "")
ENV = dict(os.environ, TSAN_OPTIONS="halt_on_error=1 exitcode=66 second_deadlock_stack=1")


def run(name):
    if not BUILD:
        pytest.skip("VT_TSAN_BUILD not set (make test builds build-tsan and sets it)")
    binary = pathlib.Path(BUILD) / name
    assert binary.exists(), f"{binary} was not built"
    return subprocess.run([str(binary)], capture_output=True, text=True, timeout=600, env=ENV)


@pytest.mark.parametrize("test", ["tsan_paced_simulation", "tsan_can_bridge", "tsan_fault_handling"])
def test_no_data_race_in_the_rt_hand_off(test):
    p = run(test)
    out = p.stdout + p.stderr
    assert "WARNING: ThreadSanitizer" not in out, out[-6000:]
    assert p.returncode == 0, out[-4000:]


def test_the_build_sees_a_planted_race():
    p = run("tsan_selfcheck")
    assert p.returncode == 66 and "WARNING: ThreadSanitizer: data race" in p.stderr, p.stderr[-2000:]
