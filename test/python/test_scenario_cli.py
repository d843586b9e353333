"""`valvetrain run --scenario` on the in-memory bus (--can memory), checked from the outside:
cantools decodes the candump log against our DBC and our own CRC-8 checks it. The same scenario
and seed give the same frames (stamps aside); the speed ramp, the heartbeat gap, the corrupted
CRCs and the frozen counter are where the scenario puts them and nowhere else; every frame a
fault touched is marked in the log, and the fault log has every window with its times. A seed
changes a fault's draws; a bad scenario file is refused naming the file and line."""
import re

import pytest

from can_check import DATA_IDS, crc8_j1850, parse_candump
from conftest import CONFIG, SOURCE_DIR, run_valvetrain

cantools = pytest.importorskip("cantools")
SCENARIO = SOURCE_DIR / "config" / "scenarios" / "ramp_with_faults.yaml"


def run(tmp, name, scenario=SCENARIO, *extra):
    log, faults = tmp / f"{name}.candump", tmp / f"{name}.faults"
    p = run_valvetrain("run", CONFIG, "--can", "memory", "--mode", "fast", "--active", "In.2,Ex.2",
                       "--scenario", scenario, "--log", log, "--fault-log", faults, *extra, check=True)
    return {"log": log.read_text(), "faults": faults.read_text(), "stdout": p.stdout, "stderr": p.stderr}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("scenario")
    db = cantools.database.load_file(str(SOURCE_DIR / "config" / "valvetrain_hil.dbc"))
    return {"a": run(tmp, "a"), "b": run(tmp, "b"), "db": db, "tmp": tmp}


def frames(log):
    return [(i, d) for _, _, i, _, d in parse_candump(log)]


def timeline(run, db):
    """Every frame with the model time of the last cam-state frame before it (the cam state
    carries the model time; the others follow it in the order they were sent)."""
    cam = db.get_message_by_name("vt_cam_state")
    t, out = 0.0, []
    for frame_id, data in frames(run["log"]):
        if frame_id == 0x100 and len(data) == 12:
            t = cam.decode(data, decode_choices=False)["model_time"]
        out.append((t, frame_id, data))
    return out


def test_the_same_scenario_gives_the_same_frames(runs):
    a, b = frames(runs["a"]["log"]), frames(runs["b"]["log"])
    assert len(a) > 4000
    assert a == b


def test_the_speed_follows_the_scenario(runs):
    cam = runs["db"].get_message_by_name("vt_cam_state")
    speed = {round(t, 3): cam.decode(d, decode_choices=False)["cam_speed"] * 30 / 3.141592653589793
             for t, i, d in timeline(runs["a"], runs["db"]) if i == 0x100}
    # 700 r/min start, to 600 at the loop's live ramp (50 rad/s^2 = 477 r/min/s), from 0.3 s
    # to 900 at 400 r/min/s (there at 1.05 s).
    assert speed[0.0] == pytest.approx(700, abs=0.1)
    assert speed[0.25] == pytest.approx(600, abs=0.1)
    assert speed[0.55] == pytest.approx(600 + 400 * 0.25, abs=0.2)
    assert speed[1.5] == pytest.approx(900, abs=0.1)


def test_faults_are_where_the_scenario_puts_them_and_nowhere_else(runs):
    db = runs["db"]
    cam = db.get_message_by_name("vt_cam_state")
    status_times, bad_crc, counters = [], [], []
    for t, frame_id, data in timeline(runs["a"], db):
        if frame_id == 0x1F0:
            status_times.append(t)
        if frame_id != 0x100:
            continue
        crc_ok = data[0] == crc8_j1850(DATA_IDS[0x100], data[1:])
        if not crc_ok:
            bad_crc.append(t)
        counters.append((t, cam.decode(data, decode_choices=False)["alive_counter"]))
    # heartbeat_stop 0.5-0.9 s: no vt_status at 0.5, 0.6, 0.7, 0.8; at 0.4 and 0.9 it is there.
    assert not [t for t in status_times if 0.5 - 1e-9 <= t < 0.9 - 1e-9]
    assert any(abs(t - 0.4) < 1e-9 for t in status_times) and any(abs(t - 0.9) < 1e-9 for t in status_times)
    # bad_crc on every cam state of 1.2-1.25 s, and only there.
    assert [round(t, 3) for t in bad_crc] == [round(1.2 + k * 0.001, 3) for k in range(50)]
    # freeze_counter 1.6-1.65 s: the counter stands (with a valid CRC); elsewhere it steps by one.
    frozen = {c for t, c in counters if 1.6 - 1e-9 <= t < 1.65 - 1e-9}
    assert len(frozen) == 1
    for (t0, c0), (t1, c1) in zip(counters, counters[1:]):
        if 1.6 - 1e-9 <= t1 < 1.65 + 1e-9:
            continue
        assert c1 == (c0 + 1) % 16, f"counter {c0} -> {c1} at {t1} s"


def test_every_faulted_frame_is_marked_and_every_window_logged(runs):
    lines = runs["a"]["log"].splitlines()
    marked = [lines[i + 1] for i, l in enumerate(lines) if l == "# fault bad_crc"]
    assert len(marked) == 50 and all(" 100##" in l for l in marked)
    assert sum(1 for l in lines if l == "# fault freeze_counter") == 50
    assert sum(1 for l in lines if l.endswith("heartbeat_stop: frame 0x1F0 withheld")) == 4
    events = [l for l in runs["a"]["faults"].splitlines() if " fault " in l and ("starts" in l or "ends" in l)]
    times = [float(l.split()[0]) for l in events]
    assert times == pytest.approx([0.5, 0.9, 1.2, 1.25, 1.6, 1.65], abs=1e-9)
    assert "fault 2 bad_crc on vt_cam_state (0x100)" in events[2] and "ramp_with_faults.yaml:14" in events[2]
    assert "ends: 50 of 50 frames hit" in events[3]
    # The model's actions too, at their model times; the oil temperature at cam cycle 25.
    scenario = [l for l in runs["a"]["faults"].splitlines() if " scenario " in l]
    assert [l.split(" scenario ")[1].split(" (")[0] for l in scenario] == [
        "speed 600.0 r/min", "ramp to 900.0 r/min at 400.0 r/min/s", "oil temperature 110.0 C"]
    assert "scenario ramp_with_faults: 6 fault event(s), 100 frames faulted, 4 withheld" in runs["a"]["stdout"]


def test_a_seed_changes_the_draws_of_a_rate_and_repeats_them(runs):
    tmp = runs["tmp"]
    body = ("schema_version: 1\nseed: {seed}\nend_s: 0.5\nactions:\n"
            "  - {{at_s: 0.1, fault: drop, frame: vt_cam_state, rate: 0.3, for_s: 0.3}}\n")
    dropped = {}
    for name, seed in (("s1", 1), ("s1b", 1), ("s2", 2)):
        path = tmp / f"{name}.yaml"
        path.write_text(body.format(seed=seed))
        log = run(tmp, name, path)["log"].splitlines()
        dropped[name] = [l.split()[1] for l in log if l.endswith("frame 0x100 withheld")]  # model time
    assert dropped["s1"] == dropped["s1b"]
    assert dropped["s1"] != dropped["s2"]
    assert 90 - 4 * 8 < len(dropped["s1"]) < 90 + 4 * 8  # 300 frames at 0.3


@pytest.mark.parametrize("text, expected", [
    ("schema_version: 1\nactions:\n  - {at_s: 0.1, fault: drop, frame: vt_nothing}\n",
     r"bad\.yaml:3: frame 'vt_nothing' is not one the simulator sends"),
    ("schema_version: 1\nactions:\n  - {at_s: 0.1, deactivate: [In.3]}\n",
     r"bad\.yaml:3: In\.3 is not driven in this run \(In\.2, Ex\.2\)"),
    ("schema_version: 1\nactions:\n  - {at_s: 0.1, speed_rpm: fast}\n",
     r"bad\.yaml:3:\d+: error: actions\[0\]\.speed_rpm: 'fast' is not a number"),
    ("schema_version: 1\nactions:\n  - {at: 0.1, speed_rpm: 600}\n",
     r"bad\.yaml:3:\d+: error: actions\[0\]: give the time of the action"),
])
def test_a_bad_scenario_is_refused_naming_file_and_line(tmp_path, text, expected):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    log = tmp_path / "x.candump"
    p = run_valvetrain("run", CONFIG, "--can", "memory", "--mode", "fast", "--active", "In.2,Ex.2",
                       "--scenario", path, "--log", log, "--duration", 1)
    assert p.returncode == 2, p.stderr
    assert re.search(expected, p.stderr), p.stderr
    assert not log.exists()
