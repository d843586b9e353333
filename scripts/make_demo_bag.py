#!/usr/bin/env python3
"""Makes test/data/demo_bench.bag: a SYNTHETIC bench recording for the comparison demo (we have
no real one to ship). The real-time model with a valve-train a few per cent off the shipped
configuration (rocker pedestal stiffness +4 %, element contact damping 0.04 -> 0.05) runs on a
speed drifting from 700 to 714 r/min over 2 s; its valve acceleration goes through an
accelerometer of its own (mounted resonance 12 kHz, damping ratio 0.03) with 30 m/s^2 RMS of
noise (seeded); three 1 ms batches are dropped. Written by an independent writer (the
`rosbags` library, uncompressed): /bench/valve_accel/in_2 (AccelerometerBatch, 20 kHz),
/bench/cam_state (CamState, 1 kHz) and /bench/about (std_msgs/String: this description).

usage: .venv/bin/python scripts/make_demo_bag.py [VALVETRAIN_BIN]"""
import pathlib
import re
import subprocess
import sys
import tempfile

import numpy as np
from scipy import signal

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "test" / "python"))
import synthetic_bags  # noqa: E402
from rosbags.rosbag1 import Writer  # noqa: E402

ABOUT = ("SYNTHETIC bench recording made by scripts/make_demo_bag.py, not a measurement: the real-time model with "
         "rocker pedestal stiffness +4 % and element damping 0.05 (shipped: 0.04), speed 700 -> 714 r/min over 2 s, "
         "an accelerometer resonance at 12 kHz (zeta 0.03), 30 m/s^2 RMS noise, three dropped batches.")


def main(valvetrain):
    config = (ROOT / "config" / "engine_4cyl_diesel.yaml").read_text()
    config = re.sub(r"pedestal_stiffness_N_m: ([0-9.e+]+)", lambda m: f"pedestal_stiffness_N_m: {float(m.group(1)) * 1.04:.6g}",
                    config, count=1)
    config = config.replace("valve_seat_stiffness_N_m: 3.0e8\n      damping_ratio: 0.04",
                            "valve_seat_stiffness_N_m: 3.0e8\n      damping_ratio: 0.05")
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        (d / "perturbed.yaml").write_text(config)
        (d / "speed.csv").write_text("time_s,cam_speed_rad_s\n0,%.6f\n2.0,%.6f\n" % (700 * np.pi / 30, 714 * np.pi / 30))
        subprocess.run([valvetrain, "simulate", str(d / "perturbed.yaml"), "--model", "realtime", "--active", "In.2",
                        "--speed-profile", str(d / "speed.csv"), "--duration", "2.0", "--out", str(d / "run.csv"),
                        "--quiet"], check=True)
        lines = [l for l in (d / "run.csv").read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
    col = {h: data[:, i] for i, h in enumerate(head)}
    fs = 20000.0
    # The accelerometer: a second-order mounted resonance (unit gain at low frequency), then noise.
    wn, zeta = 2 * np.pi * 12000.0, 0.03
    b, a = signal.bilinear([wn * wn], [1.0, 2 * zeta * wn, wn * wn], fs)
    accel = signal.lfilter(b, a, col["In.2.valve_accel_mps2"]) + 30.0 * np.random.default_rng(2026).standard_normal(len(data))
    store = synthetic_bags.typestore()
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    origin = 1700000000.0

    def stamp(s):
        sec = int(np.floor(s))
        return Time(sec=sec, nanosec=int(round((s - sec) * 1e9)))

    out = ROOT / "test" / "data" / "demo_bench.bag"
    out.unlink(missing_ok=True)
    with Writer(out) as w:
        about = w.add_connection("/bench/about", "std_msgs/msg/String", typestore=store, latching=1)
        w.write(about, int(origin * 1e9), store.serialize_ros1(store.types["std_msgs/msg/String"](data=ABOUT),
                                                               "std_msgs/msg/String"))
        cam = w.add_connection("/bench/cam_state", "valvetrain_hil/msg/CamState", typestore=store)
        CamState = store.types["valvetrain_hil/msg/CamState"]
        for i in range(0, len(data), 20):
            t = col["time_s"][i]
            m = CamState(header=Header(seq=0, stamp=stamp(origin + t), frame_id=""), model_time=t,
                         angle=col["cam_angle_rad"][i], speed=col["cam_speed_rad_s"][i], drive_torque=0.0)
            w.write(cam, int((origin + t) * 1e9), store.serialize_ros1(m, "valvetrain_hil/msg/CamState"))
        acc = w.add_connection("/bench/valve_accel/in_2", "valvetrain_hil/msg/AccelerometerBatch", typestore=store)
        Batch = store.types["valvetrain_hil/msg/AccelerometerBatch"]
        dropped = {700, 1100, 1500}
        for k, first in enumerate(range(0, len(data) - 19, 20)):
            if k in dropped:
                continue
            t = col["time_s"][first]
            m = Batch(header=Header(seq=k, stamp=stamp(origin + t), frame_id=""), first_sample_index=first,
                      sample_rate=fs, channel="in_2", unit="m/s^2", measurement_point="SYNTHETIC accelerometer on the valve",
                      samples=accel[first:first + 20].astype(np.float32))
            w.write(acc, int((origin + t) * 1e9), store.serialize_ros1(m, "valvetrain_hil/msg/AccelerometerBatch"))
    print(f"wrote {out} ({out.stat().st_size / 1e3:.0f} kB)")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "build" / "devel" / "bin" / "valvetrain"))
