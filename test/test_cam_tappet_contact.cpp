// Cam-tappet EHL contact: every law evaluated here independently from its formula at a
// loaded state (normal force, steady film, squeeze rate, Hertz width, Greenwood-Tripp load,
// limited viscous shear, torque), friction reversing with the sliding, and the automatic
// derivatives equal to central differences of the values.
#include "valvetrain_hil/model/cam_tappet_contact.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil::model;

namespace {
CamTappetParameters params() {
  CamTappetParameters p;
  p.law = {3e8, 2000.0, 1e-8};
  p.base_circle_radius_m = 0.018;
  p.length_m = 0.016;
  p.reduced_modulus_Pa = 2.1e11 / 0.91;
  p.viscosity_Pa_s = 0.01;
  p.pressure_viscosity_1_Pa = 1.5e-8;
  p.limiting_shear_stress_Pa = 1e7;
  p.roughness_m = 0.2e-6;
  p.boundary_friction = 0.12;
  p.eta_beta_sigma = 0.04;
  p.sigma_over_beta = 0.001;
  return p;
}
const CamLift kLift{3e-3, 4e-3, 0.03, -0.1};
}  // namespace

TEST(CamTappetContact, EveryLawAgainstItsFormula) {
  const auto p = params();
  const double omega = 115.0, x_t = kLift.lift_m - 4e-6, xt_rate = 0.4, film = 0.3e-6;
  const auto r = cam_tappet_contact<double>(p, kLift, 0.0, 0.0, 0.0, 0.0, x_t, xt_rate, film, omega);
  // Normal force: k d + c d' beyond the smoothing width.
  const double d = 4e-6, d_rate = kLift.velocity_m_rad * omega - xt_rate;
  const double fn = 3e8 * d + 2000.0 * d_rate;
  EXPECT_NEAR(r.normal_force, fn, 1e-9 * fn);
  // Kinematics of the flat tappet.
  const double rho = 0.018 + 3e-3 + 0.03, u_m = 0.5 * omega * (0.018 + 3e-3 + 0.06), u_s = omega * 0.021;
  EXPECT_NEAR(r.entraining_velocity_m_s, u_m, 1e-12);
  // Steady film, dimensional Dowson-Higginson.
  const double e = p.reduced_modulus_Pa;
  const double h_dh = 2.65 * std::pow(0.01 * u_m, 0.70) * std::pow(1.5e-8, 0.54) * std::pow(e, -0.03) *
                      std::pow(rho, 0.43) * std::pow(fn / 0.016, -0.13);
  EXPECT_NEAR(r.film_dh_m, h_dh, 1e-9 * h_dh);
  // Film state above h_DH thins at the tracking rate or the squeeze rate, whichever is slower.
  const double v_sq = (fn / 0.016) * std::pow(film, 1.5) / (3 * std::sqrt(2.0) * M_PI * 0.01 * std::pow(rho, 1.5));
  EXPECT_NEAR(r.film_rate, std::max((h_dh - film) / p.track_time_s, -v_sq), 1e-9 * std::abs(r.film_rate));
  // Friction: Greenwood-Tripp on the Hertz area plus limited viscous shear.
  const double b = std::sqrt(8 * (fn / 0.016) * rho / (M_PI * e)), area = 2 * b * 0.016;
  const double lambda = film / 0.2e-6;
  const double wa = 16 * std::sqrt(2.0) / 15 * M_PI * 0.04 * 0.04 * std::sqrt(0.001) * e * area *
                    4.4086e-5 * std::pow(4 - lambda, 6.804);
  const double tau = 0.01 * std::exp(std::min(1.5e-8 * fn / area, 40.0)) * u_s / film;
  const double ff = 0.12 * std::min(wa, fn) * std::tanh(u_s / 1e-3) + 1e7 * std::tanh(tau / 1e7) * area;
  EXPECT_NEAR(r.friction_force, ff, 1e-9 * ff);
  EXPECT_NEAR(r.cam_torque, fn * 4e-3 + ff * 0.021, 1e-9 * std::abs(r.cam_torque));
  // Plausible magnitudes: a few percent of the normal force, a sub-micrometre film.
  EXPECT_GT(ff / fn, 0.005);
  EXPECT_LT(ff / fn, 0.15);
  EXPECT_GT(h_dh, 0.1e-6);
  EXPECT_LT(h_dh, 2e-6);
}

TEST(CamTappetContact, FrictionOpposesTheSlidingInBothDirections) {
  const auto p = params();
  const double x_t = kLift.lift_m - 4e-6;
  const auto fwd = cam_tappet_contact<double>(p, kLift, 0.0, 0.0, 0.0, 0.0, x_t, 0.0, 0.3e-6, 100.0, 0.0);
  const auto rev = cam_tappet_contact<double>(p, kLift, 0.0, 0.0, 0.0, 0.0, x_t, 0.0, 0.3e-6, -100.0, 0.0);
  const auto still = cam_tappet_contact<double>(p, kLift, 0.0, 0.0, 0.0, 0.0, x_t, 0.0, 0.3e-6, 0.0, 0.0);
  EXPECT_GT(fwd.friction_force, 0.0);
  EXPECT_NEAR(rev.friction_force, -fwd.friction_force, 1e-9 * fwd.friction_force);
  EXPECT_NEAR(still.friction_force, 0.0, 1e-12);
}

TEST(CamTappetContact, SeparatedContactCarriesNothing) {
  const auto p = params();
  const auto r = cam_tappet_contact<double>(p, kLift, 0.0, 0.0, 0.0, 0.0, kLift.lift_m + 1e-6, 0.0, 0.3e-6, 100.0);
  EXPECT_EQ(r.normal_force, 0.0);
  EXPECT_EQ(r.friction_force, 0.0);
  EXPECT_EQ(r.cam_torque, 0.0);
  EXPECT_EQ(r.film_rate, 0.0);  // the film state is held while apart
}

TEST(CamTappetContact, AutomaticDerivativesEqualCentralDifferences) {
  using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, 7, 1>>;
  const auto p = params();
  const double x0[7] = {0.0, 2.0, 1e-6, 0.01, kLift.lift_m - 3e-6, 0.3, 0.35e-6};
  auto eval = [&](const double* x) {
    return cam_tappet_contact<double>(p, kLift, x[0], x[1], x[2], x[3], x[4], x[5], x[6], 110.0);
  };
  Ad v[7];
  for (int k = 0; k < 7; ++k) v[k] = Ad(x0[k], 7, k);
  const auto a = cam_tappet_contact<Ad>(p, kLift, v[0], v[1], v[2], v[3], v[4], v[5], v[6], 110.0);
  const double steps[7] = {1e-6, 1e-3, 1e-10, 1e-5, 1e-10, 1e-5, 1e-11};
  for (int k = 0; k < 7; ++k) {
    double xp[7], xm[7];
    std::copy(x0, x0 + 7, xp);
    std::copy(x0, x0 + 7, xm);
    xp[k] += steps[k];
    xm[k] -= steps[k];
    const auto rp = eval(xp), rm = eval(xm);
    const auto check = [&](double ad, double fd, const char* what) {
      EXPECT_NEAR(ad, fd, 1e-4 * std::abs(fd) + 1e-6 * std::abs(ad) + 1e-9) << what << " / variable " << k;
    };
    check(a.normal_force.derivatives()[k], (rp.normal_force - rm.normal_force) / (2 * steps[k]), "normal force");
    check(a.friction_force.derivatives()[k], (rp.friction_force - rm.friction_force) / (2 * steps[k]), "friction");
    check(a.cam_torque.derivatives()[k], (rp.cam_torque - rm.cam_torque) / (2 * steps[k]), "torque");
    check(a.film_rate.derivatives()[k], (rp.film_rate - rm.film_rate) / (2 * steps[k]), "film rate");
  }
}
