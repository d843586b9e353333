// Periodic smoothing spline against analytic periodic functions.
#include "valvetrain_hil/model/periodic_smoothing_spline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using valvetrain_hil::model::PeriodicSmoothingSpline;

namespace {
constexpr double kTwoPi = 2.0 * M_PI;

// f = sin 3x + 0.5 cos 7x and its derivatives.
double f(double x) { return std::sin(3 * x) + 0.5 * std::cos(7 * x); }
double f1(double x) { return 3 * std::cos(3 * x) - 3.5 * std::sin(7 * x); }
double f2(double x) { return -9 * std::sin(3 * x) - 24.5 * std::cos(7 * x); }

PeriodicSmoothingSpline sample(int n, double lambda, double (*g)(double), double x0 = 0.0) {
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = x0 + kTwoPi * i / n;
    y[i] = g(x[i]);
  }
  return PeriodicSmoothingSpline(x, y, kTwoPi, lambda);
}
}  // namespace

TEST(PeriodicSmoothingSpline, InterpolatesWithoutSmoothing) {
  const auto s = sample(720, 0.0, f);
  EXPECT_LT(s.residual_max(), 1e-12);
  double e0 = 0, e1 = 0, e2 = 0;
  for (int k = 0; k < 10007; ++k) {  // off-knot points
    const double x = kTwoPi * (k + 0.37) / 10007;
    const auto p = s.evaluate(x);
    e0 = std::max(e0, std::abs(p.value - f(x)));
    e1 = std::max(e1, std::abs(p.d1 - f1(x)));
    e2 = std::max(e2, std::abs(p.d2 - f2(x)));
  }
  // Interpolating cubic spline error bounds (Hall & Meyer 1976): |e| <= 5/384 h^4 M4,
  // |e'| <= 1/24 h^3 M4, |e''| <= 3/8 h^2 M4 with M4 = max |f''''| = 81 + 0.5 * 2401.
  const double h = 2 * M_PI / 720, m4 = 81 + 0.5 * 2401;
  EXPECT_LT(e0, 5.0 / 384.0 * std::pow(h, 4) * m4);
  EXPECT_LT(e1, 1.0 / 24.0 * std::pow(h, 3) * m4);
  EXPECT_LT(e2, 3.0 / 8.0 * std::pow(h, 2) * m4);
}

TEST(PeriodicSmoothingSpline, GainMatchesOneOverOnePlusLambdaNToTheFourth) {
  // Continuous-limit transfer function of the penalised fit: 1 / (1 + lambda n^4).
  const double nc = 60.0, lambda = std::pow(nc, -4.0);
  for (const int n : {5, 30, 60, 120}) {
    std::vector<double> x(1440), y(1440);
    for (int i = 0; i < 1440; ++i) {
      x[i] = kTwoPi * i / 1440;
      y[i] = std::cos(n * x[i]);
    }
    const PeriodicSmoothingSpline s(x, y, kTwoPi, lambda);
    const double gain = s.evaluate(0.0).value;  // amplitude of the cosine at x = 0
    const double expected = 1.0 / (1.0 + lambda * std::pow(n, 4));
    EXPECT_NEAR(gain, expected, 0.02) << "order " << n;
  }
}

TEST(PeriodicSmoothingSpline, ContinuousAcrossThePeriodBoundary) {
  const auto s = sample(360, 1e-8, f, -M_PI);
  const double eps = 1e-9;
  for (const double x : {-M_PI, M_PI}) {
    const auto a = s.evaluate(x - eps), b = s.evaluate(x + eps);
    EXPECT_NEAR(a.value, b.value, 1e-7);
    EXPECT_NEAR(a.d1, b.d1, 1e-6);
    EXPECT_NEAR(a.d2, b.d2, 1e-4);
  }
  // Periodicity: evaluate anywhere.
  EXPECT_NEAR(s.evaluate(0.3).value, s.evaluate(0.3 + 5 * kTwoPi).value, 1e-12);
  EXPECT_NEAR(s.evaluate(0.3).value, s.evaluate(0.3 - 3 * kTwoPi).value, 1e-12);
}

TEST(PeriodicSmoothingSpline, SmoothingRemovesNoiseFromTheSecondDerivative) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-4);
  const int n = 720;
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = kTwoPi * i / n;
    y[i] = f(x[i]) + noise(rng);
  }
  const PeriodicSmoothingSpline raw(x, y, kTwoPi, 0.0);
  const PeriodicSmoothingSpline smooth(x, y, kTwoPi, std::pow(40.0, -4.0));
  double err_raw = 0, err_smooth = 0;
  for (int k = 0; k < 5000; ++k) {
    const double t = kTwoPi * (k + 0.5) / 5000;
    err_raw += std::pow(raw.evaluate(t).d2 - f2(t), 2);
    err_smooth += std::pow(smooth.evaluate(t).d2 - f2(t), 2);
  }
  EXPECT_LT(err_smooth, 0.05 * err_raw);
  EXPECT_LT(std::sqrt(err_smooth / 5000), 0.01 * 33.5);  // 1 % of the curvature's peak
}

TEST(PeriodicSmoothingSpline, NonUniformKnots) {
  std::vector<double> x, y;
  for (int i = 0; i < 900; ++i) {
    const double u = kTwoPi * i / 900;
    x.push_back(u + 0.3 * std::sin(u) / 900);  // gently graded spacing
  }
  for (const double xi : x) y.push_back(f(xi));
  const PeriodicSmoothingSpline s(x, y, kTwoPi, 0.0);
  for (int k = 0; k < 100; ++k) {
    const double t = kTwoPi * (k + 0.21) / 100;
    EXPECT_NEAR(s.evaluate(t).value, f(t), 1e-8);
    EXPECT_NEAR(s.evaluate(t).d2, f2(t), 0.3);
  }
}

TEST(PeriodicSmoothingSpline, RejectsBadInput) {
  EXPECT_THROW(PeriodicSmoothingSpline({0, 1, 2}, {0, 1, 2}, kTwoPi, 0), std::invalid_argument);
  EXPECT_THROW(PeriodicSmoothingSpline({0, 1, 1, 2}, {0, 1, 2, 3}, kTwoPi, 0), std::invalid_argument);
  EXPECT_THROW(PeriodicSmoothingSpline({0, 1, 2, 7}, {0, 1, 2, 3}, kTwoPi, 0), std::invalid_argument);
  EXPECT_THROW(PeriodicSmoothingSpline({0, 1, 2, 3}, {0, 1, 2}, kTwoPi, 0), std::invalid_argument);
  EXPECT_THROW(PeriodicSmoothingSpline({0, 1, 2, 3}, {0, 1, 2, 3}, kTwoPi, -1), std::invalid_argument);
}
