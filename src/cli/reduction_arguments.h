// The real-time model's reduction as `simulate` and `modes` take it: --cutoff-hz and
// --shaft-support.
#pragma once

#include "arguments.h"
#include "valvetrain_hil/model/realtime_model.h"

namespace valvetrain_hil::cli {

/// Sets o's cut-off and shaft support factor from --cutoff-hz F (> 0) and --shaft-support X
/// (>= 1) where given; UsageError naming the option otherwise.
void apply_reduction_arguments(const Arguments& args, model::RealtimeModelOptions& o);

}  // namespace valvetrain_hil::cli
