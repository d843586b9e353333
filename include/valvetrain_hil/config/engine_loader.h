// Reads and validates an engine description (YAML, SI units; schema in config/README.md).
//
// Every problem found is reported, not only the first: unknown, missing or duplicate keys,
// wrong types, NaN or infinite values, out-of-range values, inconsistent geometry, lift
// tables that are not one closed period, undercut cams. Nothing is returned half-read:
// either a complete, validated EngineParameters or a ConfigError.
#pragma once

#include "valvetrain_hil/config/config_error.h"
#include "valvetrain_hil/model/engine_parameters.h"

#include <string>
#include <vector>

namespace valvetrain_hil::config {

struct LoadedEngine {
  model::EngineParameters engine;
  std::vector<ConfigMessage> warnings;
  std::string source;        ///< the file name (or the label given for text)
  std::string content_sha256;  ///< of the bytes read, for provenance
};

/// Largest configuration file accepted, in bytes (the shipped one is about 60 kB).
constexpr std::size_t kMaxConfigBytes = 8u << 20;

/// @throws ConfigError with every error found (the file unreadable counts as one).
LoadedEngine load_engine_file(const std::string& path);

/// Same as load_engine_file on text already in memory; `label` stands for the file name in
/// messages.
LoadedEngine load_engine_text(const std::string& text, const std::string& label);

}  // namespace valvetrain_hil::config
