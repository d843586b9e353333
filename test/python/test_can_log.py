"""`valvetrain simulate --out run.candump` against an independent decoder: cantools reads our
DBC and decodes every frame of the log; the signals must equal the CSV the same run wrote
(within the signal's resolution), counters must step by one, CRCs (computed here, by our own
Python CRC-8 SAE J1850) must hold, and the cycle times must be the DBC's GenMsgCycleTime."""
import numpy as np
import pytest

from can_check import DATA_IDS, crc8_j1850, decimator_output, parse_candump
from conftest import CONFIG, SOURCE_DIR, STAMP_ORIGIN, run_valvetrain

cantools = pytest.importorskip("cantools")


@pytest.fixture(scope="module")
def can_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("can")
    log, csv = d / "run.candump", d / "run.csv"
    run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 1100, "--duration", 0.1,
                   "--active", "In.2,Ex.2", "--stamp-origin", STAMP_ORIGIN, "--out", log, "--out", csv,
                   check=True)
    db = cantools.database.load_file(str(SOURCE_DIR / "config" / "valvetrain_hil.dbc"))
    frames = []
    for t, _, frame_id, fd, data in parse_candump(log.read_text()):
        assert fd, f"0x{frame_id:03X}: every frame we send is CAN FD"
        frames.append((t, frame_id, data))
    lines = [l for l in csv.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    table = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    return {"db": db, "frames": frames, "csv": {h: table[:, i] for i, h in enumerate(head)}}


def by_id(run, frame_id):
    return [(t, data) for t, i, data in run["frames"] if i == frame_id]


def csv_row(run, t):
    k = int(round((t - STAMP_ORIGIN) * 20000))
    return {h: v[k] for h, v in run["csv"].items()}


def test_every_frame_decodes_with_cantools(can_run):
    db = can_run["db"]
    for _, frame_id, data in can_run["frames"]:
        msg = db.get_message_by_frame_id(frame_id)
        assert len(data) == msg.length
        msg.decode(data, decode_choices=False)


def test_cam_state_equals_the_csv_with_counters_and_crc(can_run):
    msg = can_run["db"].get_message_by_name("vt_cam_state")
    frames = by_id(can_run, 0x100)
    assert len(frames) == 101  # 1 kHz over 0.1 s, both ends
    last = None
    for t, data in frames:
        s = msg.decode(data, decode_choices=False)
        row = csv_row(can_run, t)
        assert s["crc"] == crc8_j1850(DATA_IDS[0x100], data[1:])
        if last is not None:
            assert s["alive_counter"] == (last + 1) % 16
        last = s["alive_counter"]
        assert abs(s["cam_angle"] - np.degrees(row["cam_angle_rad"])) <= 0.005 + 1e-9
        assert abs(s["cam_speed"] - row["cam_speed_rad_s"]) <= 0.005 + 1e-9
        assert abs(s["drive_torque"] - np.clip(row["drive_torque_Nm"], -327.68, 327.67)) <= 0.005 + 1e-9
        assert abs(s["model_time"] - (t - STAMP_ORIGIN)) <= 1e-6


def test_contacts_equal_the_csv(can_run):
    for name, frame_id in (("In.2", 0x112), ("Ex.2", 0x113)):
        msg = can_run["db"].get_message_by_frame_id(frame_id)
        frames = by_id(can_run, frame_id)
        assert len(frames) == 21  # 200 Hz
        for t, data in frames:
            s = msg.decode(data, decode_choices=False)
            row = csv_row(can_run, t)
            assert abs(s["normal_force"] - row[f"{name}.normal_force_N"]) <= 0.1 + 1e-9
            assert abs(s["friction_force"] - row[f"{name}.friction_force_N"]) <= 0.1 + 1e-9
            assert abs(s["cam_torque"] - row[f"{name}.cam_torque_Nm"]) <= 0.005 + 1e-9
            film = row[f"{name}.film_thickness_m"]
            if np.isnan(film):
                assert data[6:8] == b"\xff\xff"
            else:
                assert abs(s["film_thickness"] - film) <= 5e-9 + 1e-15


def test_cycle_times_are_the_dbcs(can_run):
    db = can_run["db"]
    for frame_id in (0x100, 0x112, 0x1F0):
        stamps = np.array([t for t, _ in by_id(can_run, frame_id)])
        expected = db.get_message_by_frame_id(frame_id).cycle_time / 1000.0
        assert np.allclose(np.diff(stamps), expected, atol=1e-6), hex(frame_id)


def test_accelerometer_frames_are_contiguous_at_10_khz(can_run):
    msg = can_run["db"].get_message_by_name("vt_accel_in_2")
    frames = by_id(can_run, 0x122)
    assert len(frames) >= 45  # 1000 samples / 20, less the filter's start
    indices = [msg.decode(d, decode_choices=False)["first_sample_index"] for _, d in frames]
    assert all(b - a == 20 for a, b in zip(indices, indices[1:]))
    stamps = np.array([t for t, _ in frames])
    assert np.allclose(np.diff(stamps), 0.002, atol=1e-6)
    # The samples are the decimator's output of the CSV's valve acceleration (the filter
    # written again in can_check.py from its formula), within the 0.2 m/s^2 resolution.
    expected = decimator_output(can_run["csv"]["In.2.valve_accel_mps2"])
    for _, data in frames:
        s = msg.decode(data, decode_choices=False)
        batch = expected[s["first_sample_index"]:s["first_sample_index"] + s["sample_count"]]
        assert s["saturated"] == int(np.any((batch < -6553.6) | (batch > 6553.4)))
        for j, a in enumerate(np.clip(batch, -6553.6, 6553.4)):
            assert abs(s[f"sample_{j:02d}"] - a) <= 0.1 + 1e-6 * abs(a)


def test_run_on_an_interface_that_cannot_be_opened_says_why(tmp_path):
    # This machine's kernel has no CAN support (in the VM it has, and vcan0 exists): either
    # way an interface that cannot be opened is a clear exit 2 naming it.
    p = run_valvetrain("run", CONFIG, "--can", "vtnosuch0", "--duration", 0.2)
    assert p.returncode == 2
    assert "vtnosuch0" in p.stderr
    assert "no CAN support" in p.stderr or "no such interface" in p.stderr
    p = run_valvetrain("run", CONFIG)
    assert p.returncode == 2 and "--can IFACE is required" in p.stderr
