// YAML -> EngineParameters, field by field (private to src/config). Checks each value on
// its own (type, range, unknown keys); engine_validation.h checks how values fit together.
#pragma once

#include "valvetrain_hil/model/engine_parameters.h"
#include "yaml_reader.h"

#include <map>
#include <string>

namespace valvetrain_hil::config::detail {

/// Where each item the cross-field checks talk about sits in the file, by key path.
struct SourceMarks {
  std::map<std::string, YAML::Mark> at;
  YAML::Mark of(const std::string& path) const {
    const auto it = at.find(path);
    return it == at.end() ? YAML::Mark::null_mark() : it->second;
  }
};

/// Reads the whole document; every problem goes into `diag`.
model::EngineParameters read_engine(const YAML::Node& root, Diagnostics& diag,
                                    SourceMarks& marks);

}  // namespace valvetrain_hil::config::detail
