#!/usr/bin/env python3
"""Checks the simulator node in fast mode (test/rostest/simulator_fast.test): every topic
published with its documented type at its rate in model time, /clock advancing with the
stamps, accelerometer samples contiguous over many batches, faster than real time."""
import sys
import time
import unittest

import numpy

import offline_run
import rospy
import rostest
from rosgraph_msgs.msg import Clock
from valvetrain_hil.msg import (AccelerometerBatch, CamContactArray, CamshaftState, CamState, SimulationMetadata,
                                SimulatorStatus, ValveTrainMotionArray)

NS = "/valvetrain/"
TOPICS = {"cam_state": CamState, "contacts": CamContactArray, "valve_train": ValveTrainMotionArray,
          "camshaft_state": CamshaftState, "valve_acceleration/in_2": AccelerometerBatch,
          "valve_acceleration/ex_2": AccelerometerBatch, "metadata": SimulationMetadata, "status": SimulatorStatus,
          "sensors/valve_accel_in_2": AccelerometerBatch, "sensors/valve_accel_in_2/raw": AccelerometerBatch,
          "sensors/cam_speed_in_2": AccelerometerBatch}


class SimulatorFastTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("simulator_fast_check")
        cls.msgs = {t: [] for t in TOPICS}
        cls.subs = [rospy.Subscriber(NS + t, c, cls.msgs[t].append, queue_size=100000) for t, c in TOPICS.items()]
        cls.clock = []
        cls.subs.append(rospy.Subscriber("/clock", Clock, cls.clock.append, queue_size=100000))
        deadline = time.time() + 30
        while not cls.msgs["metadata"] and time.time() < deadline:
            time.sleep(0.1)
        cls.wall0 = time.time()
        time.sleep(4.0)
        cls.wall = time.time() - cls.wall0
        cls.snapshot = {t: m[:] for t, m in cls.msgs.items()}

    def test_every_topic_at_its_rate_in_model_time(self):
        for topic in TOPICS:
            self.assertTrue(self.snapshot[topic], f"nothing on {topic}")
        for topic in ("cam_state", "contacts", "valve_train", "camshaft_state"):
            stamps = [m.header.stamp.to_sec() for m in self.snapshot[topic]]
            steps = [b - a for a, b in zip(stamps, stamps[1:])]
            self.assertAlmostEqual(min(steps), 0.02, delta=1e-6, msg=topic)  # 50 Hz in model time
            self.assertAlmostEqual(max(steps), 0.02, delta=1e-6, msg=topic + ": a gap (dropped messages)")

    def test_accelerometer_samples_are_contiguous(self):
        for topic in ("valve_acceleration/in_2", "valve_acceleration/ex_2"):
            b = self.snapshot[topic]
            self.assertGreater(len(b), 50)
            for x, y in zip(b, b[1:]):
                self.assertEqual(y.first_sample_index, x.first_sample_index + len(x.samples), topic)
            self.assertTrue(all(len(x.samples) == 400 for x in b[1:-1]))  # 20 kHz / 50 Hz

    def test_virtual_sensors_beside_their_raw_values(self):
        out, raw = self.snapshot["sensors/valve_accel_in_2"], self.snapshot["sensors/valve_accel_in_2/raw"]
        self.assertEqual(out[0].unit, "V")
        self.assertEqual(raw[0].unit, "m/s^2")
        self.assertIn("virtual sensor: mounted resonance 8000 Hz", out[0].measurement_point)
        self.assertTrue(all(len(b.samples) == 400 for b in out[1:-1]))  # 20 kHz output in 50 Hz batches
        for x, y in zip(out, out[1:]):
            self.assertEqual(y.first_sample_index, x.first_sample_index + len(x.samples))
        # 0.5 mV/g of a valve acceleration: volts where the model says m/s^2, below the sensor's
        # 8 kHz resonance (which the seat impacts and bounces ring): compared over 5 ms means of
        # both (over 1 ms means the ringing's decay still leaks in: 6.6e-5 with the valve's
        # bounces on its seat, 5.65e-5 with plastic seat impacts).
        n = min(len(out), len(raw))
        vo = numpy.array([v for b in out[:n] for v in b.samples])
        vr = numpy.array([v for b in raw[:n] for v in b.samples])
        mean = numpy.ones(100) / 100
        lo, lr = numpy.convolve(vo, mean, "valid"), numpy.convolve(vr, mean, "valid")
        ratio = numpy.sqrt(numpy.mean(lo ** 2) / numpy.mean(lr ** 2))
        self.assertAlmostEqual(ratio, 5.1e-5, delta=1.0e-5)  # measured 5.49e-5 (simulate --sensors, 0.5 s)
        speed = self.snapshot["sensors/cam_speed_in_2"]
        self.assertEqual(speed[0].sample_rate, 1000.0)

    def test_clock_follows_the_stamps_and_runs_faster_than_real_time(self):
        self.assertTrue(self.clock)
        ticks = [c.clock.to_sec() for c in self.clock]
        self.assertTrue(all(b >= a for a, b in zip(ticks, ticks[1:])))
        # Within the stretch both subscriptions saw (they connect at different moments), every
        # /clock tick is a cam-state stamp: the clock is the stamps' time.
        cam_stamps = {m.header.stamp.to_sec() for m in self.snapshot["cam_state"]}
        lo, hi = min(cam_stamps), max(cam_stamps)
        inside = [t for t in ticks if lo <= t <= hi]
        self.assertGreater(len(inside), 50)
        self.assertTrue(set(inside) <= cam_stamps)
        status = self.msgs["status"][-1]
        self.assertEqual(status.mode, "fast")
        self.assertGreater(status.real_time_factor, 1.0)
        self.assertEqual(status.ring_drops, 0)

    def test_numbers_match_valvetrain_simulate(self):
        # The subscription starts after the run did: the first messages received, offline to there.
        contacts = self.snapshot["contacts"][:20]
        offline_run.assert_contacts_match(self, contacts, self.snapshot["metadata"][-1].model_time_origin,
                                          ["In.2", "Ex.2"], contacts[-1].model_time + 0.001)


if __name__ == "__main__":
    rostest.rosrun("valvetrain_hil", "simulator_fast_topics", SimulatorFastTest, sys.argv)
