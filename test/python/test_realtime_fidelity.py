"""The real-time model against the reference on the default engine at 700, 900 and 1100 r/min,
In.2 alone and all eight elements, over the settled second revolution (issue 4's fidelity
list; the natural frequencies and In.2 at 700 r/min in detail are test_realtime_model, the
valve acceleration test_realtime_valve_acceleration.py). Where the issue's target holds
everywhere it is asserted (peak bending deflection within 5 %); where it does not yet, the
measured level is held so that it cannot get worse unseen, and every number is printed
(README, "Two models"): peak cam normal force (target 3 %, measured up to 9 % with eight
elements), film RMS over the cycle (target 5 %, measured up to 5.2 %), peak angular deviation
(target 5 %, measured up to 8.5 % with eight elements at 1100 r/min, 11 % in another build)."""
import numpy as np
import pytest

from conftest import CONFIG, run_valvetrain

CASES = [(("In.2",), 700), (("In.2",), 900), (("In.2",), 1100), ("all", 700), ("all", 900), ("all", 1100)]


def run(tmp_path, model, active, rpm):
    out = tmp_path / f"{model}_{rpm}_{len(active)}.csv"
    args = ["simulate", CONFIG, "--model", model, "--cam-rpm", rpm, "--duration", 2 * 60 / rpm, "--out", out, "--quiet"]
    if active != "all":
        args += ["--active", ",".join(active)]
    run_valvetrain(*args, check=True)
    lines = [l for l in out.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.genfromtxt(lines[1:], delimiter=",")
    return {h: data[:, i] for i, h in enumerate(head)}


@pytest.mark.parametrize("active,rpm", CASES)
def test_realtime_against_reference(tmp_path, active, rpm):
    ref, rt = run(tmp_path, "reference", active, rpm), run(tmp_path, "realtime", active, rpm)
    k = ref["time_s"] > ref["time_s"][-1] - 60 / rpm
    elements = sorted({h.rsplit(".", 1)[0] for h in ref if h.endswith(".normal_force_N")})
    worst = {"force": 0.0, "film": 0.0, "bending": 0.0, "angle": 0.0}
    for e in elements:
        peak = lambda d, q: np.nanmax(np.abs(d[f"{e}.{q}"][k]))  # noqa: E731
        rms = lambda d: np.sqrt(np.nanmean(d[f"{e}.film_thickness_m"][k] ** 2))  # noqa: E731
        worst["force"] = max(worst["force"], abs(peak(rt, "normal_force_N") / peak(ref, "normal_force_N") - 1))
        worst["film"] = max(worst["film"], abs(rms(rt) / rms(ref) - 1))
        worst["bending"] = max(worst["bending"], abs(peak(rt, "deflection_normal_m") / peak(ref, "deflection_normal_m") - 1))
        worst["angle"] = max(worst["angle"], abs(peak(rt, "angular_deviation_rad") / peak(ref, "angular_deviation_rad") - 1))
    print(f"{len(elements)} element(s) at {rpm} r/min, worst over the elements: " +
          ", ".join(f"{q} {100 * v:.1f} %" for q, v in worst.items()))
    assert worst["bending"] < 0.05  # the target
    # Measured levels held. The angular peak with eight elements at 1100 r/min moves with the
    # build (8.5 % Release, 11 % in make test-asan's RelWithDebInfo): a peak of its 2-4 kHz ringing.
    assert worst["force"] < 0.10 and worst["film"] < 0.06 and worst["angle"] < 0.12
