// `valvetrain compare --model CONFIG`: the model run on the speed profile of the recording
// (from its cam reference), from the recording's first sample at its cam angle, for as long as
// the recording lasts; the element's valve acceleration accumulated as the simulated side
// (its own cam angle with every sample), stamped like the recording.
#pragma once

#include "valvetrain_hil/analysis/channel_analysis.h"
#include "valvetrain_hil/analysis/sampled_channel.h"
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/runtime/simulation.h"

#include <string>

namespace valvetrain_hil::cli {

/// @param element display name (In.2)
/// @throws std::invalid_argument for an element the engine has not, or a reference too short
analysis::ChannelAnalysis simulate_on_recording(const config::LoadedEngine& engine, const std::string& element,
                                                runtime::ModelKind kind, const analysis::AngleReference& measured_ref,
                                                double t_first, double t_last, int points_per_cycle,
                                                std::size_t welch_segment, bool progress);

}  // namespace valvetrain_hil::cli
