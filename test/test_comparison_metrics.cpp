// The comparison metrics against their analytic values: identical curves score perfectly; a
// gain g gives Sprague-Geers M = g - 1, P = 0; a pure tone moved by phi gives P = phi / pi and
// a shift of phi; the shift is found between grid points.
#include "valvetrain_hil/analysis/comparison_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil::analysis;

namespace {
std::vector<double> curve(int n, double shift_rad = 0.0, double gain = 1.0) {
  std::vector<double> c(n);
  for (int i = 0; i < n; ++i) {
    const double th = 2 * M_PI * i / n - shift_rad;
    c[i] = gain * (std::exp(-20 * std::pow(std::remainder(th - 2.0, 2 * M_PI), 2)) + 0.3 * std::sin(63 * th));
  }
  return c;
}
}  // namespace

TEST(ComparisonMetrics, IdenticalCurvesScorePerfectly) {
  const auto m = curve(1024);
  const CurveMetrics r = compare_curves(m, m);
  EXPECT_NEAR(r.pearson_r, 1.0, 1e-12);
  EXPECT_NEAR(r.nrmse, 0.0, 1e-12);
  EXPECT_NEAR(r.peak_to_peak_ratio, 1.0, 1e-12);
  EXPECT_NEAR(r.sg_magnitude, 0.0, 1e-12);
  EXPECT_NEAR(r.sg_phase, 0.0, 1e-6);
  EXPECT_NEAR(r.shift_rad, 0.0, 1e-9);
}

TEST(ComparisonMetrics, AGainIsMagnitudeOnly) {
  const auto m = curve(1024);
  const CurveMetrics r = compare_curves(m, curve(1024, 0.0, 1.25));
  EXPECT_NEAR(r.sg_magnitude, 0.25, 1e-12);
  EXPECT_NEAR(r.sg_phase, 0.0, 1e-6);
  EXPECT_NEAR(r.sg_comprehensive, 0.25, 1e-6);
  EXPECT_NEAR(r.peak_to_peak_ratio, 1.25, 1e-12);
  EXPECT_NEAR(r.pearson_r, 1.0, 1e-12);
  EXPECT_NEAR(r.nrmse, 0.25, 1e-12);
}

TEST(ComparisonMetrics, APhaseShiftOfAToneIsPhaseOnlyAndFound) {
  const int n = 720;
  std::vector<double> m(n), c(n);
  const double phi = 0.4;
  for (int i = 0; i < n; ++i) {
    m[i] = std::sin(3 * 2 * M_PI * i / n);
    c[i] = std::sin(3 * 2 * M_PI * i / n - phi);
  }
  const CurveMetrics r = compare_curves(m, c);
  EXPECT_NEAR(r.sg_magnitude, 0.0, 1e-12);
  EXPECT_NEAR(r.sg_phase, phi / M_PI, 1e-9);
  EXPECT_NEAR(r.pearson_r, std::cos(phi), 1e-9);
  // c lags m by phi / 3 of cam angle (order 3); ambiguous by 2 pi / 3: the one nearest zero.
  EXPECT_NEAR(r.shift_rad, phi / 3, 2e-3);
}

TEST(ComparisonMetrics, TheShiftOfAnEventIsFoundBetweenGridPoints) {
  const double shift = 7.3 * M_PI / 180;  // between points of the 512-point grid (0.70 deg apart)
  const CurveMetrics r = compare_curves(curve(512), curve(512, shift));
  EXPECT_NEAR(r.shift_rad, shift, 0.1 * 2 * M_PI / 512);
  EXPECT_GT(r.pearson_r_shifted, 0.95);  // at the nearest whole point (the order-63 part is 0.23 rad off)
  EXPECT_LT(r.pearson_r, r.pearson_r_shifted);
}

TEST(ComparisonMetrics, BadInputIsRefused) {
  EXPECT_THROW(compare_curves(curve(64), curve(65)), std::invalid_argument);
  EXPECT_THROW(compare_curves(std::vector<double>(64, 0.0), curve(64)), std::invalid_argument);
}
