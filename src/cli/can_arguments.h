// The CAN profile from the command line, shared by `run`, `simulate --out x.candump` and
// `bus-load`: --can-profile fd|classic and the rate of each frame kind.
#pragma once

#include "arguments.h"
#include "valvetrain_hil/runtime/can_profile.h"

#include <string>
#include <vector>

namespace valvetrain_hil::cli {

/// The options can_profile() reads (for Arguments' list of value options).
const std::vector<std::string>& can_profile_options();
extern const char* const kCanProfileHelp;

/// @throws UsageError naming the option and what was expected
runtime::CanProfile can_profile(const Arguments& args);

}  // namespace valvetrain_hil::cli
