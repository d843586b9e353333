"""One element on a rigid camshaft at 700 r/min: the C++ reference model against the
independent scipy implementation in independent_element.py. Normal force and valve
acceleration agree within 1 % RMS (of the signal's RMS) over the lift event."""
import re

import numpy as np

from conftest import CONFIG, run_valvetrain
from independent_element import simulate

RPM = 700.0
START = 0.0          # cam angle at t = 0: In.2 (lobe centre 140 deg) on its base circle
DURATION = 0.055     # to 231 deg: the whole event and the ringing after the valve seats
RATE = 20000.0


def rigid_shaft_config(tmp_path):
    """The shipped engine with the shaft and journals 10^4 times stiffer: deflections of a
    few nanometres, a rigid shaft for the element."""
    text = CONFIG.read_text()
    material = "youngs_modulus_Pa: 2.1e11, shear_modulus_Pa: 8.1e10"
    assert text.count(material) == 1, "the shipped camshaft material line changed"
    text = text.replace(material, "youngs_modulus_Pa: 2.1e15, shear_modulus_Pa: 8.1e14")
    text, n = re.subn(r"stiffness_y_N_m: 2.0e8, stiffness_z_N_m: 2.0e8",
                      "stiffness_y_N_m: 2.0e12, stiffness_z_N_m: 2.0e12", text)
    assert n == 3, "expected three journals to stiffen"
    path = tmp_path / "rigid.yaml"
    path.write_text(text)
    return path


def read_csv(path):
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    header = lines[0].split(",")
    return {h: col for h, col in zip(header, np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]]).T)}


def test_cpp_reference_agrees_with_independent_scipy_model(tmp_path):
    cfg = rigid_shaft_config(tmp_path)
    out = tmp_path / "cpp.csv"
    run_valvetrain("simulate", cfg, "--cam-rpm", RPM, "--duration", DURATION, "--active", "In.2",
                   "--rtol", 1e-8, "--start-angle-rad", START, "--out", out, check=True)
    cols = read_csv(out)
    t = cols["time_s"]
    # The premise: the shaft is rigid for the element (deflection at the cam below 10 nm,
    # under 0.5 % of the cam contact's own deflection of about 3 um at 1 kN).
    assert np.abs(cols["In.2.deflection_normal_m"]).max() < 1e-8
    normal_py, accel_py = simulate(str(cfg), "In.2", RPM, START, t)
    normal_cpp, accel_cpp = cols["In.2.normal_force_N"], cols["In.2.valve_accel_mps2"]
    # Compare over the event (valve open or its contact loaded).
    window = cols["In.2.lift_kin_m"] > 0.2e-3
    assert window.sum() > 300
    for name, a, b in (("normal force", normal_cpp, normal_py), ("valve acceleration", accel_cpp, accel_py)):
        err = np.sqrt(np.mean((a[window] - b[window]) ** 2)) / np.sqrt(np.mean(b[window] ** 2))
        print(f"{name}: RMS difference {100 * err:.3f} % of the signal RMS")
        assert err < 0.01, f"{name}: RMS difference {100 * err:.2f} % of the signal RMS"
