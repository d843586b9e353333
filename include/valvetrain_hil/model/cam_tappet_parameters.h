// The cam-tappet contact's parameters for one cam, from the engine description: shared by the
// reference and the real-time model so that both see the same contact.
#pragma once

#include "valvetrain_hil/model/cam_tappet_contact.h"
#include "valvetrain_hil/model/engine_parameters.h"

namespace valvetrain_hil::model {

/// Surfaces, lubricant (viscosity at the oil temperature) and the cam's geometry; `law` is the
/// normal contact law the model uses.
CamTappetParameters cam_tappet_parameters(const EngineParameters& engine, const CamParameters& cam,
                                          const ContactLaw& law);

}  // namespace valvetrain_hil::model
