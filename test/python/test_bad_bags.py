"""Bad bags given to `valvetrain compare` (issue 9): cut off at several offsets, empty, only the
magic line, a length inside a message corrupted, a recording still being written (.bag.active),
and a bag rosbag cannot index. Each ends with exit status 2 and one message that names the file
and says what to do; never a crash (signal) and never a report, complete or half-written."""
import json

import pytest

from conftest import run_valvetrain

pytest.importorskip("rosbags")
import synthetic_bags  # noqa: E402

SIM_TOPIC = "/valvetrain/valve_acceleration/in_2"


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad_bags")
    return {"dir": d,
            "sim": synthetic_bags.write(d / "sim.bag", kind="batch", rate=20000, duration=1.0),
            "meas": synthetic_bags.write(d / "meas.bag", kind="imu", duration=1.0)}


def compare(good, measured, name):
    report = good["dir"] / f"report_{name}"
    p = run_valvetrain("compare", "--measured", measured, "--simulated", good["sim"], "--topic",
                       f"/bench/accel={SIM_TOPIC}", "--report", report, "--no-plots")
    return p, report


def refused(good, data, name):
    bad = good["dir"] / name
    bad.write_bytes(data)
    p, report = compare(good, bad, name)
    assert p.returncode == 2, (name, p.returncode, p.stderr)
    assert str(bad) in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert not report.exists(), f"{name}: a report was written for a bag that could not be read"
    return p.stderr


def test_the_good_pair_compares(good):
    p, report = compare(good, good["meas"], "good")
    assert p.returncode == 0, p.stderr
    assert json.loads((report / "report.json").read_text())["channels"][0]["measured"]


@pytest.mark.parametrize("fraction", [0.0005, 0.01, 0.25, 0.5, 0.75, 0.999])
def test_a_bag_cut_off_anywhere_is_refused_with_what_to_do(good, fraction):
    data = good["meas"].read_bytes()
    err = refused(good, data[: int(len(data) * fraction)], f"cut_{fraction}.bag")
    assert "rosbag reindex" in err or "not a complete bag" in err, err


def test_empty_and_magic_only_bags_are_refused(good):
    assert "empty" in refused(good, b"", "empty.bag")
    refused(good, b"#ROSBAG V2.0\n", "magic_only.bag")
    assert "not a bag of format 2.0" in refused(good, b"hello, not a bag\n" * 10, "text.bag")


def test_a_bag_still_being_written_says_so(good):
    data = good["meas"].read_bytes()
    err = refused(good, data[: len(data) // 2], "recording.bag.active")
    assert ".bag.active" in err and "still being written" in err, err


def test_a_corrupt_length_inside_a_message_is_refused_not_allocated(good):
    # The frame_id length of an Imu message made 2 GiB: roscpp would allocate it.
    data = bytearray(good["meas"].read_bytes())
    at = data.find(b"\x05\x00\x00\x00valve", len(data) // 2)  # an Imu message's frame_id "valve"
    assert at > 0
    data[at + 3] = 0x7F
    err = refused(good, bytes(data), "corrupt_length.bag")
    assert "corrupt" in err, err
