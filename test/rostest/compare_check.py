#!/usr/bin/env python3
"""compare.launch with the synthetic bench bag: comparison_node publishes a ComparisonReport
over whole cam cycles of both sides, with the valve-train peak of the recording matched in the
simulation, and reports on /diagnostics (test/rostest/compare.test)."""
import math
import sys
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from valvetrain_hil.msg import ComparisonReport


class CompareTest(unittest.TestCase):
    def test_a_report_per_window_and_diagnostics(self):
        rospy.init_node("compare_check")
        reports, diagnostics = [], []
        rospy.Subscriber("/comparison/report", ComparisonReport, reports.append, queue_size=10)
        rospy.Subscriber("/diagnostics", DiagnosticArray,
                         lambda m: diagnostics.extend(s for s in m.status if "comparison in_2" in s.name), queue_size=100)
        deadline = time.time() + 60
        while not reports and time.time() < deadline:
            time.sleep(0.1)
        self.assertTrue(reports, "no comparison report within 60 s")
        r = reports[0]
        self.assertEqual(r.channel, "in_2")
        self.assertGreaterEqual(r.measured_cycles, 5)
        self.assertGreaterEqual(r.simulated_cycles, 5)
        self.assertIn("/bench/cam_state", r.alignment)
        self.assertFalse(r.aligned_by_correlation)
        self.assertTrue(690 < r.mean_speed_rpm < 720, r.mean_speed_rpm)
        self.assertTrue(600 < r.measured_peak_hz < 800, r.measured_peak_hz)
        self.assertFalse(math.isnan(r.simulated_peak_hz), "the valve-train peak is matched in the simulation")
        self.assertIn(r.verdict, ("good", "fair", "poor"))
        self.assertTrue(-1.0 <= r.pearson_r <= 1.0)
        deadline = time.time() + 5
        while not any(d.values for d in diagnostics) and time.time() < deadline:
            time.sleep(0.1)
        keys = {v.key for d in diagnostics for v in d.values}
        self.assertIn("windows compared", keys)


if __name__ == "__main__":
    rostest.rosrun("valvetrain_hil", "comparison_report", CompareTest, sys.argv)
