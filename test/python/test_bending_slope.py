"""The bending slope at a cam (CSV bending_slope_rad, the FE slope DOF or, in the real-time
model, its modal and residual shares) against an independent estimate: the finite-difference
slope of the deflections at the two nodes either side of the cam in the bag's CamshaftState,
which for the beam's cubic shape between nodes agrees to the segment's curvature change; within
10 % of the peak, both models, In.2 at 1100 r/min."""
import numpy as np
import pytest

from conftest import CONFIG, run_valvetrain

rosbags = pytest.importorskip("rosbags")
import synthetic_bags  # noqa: E402
from rosbags.rosbag1 import Reader  # noqa: E402


@pytest.mark.parametrize("model", ["reference", "realtime"])
def test_the_slope_at_the_cam_is_the_bending_lines(tmp_path, model):
    csv, bag = tmp_path / "run.csv", tmp_path / "run.bag"
    run_valvetrain("simulate", CONFIG, "--model", model, "--active", "In.2", "--cam-rpm", 1100, "--duration", 0.06,
                   "--state-rate", 20000, "--out", csv, "--out", bag, "--quiet", check=True)
    lines = [l for l in csv.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.genfromtxt(lines[1:], delimiter=",")
    slope = data[:, head.index("In.2.bending_slope_rad")]
    store = synthetic_bags.typestore()
    y = []
    with Reader(bag) as r:
        conns = [c for c in r.connections if c.msgtype == "valvetrain_hil/msg/CamshaftState"]
        for conn, _, raw in r.messages(connections=conns):
            m = store.deserialize_ros1(raw, conn.msgtype)
            nodes = np.asarray(m.node_position)
            y.append(np.asarray(m.deflection_y))
    y = np.array(y)
    i = int(np.argmin(np.abs(nodes - 0.185)))  # In.2's node (config: position_m 0.185)
    fd = (y[:, i + 1] - y[:, i - 1]) / (nodes[i + 1] - nodes[i - 1])
    n = min(len(fd), len(slope))
    peak = np.abs(slope[:n]).max()
    assert peak > 1e-5  # the shaft does bend under the cam
    assert np.abs(fd[:n] - slope[:n]).max() < 0.10 * peak
