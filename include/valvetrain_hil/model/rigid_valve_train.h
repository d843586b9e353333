// Kinematic ("rigid train") analysis of one valve-train element at constant cam speed.
//
// Every link is rigid and every contact stays closed while the lash is taken up, so the
// motion follows from the cam profile alone and the forces from d'Alembert's principle
// (Rothbart, Cam Design Handbook, ch. 9). This is the classical first estimate of a valve
// train, and the quasi-static limit the dynamic model must reproduce at low speed; it has
// no vibration, no surge and no separation dynamics. The spring's inertia is lumped as a
// third of its active coils' mass at the retainer (uniform spring, linear deflection shape), plus
// the inactive coils under the retainer.
#pragma once

#include "valvetrain_hil/model/cam_profile.h"
#include "valvetrain_hil/model/engine_parameters.h"

namespace valvetrain_hil::model {

struct RigidTrainState {
  double tappet_lift_m = 0.0;    ///< = cam lift (the tappet follows the cam)
  double valve_lift_m = 0.0;     ///< ratio x (tappet lift - lash at the tappet), >= 0
  double valve_velocity_m_s = 0.0;
  double valve_accel_m_s2 = 0.0;
  double spring_force_N = 0.0;   ///< on the retainer, incl. one third of the spring's inertia
  double seat_force_N = 0.0;     ///< valve on its seat: the spring preload
  double pushrod_force_N = 0.0;  ///< compressive positive
  /// Force the cam must exert to keep the train on the profile; negative means the
  /// train would leave the cam (what a rigid analysis calls separation).
  double required_normal_force_N = 0.0;
};

/// @param lift cam lift and derivatives at the current angle (per rad)
/// @param omega cam speed [rad/s], taken constant
RigidTrainState rigid_train(const ValveTrainParameters& p, const CamLift& lift, double omega);

}  // namespace valvetrain_hil::model
