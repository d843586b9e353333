// Smooth unilateral contact: a spring-damper that carries load only in compression.
//
// With compression d and its rate d', the elastic part is k d beyond a smoothing width w and
// k (d + w)^2 / (4 w) on |d| < w (C1: value and slope match at both ends); the damping part
// c d' fades in over the same width. The total is clipped at zero, so a separating contact
// never pulls (Hunt & Crossley's objection to linear contact damping). The smoothing width is
// capped at 1 % of the contact's static deflection under its reference load (the spring
// preload referred to the contact), so the law is the seed's "stiffness and damping set to
// zero on separation" within that band.
#pragma once

#include <cmath>

namespace valvetrain_hil::model {

struct ContactLaw {
  double stiffness_N_m = 0.0;
  double damping_Ns_m = 0.0;
  double width_m = 0.0;  ///< smoothing half-width, > 0

  /// Fraction of the static deflection used as smoothing width.
  static constexpr double kWidthFraction = 0.01;
  static ContactLaw make(double k, double c, double reference_load_N,
                         double width_fraction = kWidthFraction) {
    return {k, c, width_fraction * reference_load_N / k};
  }
};

struct ContactForce {
  double force_N = 0.0;
  double d_force_d_compression = 0.0;  ///< N/m
  double d_force_d_rate = 0.0;         ///< N s/m
};

inline ContactForce evaluate(const ContactLaw& law, double d, double d_rate) {
  const double w = law.width_m;  // 0: the exact (non-smooth) law
  if (d <= -w) return {};
  double elastic, d_elastic, fade, d_fade;
  if (d >= w) {
    elastic = law.stiffness_N_m * d;
    d_elastic = law.stiffness_N_m;
    fade = 1.0;
    d_fade = 0.0;
  } else {
    elastic = law.stiffness_N_m * (d + w) * (d + w) / (4.0 * w);
    d_elastic = law.stiffness_N_m * (d + w) / (2.0 * w);
    fade = (d + w) / (2.0 * w);
    d_fade = 1.0 / (2.0 * w);
  }
  const double f = elastic + law.damping_Ns_m * d_rate * fade;
  if (f <= 0.0) return {};
  return {f, d_elastic + law.damping_Ns_m * d_rate * d_fade, law.damping_Ns_m * fade};
}

}  // namespace valvetrain_hil::model
