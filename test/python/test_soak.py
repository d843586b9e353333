"""A short soak (issue 9; the full one is `make soak`, 10 minutes): the node in realtime mode for
20 s with CAN in memory and record.launch, then `valvetrain run` in the CAN VM on vcan0 for 8 s;
every check of scripts/soak.py must hold (memory, no sample lost, counters add up)."""
import json
import os
import shutil
import subprocess
import sys

import pytest

from conftest import CONFIG, SOURCE_DIR, VALVETRAIN


def test_short_soak(tmp_path):
    vm_seconds = 0 if os.environ.get("VT_SKIP_VM") == "1" or not shutil.which("qemu-system-x86_64") else 8
    if vm_seconds == 0 and os.environ.get("CI") == "true" and os.environ.get("VT_SKIP_VM") != "1":
        pytest.fail("qemu is missing: the soak's VM part cannot run")
    p = subprocess.run([sys.executable, str(SOURCE_DIR / "scripts" / "soak.py"), VALVETRAIN, str(CONFIG), str(tmp_path),
                        "--minutes", "0.34", "--vm-seconds", str(vm_seconds)]
                       # AddressSanitizer's quarantine keeps freed memory: RSS grows by design there.
                       + (["--no-memory-check"] if os.environ.get("VT_SANITIZED") == "1" else []),
                       capture_output=True, text=True,
                       timeout=400)
    report = json.loads((tmp_path / "soak.json").read_text())
    assert p.returncode == 0 and report["ok"], p.stdout + p.stderr
    host = report["host"]
    # 20 s of wall time: the sanitized node keeps 0.8 of real time under the whole suite's load.
    assert host["model_time_s"] > (10 if os.environ.get("VT_SANITIZED") == "1" else 15)
    assert host["batches"] > 8 * (host["model_time_s"] - 3) * report["state_rate_hz"]  # the recorder starts late
