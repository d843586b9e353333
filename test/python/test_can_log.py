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
    assert len(frames) >= 32  # 1000 samples / 30, less the filter's start
    indices = [msg.decode(d, decode_choices=False)["first_sample_index"] for _, d in frames]
    assert all(b - a == 30 for a, b in zip(indices, indices[1:]))
    stamps = np.array([t for t, _ in frames])
    assert np.allclose(np.diff(stamps), 0.003, atol=1e-6)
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


@pytest.fixture(scope="module")
def classic_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("classic")
    log, csv = d / "run.candump", d / "run.csv"
    run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 1100, "--duration", 0.2,
                   "--active", "In.2", "--stamp-origin", STAMP_ORIGIN, "--can-profile", "classic",
                   "--out", log, "--out", csv, check=True)
    db = cantools.database.load_file(str(SOURCE_DIR / "config" / "valvetrain_hil.dbc"))
    lines = [l for l in csv.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    table = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    return {"db": db, "frames": parse_candump(log.read_text()), "csv": {h: table[:, i] for i, h in enumerate(head)}}


def test_classic_profile_sends_classic_frames_only_at_its_rates(classic_run):
    db, frames = classic_run["db"], classic_run["frames"]
    assert frames and all(not fd and len(data) <= 8 for _, _, _, fd, data in frames)
    count = {}
    for _, _, frame_id, _, data in frames:
        msg = db.get_message_by_frame_id(frame_id)
        # The classic frames, and the 8-byte frames both profiles share (sent classic here).
        assert ("classic" in msg.name) != msg.is_fd and len(data) == msg.length
        count[msg.name] = count.get(msg.name, 0) + 1
    assert count["vt_cam_state_classic"] == count["vt_cam_time_classic"] == 41  # 200 Hz over 0.2 s
    assert count["vt_contact_in_2"] == 11  # 50 Hz
    assert "vt_cam_state" not in count and "vt_accel_in_2" not in count


def test_classic_cam_state_and_time_pair_equal_the_csv(classic_run):
    db, frames, csv = classic_run["db"], classic_run["frames"], classic_run["csv"]
    state = db.get_message_by_name("vt_cam_state_classic")
    time = db.get_message_by_name("vt_cam_time_classic")
    pending = None
    for t, _, frame_id, _, data in frames:
        if frame_id == state.frame_id:
            pending = state.decode(data, decode_choices=False)
            assert pending["crc"] == crc8_j1850(0x03, data[1:])
        elif frame_id == time.frame_id:
            s = time.decode(data, decode_choices=False)
            assert s["crc"] == crc8_j1850(0x04, data[1:])
            assert pending is not None and s["alive_counter"] == pending["alive_counter"]
            k = int(round(s["model_time"] * 20000))
            assert abs(s["model_time"] - (t - STAMP_ORIGIN)) <= 1e-6
            assert abs(pending["cam_angle"] - np.degrees(csv["cam_angle_rad"][k]) % 360) <= 0.005 + 1e-9
            assert abs(pending["drive_torque"] - csv["drive_torque_Nm"][k]) <= 0.005 + 1e-9
            pending = None


def test_classic_accelerometer_is_the_500_hz_decimation_of_the_csv(classic_run):
    db, frames, csv = classic_run["db"], classic_run["frames"], classic_run["csv"]
    msg = db.get_message_by_name("vt_accel_classic_in_2")
    expected = decimator_output(csv["In.2.valve_accel_mps2"], factor=40, taps=801)
    got = [msg.decode(d, decode_choices=False) for _, _, i, _, d in frames if i == msg.frame_id]
    assert len(got) == 33  # 100 samples at 500 Hz over 0.2 s, 3 per frame
    for s in got:
        for j in range(3):
            a = np.clip(expected[s["sample_index"] + j], -6553.6, 6553.4)
            assert abs(s[f"sample_{j}"] - a) <= 0.1 + 1e-6 * abs(a)


def test_bus_load_of_the_profiles_by_an_independent_count(tmp_path):
    """`valvetrain bus-load --json` against the frame times counted here from ISO 11898-1 and
    the rates against the DBC's GenMsgCycleTime: the FD defaults are the DBC's."""
    import json
    import math
    db = cantools.database.load_file(str(SOURCE_DIR / "config" / "valvetrain_hil.dbc"))

    def classic_bits(n):
        return 47 + 8 * n + (34 + 8 * n - 1) // 4

    def fd_time(n, nominal, data):
        crc = 17 if n <= 16 else 21
        d = 5 + 8 * n
        return 34 / nominal + (d + d // 4 + 4 + crc + math.ceil((4 + crc) / 4)) / data

    for profile, elements in (("fd", 8), ("classic", 8)):
        p = run_valvetrain("bus-load", "--can-profile", profile, "--elements", elements, "--json", check=True)
        j = json.loads(p.stdout)
        total = 0.0
        for f in j["frames"]:
            t = fd_time(f["bytes"], 1e6, 5e6) if profile == "fd" else classic_bits(f["bytes"]) / 500e3
            assert abs(f["time_s"] - t) < 1e-12, f
            name = f["name"].replace("*", "in_1")
            per_frame_id = f["rate_hz"] / (elements if "*" in f["name"] else 1)
            cycle_ms = db.get_message_by_name(name).cycle_time
            if profile == "fd" or "classic" in name or name.startswith("vt_status"):
                assert abs(per_frame_id - 1000.0 / cycle_ms) < 1e-6, (profile, name)
            total += f["load"]
        assert abs(total - j["total"]) < 1e-12 and j["total"] < 0.70
    p = run_valvetrain("bus-load", "--accel-hz", 20000)
    assert p.returncode == 2 and "vt_accel_*" in p.stderr and "over the limit" in p.stderr
