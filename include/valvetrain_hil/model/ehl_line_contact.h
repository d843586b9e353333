// Elasto-hydrodynamic film of the cam-tappet line contact (finite length L).
//
// Dowson-Higginson minimum film thickness, elastic-piezoviscous regime of a line contact
// (Dowson & Higginson, Elasto-Hydrodynamic Lubrication, 1977, ch. 7):
//     h_min / R = 2.65 U^0.70 G^0.54 W'^-0.13,
//     U = eta0 |u_m| / (E' R),  G = alpha E',  W' = w / (E' R L),
//     2 / E' = (1 - nu1^2) / E1 + (1 - nu2^2) / E2.
// R is the reduced radius; against a flat tappet it is the cam's radius of curvature.
// This is the steady-entrainment law: it goes to zero where u_m reverses (near the nose);
// the squeeze-film term that keeps the film there belongs to the dynamic contact model.
#pragma once

namespace valvetrain_hil::model {

/// Reduced (effective) modulus E' [Pa] of two elastic bodies.
double reduced_modulus(double e1_Pa, double nu1, double e2_Pa, double nu2);

struct LineContact {
  double load_N = 0.0;                   ///< normal load w
  double entraining_velocity_m_s = 0.0;  ///< u_m (sign ignored)
  double reduced_radius_m = 0.0;         ///< R
  double length_m = 0.0;                 ///< L
  double reduced_modulus_Pa = 0.0;       ///< E'
  double viscosity_Pa_s = 0.0;           ///< eta0 at ambient pressure
  double pressure_viscosity_1_Pa = 0.0;  ///< alpha
};

/// Dowson-Higginson minimum film thickness [m]; NaN where the law does not apply
/// (load, radius or length not positive).
double dowson_higginson_min_film(const LineContact& c);

}  // namespace valvetrain_hil::model
