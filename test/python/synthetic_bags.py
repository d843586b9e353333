"""Bags with known answers for the comparison, written by an independent writer (the
`rosbags` library, uncompressed): a cam turning at a known (possibly drifting) speed, its
cam state at 1 kHz, and an accelerometer channel whose cycle is known in closed form, as
sensor_msgs/Imu (one message per sample) or as our AccelerometerBatch."""
import pathlib

import numpy as np
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

MSG_DIR = pathlib.Path(__file__).resolve().parents[2] / "msg"


def typestore():
    store = get_typestore(Stores.ROS1_NOETIC)
    for name in ("AccelerometerBatch", "CamState", "CamshaftState"):
        store.register(get_types_from_msg((MSG_DIR / f"{name}.msg").read_text(), f"valvetrain_hil/msg/{name}"))
    return store


def cycle_shape(theta):
    """The valve-train mode as order 63 (735 Hz at 700 r/min, the seed's Figure 9) on top of
    the cam's 3rd and 7th harmonics."""
    return 100 * np.sin(63 * theta) + 50 * np.cos(3 * theta) + 30 * np.sin(7 * theta + 1.0)


def write(path, *, rpm=700.0, drift=0.0, duration=2.0, rate=10000.0, gain=1.0, delay_rad=0.0, noise=0.0,
          kind="imu", drop=(), with_cam_state=True, with_pulses=False, pulse_every=2 * np.pi, pulse_first=0.0,
          stamp0=1000.0, seed=1, stamp_jitter=0.0, accel_bag_delay=0.0, reference_bag_delay=0.0,
          second_channel_gain=None, empty_topic=False):
    """theta(t) = omega (t + drift t^2 / 2); the channel is gain * cycle_shape(theta - delay) +
    noise; `drop`: sample index ranges [a, b) left out (gaps). `stamp_jitter`: Imu samples taken
    (and stamped) up to this fraction of a period off the uniform grid, uniformly distributed;
    `*_bag_delay`: the bag's receive time [s] behind the header stamps (transport latency).
    `second_channel_gain`: Imu only, a second channel /bench/accel_2 of the same signal times it;
    `empty_topic`: a connection /bench/silent with no message."""
    store = typestore()
    omega = rpm * np.pi / 30
    t = np.arange(int(duration * rate)) / rate
    if stamp_jitter:
        t = t + stamp_jitter / rate * np.random.default_rng(seed + 1).uniform(-1, 1, t.size)
    theta = omega * (t + 0.5 * drift * t * t)
    x = gain * cycle_shape(theta - delay_rad) + noise * np.random.default_rng(seed).standard_normal(t.size)
    keep = np.ones(t.size, bool)
    for a, b in drop:
        keep[a:b] = False
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]

    def stamp(s):
        sec = int(np.floor(s))
        return Time(sec=sec, nanosec=int(round((s - sec) * 1e9)))

    with Writer(path) as w:
        if with_cam_state:
            CamState = store.types["valvetrain_hil/msg/CamState"]
            c = w.add_connection("/valvetrain/cam_state", "valvetrain_hil/msg/CamState", typestore=store)
            for tc in np.arange(0.0, duration, 1e-3):
                th = omega * (tc + 0.5 * drift * tc * tc)
                m = CamState(header=Header(seq=0, stamp=stamp(stamp0 + tc), frame_id=""), model_time=tc,
                             angle=th % (2 * np.pi), speed=omega * (1 + drift * tc), drive_torque=0.0)
                w.write(c, int((stamp0 + tc + reference_bag_delay) * 1e9), store.serialize_ros1(m, "valvetrain_hil/msg/CamState"))
        if with_pulses:  # sensor_msgs/TimeReference each time the cam passes pulse_first + k pulse_every
            TimeReference = store.types["sensor_msgs/msg/TimeReference"]
            c = w.add_connection("/bench/cam_pulse", "sensor_msgs/msg/TimeReference", typestore=store)
            k = 0
            while True:
                target = pulse_first + pulse_every * k
                tp = target / omega if drift == 0 else (-1 + np.sqrt(1 + 2 * drift * target / omega)) / drift
                if tp > duration:
                    break
                m = TimeReference(header=Header(seq=k, stamp=stamp(stamp0 + tp), frame_id=""),
                                  time_ref=stamp(stamp0 + tp), source="cam")
                w.write(c, int((stamp0 + tp + reference_bag_delay) * 1e9),
                        store.serialize_ros1(m, "sensor_msgs/msg/TimeReference"))
                k += 1
        if kind == "imu":
            Imu = store.types["sensor_msgs/msg/Imu"]
            Vec = store.types["geometry_msgs/msg/Vector3"]
            Quat = store.types["geometry_msgs/msg/Quaternion"]
            c = w.add_connection("/bench/accel", "sensor_msgs/msg/Imu", typestore=store)
            channels = [(c, 1.0)]
            if second_channel_gain is not None:
                channels.append((w.add_connection("/bench/accel_2", "sensor_msgs/msg/Imu", typestore=store),
                                 second_channel_gain))
            zero9 = np.zeros(9)
            for (c, g), i in ((cg, i) for i in np.flatnonzero(keep) for cg in channels):
                m = Imu(header=Header(seq=int(i), stamp=stamp(stamp0 + t[i]), frame_id="valve"),
                        orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0), orientation_covariance=zero9,
                        angular_velocity=Vec(x=0.0, y=0.0, z=0.0), angular_velocity_covariance=zero9,
                        linear_acceleration=Vec(x=0.0, y=0.0, z=float(g * x[i])), linear_acceleration_covariance=zero9)
                w.write(c, int((stamp0 + t[i] + accel_bag_delay) * 1e9), store.serialize_ros1(m, "sensor_msgs/msg/Imu"))
        else:
            Batch = store.types["valvetrain_hil/msg/AccelerometerBatch"]
            c = w.add_connection("/valvetrain/valve_acceleration/in_2", "valvetrain_hil/msg/AccelerometerBatch",
                                 typestore=store)
            per = int(rate / 1000)
            for first in range(0, t.size - per + 1, per):
                if not keep[first:first + per].all():
                    continue
                m = Batch(header=Header(seq=0, stamp=stamp(stamp0 + t[first]), frame_id=""),
                          first_sample_index=first, sample_rate=rate, channel="in_2", unit="m/s^2",
                          measurement_point="valve, along the valve axis",
                          samples=x[first:first + per].astype(np.float32))
                w.write(c, int((stamp0 + t[first] + accel_bag_delay) * 1e9),
                        store.serialize_ros1(m, "valvetrain_hil/msg/AccelerometerBatch"))
        if empty_topic:
            w.add_connection("/bench/silent", "sensor_msgs/msg/Imu", typestore=store)
    return path
