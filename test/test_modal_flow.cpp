// ModalFlow against an independent implementation: Eigen's matrix exponential of the 2x2
// system matrix, for undamped, underdamped, critically damped and overdamped modes.
#include "valvetrain_hil/model/modal_flow.h"

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

using valvetrain_hil::model::ModalFlow;

namespace {
void expect_matches_matrix_exponential(double omega2, double c, double h) {
  Eigen::Matrix2d a;
  a << 0.0, 1.0, -omega2, -c;
  const Eigen::Matrix2d e = (a * h).exp();
  const ModalFlow f = ModalFlow::of(omega2, c, h);
  const double scale = e.cwiseAbs().maxCoeff();
  EXPECT_NEAR(f.xx, e(0, 0), 1e-10 * scale) << "w^2 " << omega2 << " c " << c << " h " << h;
  EXPECT_NEAR(f.xv, e(0, 1), 1e-10 * scale * h) << "w^2 " << omega2 << " c " << c << " h " << h;
  EXPECT_NEAR(f.vx, e(1, 0), 1e-10 * scale / h) << "w^2 " << omega2 << " c " << c << " h " << h;
  EXPECT_NEAR(f.vv, e(1, 1), 1e-10 * scale) << "w^2 " << omega2 << " c " << c << " h " << h;
}
}  // namespace

TEST(ModalFlow, MatchesTheMatrixExponentialInEveryDampingRegime) {
  const double w = 2 * M_PI * 3900.0;
  for (const double h : {1e-6, 2.5e-5, 5e-5, 2e-4}) {
    expect_matches_matrix_exponential(w * w, 0.0, h);        // undamped
    expect_matches_matrix_exponential(w * w, 0.05 * w, h);   // lightly damped
    expect_matches_matrix_exponential(w * w, 2.0 * w, h);    // critical
    expect_matches_matrix_exponential(w * w, 2.0 * w * (1 + 1e-7), h);  // just overdamped
    expect_matches_matrix_exponential(w * w, 6.0 * w, h);    // overdamped
    expect_matches_matrix_exponential(0.0, 100.0, h);        // a free coordinate, damped
  }
}

TEST(ModalFlow, KeepsTheFrequencyAndDecayOfAMode) {
  // Stepping many times reproduces the analytic free response x = e^(-a t) cos(w_d t) for any
  // step: the flow is exact, not an approximation that needs the period resolved.
  const double w = 2 * M_PI * 735.0, zeta = 0.02, c = 2 * zeta * w, wd = w * std::sqrt(1 - zeta * zeta);
  const double h = 1.0 / 20000.0;
  const ModalFlow f = ModalFlow::of(w * w, c, h);
  double x = 1.0, v = -zeta * w;  // so that x = e^(-zeta w t) cos(w_d t)
  for (int k = 1; k <= 400; ++k) {
    f.apply(x, v);
    const double t = k * h;
    EXPECT_NEAR(x, std::exp(-zeta * w * t) * std::cos(wd * t), 1e-11) << "step " << k;
  }
}

TEST(ModalFlow, KicksOfAConstantForceSettleAtTheExactStaticDisplacement) {
  // Kick - flow - kick with the filtered kick: the fixed point is F / w^2 at any step below
  // half the period, damped or not (plain kicks would settle (w h / 2) / tan(w h / 2) short).
  const double w = 2 * M_PI * 3900.0, force = 2.5;
  for (const double zeta : {0.0, 0.02, 0.3})
    for (const double h : {1e-5, 5e-5, 1.1e-4}) {
      const ModalFlow f = ModalFlow::of(w * w, 2 * zeta * w, h);
      double x = 0.0, v = 0.0;
      for (int k = 0; k < 200000; ++k) {
        v += 0.5 * h * f.kick * force;
        f.apply(x, v);
        v += 0.5 * h * f.kick * force;
      }
      if (zeta == 0.0) {
        // Undamped, it oscillates about the fixed point: check the fixed point itself.
        EXPECT_NEAR(f.kick, std::tan(0.5 * w * h) / (0.5 * w * h), 1e-12) << "h " << h;
        continue;
      }
      EXPECT_NEAR(x, force / (w * w), 1e-9 * force / (w * w)) << "zeta " << zeta << " h " << h;
    }
}

TEST(ModalFlow, VerletWithTheMatchedMassRingsAtTheModesOwnFrequency) {
  // An independent loop of velocity Verlet (kick, drift, kick) on x'' = (F - w^2 x) / mu: the
  // free ringing's period, timed from its upward zero crossings over 2000 periods, against
  // 2 pi / w; plain Verlet (mu = 1) against its known (2 / h) asin(w h / 2). Then a constant
  // force settles at the static F / w^2 (with some damping to let it settle).
  const double w = 2 * M_PI * 3900.0;
  for (const double h : {2.5e-5, 5e-5, 7e-5}) {
    auto measured_frequency = [&](double mu) {
      double x = 1.0, v = 0.0, t = 0.0, first = -1.0, last = -1.0;
      int crossings = 0;
      const int n = static_cast<int>(2000 * 2 * M_PI / w / h);
      for (int k = 0; k < n; ++k) {
        const double x0 = x;
        v += 0.5 * h * (-w * w * x) / mu;
        x += h * v;
        v += 0.5 * h * (-w * w * x) / mu;
        t += h;
        if (x0 < 0.0 && x >= 0.0) {  // upward crossing, placed by linear interpolation
          const double tc = t - h * x / (x - x0);
          if (first < 0.0) first = tc;
          last = tc;
          ++crossings;
        }
      }
      return 2 * M_PI * (crossings - 1) / (last - first);
    };
    EXPECT_NEAR(measured_frequency(ModalFlow::matched_verlet_mass(w, h)) / w, 1.0, 2e-4) << "h " << h;
    EXPECT_NEAR(measured_frequency(1.0), 2.0 / h * std::asin(0.5 * w * h), 2e-4 * w) << "h " << h;
    EXPECT_GT(measured_frequency(1.0) / w - 1.0, 0.015) << "h " << h;  // what the mass is for

    const double mu = ModalFlow::matched_verlet_mass(w, h), c = 0.2 * w, force = 3.0;
    const ModalFlow damping = ModalFlow::of(0.0, c / mu, h);
    double x = 0.0, v = 0.0;
    for (int k = 0; k < 20000; ++k) {
      v += 0.5 * h * (force - w * w * x) / mu;
      damping.apply(x, v);
      v += 0.5 * h * (force - w * w * x) / mu;
    }
    EXPECT_NEAR(x * w * w / force, 1.0, 1e-9) << "h " << h;
  }
  EXPECT_NEAR(ModalFlow::matched_verlet_mass(w, 1e-9), 1.0, 1e-10);  // the series where sin loses digits
}
