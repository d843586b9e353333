#!/usr/bin/python3
"""Writes the bag reader fuzzer's seed corpus (test/fuzz/corpus/bag_reader): a short simulated
bag (AccelerometerBatch, CamState, SimulationMetadata), an Imu channel with a once-per-revolution
pulse, and cut-off copies of both. Usage: make_bag_corpus.py VALVETRAIN CONFIG OUT_DIR"""
import math
import pathlib
import subprocess
import sys

import rosbag
import rospy
from sensor_msgs.msg import Imu, TimeReference

valvetrain, config, out = sys.argv[1], sys.argv[2], pathlib.Path(sys.argv[3])
out.mkdir(parents=True, exist_ok=True)
simulated = out / "simulated.bag"
subprocess.run([valvetrain, "simulate", config, "--cam-rpm", "1100", "--duration", "0.004", "--model", "kinematic",
                "--active", "In.2", "--stamp-origin", "1700000000", "--out", str(simulated), "--quiet"], check=True)
imu = out / "imu_pulse.bag"
with rosbag.Bag(str(imu), "w") as bag:
    rate, omega = 2000.0, 1100 * math.pi / 30
    for i in range(210):
        t = rospy.Time.from_sec(1700000000 + i / rate)
        m = Imu()
        m.header.stamp = t
        m.linear_acceleration.z = math.sin(2 * math.pi * 500 * i / rate)
        bag.write("/bench/imu", m, t)
        if i % 20 == 0:
            p = TimeReference()
            p.header.stamp = t
            bag.write("/bench/pulse", p, t)
for src in (simulated, imu):
    data = src.read_bytes()
    for fraction in (0.1, 0.5, 0.9):
        (out / f"{src.stem}_cut_{int(fraction * 100)}.bag").write_bytes(data[: int(len(data) * fraction)])
(out / "empty.bag").write_bytes(b"")
(out / "header_only.bag").write_bytes(b"#ROSBAG V2.0\n")
