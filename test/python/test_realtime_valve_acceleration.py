"""The real-time model's valve acceleration against the reference model's, both low-passed at
the cut-off (4th-order Butterworth, zero phase, scipy), over the settled second revolution of
In.2 alone at 700 r/min: the issue's measure (Pearson r >= 0.95, NRMSE <= 10 %) is NOT met
today; this test holds what is measured (r 0.81, NRMSE 0.60: README, "Two models") so that it
cannot get worse unseen, and prints the numbers."""
import numpy as np
import pytest

from conftest import CONFIG, run_valvetrain

signal = pytest.importorskip("scipy.signal")


def valve_acceleration(tmp_path, model):
    csv = tmp_path / f"{model}.csv"
    run_valvetrain("simulate", CONFIG, "--model", model, "--active", "In.2", "--cam-rpm", 700, "--duration", 0.35,
                   "--out", csv, "--quiet", check=True)
    lines = [l for l in csv.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.genfromtxt(lines[1:], delimiter=",")
    return data[:, head.index("time_s")], data[:, head.index("In.2.valve_accel_mps2")]


def test_the_valve_acceleration_below_the_cut_off_holds_what_is_measured(tmp_path):
    t, ref = valve_acceleration(tmp_path, "reference")
    t_rt, rt = valve_acceleration(tmp_path, "realtime")
    assert np.array_equal(t, t_rt)
    sos = signal.butter(4, 4000.0, fs=20000.0, output="sos")
    last = t > t[-1] - 60 / 700
    a, b = signal.sosfiltfilt(sos, ref)[last], signal.sosfiltfilt(sos, rt)[last]
    r = np.corrcoef(a, b)[0, 1]
    nrmse = np.sqrt(np.mean((b - a) ** 2) / np.mean(a ** 2))
    print(f"In.2 700 r/min valve acceleration below 4 kHz: r {r:.3f}, NRMSE {nrmse:.3f} (issue: 0.95, 0.10)")
    assert r > 0.78 and nrmse < 0.65
