"""`valvetrain compare` on bags with known answers (synthetic_bags.py, written by rosbags, an
independent writer): identical inputs score perfectly; a known gain, delay and noise are
recovered, with the 735 Hz peak and the 3rd and 7th orders; a drifting speed is tracked; a gap
is found and the result labelled partial; without a cam reference the phase is found by
correlation and the report says so; bad input is a clear error and leaves no report."""
import json
import pathlib
import math

import pytest

from conftest import run_valvetrain

pytest.importorskip("rosbags")
import synthetic_bags  # noqa: E402

SIM_TOPIC = "/valvetrain/valve_acceleration/in_2"


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    d = tmp_path_factory.mktemp("compare")
    return {
        "sim": synthetic_bags.write(d / "sim.bag", kind="batch", rate=20000, duration=1.5),
        "known": synthetic_bags.write(d / "known.bag", kind="imu", gain=1.25, delay_rad=0.02, noise=20, duration=1.5),
        "drift": synthetic_bags.write(d / "drift.bag", kind="imu", drift=0.05, duration=1.5),
        "gap": synthetic_bags.write(d / "gap.bag", kind="imu", duration=1.5, drop=[(4000, 4500)]),
        "noref": synthetic_bags.write(d / "noref.bag", kind="imu", delay_rad=1.0, duration=1.5, with_cam_state=False),
        # TDC pulses once per crank revolution, the first at cam angle 180 deg (the overlap TDC):
        # counted from there, the recording's cycle is half a turn off until correlation says.
        "tdc": synthetic_bags.write(d / "tdc.bag", kind="imu", duration=1.5, with_cam_state=False, with_pulses=True,
                                    pulse_every=math.pi, pulse_first=math.pi),
        "pulse": synthetic_bags.write(d / "pulse.bag", kind="imu", drift=0.05, duration=1.5, with_cam_state=False,
                                      with_pulses=True),
        # Stamps off the uniform grid by up to 20 % of a period (the values taken at those times).
        "jitter": synthetic_bags.write(d / "jitter.bag", kind="imu", duration=1.5, stamp_jitter=0.2),
        # The bag's receive time behind the header stamps: the accelerometer by 250 ms (its
        # messages come after the cam states they belong with), or the cam state by 250 ms.
        "late_accel": synthetic_bags.write(d / "late_accel.bag", kind="imu", duration=1.5, accel_bag_delay=0.25),
        "late_reference": synthetic_bags.write(d / "late_reference.bag", kind="imu", duration=1.5,
                                               reference_bag_delay=0.25),
        "plain": synthetic_bags.write(d / "plain.bag", kind="imu", duration=1.5),
        "two": synthetic_bags.write(d / "two.bag", kind="imu", duration=1.5, second_channel_gain=0.5, empty_topic=True),
        "dir": d,
    }


def compare(bags, measured, topic="/bench/accel", *extra, ok=True):
    report = bags["dir"] / f"report_{measured}"
    p = run_valvetrain("compare", "--measured", bags[measured] if measured in bags else measured,
                       "--simulated", bags["sim"], "--topic", f"{topic}={SIM_TOPIC}", "--report", report,
                       "--no-plots", *extra)
    if ok:
        assert p.returncode == 0, p.stderr
        return json.loads((report / "report.json").read_text())["channels"][0], p
    return None, p


def test_identical_inputs_score_perfectly(bags):
    ch, _ = compare(bags, "sim", SIM_TOPIC)
    m = ch["metrics"]
    assert m["pearson_r"] == pytest.approx(1, abs=1e-12) and m["nrmse"] == pytest.approx(0, abs=1e-12)
    assert m["sprague_geers_comprehensive"] == pytest.approx(0, abs=1e-6) and m["shift_deg"] == pytest.approx(0, abs=1e-6)
    assert ch["verdict"] == "good" and not ch["partial"]


def test_known_gain_delay_and_noise_are_recovered(bags):
    ch, p = compare(bags, "known")
    m = ch["metrics"]
    # c = s, m = 1.25 s(theta - 0.02) + noise: M = 1 / 1.25 - 1 = -0.2 (noise averaged over
    # 17 cycles: 20 / sqrt(17) against an RMS of 83), shift -0.02 rad (the simulation leads).
    assert m["sprague_geers_magnitude"] == pytest.approx(-0.2, abs=0.01)
    assert m["shift_deg"] == pytest.approx(-math.degrees(0.02), abs=0.1)
    assert m["pearson_r_at_shift"] > 0.99
    assert m["peak_to_peak_ratio"] == pytest.approx(0.8, abs=0.05)
    assert ch["measured"]["type"] == "sensor_msgs/Imu" and ch["simulated"]["type"] == "valvetrain_hil/AccelerometerBatch"
    assert ch["mean_speed_rpm"] == pytest.approx(700, rel=1e-3)
    top = ch["psd_peaks_hz"][0]
    assert top["measured"]["frequency"] == pytest.approx(735, rel=0.005)
    assert top["simulated"]["frequency"] == pytest.approx(735, rel=0.005)
    orders = {round(o["measured"]["frequency"]): o["measured"]["value"] for o in ch["order_peaks"]}
    assert orders[3] == pytest.approx(1.25 * 50, rel=0.02) and orders[7] == pytest.approx(1.25 * 30, rel=0.02)
    assert "in_2" not in p.stdout.split(":")[0]  # the channel is named by the measured topic: accel


def test_the_coherence_with_the_simulation_is_high_at_its_orders_and_low_in_noise(bags):
    ch, _ = compare(bags, "known")
    coh = ch["coherence"]
    assert coh["cycles"] == ch["measured"]["cycles"] and coh["order"][63] == 63
    measured = [math.nan if v is None else v for v in coh["measured"]]
    # Order k of amplitude a over N = 1024 points: |S|^2 = (a N / 2)^2; the noise (sigma 20) about
    # N sigma^2 per order: 1 - coherence = (1 - 1/n) N sigma^2 / (|S|^2 + N sigma^2), within 50 %
    # (the resampling's interpolation and the noise's band below order 428 move it by less). At
    # order 63 (13.6 samples per period) the cubic interpolation's own error, different in each
    # cycle because the samples fall elsewhere on the angle grid, adds up to as much again.
    n, N = coh["cycles"], 1024
    for k, a, upper in ((3, 1.25 * 50, 1.5), (7, 1.25 * 30, 1.5), (63, 1.25 * 100, 2.0)):
        expected = (1 - 1 / n) * N * 20**2 / ((a * N / 2) ** 2 + N * 20**2)
        assert 0.5 * expected < 1 - measured[k] < upper * expected, k
    # Between them only the measured noise: about 1 / cycles, never near 1.
    noise = sorted(v for v in measured[20:50] if not math.isnan(v))
    assert noise and noise[len(noise) // 2] < 3.0 / coh["cycles"] and noise[-1] < 0.6
    assert ch["psd_peaks_hz"][0]["coherence"] == pytest.approx(1.0, abs=1e-3)
    assert coh["at_valve_train_mode"] == pytest.approx(1.0, abs=1e-3)
    assert all(v == pytest.approx(1.0, abs=1e-6) for v in (coh["simulated_periodicity"][k] for k in (3, 7, 63)))


def test_non_uniform_stamps_are_resampled_at_their_own_times(bags):
    ch, _ = compare(bags, "jitter")
    base, _ = compare(bags, "plain")
    m = ch["metrics"]
    assert ch["measured"]["gaps"] == [] and not ch["partial"]
    assert m["pearson_r"] > 0.9999 and abs(m["sprague_geers_magnitude"]) < 2e-3 and abs(m["shift_deg"]) < 0.05
    assert ch["measured"]["sample_rate_hz"] == pytest.approx(10000, rel=0.01)
    assert ch["measured"]["cycles"] == base["measured"]["cycles"]


@pytest.mark.parametrize("late", ["late_accel", "late_reference"])
def test_bag_time_behind_the_header_stamps_changes_nothing(bags, late):
    ch, _ = compare(bags, late)
    base, _ = compare(bags, "plain")
    assert ch["measured"]["cycles"] == base["measured"]["cycles"] and ch["measured"]["gaps"] == []
    for key, value in base["metrics"].items():
        assert ch["metrics"][key] == pytest.approx(value, rel=1e-9, abs=1e-12), key


def test_several_channels_at_once(bags):
    report = bags["dir"] / "report_two"
    p = run_valvetrain("compare", "--measured", bags["two"], "--simulated", bags["sim"], "--topic",
                       f"/bench/accel={SIM_TOPIC}", "--topic", f"/bench/accel_2={SIM_TOPIC}", "--report", report,
                       "--no-plots")
    assert p.returncode == 0, p.stderr
    channels = json.loads((report / "report.json").read_text())["channels"]
    assert [c["name"] for c in channels] == ["accel", "accel_2"]
    # The second channel is the first at half the gain: M = 1 / 0.5 - 1 = +1.
    assert channels[0]["metrics"]["sprague_geers_magnitude"] == pytest.approx(0.0, abs=1e-3)
    assert channels[1]["metrics"]["sprague_geers_magnitude"] == pytest.approx(1.0, abs=2e-3)
    assert channels[1]["metrics"]["pearson_r"] == pytest.approx(1.0, abs=1e-6)
    assert p.stdout.count("accel") >= 2 and (report / "accel_2_average.csv").exists()


def test_a_drifting_speed_is_tracked(bags):
    ch, _ = compare(bags, "drift")
    assert ch["metrics"]["pearson_r"] > 0.999 and abs(ch["metrics"]["sprague_geers_magnitude"]) < 0.005
    assert ch["mean_speed_rpm"] > 700 * 1.02  # faster on average than the simulation


def test_a_gap_is_found_and_the_result_labelled_partial(bags):
    ch, p = compare(bags, "gap")
    gaps = ch["measured"]["gaps"]
    assert len(gaps) == 1 and gaps[0]["missing_samples"] == 500
    assert gaps[0]["start_s"] == pytest.approx(1000 + 3999 / 10000, abs=1e-6)
    assert ch["partial"] and "PARTIAL" in p.stdout
    assert ch["measured"]["cycles"] < ch["simulated"]["cycles"] + 1  # cycles with the gap are in none
    assert ch["metrics"]["pearson_r"] > 0.999


def test_without_a_reference_the_phase_is_found_by_correlation(bags):
    ch, p = compare(bags, "noref")
    assert ch["aligned_by_correlation"] and "cross-correlation" in ch["alignment"]
    assert "aligned by correlation" in p.stdout
    assert ch["metrics"]["shift_deg"] == pytest.approx(-math.degrees(1.0), abs=0.5)
    assert ch["metrics"]["pearson_r"] > 0.99


def test_bad_input_is_a_clear_error_and_leaves_no_report(bags, tmp_path):
    _, p = compare(bags, str(tmp_path / "nosuch.bag"), ok=False)
    assert p.returncode == 2 and "no such file" in p.stderr
    _, p = compare(bags, "known", "/bench/nothing", ok=False)
    assert p.returncode == 2 and "no topic '/bench/nothing'" in p.stderr and "/bench/accel (sensor_msgs/Imu)" in p.stderr
    _, p = compare(bags, "known", "/valvetrain/cam_state", ok=False)
    assert p.returncode == 2 and "valvetrain_hil/CamState" in p.stderr and "sensor_msgs/Imu" in p.stderr
    _, p = compare(bags, "two", "/bench/silent", ok=False)
    # A topic whose publisher never sent anything (written by rosbags as a connection without
    # messages; rosbag record leaves it out altogether): the same clear error.
    assert p.returncode == 2 and "no topic '/bench/silent' with messages" in p.stderr, p.stderr
    # A recording cut off before its index was written (rosbag record killed): say how to reindex.
    rosbag = pytest.importorskip("rosbag")
    unindexed = tmp_path / "unindexed.bag"
    with rosbag.Bag(str(bags["known"])) as src:
        messages = list(src.read_messages(topics=["/bench/accel", "/valvetrain/cam_state"]))
    out = rosbag.Bag(str(unindexed) + ".tmp", "w")
    for topic, m, t in messages:
        out.write(topic, m, t)
    out._file.flush()
    unindexed.write_bytes((pathlib.Path(str(unindexed) + ".tmp")).read_bytes())  # as it was before close
    out.close()
    _, p = compare(bags, str(unindexed), ok=False)
    assert p.returncode == 2 and "not indexed" in p.stderr and "rosbag reindex" in p.stderr, p.stderr
    truncated = tmp_path / "truncated.bag"
    data = bags["known"].read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    _, p = compare(bags, str(truncated), ok=False)
    assert p.returncode == 2 and "truncated.bag" in p.stderr, p.stderr
    assert not list(bags["dir"].glob("*.partial"))
    assert not (bags["dir"] / f"report_{tmp_path / 'nosuch.bag'}").exists()
    # A failed run leaves the previous report as it was.
    report = bags["dir"] / "kept"
    good = ["--simulated", bags["sim"], "--topic", f"/bench/accel={SIM_TOPIC}", "--report", report, "--no-plots"]
    assert run_valvetrain("compare", "--measured", bags["known"], *good).returncode == 0
    before = (report / "report.json").read_text()
    assert run_valvetrain("compare", "--measured", truncated, *good).returncode == 2
    assert (report / "report.json").read_text() == before and not list(bags["dir"].glob("*.partial"))


def test_the_model_run_on_the_recordings_speed_matches_a_recording_of_itself(bags, tmp_path):
    """--model: the real-time model on the speed profile read off a recording made by the same
    model (valvetrain simulate): the same curve back, within what the 10 ms speed estimate and
    the start from rest at another angle leave (r >= 0.98, |M| <= 0.02)."""
    from conftest import CONFIG
    rec = tmp_path / "rec.bag"
    run_valvetrain("simulate", CONFIG, "--model", "realtime", "--active", "In.2", "--cam-rpm", 700,
                   "--duration", 1.2, "--out", rec, "--quiet", check=True)
    report = tmp_path / "r"
    p = run_valvetrain("compare", "--measured", rec, "--model", CONFIG, "--report", report, "--no-plots")
    assert p.returncode == 0, p.stderr
    ch = json.loads((report / "report.json").read_text())["channels"][0]
    assert ch["metrics"]["pearson_r"] >= 0.98 and abs(ch["metrics"]["sprague_geers_magnitude"]) <= 0.02, ch["metrics"]
    assert ch["simulated"]["type"] == "simulation" and "on the recording's speed" in ch["simulated"]["source"]
    assert "simulating In.2" in p.stderr  # progress
    p = run_valvetrain("compare", "--measured", bags["noref"], "--model", CONFIG, "--topic",
                       f"/bench/accel={SIM_TOPIC}", "--report", report, "--no-plots")
    assert p.returncode == 2 and "needs the recording's cam reference" in p.stderr

    # The same recording with its cam state replaced by a pulse (once per revolution at 0, or
    # TDC pulses at 180 and 360 deg, given as starting at 0: the wrong half turn, which
    # correlation must undo): the speed between pulses, the same answer.
    rosbag = pytest.importorskip("rosbag")
    import numpy as np
    from sensor_msgs.msg import TimeReference
    with rosbag.Bag(str(rec)) as b:
        states = [(m.header.stamp.to_sec(), m.angle) for _, m, _ in b.read_messages(topics=["/valvetrain/cam_state"])]
        accel = list(b.read_messages(topics=[SIM_TOPIC]))
    t, a = np.array(states).T
    unwrapped = np.unwrap(a)
    for kind, step, first, given_deg in (("pulse", 2 * math.pi, 2 * math.pi, 0), ("tdc", math.pi, math.pi, 0)):
        targets = np.arange(first, unwrapped[-1], step)
        pulse_times = np.interp(targets, unwrapped, t)
        bag = tmp_path / f"{kind}.bag"
        with rosbag.Bag(str(bag), "w") as out:
            for topic, m, stamp in accel:
                out.write(topic, m, stamp)
            for i, tp in enumerate(pulse_times):
                m = TimeReference()
                m.header.seq, m.header.stamp = i, rospy_time(tp)
                m.time_ref, m.source = m.header.stamp, "cam"
                out.write("/bench/pulse", m, m.header.stamp)
        p = run_valvetrain("compare", "--measured", bag, "--model", CONFIG, "--reference", "/bench/pulse",
                           "--reference-type", kind, "--pulse-angle-deg", given_deg, "--report", report,
                           "--no-plots", "--quiet")
        assert p.returncode == 0, p.stderr
        ch = json.loads((report / "report.json").read_text())["channels"][0]
        assert ch["metrics"]["pearson_r"] >= 0.98 and abs(ch["metrics"]["sprague_geers_magnitude"]) <= 0.02, (kind, ch)
        assert ch["mean_speed_rpm"] == pytest.approx(700, rel=2e-3)
        if kind == "tdc":
            assert "resolved by correlation" in ch["alignment"] and ": moved)" in ch["alignment"], ch["alignment"]


def test_the_cam_lift_comes_from_the_simulated_bags_configuration_while_it_is_unchanged(bags, tmp_path):
    from conftest import CONFIG
    import numpy as np
    config = tmp_path / "engine.yaml"
    config.write_text(pathlib.Path(CONFIG).read_text())
    rec = tmp_path / "rec.bag"
    run_valvetrain("simulate", config, "--model", "kinematic", "--active", "In.2", "--cam-rpm", 700, "--duration", 0.6,
                   "--out", rec, "--quiet", check=True)
    report = tmp_path / "r"

    def lift_of(*extra):
        p = run_valvetrain("compare", "--measured", rec, "--simulated", rec, "--report", report, "--no-plots", *extra)
        assert p.returncode == 0, p.stderr
        lift = np.genfromtxt(report / "in_2_average.csv", delimiter=",", names=True)["cam_lift_mm"]
        return json.loads((report / "report.json").read_text())["cam_lift"], lift

    about, lift = lift_of()
    assert about["config"] == str(config) and 6.0 < np.nanmax(lift) < 6.6
    config.write_text(config.read_text() + "\n# edited after the run\n")
    about, lift = lift_of()
    assert about["config"] is None and "has changed" in about["why_not"] and np.isnan(lift).all()
    about, lift = lift_of("--config", CONFIG)
    assert about["config"] == str(CONFIG) and 6.0 < np.nanmax(lift) < 6.6
    p = run_valvetrain("compare", "--measured", bags["known"], "--simulated", bags["sim"], "--topic",
                       f"/bench/accel={SIM_TOPIC}", "--report", report, "--no-plots")
    assert p.returncode == 0, p.stderr
    assert "names no configuration" in json.loads((report / "report.json").read_text())["cam_lift"]["why_not"]


def rospy_time(seconds):
    import rospy
    return rospy.Time.from_sec(seconds)


def test_the_shipped_demo_bag_is_labelled_synthetic_and_compares(tmp_path):
    """test/data/demo_bench.bag (scripts/make_demo_bag.py): read by Debian's python rosbag as
    well, says it is synthetic, and `make demo`'s comparison of it runs: three dropped batches
    found, the result partial, the 735 Hz-region valve-train peak matched."""
    from conftest import CONFIG, SOURCE_DIR
    rosbag = pytest.importorskip("rosbag")
    bag = SOURCE_DIR / "test" / "data" / "demo_bench.bag"
    with rosbag.Bag(str(bag)) as b:
        about = [m.data for _, m, _ in b.read_messages(topics=["/bench/about"])]
    assert about and about[0].startswith("SYNTHETIC")
    report = tmp_path / "demo"
    p = run_valvetrain("compare", "--measured", bag, "--model", CONFIG, "--topic", "/bench/valve_accel/in_2",
                       "--reference", "/bench/cam_state", "--report", report, "--quiet")
    assert p.returncode == 0, p.stderr
    ch = json.loads((report / "report.json").read_text())["channels"][0]
    assert len(ch["measured"]["gaps"]) == 3 and ch["partial"]
    top = ch["psd_peaks_hz"][0]
    assert 600 < top["measured"]["frequency"] < 800 and top["simulated"] is not None
    for name in ("in_2_average.png", "in_2_psd.png", "in_2_orders.png"):
        assert (report / name).stat().st_size > 10000
    # With --model the averages have the element's cam lift under them (6 mm + 0.3 mm ramps).
    import numpy as np
    lift = np.genfromtxt(report / "in_2_average.csv", delimiter=",", names=True)["cam_lift_mm"]
    assert 6.0 < np.nanmax(lift) < 6.6 and np.nanmin(lift) == pytest.approx(0.0, abs=1e-4)  # the spline: 18 nm under


def stiffer(text, factor):
    """Every stiffness of the valve-train mode's path times `factor`: the element's springs and
    contacts, the valve spring's rate, the camshaft's moduli and its bearings (the mode rings
    through the shaft too: with the element's alone the ringing moves 1.7 %, README)."""
    import re
    text = re.sub(r"(youngs_modulus_Pa|shear_modulus_Pa): ([0-9.e+]+)(, shear|, density)",
                  lambda m: f"{m.group(1)}: {float(m.group(2)) * factor:.6g}{m.group(3)}", text, count=2)
    i, j = text.index("camshaft:"), text.index("lubricant:")
    part = re.sub(r"(stiffness_N_m|stiffness_[yz]_N_m|rate_N_m): ([0-9.e+]+)",
                  lambda m: f"{m.group(1)}: {float(m.group(2)) * factor:.6g}", text[i:j])
    return text[:i] + part + text[j:]


def test_a_five_percent_stiffer_valve_train_moves_the_mode_by_the_square_root(tmp_path):
    """The simulation against itself with every stiffness of the mode's path 5 % higher, at
    700 r/min: the fitted valve-train mode moves by sqrt(1.05) - 1 = 2.47 % within 0.5
    percentage points (a periodic response has lines only at cam orders, 1.6 % apart there:
    the fit is on the free ringing), and the metrics leave perfect agreement."""
    from conftest import CONFIG
    stiff = tmp_path / "stiff.yaml"
    stiff.write_text(stiffer(CONFIG.read_text(), 1.05))
    bags = {}
    for name, config in (("base", CONFIG), ("stiff", stiff)):
        bags[name] = tmp_path / f"{name}.bag"
        run_valvetrain("simulate", config, "--model", "realtime", "--active", "In.2", "--cam-rpm", 700,
                       "--duration", 1.3, "--out", bags[name], "--quiet", check=True)
    report = tmp_path / "r"
    p = run_valvetrain("compare", "--measured", bags["base"], "--simulated", bags["stiff"], "--report", report,
                       "--no-plots")
    assert p.returncode == 0, p.stderr
    ch = json.loads((report / "report.json").read_text())["channels"][0]
    mode = ch["valve_train_mode"]
    assert mode["measured"]["r_squared"] > 0.95 and mode["simulated"]["r_squared"] > 0.95
    assert mode["simulated_minus_measured_percent"] == pytest.approx(100 * (math.sqrt(1.05) - 1), abs=0.5)
    assert ch["metrics"]["pearson_r"] < 0.9 and ch["metrics"]["sprague_geers_phase"] > 0.1
    assert "valve-train mode" in p.stdout


def test_a_once_per_revolution_pulse_is_a_reference(bags):
    """The measured cam angle from a sensor_msgs/TimeReference pulse at each revolution (the
    speed drifting 5 %/s, linear between pulses): the curve comes back, phase included."""
    ch, p = compare(bags, "pulse", "/bench/accel", "--reference", "/bench/cam_pulse", "--reference-type", "pulse")
    assert not ch["aligned_by_correlation"] and "once-per-revolution pulse" in ch["alignment"]
    assert ch["metrics"]["pearson_r"] > 0.99 and abs(ch["metrics"]["shift_deg"]) < 0.5
    _, p = compare(bags, "pulse", "/bench/accel", "--reference", "/bench/accel", "--reference-type", "pulse", ok=False)
    assert p.returncode == 2 and "sensor_msgs/TimeReference" in p.stderr


def test_tdc_pulses_leave_half_a_turn_that_correlation_resolves(bags):
    ch, _ = compare(bags, "tdc", "/bench/accel", "--reference", "/bench/cam_pulse", "--reference-type", "tdc")
    assert "ambiguous by 180 deg" in ch["alignment"] and ": moved)" in ch["alignment"]
    assert ch["metrics"]["pearson_r"] > 0.99 and abs(ch["metrics"]["shift_deg"]) < 0.5
