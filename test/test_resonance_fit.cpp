// The resonance fit against a cycle whose ringing is known: a damped order-63.7 mode
// (zeta 0.04) set off at 90 deg, with the cam's 3rd and 7th orders, a seating spike and noise
// on top: the order within 0.2 %, the damping ratio within 10 %.
#include "valvetrain_hil/analysis/resonance_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace valvetrain_hil::analysis;

TEST(ResonanceFit, FindsTheRingingModeBetweenTheCamOrders) {
  const int N = 2048;
  const double nu = 63.7, zeta = 0.04;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 20.0);
  std::vector<double> cycle(N);
  for (int k = 0; k < N; ++k) {
    const double th = 2 * M_PI * k / N, x = th - M_PI / 2;
    double v = 50 * std::cos(3 * th) + 30 * std::sin(7 * th + 1.0) + noise(rng);
    if (x > 0) v += 2000 * std::exp(-zeta * nu * x) * std::sin(nu * std::sqrt(1 - zeta * zeta) * x);
    v += 8000 * std::exp(-std::pow((th - 190 * M_PI / 180) / 0.01, 2));  // seating spike
    cycle[k] = v;
  }
  const ResonanceFit f = fit_resonance(cycle);
  ASSERT_TRUE(f.found);
  EXPECT_NEAR(f.order, nu * std::sqrt(1 - zeta * zeta), 0.002 * nu);
  EXPECT_NEAR(f.damping_ratio, zeta, 0.1 * zeta);
  EXPECT_GT(f.r_squared, 0.95);
  EXPECT_NEAR(f.start_rad, M_PI / 2, 0.5);  // the window starts near the event
}

TEST(ResonanceFit, NothingRingingIsNotFound) {
  std::vector<double> cycle(1024);
  for (int k = 0; k < 1024; ++k) cycle[k] = std::cos(3 * 2 * M_PI * k / 1024);
  EXPECT_FALSE(fit_resonance(cycle).found);
}
