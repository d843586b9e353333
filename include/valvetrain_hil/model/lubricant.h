// Lubricant viscosity against temperature.
#pragma once

#include "valvetrain_hil/model/engine_parameters.h"

namespace valvetrain_hil::model {

/// Dynamic viscosity at ambient pressure [Pa s] at temperature T [K], by the configured law:
/// Reynolds  eta = eta_ref exp(-beta (T - T_ref));
/// Vogel     eta = eta_ref exp(B / (T - C) - B / (T_ref - C))   (requires T > C).
double viscosity_at(const LubricantParameters& lubricant, double temperature_K);

}  // namespace valvetrain_hil::model
