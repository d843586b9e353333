// `valvetrain compare --model CONFIG`: the model run on the speed profile of the recording
// (from its cam reference), from the recording's first sample at its cam angle, for as long as
// the recording lasts; the element's valve acceleration as a simulated channel and the
// model's cam angle as its reference, stamped like the recording.
#pragma once

#include "valvetrain_hil/analysis/sampled_channel.h"
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/runtime/simulation.h"

#include <string>

namespace valvetrain_hil::cli {

struct SimulatedRecording {
  analysis::SampledChannel channel;
  analysis::AngleReference reference;
};

/// @param element display name (In.2)
/// @throws std::invalid_argument for an element the engine has not, or a reference too short
SimulatedRecording simulate_on_recording(const config::LoadedEngine& engine, const std::string& element,
                                         runtime::ModelKind kind, const analysis::AngleReference& measured_ref,
                                         double t_first, double t_last, bool progress);

}  // namespace valvetrain_hil::cli
