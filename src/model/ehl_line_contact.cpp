#include "valvetrain_hil/model/ehl_line_contact.h"

#include <cmath>

namespace valvetrain_hil::model {

double reduced_modulus(double e1, double nu1, double e2, double nu2) {
  return 2.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
}

double dowson_higginson_min_film(const LineContact& c) {
  if (!(c.load_N > 0.0) || !(c.reduced_radius_m > 0.0) || !(c.length_m > 0.0)) return NAN;
  return dowson_higginson_min_film<double>(c.load_N, c.entraining_velocity_m_s, c.reduced_radius_m,
                                           c.length_m, c.reduced_modulus_Pa, c.viscosity_Pa_s,
                                           c.pressure_viscosity_1_Pa);
}

}  // namespace valvetrain_hil::model
