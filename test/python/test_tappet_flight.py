"""The tappet's flight off the base circle (eight elements at 700 r/min: the neighbours' events
bend the shaft under In.2's cam and throw its tappet side off for about 7 deg): in the air the
tappet side is held by the rocker's return preload alone, so it decelerates at that preload over
its mass, 10 N / 0.236 kg = 42.3 m/s^2 on the default engine (the reference: 38.8). With the
real-time model's tappet-free base (the default, `--tappet-flight-steps 4`) the flight is
fitted at 43.3 m/s^2; on the seated base (`--tappet-flight-steps 0`), which retains 59 % of the
tappet side's mass, at 65.8. The option is refused for the reference model and below zero."""
import numpy as np
import pytest

from conftest import CONFIG, run_valvetrain

RPM = 700
RETURN_PRELOAD_N = 10.0
# tappet, pushrod, and the rocker's inertia at its 25 mm pushrod arm (config/engine_4cyl_diesel.yaml)
TAPPET_SIDE_KG = 0.122 + 0.052 + 3.9e-5 / 0.025 ** 2


def flight_deceleration(tmp_path, *extra):
    """The fitted acceleration of In.2's tappet over the middle of its flight off the base
    circle in the third revolution (77-84 deg of cam angle), and the flight's height."""
    csv = tmp_path / "run.csv"
    run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", RPM, "--duration", 3.05 * 60 / RPM,
                   "--out", csv, "--quiet", *extra, check=True)
    lines = [l for l in csv.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.genfromtxt(lines[1:], delimiter=",")
    col = {h: data[:, i] for i, h in enumerate(head)}
    t = col["time_s"]
    angle = np.degrees(col["cam_angle_rad"]) % 360
    third = (t > 2 * 60 / RPM) & (t <= 3 * 60 / RPM)
    tappet = col["In.2.tappet_disp_m"]
    gap = tappet - col["In.2.lift_kin_m"] - col["In.2.deflection_normal_m"]
    flying = np.flatnonzero(third & (angle > 76) & (angle < 85) & (gap > 5e-6))
    assert len(flying) > 20, "In.2's tappet did not fly off the base circle before its opening"
    middle = flying[len(flying) // 5: 4 * len(flying) // 5]
    curve = np.polyfit(t[middle] - t[middle[0]], tappet[middle], 2)
    # Landed before the opening: back on the cam, within its contact's compression.
    after = third & (angle > 85) & (angle < 88)
    assert np.all(np.abs(gap[after]) < 10e-6), f"In.2's tappet not back on its cam at 85-88 deg: {gap[after].min()} m"
    return 2 * curve[0], gap[flying].max()


def test_a_tappet_flying_off_its_cam_decelerates_at_the_return_preload_over_its_mass(tmp_path):
    expected = -RETURN_PRELOAD_N / TAPPET_SIDE_KG
    default, height = flight_deceleration(tmp_path)
    seated, seated_height = flight_deceleration(tmp_path, "--tappet-flight-steps", 0)
    print(f"In.2's tappet in flight at {RPM} r/min, eight elements: {default:.1f} m/s^2, {1e6 * height:.0f} um high "
          f"(on the seated base {seated:.1f} m/s^2, {1e6 * seated_height:.0f} um); F / m = {expected:.1f} m/s^2")
    assert default == pytest.approx(expected, rel=0.1)  # measured -43.3
    assert seated < 1.3 * expected  # measured -65.8: the seated base's 59 % of the mass


def test_the_tappet_flight_option_is_refused_where_it_means_nothing(tmp_path):
    p = run_valvetrain("simulate", CONFIG, "--model", "reference", "--cam-rpm", RPM, "--duration", 0.001,
                       "--tappet-flight-steps", 4, "--out", tmp_path / "ref.csv")
    assert p.returncode == 2 and "--tappet-flight-steps: only with --model realtime" in p.stderr
    p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", RPM, "--duration", 0.001,
                       "--tappet-flight-steps", -1, "--out", tmp_path / "neg.csv")
    assert p.returncode == 2 and "--tappet-flight-steps -1: expected 0 or more steps" in p.stderr
