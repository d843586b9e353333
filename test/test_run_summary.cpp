// Run summary: peaks with where they occur, and the settling verdict from revolution peaks.
#include "valvetrain_hil/analysis/run_summary.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil;

namespace {
/// One element whose normal force per revolution is amplitude(rev) x (1 + cos theta).
analysis::RunSummary feed(double (*amplitude)(int), int revolutions) {
  analysis::RunSummary s({"In.2"});
  model::Sample x;
  x.elements.resize(1);
  const int per_rev = 360;
  for (int i = 0; i <= revolutions * per_rev; ++i) {
    const double theta = 2 * M_PI * i / per_rev;
    x.time_s = i * 1e-4;
    x.cam_angle_rad = std::fmod(theta, 2 * M_PI);
    x.elements[0].normal_force_N = amplitude(i / per_rev) * (1 + std::cos(theta + 0.3));
    x.elements[0].valve_accel_mps2 = -2.0 * x.elements[0].normal_force_N;
    x.elements[0].film_thickness_m = i % 2 ? NAN : 1e-7 * (1 + std::sin(theta));
    x.drive_torque_Nm = 1.0;
    s.add(x);
  }
  return s;
}
}  // namespace

TEST(RunSummary, PeaksAndWhereTheyOccur) {
  const auto s = feed([](int) { return 100.0; }, 1);
  EXPECT_NEAR(s.peak_normal_force().value, 200.0, 1e-3);
  EXPECT_EQ(s.peak_normal_force().element, "In.2");
  EXPECT_NEAR(s.peak_abs_valve_accel().value, 400.0, 1e-2);
  EXPECT_NEAR(s.max_film_thickness().value, 2e-7, 1e-10);  // NaN samples skipped
}

TEST(RunSummary, SettlingNeedsTwoRevolutionsAndRepeatingPeaks) {
  EXPECT_EQ(feed([](int) { return 100.0; }, 1).settling().settled_from_revolution, -1);
  const auto steady = feed([](int) { return 100.0; }, 3).settling();
  EXPECT_EQ(steady.complete_revolutions, 3);
  EXPECT_EQ(steady.settled_from_revolution, 2);
  // A transient dying out: 100 (1 + 0.5^r); settles once the change is below 1 %.
  const auto decaying = feed([](int r) { return 100.0 * (1 + std::pow(0.5, r)); }, 9).settling();
  EXPECT_GT(decaying.settled_from_revolution, 2);
  const auto growing = feed([](int r) { return 100.0 * (1 + 0.1 * r); }, 4).settling();
  EXPECT_EQ(growing.settled_from_revolution, -1);
  EXPECT_GT(growing.last_change, 0.05);
}
