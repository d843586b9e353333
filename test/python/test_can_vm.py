"""The SocketCAN path on a real kernel CAN stack: a qemu VM (TCG) boots Debian's kernel with an
initramfs (scripts/vm/build_image.sh) holding the CAN modules, can-utils and `valvetrain run`,
runs every scenario of scripts/vm/scenario.sh on vcan0 in one boot and hands its files back
over the serial console. Here, on the host, cantools decodes the recorded bus against our DBC
and every check is made: signals against the CSV of the same run, cycle times, counters and
CRCs; the bench speed followed, bad frames counted, the fallback and the safe torque on loss;
back-pressure from a tbf qdisc; the interface taken down and up, removed and re-added; the example
integration test: a scenario with a speed ramp and three injected faults against the stand-in
bench controller (`valvetrain bench-stub`), the frames, faults and reactions where the scenario
puts them, and canplayer replaying our marked log.

Where qemu or the kernel package is not to be had the module is skipped, saying why, except
with CI=true, where that is a failure."""
import os
import pathlib
import re
import shutil
import subprocess

import numpy as np
import pytest

from can_check import DATA_IDS, candump_line, crc8_j1850, parse_candump, protected
from conftest import CONFIG, SOURCE_DIR, VALVETRAIN
import vm_boot

cantools = pytest.importorskip("cantools")

VM_DIR = pathlib.Path(os.environ.get("VT_VM_DIR", SOURCE_DIR / "build" / "vm"))
# One element at the default 4 kHz cut-off (the emulated CPU runs it at 0.6-0.9 times real
# time).
CUTOFF_HZ = 4000
BENCH_PERIOD_S = 0.005


def unavailable(why):
    if os.environ.get("CI") == "true":
        pytest.fail(f"CAN VM test cannot run, and CI=true makes that a failure: {why}")
    pytest.skip(f"CAN VM test skipped: {why}")


def bench_speed_log(db):
    """The bench drive's frames as canplayer plays them: 1 s at 1400 r/min (cam 700), a ramp to
    1800 (cam 900) over 1 s, 0.5 s held; 5 frames with a bad CRC, 5 with a counter that skips
    one; 0.5 s valid again at 1800; then nothing."""
    lines, t, counter = [], 0.0, 0

    def frame(rpm, bad_crc=False, skip=False):
        nonlocal t, counter
        counter = (counter + (2 if skip else 1)) % 16
        data = bytearray(protected(db, "bench_speed", counter, DATA_IDS[0x200], speed_valid=1, motor_speed=rpm))
        if bad_crc:
            data[0] ^= 0x5A
        lines.append(candump_line(1000.0 + t, "vcan0", 0x200, bytes(data)))
        t += BENCH_PERIOD_S

    n = int(round(1.0 / BENCH_PERIOD_S))
    for _ in range(n):
        frame(1400.0)
    for i in range(n):
        frame(1400.0 + 400.0 * (i + 1) / n)
    for _ in range(n // 2):
        frame(1800.0)
    for _ in range(5):
        frame(1800.0, bad_crc=True)
    for _ in range(5):
        frame(1800.0, skip=True)
    for _ in range(n // 2):
        frame(1800.0)
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def vm(tmp_path_factory):
    if os.environ.get("VT_SKIP_VM") == "1":
        pytest.skip("VT_SKIP_VM=1 (make test-asan: the initramfs has no sanitizer runtime)")
    if not shutil.which("qemu-system-x86_64"):
        unavailable("qemu-system-x86_64 is not installed (make deps installs qemu-system-x86)")
    if not pathlib.Path(VALVETRAIN).exists():
        unavailable(f"{VALVETRAIN} is not built")
    build = subprocess.run([str(SOURCE_DIR / "scripts/vm/build_image.sh"), str(VM_DIR), VALVETRAIN, str(CONFIG)],
                           capture_output=True, text=True, timeout=600)
    if build.returncode != 0:
        unavailable(f"the VM image could not be built: {build.stderr.strip()}")
    db = cantools.database.load_file(str(SOURCE_DIR / "config" / "valvetrain_hil.dbc"))
    stage = tmp_path_factory.mktemp("vm_scenario")
    (stage / "scenario").mkdir()
    shutil.copy(SOURCE_DIR / "scripts/vm/scenario.sh", stage / "scenario" / "run.sh")
    (stage / "scenario" / "bench_speed.log").write_text(bench_speed_log(db))
    (stage / "scenario" / "cutoff_hz").write_text(f"{CUTOFF_HZ}\n")
    shutil.copy(SOURCE_DIR / "config/scenarios/ramp_with_faults.yaml", stage / "scenario" / "ramp_with_faults.yaml")
    out = VM_DIR / "last_results"  # kept for a look after the test (run.log: the scenario's own output)
    try:
        serial = vm_boot.boot(VM_DIR, stage, out, timeout=240)
    except vm_boot.VmError as e:
        if "did not boot" in str(e):
            unavailable(str(e))
        pytest.fail(str(e))
    assert "VM-ERROR" not in serial, serial[:2000]
    assert re.search(r"VM-SCENARIO-RC 0", serial), (out / "run.log").read_text()[-3000:]
    return {"db": db, "out": out, "serial": serial}


def text(vm, name):
    return (vm["out"] / name).read_text()


def counts(vm, name):
    """The numbers `valvetrain run` printed at its end."""
    t = text(vm, name)
    pick = lambda pattern: float(re.search(pattern, t).group(1))  # noqa: E731
    return {"model_time": pick(r"model time ([\d.]+) s"), "wall": pick(r"in ([\d.]+) s wall time"), "misses": pick(r"deadline misses (\d+)"),
            "sent": pick(r"frames sent (\d+)"), "backpressure": pick(r"back-pressure (\d+)"),
            "dropped": pick(r"dropped (\d+)"), "bus_down": pick(r"bus down (\d+)"),
            "accepted": pick(r"(\d+) accepted"), "bad_crc": pick(r"(\d+) bad CRC"),
            "bad_counter": pick(r"(\d+) bad counter"), "timeouts": pick(r"(\d+) timeouts"),
            "reopens": pick(r"reopened (\d+) time"), "text": t}


def ours(vm, name, frame_id=None):
    frames = [f for f in parse_candump(text(vm, name)) if f[2] < 0x200]
    return [f for f in frames if frame_id is None or f[2] == frame_id]


def csv_table(path):
    lines = [l for l in path.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    table = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    return {h: table[:, i] for i, h in enumerate(head)}


# --- 1: what the simulator sends, recorded by candump on the kernel's vcan0 -------------------

def test_the_run_is_paced_and_falling_behind_is_reported(vm, record_property):
    """Paced to the VM's wall clock; where the emulated CPU cannot keep up, deadline misses are
    counted and the status frame says degraded (backlog or misses), by the default policy."""
    c = counts(vm, "traffic.txt")
    factor = c["model_time"] / c["wall"]
    record_property("vm_real_time_factor", f"{factor:.3f}")
    assert 0.3 < factor < 1.02, c["text"]
    assert c["backpressure"] == 0 and c["bus_down"] == 0
    status = [vm["db"].get_message_by_name("vt_status").decode(f[4], decode_choices=False)
              for f in ours(vm, "traffic.candump", 0x1F0)]
    assert status[-1]["deadline_misses"] == min(c["misses"], 65535) or c["misses"] > status[-1]["deadline_misses"]
    if factor < 0.98:
        assert c["misses"] > 0
        assert status[-1]["degraded"] == 1 and status[-1]["degraded_reason"] in (1, 2), status[-1]


def test_every_signal_equals_the_csv_of_the_same_run(vm):
    """The CSV holds every 20th sample (1 kHz: the emulated CPU formats no more): the samples
    of the cam state and contact frames. The accelerometer samples against the filtered model
    signal are checked on the host (test_can_log.py); here, that their stream is contiguous."""
    db, csv = vm["db"], csv_table(vm["out"] / "traffic.csv")
    frames = ours(vm, "traffic.candump")
    state_msg = db.get_message_by_name("vt_cam_state")
    contact_msg = db.get_message_by_name("vt_contact_in_2")
    accel_msg = db.get_message_by_name("vt_accel_in_2")
    row = None
    checked = {0x100: 0, 0x112: 0, 0x122: 0}
    accel_index = []
    for _, iface, frame_id, fd, data in frames:
        assert iface == "vcan0" and fd
        if frame_id == 0x100:
            s = state_msg.decode(data, decode_choices=False)
            row = int(round(s["model_time"] * 1000))
            assert abs(s["model_time"] - csv["time_s"][row]) <= 1e-6
            angle = np.degrees(csv["cam_angle_rad"][row]) % 360.0
            assert min(abs(s["cam_angle"] - angle), 360.0 - abs(s["cam_angle"] - angle)) <= 0.005 + 1e-9
            assert abs(s["cam_speed"] - csv["cam_speed_rad_s"][row]) <= 0.005 + 1e-9
        elif frame_id == 0x112:  # sent right after the cam state of the same sample
            s = contact_msg.decode(data, decode_choices=False)
            assert row is not None and row % 5 == 0
            assert abs(s["normal_force"] - csv["In.2.normal_force_N"][row]) <= 0.1 + 1e-9
            assert abs(s["friction_force"] - csv["In.2.friction_force_N"][row]) <= 0.1 + 1e-9
            assert abs(s["cam_torque"] - csv["In.2.cam_torque_Nm"][row]) <= 0.005 + 1e-9
            film = csv["In.2.film_thickness_m"][row]
            assert data[6:8] == b"\xff\xff" if np.isnan(film) else abs(s["film_thickness"] - film) <= 5e-9 + 1e-15
        elif frame_id == 0x122:
            accel_index.append(accel_msg.decode(data, decode_choices=False)["first_sample_index"])
        else:
            continue
        checked[frame_id] += 1
    n = counts(vm, "traffic.txt")["model_time"] * 1000  # cam states the run's model time makes
    assert checked[0x100] >= n - 2 and checked[0x112] >= n / 5 - 2 and checked[0x122] >= n / 3 - 30, checked
    assert all(b - a == 30 for a, b in zip(accel_index, accel_index[1:]))


def test_cycle_times_counters_and_crcs_on_the_bus(vm):
    db = vm["db"]
    c = counts(vm, "traffic.txt")
    for frame_id in (0x100, 0x112, 0x122, 0x1F0):
        frames = ours(vm, "traffic.candump", frame_id)
        stamps = np.array([f[0] for f in frames])
        cycle = db.get_message_by_frame_id(frame_id).cycle_time / 1000.0
        # In model time the cadence is exact: no more frames than the run's model time makes
        # (the cam states' model times, below, one by one; the counts from below: test_every_signal).
        # The status frame also goes on by the wall clock, one per 1.5 cycles, while no samples
        # flow (CanBridge: paused, held, stalled): a VM stalled at its start sent 32 in a run of
        # 2.04 s model time (22 by model time).
        stalled = c["wall"] / (1.5 * cycle) if frame_id == 0x1F0 else 0.0
        assert len(frames) <= c["model_time"] / cycle + stalled + 2, hex(frame_id)
        # On the VM's wall clock the frames come at the cycle time stretched by however far the
        # emulated CPU falls behind, at most (15 % allowed for the uneven pace); and where a tick
        # ran late the loop catches up at up to twice the pace (PacedOptions::max_catch_up): a
        # start that lagged and then caught up within the 3 s run measured 0.93 of the cycle on
        # the 100 ms status frame, so the floor is half the cycle, not the cycle.
        mean_interval = (stamps[-1] - stamps[0]) / (len(stamps) - 1)
        assert 0.5 * cycle <= mean_interval <= 1.15 * cycle * c["wall"] / c["model_time"], hex(frame_id)
        if frame_id in DATA_IDS:
            msg = db.get_message_by_frame_id(frame_id)
            last = None
            for _, _, _, _, data in frames:
                s = msg.decode(data, decode_choices=False)
                assert s["crc"] == crc8_j1850(DATA_IDS[frame_id], data[1:])
                assert last is None or s["alive_counter"] == (last + 1) % 16
                last = s["alive_counter"]
    model_times = [vm["db"].get_message_by_frame_id(0x100).decode(f[4])["model_time"]
                   for f in ours(vm, "traffic.candump", 0x100)]
    assert np.allclose(np.diff(model_times), 0.001, atol=1e-6)


def test_our_candump_log_equals_the_kernels(vm):
    """`--log` writes what was sent as candump -l: the same frames candump recorded."""
    mine = [(f[2], f[4]) for f in ours(vm, "traffic_ours.candump")]
    kernel = [(f[2], f[4]) for f in ours(vm, "traffic.candump")]
    assert mine == kernel[:len(mine)] and len(kernel) - len(mine) <= 2


# --- 2: the bench's speed frames, played by canplayer ----------------------------------------

def test_bench_speed_is_followed_bad_frames_counted_then_fallback(vm):
    db = vm["db"]
    c = counts(vm, "bench.txt")
    assert c["bad_crc"] == 5, c["text"]
    # A counter that skips one is wrong (5); the valid frame after the last skip steps by one
    # from it and is taken (the check follows the sender's counter, accepted or not).
    assert c["bad_counter"] == 5, c["text"]
    assert c["timeouts"] == 1, c["text"]
    assert c["accepted"] == 2 * 200 + 100 + 100, c["text"]
    msg = db.get_message_by_name("vt_cam_state")
    states = [msg.decode(f[4], decode_choices=False) for f in ours(vm, "bench.candump", 0x100)]
    speed = np.array([s["cam_speed"] for s in states])
    valid = np.array([s["drive_torque_valid"] for s in states])
    torque = np.array([s["drive_torque"] for s in states])
    w700, w900 = 700 * np.pi / 30, 900 * np.pi / 30
    assert abs(speed[0] - 500 * np.pi / 30) < 0.01  # --cam-rpm 500 until the bench speaks
    assert np.any(np.abs(speed - w700) < 0.01), "the 1400 r/min motor speed (cam 700) is followed"
    assert np.any(np.abs(speed - w900) < 0.01), "the ramp to 1800 r/min (cam 900) is followed"
    # After the last frame: lost after the 100 ms timeout, the speed ramps down to zero, the
    # torque goes to its safe value with the valid flag cleared, and the status says why.
    lost = np.flatnonzero(valid == 0)
    assert lost.size > 0 and np.all(valid[lost[0]:] == 0)
    assert np.all(valid[:lost[0]] == 1) and speed[lost[0]] > w900 - 0.02, "valid until the bench's frames stop"
    assert np.all(torque[lost[0] + 50:] == 0.0), "safe torque (0 N m) after the ramp-down of the filter"
    assert speed[-1] < speed[lost[0]] - 1.0 and np.all(np.diff(speed[lost[0]:]) <= 0.005)
    status = [db.get_message_by_name("vt_status").decode(f[4], decode_choices=False)
              for f in ours(vm, "bench.candump", 0x1F0)]
    assert status[-1]["degraded"] == 1 and status[-1]["degraded_reason"] == 4


# --- 3: back-pressure and the interface going away ------------------------------------------

def test_backpressure_from_a_tbf_qdisc_is_counted_and_safety_frames_go_first(vm):
    c = counts(vm, "backpressure.txt")
    assert c["backpressure"] > 0 and c["dropped"] > 0, c["text"]
    assert c["model_time"] / c["wall"] > 0.3, "the simulator keeps running"
    frames = ours(vm, "backpressure.candump")
    # Frames the run made: cam state 50 Hz (--cam-state-hz), contacts 200 Hz, accelerometer
    # frames 333 Hz, in model time. The bucket (60 kbit/s of 72-byte CAN FD skbs: about 104
    # frames/s) passes less than that whether the VM runs at 0.3 of real time (178 frames/s) or
    # at full speed, but always the cam state and status (60 frames/s): the share delivered
    # follows priority. (At 100 kbit/s a VM at 0.43 of real time made too few to fill the queue.)
    t = c["model_time"]
    made = {0x100: 50 * t, 0x112: 200 * t, 0x122: 10000 / 30 * t}
    share = {i: sum(1 for f in frames if f[2] == i) / n for i, n in made.items()}
    assert share[0x100] >= 0.95, share
    assert share[0x122] < 0.8 and share[0x122] <= share[0x112] + 0.02, share


def test_interface_down_up_and_removed_readded_is_survived(vm):
    c = counts(vm, "downup.txt")
    assert c["bus_down"] > 0 and c["reopens"] >= 2, c["text"]
    assert c["model_time"] / c["wall"] > 0.3, "the simulator kept running throughout"
    msg = vm["db"].get_message_by_name("vt_cam_state")
    for name in ("after_up.candump", "after_readd.candump"):
        times = [msg.decode(f[4])["model_time"] for f in ours(vm, name, 0x100)]
        assert len(times) > 100, f"{name}: frames flow again"
        # In order; what could not be sent while the socket was being reopened (every 0.5 s)
        # is a gap, and then the stream is contiguous again.
        assert np.all(np.diff(times) > 0)
        assert np.allclose(np.diff(times[-100:]), 0.001, atol=1e-6)


# --- 5: the classic CAN profile ------------------------------------------------------------

def test_classic_profile_on_the_kernel_stack(vm):
    db = vm["db"]
    c = counts(vm, "classic.txt")
    assert "classic profile" in c["text"] and c["backpressure"] == 0, c["text"]
    frames = ours(vm, "classic.candump")
    assert frames and all(not fd and len(data) == 8 for _, _, _, fd, data in frames)
    names = {db.get_message_by_frame_id(f[2]).name for f in frames}
    assert {"vt_cam_state_classic", "vt_cam_time_classic", "vt_accel_classic_in_2", "vt_contact_in_2"} <= names
    assert not names & {"vt_cam_state", "vt_accel_in_2"}
    time = db.get_message_by_name("vt_cam_time_classic")
    times = [time.decode(f[4], decode_choices=False)["model_time"] for f in frames if f[2] == time.frame_id]
    assert np.allclose(np.diff(times), 0.005, atol=1e-6)  # 200 Hz in model time
    assert abs(len(times) - c["model_time"] * 200) <= 2


# --- 6, 7: the example integration test (README, "Testing your controller against the simulator")

def integration(vm):
    """The bus of step 6: every frame with the model time of the last cam state before it."""
    cam = vm["db"].get_message_by_name("vt_cam_state")
    t, out = None, []
    for stamp, _, frame_id, _, data in parse_candump(text(vm, "integration.candump")):
        if frame_id == 0x100 and len(data) == 12:
            t = cam.decode(data, decode_choices=False)["model_time"]
        out.append((stamp, t, frame_id, data))
    return out


def test_integration_example_frames_and_faults_where_the_scenario_puts_them(vm):
    db, bus = vm["db"], integration(vm)
    cam = db.get_message_by_name("vt_cam_state")
    ours_ = [f for f in bus if f[2] < 0x200 and f[1] is not None]
    speed = {round(t, 3): cam.decode(d, decode_choices=False)["cam_speed"] * 30 / np.pi
             for _, t, i, d in ours_ if i == 0x100}
    assert speed[0.25] == pytest.approx(600, abs=0.1) and speed[1.5] == pytest.approx(900, abs=0.1)
    status_t = [t for _, t, i, _ in ours_ if i == 0x1F0]
    assert not [t for t in status_t if 0.5 - 1e-9 <= t < 0.9 - 1e-9], "vt_status inside the heartbeat gap"
    bad = [round(t, 3) for _, t, i, d in ours_ if i == 0x100 and d[0] != crc8_j1850(DATA_IDS[0x100], d[1:])]
    assert bad == [round(1.2 + k * 0.001, 3) for k in range(50)]
    frozen = {d[1] & 0x0F for _, t, i, d in ours_ if i == 0x100 and 1.6 - 1e-9 <= t < 1.65 - 1e-9}
    assert len(frozen) == 1
    # Withheld: the four status frames the samples carry in the gap (0.5, 0.6, 0.7, 0.8 s), plus
    # one for each stall of the emulated CPU longer than 1.5 status periods inside it (the status
    # then goes by the wall clock, and the gap withholds that one too). The fault log names each.
    summary = re.search(r"scenario ramp_with_faults: 6 fault event\(s\), 100 frames faulted, (\d+) withheld",
                        text(vm, "integration.txt"))
    assert summary, text(vm, "integration.txt")[-2000:]
    withheld = [(float(m.group(1)), int(m.group(2), 16)) for m in
                re.finditer(r"^([\d.]+) [\d.]+ \S+: frame 0x([0-9A-F]+) withheld$", text(vm, "integration.faults"), re.M)]
    assert len(withheld) == int(summary.group(1))
    assert all(i == 0x1F0 and 0.5 - 1e-9 <= t < 0.9 - 1e-9 for t, i in withheld), withheld
    for at in (0.5, 0.6, 0.7, 0.8):
        assert any(abs(t - at) < 1e-6 for t, _ in withheld), (at, withheld)


def test_integration_example_the_controller_reacts_where_it_should(vm, record_property):
    """The stand-in controller's bench_status frames: heartbeat_lost 0.3 s after the last status
    before the gap (its timeout) and clear after the first one after it, bad_crc and counter after
    the first corrupted / frozen frame; within one report period (0.1 s) and the emulated CPU's
    slack (0.3 s: it stalls now and then; measured 0.37 s, 0.07, 0.09 and 0.03 s against 0.3, 0,
    0 and 0). No CRC or counter alarm before the first fault (a heartbeat or cam state
    late can be: the emulated CPU stalls now and then for longer than the timeouts; that no
    alarm rises on a clean stream is test_bench_controller_stub's)."""
    db, bus = vm["db"], integration(vm)
    rep = db.get_message_by_name("bench_status")
    reports = [(stamp, rep.decode(d, decode_choices=False)) for stamp, _, i, d in bus if i == 0x203]
    assert len(reports) > 20
    for stamp, _, i, d in bus:
        if i == 0x203:
            assert d[0] == crc8_j1850(DATA_IDS[0x203], d[1:])
    ours_ = [f for f in bus if f[2] < 0x200 and f[1] is not None]
    first_status = next(s for s, _, i, _ in ours_ if i == 0x1F0)
    last_before_gap = max(s for s, t, i, _ in ours_ if i == 0x1F0 and t < 0.5)
    first_after_gap = min(s for s, t, i, _ in ours_ if i == 0x1F0 and t >= 0.9 - 1e-9)
    first_bad = min(s for s, t, i, d in ours_ if i == 0x100 and d[0] != crc8_j1850(DATA_IDS[0x100], d[1:]))
    first_frozen = min(s for s, t, i, _ in ours_ if i == 0x100 and t >= 1.6 + 0.001 - 1e-9)
    slack = 0.1 + 0.3

    def first(alarm, value, after):
        return min((s for s, r in reports if s > after and r[alarm] == value), default=None)

    for alarm in ("alarm_bad_crc", "alarm_counter"):
        early = [s for s, r in reports if first_status + 0.35 < s < last_before_gap + 0.3 and r[alarm]]
        assert not early, f"{alarm} before any fault"

    def latest(due):
        # Within the slack of when it is due, or, where the emulated CPU stalled and the reports
        # themselves came late, in the first report after it (one clean-clone run: the heartbeat
        # alarm 2.29 s after the last status, against 0.7).
        late = min((s for s, _ in reports if s >= due - 0.02), default=due)
        return max(due + slack, late + 1e-6)

    lost = first("alarm_heartbeat_lost", 1, last_before_gap)
    assert lost is not None and 0.3 - 0.02 <= lost - last_before_gap, lost - last_before_gap
    assert lost <= latest(last_before_gap + 0.3), lost - last_before_gap
    back = first("alarm_heartbeat_lost", 0, first_after_gap - 1e-3)
    assert back is not None and back <= latest(first_after_gap), back - first_after_gap
    crc = first("alarm_bad_crc", 1, first_bad - 1e-3)
    assert crc is not None and crc <= latest(first_bad), crc - first_bad
    counter = first("alarm_counter", 1, first_frozen - 1e-3)
    assert counter is not None and counter <= latest(first_frozen), counter - first_frozen
    for name, value in (("heartbeat_lost_after_last_status_s", lost - last_before_gap),
                        ("heartbeat_back_after_status_s", back - first_after_gap),
                        ("bad_crc_alarm_after_first_bad_s", crc - first_bad),
                        ("counter_alarm_after_first_frozen_s", counter - first_frozen)):
        record_property(name, f"{value:.3f}")  # the figures the README quotes
    # The simulator heard them: its log notes the controller's alarms.
    assert "bench_status: heartbeat_lost 1" in text(vm, "integration.faults")
    assert re.search(r"ALARM [\d.]+ heartbeat_lost 1", text(vm, "stub.txt"))


def test_canplayer_replays_our_marked_log(vm):
    assert "canplayer rc 0" in text(vm, "replay.txt"), text(vm, "replay.txt")
    ours_lines = [l for l in text(vm, "integration_ours.candump").splitlines() if l.startswith("(")]
    assert any(l.startswith("# fault bad_crc") for l in text(vm, "integration_ours.candump").splitlines())
    replayed = parse_candump(text(vm, "replay.candump"))
    assert len(replayed) == len(ours_lines)
