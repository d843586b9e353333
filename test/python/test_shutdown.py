"""SIGINT and SIGTERM at seeded random moments, start-up and closing included (issue 9):
`valvetrain simulate --out x.bag --out x.csv` leaves complete outputs of what it simulated (an
indexed bag that an independent reader, rosbags, reads to the end, a CSV whose rows are whole)
or none, never a half-written file under the final name or a .partial left behind; record.launch
(rosbag record beside the simulator node, under roslaunch) leaves a complete, indexed bag."""
import os
import pathlib
import random
import signal
import socket
import subprocess
import time

import pytest

from conftest import CONFIG, SOURCE_DIR, VALVETRAIN

rosbags = pytest.importorskip("rosbags.rosbag1")


def read_all(bag):
    """Every message of the bag through rosbags (independent of rosbag), and the topics' counts."""
    counts = {}
    with rosbags.Reader(bag) as reader:
        for connection, _, raw in reader.messages():
            assert raw is not None
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    return counts


def check_simulate_outputs(d, rc, stderr):
    bag, csv = d / "x.bag", d / "x.csv"
    assert not list(d.glob("*.partial")), f"partial files left: {list(d.glob('*'))}"
    if "nothing was written" in stderr or (rc in (-signal.SIGINT, -signal.SIGTERM)):
        assert not bag.exists() and not csv.exists(), stderr
        return "none"
    assert rc in (0, 128 + signal.SIGINT, 128 + signal.SIGTERM), (rc, stderr)
    import rosbag  # Debian's: refuses an unindexed bag
    with rosbag.Bag(str(bag)) as b:
        n_index = b.get_message_count()
    counts = read_all(bag)
    assert sum(counts.values()) == n_index > 0 and counts.get("/valvetrain/metadata") == 1
    lines = csv.read_text().splitlines()
    rows = [l for l in lines if not l.startswith("#")]
    width = len(rows[0].split(","))
    assert all(len(r.split(",")) == width for r in rows[1:]), "a CSV row was cut"
    # The CSV and the bag end at the same model time (the state topics at 1 kHz). A signal
    # after the handlers are in place but before the first sample leaves the header alone
    # (seen when the model's start took longer than the signal's delay).
    data = rows[1:]
    t_csv = float(data[-1].split(",")[0]) if data else 0.0
    assert counts.get("/valvetrain/cam_state", 0) == pytest.approx(t_csv * 1000, abs=2)
    return "complete" if rc == 0 else "cut"


def test_simulate_at_seeded_random_signals(tmp_path):
    rng = random.Random(1)
    seen = set()
    # Start-up (before and after the handlers are in place), running (three), after the end.
    moments = [0.0, 0.01, 0.1, rng.uniform(0.3, 1.2), rng.uniform(0.3, 1.2), rng.uniform(0.3, 1.2), 12.0]
    for k, delay in enumerate(moments):
        d = tmp_path / f"run{k}"
        d.mkdir()
        sig = rng.choice([signal.SIGINT, signal.SIGTERM])
        p = subprocess.Popen([VALVETRAIN, "simulate", str(CONFIG), "--model", "realtime", "--cam-rpm", "1100",
                              "--duration", "3", "--sample-rate", "4000", "--out",
                              str(d / "x.bag"), "--out", str(d / "x.csv"), "--quiet"],
                             stderr=subprocess.PIPE, text=True)
        time.sleep(delay)
        if p.poll() is None:
            p.send_signal(sig)
        _, err = p.communicate(timeout=120)
        seen.add(check_simulate_outputs(d, p.returncode, err))
    assert "cut" in seen, f"no run was interrupted while running (seen {seen}): move the moments"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("sig,after", [(signal.SIGINT, 6.0), (signal.SIGTERM, 7.5)])
def test_record_launch_leaves_a_complete_indexed_bag(tmp_path, sig, after):
    bag = tmp_path / "rec.bag"
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_LOG_DIR=str(tmp_path / "log"))
    launch = SOURCE_DIR / "launch"
    p = subprocess.Popen(["roslaunch", "-p", str(port), str(launch / "sim.launch"), str(launch / "record.launch"),
                          f"bag:={bag}", "active:=In.2", "sample_rate:=10000"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env,
                         start_new_session=True)
    try:
        time.sleep(after)
        assert p.poll() is None, p.stderr.read()
        p.send_signal(sig)
        p.wait(timeout=60)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert not pathlib.Path(str(bag) + ".active").exists(), "rosbag record left its .active file"
    assert bag.exists(), "no bag"
    import rosbag
    with rosbag.Bag(str(bag)) as b:
        n_index = b.get_message_count()
        topics = b.get_type_and_topic_info().topics
    counts = read_all(bag)
    assert sum(counts.values()) == n_index and counts.get("/valvetrain/cam_state", 0) > 100, counts
    assert "/valvetrain/valve_acceleration/in_2" in topics
