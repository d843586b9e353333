// The exact flow over a step h of one damped modal coordinate, x'' + c x' + w^2 x = 0:
//
//   [x(h); x'(h)] = exp(A h) [x; x'],  A = [0 1; -w^2 -c],
//   exp(A h) = e^(-a h) (C I + S (A + a I)),  a = c / 2,  s^2 = a^2 - w^2,
//   C = cosh(s h), S = sinh(s h) / s  (s real: overdamped; cos and sin / w_d when s^2 < 0;
//   C = 1, S = h at critical damping).
//
// The real-time model integrates its modal coordinates' own stiffness and damping with it
// and only the coupling forces (contacts, the other modes' damping, the input) by kicks, so
// the step no longer resolves the retained modes' periods or their damping: a retained mode
// keeps its frequency exactly at any step.
//
// Plain kicks (the impulse method) would put a mode's static displacement under a constant
// force F at F / w^2 (w h / 2) / tan(w h / 2): 13 % short at w h = 1.2, which the stiff
// contacts turn into force errors of several times the load (measured). So each kick is
// scaled by the filter psi that makes the kicked flow's fixed point exact, F / w^2; without
// damping psi = tan(w h / 2) / (w h / 2), and the scheme is Gautschi's (1961) trigonometric
// method, x+ - 2 cos(h w) x + x- = h^2 sinc^2(h w / 2) F. It needs w h < pi.
#pragma once

#include <cmath>

namespace valvetrain_hil::model {

struct ModalFlow {
  double xx = 1.0, xv = 0.0, vx = 0.0, vv = 1.0;  ///< exp(A h), row by row
  double kick = 1.0;  ///< psi: the factor on each half-kick h/2 F

  static ModalFlow of(double omega2, double damping, double h) {
    const double a = 0.5 * damping, s2 = a * a - omega2;
    double c, s;  // C and S above
    const double scale = std::abs(s2) * h * h;
    if (scale < 1e-8) {  // near critical: the series of cosh and sinh / s in s^2
      c = 1.0 + 0.5 * s2 * h * h;
      s = h * (1.0 + s2 * h * h / 6.0);
    } else if (s2 > 0.0) {
      const double r = std::sqrt(s2);
      c = std::cosh(r * h);
      s = std::sinh(r * h) / r;
    } else {
      const double wd = std::sqrt(-s2);
      c = std::cos(wd * h);
      s = std::sin(wd * h) / wd;
    }
    const double e = std::exp(-a * h);
    ModalFlow f{e * (c + a * s), e * s, -e * omega2 * s, e * (c - a * s), 1.0};
    // Fixed point of (kick k, flow, kick k) with k = h psi F / 2: solve x = F / w^2 for psi.
    if (omega2 * h * h > 1e-12)
      f.kick = -(f.vx + (f.vv - 1.0) * (1.0 - f.xx) / f.xv) / (h * omega2);
    return f;
  }
  /// The mass mu by which velocity Verlet's kicks of x'' + w^2 x = F / mu make its discrete
  /// frequency, (2 / h) asin(w h / (2 sqrt(mu))), the mode's own w at step h:
  /// mu = ((w h / 2) / sin(w h / 2))^2 (1 + (w h)^2 / 12 for small w h). The static response
  /// w^2 x = F is untouched; what the scaling costs is inertia, mu - 1 of it. Needs w h < pi.
  static double matched_verlet_mass(double omega, double h) {
    const double theta = 0.5 * omega * h;
    if (theta < 1e-4) return 1.0 + theta * theta / 3.0;
    const double r = theta / std::sin(theta);
    return r * r;
  }
  /// A coordinate's step in the real-time model's kicked schemes: its flow over h (its damping
  /// alone where its stiffness is in the kicks), the half kick h/2 psi / mu and 1 / mu, with
  /// mu = matched_verlet_mass where the mass is matched (else 1).
  struct Kicked;
  static Kicked kicked(double omega2, double damping, double h, bool matched_mass, bool stiffness_in_kicks);
  void apply(double& x, double& v) const {
    const double x0 = x;
    x = xx * x0 + xv * v;
    v = vx * x0 + vv * v;
  }
};

struct ModalFlow::Kicked {
  ModalFlow flow;
  double half_kick = 0.0, inverse_mass = 1.0;
};

inline ModalFlow::Kicked ModalFlow::kicked(double omega2, double damping, double h, bool matched_mass,
                                           bool stiffness_in_kicks) {
  const double mu = matched_mass ? matched_verlet_mass(std::sqrt(omega2), h) : 1.0;
  const ModalFlow f = of(stiffness_in_kicks ? 0.0 : omega2, damping / mu, h);
  return {f, 0.5 * h * f.kick / mu, 1.0 / mu};
}

}  // namespace valvetrain_hil::model
