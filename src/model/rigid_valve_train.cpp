#include "valvetrain_hil/model/rigid_valve_train.h"

namespace valvetrain_hil::model {

RigidTrainState rigid_train(const ValveTrainParameters& p, const CamLift& lift, double omega) {
  RigidTrainState st;
  const double w2 = omega * omega;
  const double ratio = p.rocker.ratio;
  const double lash_at_tappet = p.lash_m / ratio;
  const double tappet_accel = lift.pseudo_accel_m_rad2 * w2;
  // Rocker inertia referred to the pushrod line: I / l_p^2.
  const double rocker_mass_at_pushrod = p.rocker.inertia_kg_m2 /
                                        (p.rocker.pushrod_arm_m * p.rocker.pushrod_arm_m);
  st.tappet_lift_m = lift.lift_m;
  const bool valve_open = lift.lift_m > lash_at_tappet;
  if (valve_open) {
    st.valve_lift_m = ratio * (lift.lift_m - lash_at_tappet);
    st.valve_velocity_m_s = ratio * lift.velocity_m_rad * omega;
    st.valve_accel_m_s2 = ratio * tappet_accel;
    st.spring_force_N = p.spring.preload_N + p.spring.rate_N_m * st.valve_lift_m +
                        (p.spring.active_mass_kg() / 3.0 + p.spring.retainer_dead_mass_kg()) *
                            st.valve_accel_m_s2;
    const double valve_mass = p.valve.upper_mass_kg + p.valve.lower_mass_kg;
    const double rocker_on_valve = st.spring_force_N + valve_mass * st.valve_accel_m_s2;
    // Moments about the pivot: F_p l_p = F_v (ratio l_p) + I (a_v / (ratio l_p)).
    st.pushrod_force_N = ratio * rocker_on_valve + rocker_mass_at_pushrod * tappet_accel;
  } else {
    // Lash open: the valve rests on its seat; tappet, pushrod and rocker move together.
    st.spring_force_N = p.spring.preload_N;
    st.seat_force_N = p.spring.preload_N;
    st.pushrod_force_N = rocker_mass_at_pushrod * tappet_accel;
  }
  st.required_normal_force_N =
      st.pushrod_force_N + (p.tappet.mass_kg + p.pushrod.mass_kg) * tappet_accel;
  return st;
}

}  // namespace valvetrain_hil::model
