"""scripts/valve_acceleration_matrix.py (issue 4's valve-acceleration matrix; its runs take
minutes, the README's figures come from it): its measure on synthetic runs whose answer is
known, and its command line's errors."""
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("scipy.signal")

from conftest import SOURCE_DIR, VALVETRAIN

sys.path.insert(0, str(SOURCE_DIR / "scripts"))
import valve_acceleration_matrix as matrix  # noqa: E402

SCRIPT = SOURCE_DIR / "scripts" / "valve_acceleration_matrix.py"
RPM, REVOLUTIONS = 900, 4


def synthetic(path, rate, gain=1.0, shift_s=0.0):
    """A CSV as `valvetrain simulate` writes it: In.2's valve acceleration a 600 Hz burst once
    per revolution (times gain, shifted by shift_s), its displacement a lobe."""
    period = 60.0 / RPM
    t = np.arange(1, int(round((REVOLUTIONS + 0.1) * period * rate)) + 1) / rate
    phase = ((t - shift_s) % period) / period
    burst = np.exp(-(((phase - 0.5) / 0.03) ** 2)) * np.sin(2 * np.pi * 600 * (t - shift_s))
    with open(path, "w") as f:
        f.write("# valvetrain_hil (synthetic)\ntime_s,In.2.valve_accel_mps2,In.2.valve_disp_m\n")
        np.savetxt(f, np.column_stack([t, 1000 * gain * burst, np.maximum(np.sin(2 * np.pi * phase), 0) * 1e-2]),
                   delimiter=",", fmt="%.12g")
    return path


def test_the_cycle_of_a_run_against_itself_and_against_a_scaled_copy(tmp_path):
    ref = synthetic(tmp_path / "ref.csv", 200000.0)
    same = synthetic(tmp_path / "same.csv", 20000.0)
    half = synthetic(tmp_path / "half.csv", 20000.0, gain=0.5)
    c_ref = matrix.cycle(ref, "In.2", RPM, REVOLUTIONS, 200000.0, 4000.0)
    r, nrmse = matrix.measure.agreement(c_ref, matrix.cycle(same, "In.2", RPM, REVOLUTIONS, 20000.0, 4000.0))
    assert r > 0.9999 and nrmse < 0.01  # the same signal on the two grids
    r, nrmse = matrix.measure.agreement(c_ref, matrix.cycle(half, "In.2", RPM, REVOLUTIONS, 20000.0, 4000.0))
    assert r > 0.9999 and abs(nrmse - 0.5) < 0.01  # half the amplitude: NRMSE 0.5, r unchanged


def test_a_missing_column_and_bad_arguments_are_named(tmp_path):
    ref = synthetic(tmp_path / "ref.csv", 200000.0)
    p = subprocess.run([sys.executable, "-c", f"import sys; sys.path.insert(0, {str(SCRIPT.parent)!r}); "
                        f"import valve_acceleration_matrix as m; m.columns(__import__('pathlib').Path({str(ref)!r}), "
                        "['time_s', 'Ex.9.valve_accel_mps2'])"], capture_output=True, text=True)
    assert p.returncode != 0 and "ref.csv" in p.stderr and "Ex.9.valve_accel_mps2" in p.stderr
    out = str(tmp_path / "o.md")
    for args, said in (([out, "--revolutions", "1"], "at least 2"), ([out, "--reuse-reference"], "needs --work"),
                       ([str(tmp_path / "nowhere" / "o.md")], "does not exist"),
                       ([out, "--work", str(tmp_path)], "config.yaml")):
        p = subprocess.run([sys.executable, str(SCRIPT), str(VALVETRAIN), str(tmp_path / "config.yaml"), *args],
                           capture_output=True, text=True)
        assert p.returncode != 0 and said in p.stderr, p.stderr
        assert not (tmp_path / "o.md").exists() and not (tmp_path / "o.md.partial").exists()
