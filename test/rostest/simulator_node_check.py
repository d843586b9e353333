#!/usr/bin/env python3
"""Checks the running simulator node (test/rostest/simulator_node.test): topic types and rates,
contiguous accelerometer samples, stamps that line up across topics, numbers equal to
`valvetrain simulate` with the same model and speed, and a ramp-limited speed command."""
import math
import os
import sys
import tempfile
import time
import unittest

import offline_run
import rospy
import rostest
from valvetrain_hil.msg import (AccelerometerBatch, CamContactArray, CamState, SimulationMetadata,
                                SimulatorStatus)
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger
from valvetrain_hil.srv import Reload, SetSpeed

NS = "/valvetrain/"
SOURCE = offline_run.SOURCE


class Collector:
    def __init__(self, topic, cls):
        self.msgs = []
        self.sub = rospy.Subscriber(NS + topic, cls, self.msgs.append, queue_size=100000)


class SimulatorNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("simulator_node_check")
        cls.cam = Collector("cam_state", CamState)
        cls.contacts = Collector("contacts", CamContactArray)
        cls.accel = Collector("valve_acceleration/in_2", AccelerometerBatch)
        cls.meta = Collector("metadata", SimulationMetadata)
        cls.status = Collector("status", SimulatorStatus)
        deadline = time.time() + 30
        while not cls.meta.msgs and time.time() < deadline:
            time.sleep(0.1)
        time.sleep(3.0)
        cls.window = (cls.cam.msgs[:], cls.contacts.msgs[:], cls.accel.msgs[:])

    def test_topics_and_rates(self):
        cam, contacts, accel = self.window
        self.assertTrue(self.meta.msgs, "no metadata (latched) received")
        span = (cam[-1].header.stamp - cam[0].header.stamp).to_sec()
        self.assertGreater(span, 1.0)
        self.assertAlmostEqual((len(cam) - 1) / span, 200.0, delta=5.0)  # state_rate
        self.assertEqual(accel[0].sample_rate, 20000.0)
        self.assertEqual(accel[0].channel, "in_2")
        self.assertTrue(all(len(b.samples) == 100 for b in accel[1:-1]))  # 20 kHz / 200 Hz

    def test_samples_are_contiguous_and_stamps_line_up(self):
        cam, contacts, accel = self.window
        for a, b in zip(accel, accel[1:]):
            self.assertEqual(b.first_sample_index, a.first_sample_index + len(a.samples))
        cam_stamps = {m.header.stamp for m in cam}
        common = [m for m in contacts if m.header.stamp in cam_stamps]
        self.assertGreater(len(common), 0.95 * len(contacts))
        batch_stamps = {b.header.stamp for b in accel}
        self.assertGreater(len(batch_stamps & cam_stamps), 0.95 * len(accel))

    def test_numbers_match_valvetrain_simulate(self):
        # The same model, engine and speed offline: at the same model time the same force.
        _, contacts, _ = self.window
        # The first messages received (the subscription connects some time after the start).
        first = contacts[:40]
        offline_run.assert_contacts_match(self, first, self.meta.msgs[-1].model_time_origin, ["In.2"],
                                          first[-1].model_time + 0.001)

    def test_speed_command_is_ramped(self):
        set_speed = rospy.ServiceProxy(NS + "set_speed", SetSpeed)
        set_speed.wait_for_service(10)
        w0 = 73.30382858376184
        self.assertTrue(set_speed(w0 + 50.0).success)
        n0 = len(self.cam.msgs)
        time.sleep(1.2)  # 50 rad/s at 100 rad/s^2: 0.5 s
        ramp = [m for m in self.cam.msgs[n0:]]
        speeds = [m.speed for m in ramp]
        self.assertAlmostEqual(speeds[-1], w0 + 50.0, delta=1e-6)
        steps = [abs(b - a) for a, b in zip(speeds, speeds[1:])]
        self.assertLessEqual(max(steps), 100.0 / 200.0 * 1.01)  # no step: at most ramp / state rate
        self.assertEqual(self.status.msgs[-1].speed_source, "service")

    def latest_status(self, after):
        deadline = time.time() + 5
        while time.time() < deadline:
            fresh = [m for m in self.status.msgs if m.header.stamp.to_sec() > after]
            if fresh:
                return fresh[-1]
            time.sleep(0.05)
        self.fail("no status message")

    def test_z_services_reload_oil_pause_reset(self):
        reload = rospy.ServiceProxy(NS + "reload", Reload)
        reload.wait_for_service(10)
        with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as bad:
            bad.write(open(os.path.join(SOURCE, "config/engine_4cyl_diesel.yaml")).read()
                      .replace("max_element_length_m: 0.02", "max_element_length_m: -0.02"))
        r = reload(bad.name)
        self.assertFalse(r.success)
        self.assertIn(bad.name, r.message)  # the error names the file (and line, key)
        self.assertIn("max_element_length_m", r.message)
        n = len(self.cam.msgs)
        time.sleep(0.5)
        self.assertGreater(len(self.cam.msgs), n + 50, "the model stopped after a refused reload")
        r = reload("")  # the running file again: accepted, taken over where it stands
        self.assertTrue(r.success, r.message)
        time.sleep(0.3)
        stamps = [m.header.stamp.to_sec() for m in self.cam.msgs[-40:]]
        self.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])))

        pub = rospy.Publisher(NS + "oil_temperature", Float64, queue_size=1, latch=True)
        pub.publish(Float64(393.15))
        st = self.latest_status(time.time() + 0.3)
        self.assertAlmostEqual(st.oil_temperature_K, 393.15)

        pause = rospy.ServiceProxy(NS + "pause", SetBool)
        self.assertTrue(pause(True).success)
        self.assertEqual(self.latest_status(time.time() + 0.2).mode, "paused")
        t_paused = self.latest_status(time.time()).model_time_s
        time.sleep(0.5)
        self.assertAlmostEqual(self.latest_status(time.time()).model_time_s, t_paused, delta=1e-3)
        self.assertTrue(pause(False).success)
        self.assertEqual(self.latest_status(time.time() + 0.2).mode, "realtime")
        self.assertTrue(rospy.ServiceProxy(NS + "reset", Trigger)().success)
        st = self.latest_status(time.time() + 0.3)
        self.assertFalse(st.degraded and st.degraded_reason.startswith("solver"))


if __name__ == "__main__":
    rostest.rosrun("valvetrain_hil", "simulator_node_topics", SimulatorNodeTest, sys.argv)
