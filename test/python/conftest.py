"""Shared fixtures: where the built tool and the sources are, and one simulated run reused by
the output tests (so the run happens once per session)."""
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("VT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
VALVETRAIN = os.environ.get("VALVETRAIN_BIN", str(SOURCE_DIR / "build/devel/bin/valvetrain"))
CONFIG = SOURCE_DIR / "config" / "engine_4cyl_diesel.yaml"
STAMP_ORIGIN = 1700000000.0


def low_passed(x, sample_hz, cutoff_hz):
    """The real-time fidelity tests' "low-passed at the cut-off": scripts/valve_acceleration_cycle.py's
    (a 4th-order Butterworth, zero phase), imported here so that the tests that do not use it
    need neither numpy nor scipy."""
    import sys
    sys.path.insert(0, str(SOURCE_DIR / "scripts"))
    import valve_acceleration_cycle
    return valve_acceleration_cycle.low_passed(x, sample_hz, cutoff_hz)


def run_valvetrain(*args, check=False):
    p = subprocess.run([VALVETRAIN, *map(str, args)], capture_output=True, text=True, timeout=300)
    if check and p.returncode != 0:
        raise AssertionError(f"valvetrain {' '.join(map(str, args))} -> {p.returncode}\n{p.stderr}")
    return p


def _run(tmp_path_factory, model, duration):
    d = tmp_path_factory.mktemp(model)
    bag, csv = d / "run.bag", d / "run.csv"
    p = run_valvetrain("simulate", CONFIG, "--model", model, "--cam-rpm", 1100, "--duration",
                       duration, "--active", "In.2,Ex.2", "--stamp-origin", STAMP_ORIGIN,
                       "--out", bag, "--out", csv, check=True)
    return {"dir": d, "bag": bag, "csv": csv, "stdout": p.stdout, "duration": duration,
            "sample_rate": 20000.0, "state_rate": 1000.0, "elements": ["In.2", "Ex.2"],
            "model": model}


@pytest.fixture(scope="session")
def simulated_run(tmp_path_factory):
    """The reference model (the default): In.2 and Ex.2 at 1100 r/min over the In.2 event
    (0.06 s), written to a bag and a CSV."""
    return _run(tmp_path_factory, "reference", 0.06)


@pytest.fixture(scope="session")
def kinematic_run(tmp_path_factory):
    """The kinematic model, same scenario over 0.1 s."""
    return _run(tmp_path_factory, "kinematic", 0.1)
