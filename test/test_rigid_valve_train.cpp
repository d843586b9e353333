// Rigid-train forces against an energy (virtual work) derivation done here independently.
#include "valvetrain_hil/model/rigid_valve_train.h"

#include <gtest/gtest.h>

using namespace valvetrain_hil::model;

namespace {
ValveTrainParameters params() {
  ValveTrainParameters p;
  p.tappet.mass_kg = 0.122;
  p.pushrod.mass_kg = 0.052;
  p.rocker.inertia_kg_m2 = 3.9e-5;
  p.rocker.ratio = 1.7;
  p.rocker.pushrod_arm_m = 0.025;
  p.valve.upper_mass_kg = 0.025;
  p.valve.lower_mass_kg = 0.066;
  p.spring.rate_N_m = 35000;
  p.spring.mass_kg = 0.069;
  p.spring.active_coils = 5;
  p.spring.total_coils = 7;
  p.spring.preload_N = 350;
  p.lash_m = 0.35e-3;
  return p;
}
}  // namespace

TEST(RigidValveTrain, QuasiStaticForceIsSpringForceThroughTheRockerRatio) {
  const auto p = params();
  const CamLift lift{5e-3, 1e-3, -0.02, 0.0};
  const auto st = rigid_train(p, lift, 1e-4);  // almost standing still
  const double valve_lift = 1.7 * (5e-3 - 0.35e-3 / 1.7);
  EXPECT_NEAR(st.valve_lift_m, valve_lift, 1e-15);
  EXPECT_NEAR(st.required_normal_force_N, 1.7 * (350 + 35000 * valve_lift), 1e-6);
  EXPECT_DOUBLE_EQ(st.seat_force_N, 0.0);
}

TEST(RigidValveTrain, InertiaForceEqualsEquivalentMassAtTheTappet) {
  // Kinetic energy T = 1/2 m_eq v_t^2 with v_v = r v_t, w_rocker = v_t / l_p:
  // m_eq = m_t + m_p + I / l_p^2 + r^2 (m_valve + m_spring / 3). With no spring force the cam
  // force is m_eq a_t.
  auto p = params();
  p.spring.rate_N_m = 0.0;
  p.spring.preload_N = 0.0;
  const double omega = 120.0, s2 = 0.05;
  const CamLift lift{3e-3, 0.0, s2, 0.0};
  const auto st = rigid_train(p, lift, omega);
  const double r = 1.7;
  // Spring: a third of the active coils' mass (5/7 of 69 g) plus the dead coil at the retainer.
  const double spring_eq = 0.069 * 5.0 / 7.0 / 3.0 + 0.5 * 0.069 * 2.0 / 7.0;
  const double m_eq = 0.122 + 0.052 + 3.9e-5 / (0.025 * 0.025) + r * r * (0.091 + spring_eq);
  EXPECT_NEAR(st.required_normal_force_N, m_eq * s2 * omega * omega, 1e-9 * m_eq * s2 * omega * omega);
  EXPECT_NEAR(st.valve_accel_m_s2, r * s2 * omega * omega, 1e-9);
}

TEST(RigidValveTrain, ClosedValveRestsOnItsSeat) {
  const auto p = params();
  const CamLift lift{0.1e-3, 0.0, 0.0, 0.0};  // inside the lash
  const auto st = rigid_train(p, lift, 100.0);
  EXPECT_DOUBLE_EQ(st.valve_lift_m, 0.0);
  EXPECT_DOUBLE_EQ(st.seat_force_N, 350.0);
  EXPECT_DOUBLE_EQ(st.required_normal_force_N, 0.0);
}
