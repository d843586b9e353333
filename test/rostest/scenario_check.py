#!/usr/bin/env python3
"""Checks scenarios, injected faults and the phase lock on the node (test/rostest/scenario.test):
~scenario_file's speed action takes over and its fault window starts and ends (status); the
inject_fault service injects or refuses naming what was wrong; run_scenario refuses a bad file
naming file and line and starts a good one from the present model time; bench angles on the
~bench_angle topic lock the model's phase."""
import math
import sys
import time
import unittest

import rospy
import rostest
from std_msgs.msg import Header
from valvetrain_hil.msg import CamState, SimulatorStatus
from valvetrain_hil.srv import InjectFault, InjectFaultRequest, RunScenario

NS = "/valvetrain/"


class ScenarioTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("scenario_check")
        cls.status = []
        cls.sub = rospy.Subscriber(NS + "status", SimulatorStatus, cls.status.append, queue_size=1000)
        for s in ("inject_fault", "run_scenario"):
            rospy.wait_for_service(NS + s, timeout=30)
        cls.inject = rospy.ServiceProxy(NS + "inject_fault", InjectFault)
        cls.start_scenario = rospy.ServiceProxy(NS + "run_scenario", RunScenario)

    def wait_for(self, what, timeout=15.0):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.status and what(self.status[-1]):
                return self.status[-1]
            time.sleep(0.05)
        self.fail(f"status never showed it; last: {self.status[-1] if self.status else None}")

    def test_1_the_start_scenario_runs(self):
        st = self.wait_for(lambda s: s.model_time_s > 1.0)
        self.assertTrue(st.scenario_file.endswith("node_scenario.yaml"))
        self.assertEqual(st.speed_source, "scenario")
        self.assertAlmostEqual(st.commanded_speed_rad_s, 600 * math.pi / 30, places=6)
        self.assertGreaterEqual(st.fault_events, 2)  # heartbeat_stop started and ended

    def test_2_inject_fault_injects_or_refuses(self):
        before = self.wait_for(lambda s: s.model_time_s > 0.0).fault_events
        r = self.inject(InjectFaultRequest(fault="bad_crc", frame="vt_cam_state", duration_s=0.2))
        self.assertTrue(r.success, r.message)
        self.wait_for(lambda s: s.fault_events >= before + 2)
        r = self.inject(InjectFaultRequest(fault="explode"))
        self.assertFalse(r.success)
        self.assertIn("not one of: heartbeat_stop", r.message)
        r = self.inject(InjectFaultRequest(fault="drop", frame="vt_nothing"))
        self.assertFalse(r.success)
        self.assertIn("frame 'vt_nothing' is not one the simulator sends", r.message)

    def test_3_run_scenario_refuses_a_bad_file_and_starts_a_good_one(self):
        import tempfile
        with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
            f.write("schema_version: 1\nactions:\n  - {at_s: 0.1, speed_rpm: slow}\n")
            bad = f.name
        r = self.start_scenario(bad)
        self.assertFalse(r.success)
        self.assertIn(bad + ":3:", r.message)
        with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
            f.write("schema_version: 1\nactions:\n  - {at_s: 0.2, speed_rpm: 650}\n")
            good = f.name
        r = self.start_scenario(good)
        self.assertTrue(r.success, r.message)
        self.assertIn("from model time", r.message)
        st = self.wait_for(lambda s: abs(s.commanded_speed_rad_s - 650 * math.pi / 30) < 1e-6)
        self.assertEqual(st.scenario_file, good)

    def test_4_bench_angles_on_the_topic_lock_the_phase(self):
        pub = rospy.Publisher(NS + "bench_angle", CamState, queue_size=100)
        w = 620 * math.pi / 30
        t0 = time.time()
        locked = None
        while time.time() - t0 < 12.0:
            now = time.time()
            pub.publish(CamState(header=Header(stamp=rospy.Time.from_sec(now)), angle=(w * (now - t0)) % (2 * math.pi)))
            time.sleep(0.002)
            if self.status and self.status[-1].phase_lock == "locked" and now - t0 > 3.0:
                locked = self.status[-1]
                break
        self.assertIsNotNone(locked, f"never locked; last: {self.status[-1]}")
        self.assertLess(abs(locked.phase_error_rad), math.radians(2.0))
        self.assertAlmostEqual(locked.commanded_speed_rad_s, w, delta=1.0)


if __name__ == "__main__":
    rostest.rosrun("valvetrain_hil", "simulator_scenario", ScenarioTest, sys.argv)
