"""`valvetrain simulate` outputs read back by independent readers: Debian's python rosbag,
the `rosbags` package (pure Python, its own parser), and numpy on the CSV. Checks topics,
types, counts, sample contiguity and stamps, provenance, and the kinematics themselves."""
import re
import hashlib
import math
import os

import numpy as np
import pytest
import rosbag

from conftest import CONFIG, STAMP_ORIGIN, run_valvetrain

NS = "/valvetrain"
STATE_TOPICS = {
    f"{NS}/cam_state": "valvetrain_hil/CamState",
    f"{NS}/contacts": "valvetrain_hil/CamContactArray",
    f"{NS}/valve_train": "valvetrain_hil/ValveTrainMotionArray",
    f"{NS}/camshaft_state": "valvetrain_hil/CamshaftState",
}
ELEMENT_COLUMNS = ["lift_kin_m", "tappet_disp_m", "normal_force_N", "friction_force_N",
                   "cam_torque_Nm", "film_thickness_m", "entraining_velocity_m_s",
                   "contact_offset_m", "pushrod_force_N", "spring_force_N", "seat_force_N",
                   "valve_disp_m", "valve_vel_m_s", "valve_accel_mps2", "deflection_normal_m",
                   "deflection_tangential_m", "angular_deviation_rad", "bending_slope_rad"]


def read_csv(path):
    lines = path.read_text().splitlines()
    meta = dict(ln[2:].split(": ", 1) for ln in lines if ln.startswith("# ") and ": " in ln)
    body = [ln for ln in lines if not ln.startswith("#")]
    header = body[0].split(",")
    data = np.array([[float(x) for x in ln.split(",")] for ln in body[1:]])
    return meta, header, data


def test_no_partial_files_left(simulated_run):
    assert not list(simulated_run["dir"].glob("*.partial"))
    assert "peak contact force" in simulated_run["stdout"]
    assert "real-time factor" in simulated_run["stdout"]


def test_bag_topics_types_and_counts(simulated_run):
    n_samples = round(simulated_run["duration"] * simulated_run["sample_rate"]) + 1
    batch = round(simulated_run["sample_rate"] / simulated_run["state_rate"])
    with rosbag.Bag(str(simulated_run["bag"])) as bag:
        info = bag.get_type_and_topic_info().topics
        expected = dict(STATE_TOPICS)
        expected[f"{NS}/metadata"] = "valvetrain_hil/SimulationMetadata"
        for g in ("in_2", "ex_2"):
            expected[f"{NS}/valve_acceleration/{g}"] = "valvetrain_hil/AccelerometerBatch"
        assert {t: i.msg_type for t, i in info.items()} == expected
        for t in STATE_TOPICS:
            assert info[t].message_count == math.ceil(n_samples / batch)
        assert info[f"{NS}/metadata"].message_count == 1


def test_accelerometer_batches_are_contiguous_and_stamped(simulated_run):
    rate = simulated_run["sample_rate"]
    with rosbag.Bag(str(simulated_run["bag"])) as bag:
        for g in ("in_2", "ex_2"):
            expected_index = 0
            for _, m, _ in bag.read_messages(topics=[f"{NS}/valve_acceleration/{g}"]):
                assert m.first_sample_index == expected_index
                assert m.sample_rate == rate and m.unit == "m/s^2" and m.channel == g
                t = m.header.stamp.to_sec() - STAMP_ORIGIN
                assert abs(t - m.first_sample_index / rate) < 1e-6
                expected_index += len(m.samples)
            assert expected_index == round(simulated_run["duration"] * rate) + 1


def test_stamps_line_up_across_topics(simulated_run):
    stamps = {}
    with rosbag.Bag(str(simulated_run["bag"])) as bag:
        for topic, m, _ in bag.read_messages(topics=list(STATE_TOPICS)):
            stamps.setdefault(topic, []).append((m.header.stamp.to_nsec(), m.model_time))
    ref = stamps[f"{NS}/cam_state"]
    for topic, s in stamps.items():
        assert s == ref, topic
    for ns, t in ref:
        assert abs(ns * 1e-9 - STAMP_ORIGIN - t) < 1e-6


def test_metadata_carries_provenance(simulated_run):
    with rosbag.Bag(str(simulated_run["bag"])) as bag:
        (_, meta, _), = list(bag.read_messages(topics=[f"{NS}/metadata"]))
    assert meta.config_sha256 == hashlib.sha256(CONFIG.read_bytes()).hexdigest()
    assert meta.model == "reference"
    assert meta.integrator == "cvode-bdf" and meta.relative_tolerance == 1e-6
    assert list(meta.element_names) == ["In.2", "Ex.2"]
    assert list(meta.element_graph_names) == ["in_2", "ex_2"]
    assert meta.git_revision and meta.package_version
    assert meta.model_time_origin == STAMP_ORIGIN
    assert list(meta.fields_not_modelled) == []


def test_independent_reader_rosbags_agrees(simulated_run):
    if not os.environ.get("VT_REQUIRE_INDEPENDENT_READERS"):
        pytest.importorskip("rosbags", reason="rosbags comes with .venv (make test)")
    from rosbags.rosbag1 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    counts, accel = {}, {}
    with Reader(simulated_run["bag"]) as reader:
        for c in reader.connections:
            store.register(get_types_from_msg(c.msgdef.data, c.msgtype))
        for c, _, raw in reader.messages():
            counts[c.topic] = counts.get(c.topic, 0) + 1
            if "valve_acceleration" in c.topic:
                m = store.deserialize_ros1(raw, c.msgtype)
                accel.setdefault(m.channel, []).append(np.asarray(m.samples))
    with rosbag.Bag(str(simulated_run["bag"])) as bag:
        info = bag.get_type_and_topic_info().topics
        assert counts == {t: i.message_count for t, i in info.items()}
    _, header, data = read_csv(simulated_run["csv"])
    for name, g in (("In.2", "in_2"), ("Ex.2", "ex_2")):
        from_bag = np.concatenate(accel[g])
        from_csv = data[:, header.index(f"{name}.valve_accel_mps2")]
        np.testing.assert_allclose(from_bag, from_csv, rtol=1e-6, atol=1e-3)


def test_csv_columns_are_the_documented_ones(simulated_run):
    meta, header, data = read_csv(simulated_run["csv"])
    expected = ["time_s", "cam_angle_rad", "cam_speed_rad_s", "drive_torque_Nm"]
    for name in simulated_run["elements"]:
        expected += [f"{name}.{c}" for c in ELEMENT_COLUMNS]
    assert header == expected
    assert data.shape == (round(simulated_run["duration"] * simulated_run["sample_rate"]) + 1, len(expected))
    assert meta["config_sha256"] == hashlib.sha256(CONFIG.read_bytes()).hexdigest()
    assert meta["model"] == "reference"


def test_camshaft_state_has_every_node(simulated_run):
    with rosbag.Bag(str(simulated_run["bag"])) as bag:
        _, m, _ = next(bag.read_messages(topics=[f"{NS}/camshaft_state"]))
    n = len(m.node_position)
    assert n > 20 and len(m.deflection_y) == len(m.deflection_z) == len(m.angular_deviation) == n
    assert m.node_position[0] == 0.0 and abs(m.node_position[-1] - 0.55) < 1e-12


def test_kinematic_model_metadata_says_what_is_missing(kinematic_run):
    with rosbag.Bag(str(kinematic_run["bag"])) as bag:
        (_, meta, _), = list(bag.read_messages(topics=[f"{NS}/metadata"]))
    assert meta.model == "kinematic" and "friction_force_N" in meta.fields_not_modelled


def test_kinematics_are_consistent_by_finite_differences(kinematic_run):
    """Valve acceleration equals the second time derivative of the valve lift, and the cam
    angle advances at the commanded speed: an independent check on the CSV alone."""
    simulated_run = kinematic_run
    _, header, data = read_csv(simulated_run["csv"])
    col = {h: data[:, i] for i, h in enumerate(header)}
    dt = 1.0 / simulated_run["sample_rate"]
    omega = 1100 * math.pi / 30
    np.testing.assert_allclose(np.unwrap(col["cam_angle_rad"]), omega * col["time_s"], atol=1e-6)
    for name in simulated_run["elements"]:
        x, a = col[f"{name}.valve_disp_m"], col[f"{name}.valve_accel_mps2"]
        fd = (x[2:] - 2 * x[1:-1] + x[:-2]) / dt**2
        open_ = (x[:-2] > 1e-4) & (x[1:-1] > 1e-4) & (x[2:] > 1e-4)
        assert open_.sum() > 100
        err = np.abs(fd[open_] - a[1:-1][open_])
        assert err.max() < 0.01 * np.abs(a).max(), f"{name}: {err.max()} m/s^2"


def test_film_only_when_loaded(simulated_run):
    _, header, data = read_csv(simulated_run["csv"])
    col = {h: data[:, i] for i, h in enumerate(header)}
    for name in simulated_run["elements"]:
        f, h = col[f"{name}.normal_force_N"], col[f"{name}.film_thickness_m"]
        floor = 50.0  # model::kFilmReportLoadFloor_N
        assert np.isnan(h[f <= floor]).all()
        loaded = h[f > floor]
        assert loaded.size > 100
        # Sub-micrometre to a few micrometres: the seed reports about 0.8 um at its maxima.
        assert np.isfinite(loaded).all() and (loaded > 0).all() and loaded.max() < 3e-6


def test_bad_config_writes_nothing(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(CONFIG.read_text().replace("max_element_length_m: 0.02", "max_element_length_m: -1"))
    out = tmp_path / "x.csv"
    p = run_valvetrain("simulate", bad, "--cam-rpm", 700, "--duration", 0.01, "--out", out)
    assert p.returncode == 2
    assert "camshaft.max_element_length_m" in p.stderr
    assert not list(tmp_path.glob("x.csv*"))


def test_unknown_element_and_bad_output_name(tmp_path):
    p = run_valvetrain("simulate", CONFIG, "--cam-rpm", 700, "--duration", 0.01,
                       "--active", "In.9", "--out", tmp_path / "x.csv")
    assert p.returncode == 2 and "In.9" in p.stderr
    p = run_valvetrain("simulate", CONFIG, "--cam-rpm", 700, "--duration", 0.01,
                       "--out", tmp_path / "x.txt")
    assert p.returncode == 2 and ".bag, .csv or .candump" in p.stderr


def test_a_real_time_model_beyond_its_range_is_an_error_not_a_result(tmp_path):
    """A contact force over 100 kN (some 80 times this engine's peak) stops the run with exit 2
    naming the element, the contact and the time, and writes nothing. Since the seated base
    (README, "Two models") no cut-off from 1.05 to 8 kHz goes unstable on the default engine, so
    the input is what goes beyond: the cam at 10000 r/min, 9 times its rated speed."""
    out = tmp_path / "run.csv"
    p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--active", "In.2", "--cam-rpm", 10000,
                       "--duration", 0.05, "--out", out, "--quiet")
    assert p.returncode == 2
    # The contact that goes first at nine times the rated speed is the model's business; that
    # the message names it with its force and the time is this test's.
    assert re.search(r"left the range of a valve train: In\.2 (cam-tappet|rocker-valve|valve seat) "
                     r"(force [0-9.]+ N|contact open by [0-9]+ mm) at t = [0-9.]+ s", p.stderr), p.stderr
    assert not out.exists() and not list(tmp_path.iterdir())


def test_a_real_time_start_at_an_8_khz_cut_off_settles_and_runs(tmp_path):
    """At an 8 kHz cut-off with the eight elements the quasi-static start's full corrections
    settle into a two-cycle; it was refused (exit 2) until half corrections were taken there
    (README, "Two models"; its statics against the reference's: test_realtime_model)."""
    out = tmp_path / "run.csv"
    p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 1100, "--duration", 0.01,
                       "--cutoff-hz", 8000, "--out", out, "--quiet")
    assert p.returncode == 0, p.stderr
    data = [l for l in out.read_text().splitlines() if not l.startswith("#")]
    assert len(data) == 1 + 201 and "In.1.normal_force_N" in data[0]


def test_the_seat_impacts_bounce_by_default_and_are_plastic_on_request(tmp_path):
    """--seat-impacts (realtime only): by default a closing valve bounces off its seat (the
    restitution of the reference's valve, 0.49): the sample after its first arrival it leaves the
    seat at 0.45 of its arrival speed (measured; the spring's preload decelerating it within the
    step); plastic, it stays (0). Refused for the reference model and for an unknown kind."""
    def rebound(*extra):
        """The valve's velocity the sample after it first reaches its seat, over its arrival's."""
        out = tmp_path / "run.csv"
        p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--active", "In.2", "--cam-rpm", 1100,
                           "--duration", 0.06, "--out", out, "--quiet", *extra)
        assert p.returncode == 0, p.stderr
        lines = [l for l in out.read_text().splitlines() if not l.startswith("#")]
        head = lines[0].split(",")
        data = np.genfromtxt(lines[1:], delimiter=",")
        column = lambda name: data[:, head.index(f"In.2.{name}")]  # noqa: E731
        closing = np.flatnonzero(column("lift_kin_m") > 1e-3)[-1]  # the lobe's last millimetre
        arrival = closing + np.flatnonzero(column("valve_disp_m")[closing:] <= 0.0)[0]
        velocity = column("valve_vel_m_s")
        return velocity[arrival] / -velocity[arrival - 1]
    bounce, plastic = rebound(), rebound("--seat-impacts", "plastic")
    print(f"valve velocity after its first arrival on the seat over its arrival's: bounce {bounce:+.2f}, plastic {plastic:+.2f}")
    assert 0.3 < bounce < 0.6 and abs(plastic) < 0.1
    p = run_valvetrain("simulate", CONFIG, "--model", "reference", "--cam-rpm", 700, "--duration", 0.001,
                       "--seat-impacts", "plastic", "--out", tmp_path / "ref.csv")
    assert p.returncode == 2 and "--seat-impacts: only with --model realtime" in p.stderr
    p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 700, "--duration", 0.001,
                       "--seat-impacts", "elastic", "--out", tmp_path / "x.csv")
    assert p.returncode == 2 and "expected bounce or plastic" in p.stderr


def test_the_opening_window_sets_how_many_steps_a_run_takes(tmp_path):
    """--opening-window (realtime only): 0 gives one step per 20 kHz sample, the default 0.3 ms a
    few per cent more (the half steps after each valve opening; eight elements at 1100 r/min:
    1.17 per sample), a longer window more; refused for the reference model and when negative."""
    def steps_per_sample(*extra):
        p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 1100, "--duration", 0.06,
                           "--out", tmp_path / "run.csv", *extra)
        assert p.returncode == 0, p.stderr
        m = re.search(r"fixed steps of at most [0-9.]+ us: [0-9]+ steps \(([0-9.]+) per output sample\)", p.stdout)
        assert m, p.stdout
        return float(m.group(1))
    whole, default, long = steps_per_sample("--opening-window", 0), steps_per_sample(), steps_per_sample("--opening-window", 1.5e-3)
    assert whole == pytest.approx(1.0, abs=0.005)
    assert 1.05 < default < 1.4 and long > default + 0.1
    p = run_valvetrain("simulate", CONFIG, "--model", "reference", "--cam-rpm", 700, "--duration", 0.001,
                       "--opening-window", 1e-3, "--out", tmp_path / "ref.csv")
    assert p.returncode == 2 and "--opening-window: only with --model realtime" in p.stderr
    p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 700, "--duration", 0.001,
                       "--opening-window", -1e-3, "--out", tmp_path / "neg.csv")
    assert p.returncode == 2 and "--opening-window" in p.stderr


def test_the_shaft_support_option_sets_the_modes_kept_above_the_cut_off(tmp_path):
    """--shaft-support X (realtime only): the shaft's bending modes up to X times the cut-off kept
    as support modes, two coordinates at the default 1.25 (the pair near 4.4 kHz), none at 1, the
    step unchanged; the run's description says so. Refused below 1 and for the reference model."""
    def described(*extra):
        out = tmp_path / "run.csv"
        p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 1100, "--duration", 0.002,
                           "--out", out, "--quiet", *extra)
        assert p.returncode == 0, p.stderr
        line = next(l for l in out.read_text().splitlines() if l.startswith("# model_description:"))
        m = re.search(r"\((\d+) coordinates, .*fixed steps of at most ([0-9.]+) us", line)
        assert m, line
        return int(m.group(1)), float(m.group(2)), line
    default, none = described(), described("--shaft-support", 1)
    assert default[0] == none[0] + 2 and default[1] == none[1]
    assert "as support modes" in default[2] and "support" not in none[2]
    p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 700, "--duration", 0.001,
                       "--shaft-support", 0.5, "--out", tmp_path / "x.csv")
    assert p.returncode == 2 and "--shaft-support 0.5: expected 1 or more" in p.stderr
    p = run_valvetrain("simulate", CONFIG, "--model", "reference", "--cam-rpm", 700, "--duration", 0.001,
                       "--shaft-support", 1.25, "--out", tmp_path / "ref.csv")
    assert p.returncode == 2 and "--shaft-support: only with --model realtime" in p.stderr
