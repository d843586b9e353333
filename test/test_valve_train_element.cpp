// Valve-train element: spring surge against the wave equation, the rocker geometry against a
// one-degree-of-freedom energy model derived here, the overall mode picked by its shape.
#include "valvetrain_hil/model/valve_train_element.h"

#include "valvetrain_hil/config/engine_loader.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil;
using namespace valvetrain_hil::model;

namespace {
ValveTrainParameters shipped() {
  return config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml")
      .engine.valve_trains.at(0);
}
}  // namespace

TEST(ValveTrainElement, SpringSurgeMatchesTheWaveEquation) {
  // Fixed-fixed wave equation over the active coils: f_n = (n / 2) sqrt(k / m_active).
  // Tolerance 2 % for n = 1..3.
  auto p = shipped();
  const ValveTrainElement e(p);
  const auto f = e.spring_surge_hz();
  const double f1 = 0.5 * std::sqrt(p.spring.rate_N_m / (p.spring.mass_kg * 5.0 / 7.0));
  ASSERT_GE(f.size(), 3u);
  for (int n = 1; n <= 3; ++n) EXPECT_NEAR(f[n - 1] / (n * f1), 1.0, 0.02) << n;
  EXPECT_NEAR(f1, 421.3, 0.1);  // 35 N/mm, 5 of 7 coils of 69 g active
}

TEST(ValveTrainElement, RockerGeometryAgainstOneDofModel) {
  // Everything rigid but the pedestal, a nearly massless soft spring: with the tappet held by
  // the cam, pushrod end lp theta + y = 0, the valve moves by lv theta - y = -(r + 1) y.
  // T = 1/2 (I / lp^2 + m_r + m_v (r + 1)^2) y'^2,  V = 1/2 (k_ped + k_s (r + 1)^2) y^2.
  auto p = shipped();
  for (double* k : {&p.contacts.cam_tappet_stiffness_N_m, &p.contacts.tappet_pushrod_stiffness_N_m,
                    &p.contacts.pushrod_rocker_stiffness_N_m, &p.contacts.rocker_valve_stiffness_N_m,
                    &p.pushrod.stiffness_N_m, &p.valve.stem_stiffness_N_m})
    *k = 1e14;
  p.spring.mass_kg = 1e-9;
  const ValveTrainElement e(p);
  const auto modes = element_modes(e);
  const double r = p.rocker.ratio, lp = p.rocker.pushrod_arm_m;
  const double m_eq = p.rocker.inertia_kg_m2 / (lp * lp) + p.rocker.mass_kg +
                      (p.valve.upper_mass_kg + p.valve.lower_mass_kg) * (r + 1) * (r + 1);
  const double k_eq = p.rocker.pedestal_stiffness_N_m + p.spring.rate_N_m * (r + 1) * (r + 1);
  const double expected = std::sqrt(k_eq / m_eq) / (2 * M_PI);
  EXPECT_NEAR(modes.frequencies_hz.front() / expected, 1.0, 0.005);
}

TEST(ValveTrainElement, StiffnessIsSymmetricAndConsistentWithCompressions) {
  const ValveTrainElement e(shipped());
  const auto closed = e.valve_open_set();
  const Eigen::MatrixXd k = e.stiffness(closed);
  EXPECT_LT((k - k.transpose()).norm(), 1e-6 * k.norm());
  // Elastic energy 1/2 q K q equals 1/2 sum k delta^2 over the closed connections (gap 0).
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(e.dof_count(), 1e-5, 3e-5);
  double energy = 0;
  for (std::size_t i = 0; i < e.connections().size(); ++i) {
    if (!closed[i]) continue;
    const double d = e.compression(static_cast<int>(i), q, 0.0) + e.connections()[i].gap;
    energy += 0.5 * e.connections()[i].stiffness * d * d;
  }
  EXPECT_NEAR(0.5 * q.dot(k * q), energy, 1e-9 * energy);
}

TEST(ValveTrainElement, OverallModeIsPickedByShapeNotByNumber) {
  const auto p = shipped();
  const ValveTrainElement e(p);
  const auto modes = element_modes(e);
  ASSERT_GE(modes.overall_mode_index, 0);
  // The spring's surge modes (421, 843, 1264 Hz) are not the overall mode even when close.
  for (const double s : modes.spring_surge_hz) {
    if (s < 2000) {
      EXPECT_GT(std::abs(modes.overall_mode_hz - s), 1.0);
    }
  }
  // The default configuration is calibrated to the seed's measured 735 Hz (within 3 %).
  EXPECT_NEAR(modes.overall_mode_hz / 735.0, 1.0, 0.03) << modes.overall_mode_hz;
}
