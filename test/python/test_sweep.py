"""`valvetrain sweep`: speeds run as separate processes, merged into sweep.json and the plots;
the quantities move the way the physics says (contact force up with speed, the tappet leaving
the cam above the lift-off speed that test_realtime_model measures, 1219 r/min, and not below
it); commands.txt is the same sweep for GNU parallel or a Slurm array, and the merge alone on
its output gives the same sweep.json; bad ranges are refused and leave nothing."""
import json
import shlex
import subprocess

import pytest

from conftest import CONFIG, SOURCE_DIR, run_valvetrain


def test_a_sweep_over_the_lift_off_speed(tmp_path):
    out = tmp_path / "sweep"
    p = run_valvetrain("sweep", CONFIG, "--cam-rpm", "600:1400:400", "--active", "In.2", "--jobs", 2, "--out", out)
    assert p.returncode == 0, p.stderr
    s = json.loads((out / "sweep.json").read_text())
    assert s["cam_rpm"] == [600, 1000, 1400]
    m = s["elements"]["In.2"]
    forces = [x["peak_normal_force_N"] for x in m]
    assert forces[0] < forces[1] < forces[2]
    assert [x["tappet_leaves_cam"] for x in m] == [False, False, True]
    assert s["summary"]["In.2"]["valve_float_from_cam_rpm"] == 1400
    assert all(x["seating_velocity_m_s"] > 0 for x in m)
    assert [x["seating_velocity_m_s"] for x in m] == sorted(x["seating_velocity_m_s"] for x in m)
    assert any(600 < f < 800 for f in s["natural_frequencies_hz"])  # the overall mode in the Campbell diagram
    for png in ("campbell.png", "waterfall.png", "versus_speed.png"):
        assert (out / png).stat().st_size > 20000
    assert "In.2: valve float from 1400" in p.stdout
    # The same points from commands.txt (as GNU parallel would run them), then the merge alone.
    lines = [l for l in (out / "commands.txt").read_text().splitlines() if not l.startswith("#")]
    assert len(lines) == 3
    before = (out / "sweep.json").read_text()
    for line in lines:
        subprocess.run(shlex.split(line), check=True, timeout=300)
    subprocess.run(["/usr/bin/python3", str(SOURCE_DIR / "scripts" / "sweep_report.py"), str(out), "--no-plots"],
                   check=True, capture_output=True, timeout=300)
    assert (out / "sweep.json").read_text() == before


def test_the_lubrication_margin_is_tilt_across_the_lobe_over_the_thinnest_film(tmp_path):
    import numpy as np
    out = tmp_path / "sweep"
    p = run_valvetrain("sweep", CONFIG, "--cam-rpm", "1000:1000:1", "--active", "In.2", "--out", out, "--no-plots",
                       "--lubrication-limit", "1e9")
    assert p.returncode == 0, p.stderr
    s = json.loads((out / "sweep.json").read_text())
    m = s["elements"]["In.2"][0]
    lines = [l for l in next((out / "points").glob("*.csv")).read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.genfromtxt(lines[1:], delimiter=",")
    t = data[:, 0]
    k = t > t[-1] - 0.06
    slope = data[k, head.index("In.2.bending_slope_rad")]
    film = data[k, head.index("In.2.film_thickness_m")]
    width = 0.016  # config cam_defaults.width_m
    assert m["peak_tilt_across_lobe_m"] == pytest.approx(np.abs(slope).max() * width, rel=1e-9)
    assert m["tilt_over_min_film"] == pytest.approx(np.abs(slope).max() * width / np.nanmin(film), rel=1e-9)
    assert not m["lubrication_flag"] and s["summary"]["In.2"]["lubrication_flag_at_cam_rpm"] == []
    # At the default limit (1: the tilt as thick as the film) it is flagged: the film at the
    # entrainment reversal is nanometres, the tilt micrometres (README, "Speed sweeps").
    p = run_valvetrain("sweep", CONFIG, "--cam-rpm", "1000:1000:1", "--active", "In.2", "--out", out, "--no-plots")
    assert json.loads((out / "sweep.json").read_text())["summary"]["In.2"]["lubrication_flag_at_cam_rpm"] == [1000]


def test_commands_only_writes_the_points_to_run_elsewhere(tmp_path):
    out = tmp_path / "sweep"
    p = run_valvetrain("sweep", CONFIG, "--cam-rpm", "700:900:100", "--active", "In.2", "--out", out,
                       "--commands-only")
    assert p.returncode == 0, p.stderr
    lines = [l for l in (out / "commands.txt").read_text().splitlines() if not l.startswith("#")]
    assert len(lines) == 3 and all(str(out / "points") in l for l in lines)
    assert not list((out / "points").iterdir()) and json.loads((out / "modes.json").read_text())["system"]


def test_bad_ranges_are_refused_and_leave_nothing(tmp_path):
    out = tmp_path / "sweep"
    for spec in ("1400:600:100", "600:1400", "600:1400:0", "a:b:c"):
        p = run_valvetrain("sweep", CONFIG, "--cam-rpm", spec, "--out", out)
        assert p.returncode == 2 and "FROM:TO:STEP" in p.stderr, (spec, p.stderr)
    p = run_valvetrain("sweep", CONFIG, "--cam-rpm", "600:800:100", "--active", "In.9", "--out", out)
    assert p.returncode == 2 and "In.9" in p.stderr
    assert not list(tmp_path.iterdir())
