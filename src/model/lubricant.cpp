#include "valvetrain_hil/model/lubricant.h"

#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::model {

double viscosity_at(const LubricantParameters& l, double t) {
  switch (l.law) {
    case ViscosityTemperatureLaw::Reynolds:
      return l.viscosity_Pa_s * std::exp(-l.reynolds_beta_1_K * (t - l.reference_temperature_K));
    case ViscosityTemperatureLaw::Vogel:
      if (!(t > l.vogel_c_K)) throw std::domain_error("Vogel law: temperature not above c_K");
      return l.viscosity_Pa_s *
             std::exp(l.vogel_b_K / (t - l.vogel_c_K) -
                      l.vogel_b_K / (l.reference_temperature_K - l.vogel_c_K));
  }
  return NAN;
}

}  // namespace valvetrain_hil::model
