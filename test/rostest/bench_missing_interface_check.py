#!/usr/bin/env python3
"""bench.launch with a missing CAN interface: the simulator runs on ROS, and its status says
CAN is degraded and why (test/rostest/bench_missing_interface.test)."""
import os
import sys
import time
import unittest

import rospy
import rostest
from valvetrain_hil.msg import CamState, SimulationMetadata, SimulatorStatus


class BenchMissingInterfaceTest(unittest.TestCase):
    def test_ros_outputs_go_on_and_can_is_degraded_with_the_reason(self):
        rospy.init_node("bench_missing_interface_check")
        cam, status, meta = [], [], []
        rospy.Subscriber("/valvetrain/metadata", SimulationMetadata, meta.append, queue_size=10)
        rospy.Subscriber("/valvetrain/cam_state", CamState, cam.append, queue_size=10000)
        rospy.Subscriber("/valvetrain/status", SimulatorStatus, status.append, queue_size=100)
        deadline = time.time() + 30
        while (len(cam) < 500 or not status) and time.time() < deadline:
            time.sleep(0.1)
        self.assertGreaterEqual(len(cam), 500, "the ROS outputs stopped")
        st = status[-1]
        self.assertEqual(st.can_interface, "vtnosuch0")
        self.assertTrue(st.can_degraded)
        self.assertIn("vtnosuch0", st.can_state)
        self.assertTrue("no CAN support" in st.can_state or "no such interface" in st.can_state, st.can_state)
        if os.environ.get("VT_SANITIZED") != "1":  # make test-asan's instrumented build does not keep up
            self.assertFalse(st.degraded)  # the model itself keeps up
        self.assertTrue(meta, "no metadata")
        self.assertTrue(any("contacts (vt_contact_*) at 100 frames/s" in n and "GenMsgCycleTime: 5 ms" in n
                            for n in meta[-1].notes), meta[-1].notes)


if __name__ == "__main__":
    rostest.rosrun("valvetrain_hil", "bench_missing_interface", BenchMissingInterfaceTest, sys.argv)
