#include "valvetrain_hil/model/ehl_line_contact.h"

#include <cmath>

namespace valvetrain_hil::model {

double reduced_modulus(double e1, double nu1, double e2, double nu2) {
  return 2.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
}

double dowson_higginson_min_film(const LineContact& c) {
  if (!(c.load_N > 0.0) || !(c.reduced_radius_m > 0.0) || !(c.length_m > 0.0)) return NAN;
  const double er = c.reduced_modulus_Pa * c.reduced_radius_m;
  const double u = c.viscosity_Pa_s * std::abs(c.entraining_velocity_m_s) / er;
  const double g = c.pressure_viscosity_1_Pa * c.reduced_modulus_Pa;
  const double w = c.load_N / (er * c.length_m);
  return c.reduced_radius_m * 2.65 * std::pow(u, 0.70) * std::pow(g, 0.54) * std::pow(w, -0.13);
}

}  // namespace valvetrain_hil::model
