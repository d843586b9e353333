// The elasto-hydrodynamic cam-tappet contact of a flat-faced tappet: normal force, EHL film
// with squeeze, friction, cam torque. Written once as a template over the scalar type so that
// the same code gives values (double) and exact first derivatives (Eigen's AutoDiffScalar)
// for the Jacobian.
//
// Laws (SI):
//  - normal force: contact_law.h on the compression d = s(theta) + w_n - x_t (cam lift at the
//    local cam angle, shaft deflection along the tappet axis, tappet displacement);
//  - kinematics: flat_tappet_kinematics (cam_profile.h) at the local speed omega + phi';
//  - film: steady Dowson-Higginson minimum film h_DH (ehl_line_contact.h) with a film state h
//    that follows h_DH with time constant tau_track but may thin no faster than the rigid
//    cylinder-on-plane squeeze film allows: dh/dt = max((h_DH - h) / tau_track, -V_sq),
//    V_sq = w' h^1.5 / (3 sqrt(2) pi eta0 R^1.5) (Reynolds equation for pure squeeze,
//    isoviscous: w' = 3 sqrt(2) pi eta0 R^1.5 V / h^1.5). Where u_m reverses near the nose,
//    h_DH drops to zero and the squeeze term keeps the film; while the tappet is off the cam
//    the film state is held;
//  - boundary friction: Greenwood & Tripp asperity load
//    W_a = (16 sqrt(2) / 15) pi (eta beta sigma)^2 sqrt(sigma / beta) E' A F_5/2(h / sigma),
//    F_5/2(l) = 4.4086e-5 (4 - l)^6.804 for l < 4 (Teodorescu et al. 2003), A = 2 b L with the
//    Hertzian half-width b = sqrt(8 w' R / (pi E')); F_b = mu_b min(W_a, F_n);
//  - viscous friction: tau = eta u_s / h with the Barus viscosity eta0 exp(alpha p_m) at the
//    mean Hertzian pressure p_m = F_n / A, limited smoothly by the limiting shear stress:
//    tau_L tanh(tau / tau_L); F_v = tau A;
//  - friction force on the cam F_f = F_b sign(u_s) + F_v (opposing its sliding
//    u_s = omega (r_b + s); sign smoothed over 1 mm/s; the Barus exponent capped at 40);
//  - cam torque T = F_n e + F_f (r_b + s), e = s'.
#pragma once

#include "valvetrain_hil/model/cam_profile.h"
#include "valvetrain_hil/model/contact_law.h"
#include "valvetrain_hil/model/ehl_line_contact.h"

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <cmath>

namespace valvetrain_hil::model {

struct CamTappetParameters {
  ContactLaw law;
  double base_circle_radius_m = 0.0;
  double length_m = 0.0;  ///< line-contact length (lobe width)
  double reduced_modulus_Pa = 0.0;
  double viscosity_Pa_s = 0.0;  ///< eta0 at the oil temperature
  double pressure_viscosity_1_Pa = 0.0;
  /// dowson_higginson_material_term of alpha and E' (cam_tappet_parameters() sets it); 0: from
  /// them at each evaluation.
  double film_material_term = 0.0;
  double limiting_shear_stress_Pa = 0.0;
  double roughness_m = 0.0;
  double boundary_friction = 0.0;
  double eta_beta_sigma = 0.0;
  double sigma_over_beta = 0.0;
  double track_time_s = 1e-5;  ///< tau_track of the film state
  double max_film_m = 20e-6;   ///< cap of h_DH as the load vanishes
};

inline double value_of(double x) { return x; }
template <typename D>
double value_of(const Eigen::AutoDiffScalar<D>& x) { return x.value(); }

template <typename T>
struct CamTappetResult {
  T normal_force, friction_force, cam_torque, film_rate;
  double film_dh_m;  ///< steady film (for output)
  /// K of the squeeze-film thinning rate V_sq = K h^1.5 [1/(m^0.5 s)] (0 when separated): a
  /// fixed-step scheme integrates h' = -K h^1.5 exactly with it.
  double squeeze_coefficient = 0.0;
  double entraining_velocity_m_s, contact_offset_m, lift_m;
};

/// The lubricated part of the contact for a given normal force fn (kinematics, film rate,
/// friction, cam torque): shared by the reference model (fn from its contact law) and the
/// real-time model (fn from its reduced contact balance). Fills every field of r but
/// normal_force.
template <typename T>
void cam_tappet_lubrication(const CamTappetParameters& p, const T& s, const T& s1, const T& s2,
                            const T& w, const T& fn, const T& film, CamTappetResult<T>& r) {
  using std::exp;
  using std::log;
  using std::sqrt;
  using std::tanh;
  const double rb = p.base_circle_radius_m;
  const FlatTappetKinematicsT<T> kin = flat_tappet_kinematics<T>(s, s1, s2, rb, w);
  const T& rho = kin.radius_of_curvature_m;
  const T& u_m = kin.entraining_velocity_m_s;
  const T& u_s = kin.sliding_velocity_m_s;
  r.entraining_velocity_m_s = value_of(u_m);
  r.contact_offset_m = value_of(s1);
  r.lift_m = value_of(s);

  const T h = film > T(1e-9) ? film : T(1e-9);
  if (!(value_of(fn) > 0.0) || !(value_of(rho) > 0.0)) {
    // Separated: no friction; the film state is held until the surfaces meet again (the
    // entrainment film then takes over within tau_track if it is thicker).
    r.friction_force = T(0.0) * fn;
    r.cam_torque = fn * s1;
    r.film_rate = T(0.0) * film;
    r.film_dh_m = p.max_film_m;
    r.squeeze_coefficient = 0.0;
    return;
  }
  const double e_red = p.reduced_modulus_Pa, eta0 = p.viscosity_Pa_s;
  const T w_line = fn / p.length_m;
  // Steady film (Dowson-Higginson), capped as the load vanishes.
  const double material = p.film_material_term > 0.0
                              ? p.film_material_term
                              : dowson_higginson_material_term(p.pressure_viscosity_1_Pa, e_red);
  const T h_dh_raw = dowson_higginson_min_film_with<T>(fn, u_m, rho, p.length_m, e_red, eta0, material);
  const T h_dh = h_dh_raw < p.max_film_m ? h_dh_raw : T(p.max_film_m);
  r.film_dh_m = value_of(h_dh);
  const T squeeze = w_line / (3.0 * std::sqrt(2.0) * M_PI * eta0 * rho * sqrt(rho));
  r.squeeze_coefficient = value_of(squeeze);
  const T v_sq = squeeze * h * sqrt(h);
  const T track = (h_dh - film) / p.track_time_s;
  r.film_rate = track > -v_sq ? track : T(-v_sq);

  // Friction: Greenwood-Tripp asperity load plus limited viscous shear over the Hertz area.
  const T b = sqrt(8.0 * w_line * rho / (M_PI * e_red));
  const T area = 2.0 * b * p.length_m;
  const T lambda = h / p.roughness_m;
  T w_a = T(0.0) * fn;
  if (value_of(lambda) < 4.0) {
    const T f52 = 4.4086e-5 * exp(6.804 * log(4.0 - lambda));  // (4 - lambda)^6.804
    w_a = (16.0 * std::sqrt(2.0) / 15.0) * M_PI * p.eta_beta_sigma * p.eta_beta_sigma *
          std::sqrt(p.sigma_over_beta) * e_red * area * f52;
    if (value_of(w_a) > value_of(fn)) w_a = fn;
  }
  // Barus exponent capped at 40 (a factor 2e17): beyond that the shear is at its limit anyway,
  // and an uncapped exponential overflows where the radius of curvature nearly vanishes.
  const T p_mean = fn / area;
  T barus = p.pressure_viscosity_1_Pa * p_mean;
  if (value_of(barus) > 40.0) barus = T(40.0);
  const T tau = eta0 * exp(barus) * u_s / h;
  const T tau_lim = p.limiting_shear_stress_Pa * tanh(tau / p.limiting_shear_stress_Pa);
  // Boundary friction opposes the sliding too: a smooth sign of u_s (1 mm/s wide).
  r.friction_force = p.boundary_friction * w_a * tanh(u_s / 1e-3) + tau_lim * area;
  r.cam_torque = fn * s1 + r.friction_force * (rb + s);
}

/// @param lift  cam lift and its angle derivatives at the local cam angle (values)
/// @param dphi  perturbation of the local cam angle: value 0, it carries the derivatives with
///              respect to the shaft's angular deviation at the cam (pass 0 for values only)
/// @param phi_rate angular-deviation rate at the cam [rad/s]; omega the input speed [rad/s]
/// @param w_n, w_n_rate shaft deflection along the tappet axis and its rate
/// @param x_t, x_t_rate tappet displacement and velocity; film the film state h [m]
/// @param lift_rate_factor 1 normally; 0 for a quasi-static balance, where the cam's lift rate
///        must not load the contact damper (the tappet is taken to move with the cam)
template <typename T>
CamTappetResult<T> cam_tappet_contact(const CamTappetParameters& p, const CamLift& lift,
                                      const T& dphi, const T& phi_rate, const T& w_n,
                                      const T& w_n_rate, const T& x_t, const T& x_t_rate,
                                      const T& film, double omega, double lift_rate_factor = 1.0) {
  const T s = lift.lift_m + lift.velocity_m_rad * dphi;
  const T s1 = lift.velocity_m_rad + lift.pseudo_accel_m_rad2 * dphi;
  const T s2 = lift.pseudo_accel_m_rad2 + lift.jerk_m_rad3 * dphi;
  const T w = omega + phi_rate;  // local cam speed
  const T d = s + w_n - x_t;
  const T d_rate = lift_rate_factor * s1 * w + w_n_rate - x_t_rate;

  // Normal force: the smooth unilateral law with its derivatives carried along.
  const ContactForce cf = evaluate(p.law, value_of(d), value_of(d_rate));
  const T fn = cf.force_N + cf.d_force_d_compression * (d - value_of(d)) +
               cf.d_force_d_rate * (d_rate - value_of(d_rate));
  CamTappetResult<T> r;
  r.normal_force = fn;
  cam_tappet_lubrication<T>(p, s, s1, s2, w, fn, film, r);
  return r;
}

}  // namespace valvetrain_hil::model
