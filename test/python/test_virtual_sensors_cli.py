"""Virtual sensors end to end (issue 10): `valvetrain sensors` checks and lists the default
channels and writes their frequency responses; `valvetrain simulate --sensors` puts each channel
and its raw model value into the bag; the valve accelerometer's output there equals scipy's
simulation of the configured analog sensor (lsim) driven by the raw values, times the
sensitivity, within 2 % below 5 kHz (an independent implementation: the raw values resampled 8
times band-limited, lsim there, both sides low-passed at 5 kHz, the band the chain is specified
for; measured 0.2 %)."""
import numpy as np
import pytest

from conftest import CONFIG, SOURCE_DIR, run_valvetrain

signal = pytest.importorskip("scipy.signal")
rosbag1 = pytest.importorskip("rosbags.rosbag1")
import synthetic_bags  # noqa: E402

SENSORS = SOURCE_DIR / "config" / "virtual_sensors.yaml"


def test_sensors_lists_the_channels_and_writes_their_responses(tmp_path):
    p = run_valvetrain("sensors", SENSORS, "--config", CONFIG, "--response", tmp_path)
    assert p.returncode == 0, p.stderr
    for name in ("valve_accel_in_2", "valve_accel_ex_2", "pushrod_force_in_2", "cam_speed_in_2"):
        assert name in p.stdout
        data = np.genfromtxt(tmp_path / f"{name}.csv", delimiter=",", skip_header=1, names=True)
        assert data["frequency_hz"][0] == pytest.approx(1.0) and abs(data["configured_gain_db"][0]) < 0.01
    assert "within" in p.stdout


def test_a_bad_sensors_file_exits_2_with_its_place(tmp_path):
    bad = tmp_path / "s.yaml"
    bad.write_text(SENSORS.read_text().replace("element: In.2", "element: In.7", 1))
    p = run_valvetrain("sensors", bad, "--config", CONFIG)
    assert p.returncode == 2 and f"{bad}:" in p.stderr and "'In.7' is not an element the run drives" in p.stderr, p.stderr
    p = run_valvetrain("simulate", CONFIG, "--cam-rpm", 700, "--duration", 0.01, "--model", "kinematic",
                       "--sensors", bad, "--out", tmp_path / "x.bag")
    assert p.returncode == 2 and "In.7" in p.stderr and not (tmp_path / "x.bag").exists()


def test_the_bag_holds_each_channel_beside_its_raw_value_and_matches_an_independent_simulation(tmp_path):
    bag = tmp_path / "run.bag"
    p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 700, "--duration", 0.12,
                       "--active", "In.2,Ex.2", "--sensors", SENSORS, "--out", bag, "--quiet")
    assert p.returncode == 0, p.stderr
    store = synthetic_bags.typestore()
    series = {}
    with rosbag1.Reader(bag) as r:
        for c, _, raw in r.messages():
            if c.topic.startswith("/valvetrain/sensors/"):
                m = store.deserialize_ros1(raw, c.msgtype)
                s = series.setdefault(c.topic, {"first": [], "values": [], "rate": m.sample_rate, "unit": m.unit})
                s["first"].append(m.first_sample_index)
                s["values"].extend(m.samples)
    for name, rate in [("valve_accel_in_2", 20000), ("pushrod_force_in_2", 10000), ("cam_speed_in_2", 1000)]:
        out, raw = series[f"/valvetrain/sensors/{name}"], series[f"/valvetrain/sensors/{name}/raw"]
        assert out["rate"] == rate and len(out["values"]) == len(raw["values"]) == pytest.approx(0.12 * rate, abs=2)
        assert out["first"] == sorted(out["first"]) and out["first"][0] == 0
    assert series["/valvetrain/sensors/valve_accel_in_2"]["unit"] == "V"
    assert series["/valvetrain/sensors/valve_accel_in_2/raw"]["unit"] == "m/s^2"
    # The accelerometer: 8 kHz resonance, zeta 0.03, 5.1e-5 V per m/s^2, noise 0.2 mV, +-5 V.
    x = np.array(series["/valvetrain/sensors/valve_accel_in_2/raw"]["values"], dtype=float)
    y = np.array(series["/valvetrain/sensors/valve_accel_in_2"]["values"], dtype=float)
    # Not clipped at this speed (measured 3.3 V): from 900 r/min the valve's bounces on its seat
    # ring the sensor's 8 kHz resonance past its +-5 V (the reference's seat impacts would too).
    assert np.abs(y).max() < 5.0
    w, up = 2 * np.pi * 8000.0, 8
    xu = signal.resample_poly(x, up, 1)
    _, expected, _ = signal.lsim(([w * w], [1.0, 2 * 0.03 * w, w * w]), xu, np.arange(len(xu)) / (20000.0 * up))
    expected = expected[::up][: len(y)] * 5.1e-5
    b, a = signal.butter(8, 5000, fs=20000)
    yl, el = signal.filtfilt(b, a, y), signal.filtfilt(b, a, expected)
    k = np.arange(len(y)) / 20000.0 > 0.01  # the start-up transient of both
    err = np.sqrt(np.mean((yl[k] - el[k]) ** 2)) / np.sqrt(np.mean(el[k] ** 2))
    print(f"valve accelerometer against scipy lsim of the analog sensor below 5 kHz: NRMSE {100 * err:.2f} %")
    assert err < 0.02


def test_sensors_with_can_true_go_on_the_bus_as_their_topic_says(tmp_path):
    """Channels with `can: true` as vt_sensor_0.. (decoded with cantools): the same samples,
    float32 for float32, as the bag's sensors/<name> of `simulate` on the same model, speed and
    seed (both the real-time model from the same start), in order, contiguous."""
    cantools = pytest.importorskip("cantools")
    from can_check import parse_candump
    text = SENSORS.read_text()
    for name in ("pushrod_force_in_2", "cam_speed_in_2"):
        text = text.replace(f"  - name: {name}\n", f"  - name: {name}\n    can: true\n", 1)
    sensors = tmp_path / "sensors.yaml"
    sensors.write_text(text)
    log, bag = tmp_path / "run.candump", tmp_path / "run.bag"
    p = run_valvetrain("run", CONFIG, "--can", "memory", "--mode", "fast", "--cam-rpm", 1100, "--active", "In.2,Ex.2",
                       "--sensors", sensors, "--log", log, "--duration", 1.0)
    assert p.returncode == 0, p.stderr
    p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 1100, "--duration", 0.2,
                       "--active", "In.2,Ex.2", "--sensors", sensors, "--out", bag, "--quiet")
    assert p.returncode == 0, p.stderr
    db = cantools.database.load_file(str(SOURCE_DIR / "config" / "valvetrain_hil.dbc"))
    can = {0x140: [], 0x141: []}
    for _, _, frame_id, fd, data in parse_candump(log.read_text()):
        if frame_id in can:
            assert fd and len(data) == 64
            s = db.decode_message(frame_id, data, decode_choices=False)
            assert s["sample_count"] == 15
            assert s["first_sample_index"] == len(can[frame_id])  # contiguous
            can[frame_id].extend(s[f"sample_{j:02d}"] for j in range(15))
    store = synthetic_bags.typestore()
    topic = {}
    with rosbag1.Reader(bag) as r:
        for c, _, raw in r.messages():
            if c.topic in ("/valvetrain/sensors/pushrod_force_in_2", "/valvetrain/sensors/cam_speed_in_2"):
                topic.setdefault(c.topic, []).extend(store.deserialize_ros1(raw, c.msgtype).samples)
    for frame_id, name, full_scale in ((0x140, "pushrod_force_in_2", 10.0), (0x141, "cam_speed_in_2", 200.0)):
        ref = np.asarray(topic[f"/valvetrain/sensors/{name}"], dtype=np.float32)
        got = np.asarray(can[frame_id][: len(ref)], dtype=np.float32)
        assert len(got) == len(ref) > 100
        # The two runs' model samples agree to rounding (the run's speed arrives as a command at
        # t = 0, simulate's as its profile): far below a count of a 16-bit converter.
        assert np.max(np.abs(got - ref)) < 1e-5 * full_scale, name
    p = run_valvetrain("run", CONFIG, "--can", "memory", "--mode", "fast", "--active", "In.2,Ex.2", "--can-profile",
                       "classic", "--sensors", sensors, "--duration", 0.1)
    assert p.returncode == 2 and "need the FD profile" in p.stderr, p.stderr
