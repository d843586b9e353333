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

#include <cmath>

namespace valvetrain_hil::model {

/// Film thickness is reported only while the normal force exceeds this [N] (NaN otherwise):
/// above the rocker's return preload that holds the tappet on the base circle, so film
/// statistics cover the loaded arc.
inline constexpr double kFilmReportLoadFloor_N = 50.0;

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

/// The Dowson-Higginson film's material term (alpha E')^0.54: a constant of the contact, which a
/// caller on a hot path computes once (one of the law's three powers).
inline double dowson_higginson_material_term(double pressure_viscosity_1_Pa, double reduced_modulus_Pa) {
  return std::pow(pressure_viscosity_1_Pa * reduced_modulus_Pa, 0.54);
}

/// Dowson-Higginson minimum film thickness [m] for any scalar type T (double, or an
/// automatic-differentiation type) with the material term given; load and radius must be
/// positive. A vanishing u_m gives a vanishing film (the 1e-30 keeps the derivative finite there).
template <typename T>
T dowson_higginson_min_film_with(const T& load_N, const T& entraining_velocity_m_s, const T& radius_m,
                                 double length_m, double reduced_modulus_Pa, double viscosity_Pa_s,
                                 double material_term) {
  using std::exp;
  using std::log;
  const T u_abs = entraining_velocity_m_s >= 0.0 ? entraining_velocity_m_s : T(-entraining_velocity_m_s);
  const T er = reduced_modulus_Pa * radius_m;
  // U^0.70 W^-0.13 as one exponential: two logarithms and an exponential cost less than two
  // powers (each a logarithm and an exponential at extra precision), on the real-time
  // model's path once per element and step.
  return radius_m * 2.65 * material_term *
         exp(0.70 * log(viscosity_Pa_s * u_abs / er + 1e-30) - 0.13 * log(load_N / (er * length_m)));
}

/// The same with the material term from alpha.
template <typename T>
T dowson_higginson_min_film(const T& load_N, const T& entraining_velocity_m_s, const T& radius_m,
                            double length_m, double reduced_modulus_Pa, double viscosity_Pa_s,
                            double pressure_viscosity_1_Pa) {
  return dowson_higginson_min_film_with<T>(load_N, entraining_velocity_m_s, radius_m, length_m, reduced_modulus_Pa,
                                           viscosity_Pa_s,
                                           dowson_higginson_material_term(pressure_viscosity_1_Pa, reduced_modulus_Pa));
}

/// The same for doubles; NaN where the law does not apply (load, radius or length not positive).
double dowson_higginson_min_film(const LineContact& c);

}  // namespace valvetrain_hil::model
