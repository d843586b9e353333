// What the subcommands share about the engine they are given: loading it with the messages
// printed, and the --active list checked against its cams.
#pragma once

#include "arguments.h"
#include "valvetrain_hil/config/engine_loader.h"

#include <optional>
#include <string>
#include <vector>

namespace valvetrain_hil::cli {

/// Loads CONFIG; prints warnings, or every error and returns nullopt (exit status 2).
std::optional<config::LoadedEngine> load_engine_reporting(const std::string& path);

/// The elements to drive: --active "In.2,Ex.2" if given (each must be a cam of the engine,
/// else UsageError), the engine's active_elements otherwise.
std::vector<std::string> active_elements(const Arguments& args, const config::LoadedEngine& e);

}  // namespace valvetrain_hil::cli
