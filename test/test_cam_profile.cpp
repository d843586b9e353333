// Cam profile: lift, s' and s'' of the smoothed table against analytic cams tabulated at the
// shipped resolution (0.5 deg, lift written to 10 nm) with the shipped smoothing weight.
#include "valvetrain_hil/model/cam_profile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace valvetrain_hil::model;

namespace {
constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kShippedLambda = 6.25e-10;  // (1/200)^4, config/engine_4cyl_diesel.yaml
constexpr double kShippedStep = M_PI / 360.0;  // 0.5 deg
constexpr double kShippedQuantum = 1e-8;       // 10 nm

struct Analytic {
  std::function<double(double)> s, s1, s2;
};

// A multi-harmonic cam: lift = sum a_k (1 + cos k x) / 2 style terms, smooth and periodic.
Analytic harmonic_cam() {
  static const double a[] = {3.0e-3, 2.0e-3, 0.8e-3, 0.25e-3};
  Analytic c;
  c.s = [](double x) { double v = 0; for (int k = 1; k <= 4; ++k) v += a[k - 1] * (1 + std::cos(k * x)) / 2; return v; };
  c.s1 = [](double x) { double v = 0; for (int k = 1; k <= 4; ++k) v -= a[k - 1] * k * std::sin(k * x) / 2; return v; };
  c.s2 = [](double x) { double v = 0; for (int k = 1; k <= 4; ++k) v -= a[k - 1] * k * k * std::cos(k * x) / 2; return v; };
  return c;
}

// A polynomial dwell-rise-return-dwell cam: s = H (1 - u^2)^4 for |u| < 1, u = x / beta;
// C3 at the ends of the event (jerk continuous), zero on the base circle.
Analytic polynomial_cam(double h, double beta) {
  Analytic c;
  c.s = [=](double x) { const double u = x / beta; return std::abs(u) < 1 ? h * std::pow(1 - u * u, 4) : 0.0; };
  c.s1 = [=](double x) { const double u = x / beta; return std::abs(u) < 1 ? h * 4 * std::pow(1 - u * u, 3) * (-2 * u) / beta : 0.0; };
  c.s2 = [=](double x) {
    const double u = x / beta;
    if (std::abs(u) >= 1) return 0.0;
    const double w = 1 - u * u;
    return h * (-8 * std::pow(w, 3) + 48 * u * u * w * w) / (beta * beta);
  };
  return c;
}

LiftTable tabulate(const Analytic& c, double lambda, double quantum) {
  LiftTable t;
  t.smoothing_lambda_rad4 = lambda;
  const int n = static_cast<int>(std::lround(kTwoPi / kShippedStep));
  for (int i = 0; i <= n; ++i) {
    const double x = -M_PI + kTwoPi * i / n;
    t.angle_rad.push_back(x);
    t.lift_m.push_back(std::round(c.s(x) / quantum) * quantum);
  }
  t.lift_m.back() = t.lift_m.front();
  return t;
}

struct Errors { double s = 0, s1 = 0, s2 = 0, s1_peak = 0, s2_peak = 0; };

Errors compare(const CamProfile& p, const Analytic& c) {
  Errors e;
  for (int k = 0; k < 20000; ++k) {
    const double x = -M_PI + kTwoPi * (k + 0.31) / 20000;
    const CamLift l = p.at(x);
    e.s = std::max(e.s, std::abs(l.lift_m - c.s(x)));
    e.s1 = std::max(e.s1, std::abs(l.velocity_m_rad - c.s1(x)));
    e.s2 = std::max(e.s2, std::abs(l.pseudo_accel_m_rad2 - c.s2(x)));
    e.s1_peak = std::max(e.s1_peak, std::abs(c.s1(x)));
    e.s2_peak = std::max(e.s2_peak, std::abs(c.s2(x)));
  }
  return e;
}
}  // namespace

// Tolerances (stated): lift within 50 nm, s' within 0.5 % and s'' within 2 % of their peaks,
// at the shipped resolution and smoothing. The 10 nm rounding alone would put about 2.6 %
// noise on a raw finite-difference s'' (4 x 5 nm / h^2 against a 0.08 m/rad^2 peak).
TEST(CamProfile, HarmonicCamAtShippedResolution) {
  const Analytic c = harmonic_cam();
  const CamProfile p(tabulate(c, kShippedLambda, kShippedQuantum));
  const Errors e = compare(p, c);
  EXPECT_LT(e.s, 50e-9);
  EXPECT_LT(e.s1, 0.005 * e.s1_peak);
  EXPECT_LT(e.s2, 0.02 * e.s2_peak);
}

TEST(CamProfile, PolynomialCamAtShippedResolution) {
  const Analytic c = polynomial_cam(6.0e-3, 1.1);
  const CamProfile p(tabulate(c, kShippedLambda, kShippedQuantum));
  const Errors e = compare(p, c);
  EXPECT_LT(e.s, 50e-9);
  EXPECT_LT(e.s1, 0.005 * e.s1_peak);
  EXPECT_LT(e.s2, 0.02 * e.s2_peak);
}

TEST(CamProfile, ContinuousAcrossZeroAndTwoPi) {
  // Put the lobe across the table's seam (-pi / pi) to load the periodic closure.
  Analytic c = harmonic_cam();
  auto shifted = [](std::function<double(double)> g) { return [g](double x) { return g(x + M_PI); }; };
  Analytic d{shifted(c.s), shifted(c.s1), shifted(c.s2)};
  const CamProfile p(tabulate(d, kShippedLambda, kShippedQuantum));
  for (const double seam : {-M_PI, M_PI, 3 * M_PI}) {
    const CamLift a = p.at(seam - 1e-9), b = p.at(seam + 1e-9);
    EXPECT_NEAR(a.lift_m, b.lift_m, 1e-12);
    EXPECT_NEAR(a.velocity_m_rad, b.velocity_m_rad, 1e-9);
    EXPECT_NEAR(a.pseudo_accel_m_rad2, b.pseudo_accel_m_rad2, 1e-6);
    EXPECT_NEAR(a.pseudo_accel_m_rad2, d.s2(seam), 0.02 * 0.0111);
  }
}

TEST(CamProfile, WithoutSmoothingTheRoundingNoiseShowsInTheSecondDerivative) {
  // The smoothing is what makes s'' usable: the same table interpolated is noticeably worse.
  const Analytic c = polynomial_cam(6.0e-3, 1.1);
  const Errors raw = compare(CamProfile(tabulate(c, 0.0, kShippedQuantum)), c);
  const Errors smooth = compare(CamProfile(tabulate(c, kShippedLambda, kShippedQuantum)), c);
  EXPECT_GT(raw.s2, 2.0 * smooth.s2);
}

TEST(CamProfile, MinimumRadiusOfCurvature) {
  // s = H (1 + cos x) / 2: s + s'' = H/2 + (H/2 - H/2) cos x = H/2 everywhere.
  Analytic c;
  const double h = 4e-3;
  c.s = [=](double x) { return h * (1 + std::cos(x)) / 2; };
  const CamProfile p(tabulate(c, kShippedLambda, 1e-12));
  EXPECT_NEAR(p.min_lift_plus_pseudo_accel().value, h / 2, 1e-7);
}

TEST(FlatTappetKinematics, StandardRelations) {
  const CamLift l{2e-3, 5e-3, -8e-3, 0.0};
  const double rb = 0.018, w = 100.0;
  const auto k = flat_tappet_kinematics(l, rb, w);
  EXPECT_DOUBLE_EQ(k.contact_offset_m, 5e-3);
  EXPECT_DOUBLE_EQ(k.radius_of_curvature_m, 0.018 + 2e-3 - 8e-3);
  // u_cam = w rho = w (rb + s + s''), u_tappet = w s'': u_m = mean, u_s = difference.
  const double u_cam = w * (rb + l.lift_m + l.pseudo_accel_m_rad2), u_tap = w * l.pseudo_accel_m_rad2;
  EXPECT_NEAR(k.entraining_velocity_m_s, 0.5 * (u_cam + u_tap), 1e-12);
  EXPECT_NEAR(k.sliding_velocity_m_s, u_cam - u_tap, 1e-12);
}

TEST(CamProfile, RejectsTablesThatAreNotOnePeriod) {
  LiftTable t;
  t.angle_rad = {0, 1, 2, 3, 4, 5};
  t.lift_m = {0, 1, 2, 3, 4};
  EXPECT_THROW(CamProfile{t}, std::invalid_argument);
}
