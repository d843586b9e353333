// Tappet lift of one cam lobe as a smooth periodic function of cam angle.
//
// The lift table is smoothed by a periodic cubic smoothing spline (periodic_smoothing_spline.h)
// so that its second derivative, the seed paper's "pseudo acceleration" d2s/dtheta2 that
// sets the inertia forces, is not differentiation noise. The spline's smoothing weight
// lambda [rad^4] sets a half-power point at harmonic order lambda^-1/4.
#pragma once

#include "valvetrain_hil/model/engine_parameters.h"
#include "valvetrain_hil/model/periodic_smoothing_spline.h"

namespace valvetrain_hil::model {

/// Lift and its derivatives with respect to cam angle at one angle.
struct CamLift {
  double lift_m = 0.0;          ///< s
  double velocity_m_rad = 0.0;  ///< s' = ds/dtheta
  double pseudo_accel_m_rad2 = 0.0;  ///< s'' = d2s/dtheta2
  double jerk_m_rad3 = 0.0;          ///< s'''
};

class CamProfile {
 public:
  /// @throws std::invalid_argument if the table is not one strictly increasing, closed period.
  explicit CamProfile(const LiftTable& table);

  /// @param angle_from_lobe_centre_rad any angle; wrapped into the period.
  CamLift at(double angle_from_lobe_centre_rad) const;
  /// The same with the caller's interval hint (PeriodicSmoothingSpline::evaluate).
  CamLift at(double angle_from_lobe_centre_rad, std::size_t& hint) const;

  /// Smallest angle step of the table [rad]: the finest detail the profile carries.
  double table_step_rad() const { return spline_.min_step(); }

  /// RMS and max distance between the table and the smoothed curve at the table points [m].
  double smoothing_residual_rms_m() const { return spline_.residual_rms(); }
  double smoothing_residual_max_m() const { return spline_.residual_max(); }

  /// Minimum of s + s'' over a fine grid (n_grid points) and where it occurs: with the base
  /// circle radius r_b added this is the flat-tappet radius of curvature's minimum.
  struct Extremum {
    double value = 0.0;
    double angle_rad = 0.0;
  };
  Extremum min_lift_plus_pseudo_accel(int n_grid = 7200) const;

 private:
  PeriodicSmoothingSpline spline_;
};

/// Contact kinematics of a flat-faced tappet on a cam turning at omega (rad/s).
/// Standard results (e.g. Rothbart, Cam Design Handbook, ch. 5; Dowson & Higginson):
/// contact offset e = s', radius of curvature rho = r_b + s + s'', entraining speed
/// u_m = omega (r_b + s + 2 s'') / 2, sliding speed u_s = omega (r_b + s).
/// Written for any scalar type T (double, or an automatic-differentiation type).
template <typename T>
struct FlatTappetKinematicsT {
  T contact_offset_m{};
  T radius_of_curvature_m{};
  T entraining_velocity_m_s{};
  T sliding_velocity_m_s{};
};
using FlatTappetKinematics = FlatTappetKinematicsT<double>;

template <typename T>
FlatTappetKinematicsT<T> flat_tappet_kinematics(const T& s, const T& s1, const T& s2,
                                                double base_circle_radius_m, const T& omega) {
  const double rb = base_circle_radius_m;
  return {s1, rb + s + s2, 0.5 * omega * (rb + s + 2.0 * s2), omega * (rb + s)};
}

inline FlatTappetKinematics flat_tappet_kinematics(const CamLift& l, double base_circle_radius_m,
                                                   double omega_rad_s) {
  return flat_tappet_kinematics<double>(l.lift_m, l.velocity_m_rad, l.pseudo_accel_m_rad2,
                                        base_circle_radius_m, omega_rad_s);
}

}  // namespace valvetrain_hil::model
