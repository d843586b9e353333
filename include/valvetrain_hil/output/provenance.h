// Where a run's data came from: carried by every output (bag, CSV, report).
#pragma once

#include "valvetrain_hil/model/simulation_output.h"

#include <string>
#include <vector>

namespace valvetrain_hil::output {

struct Provenance {
  std::string package_version;
  std::string git_revision;
  std::string config_file;
  std::string config_sha256;
  std::string engine_name;
  std::string model;
  std::string model_description;
  std::string integrator = "none";
  double relative_tolerance = 0.0;
  double absolute_tolerance = 0.0;
  double sample_rate_hz = 0.0;
  double model_time_origin_s = 0.0;  ///< stamp (s since the epoch) of model time 0
  std::vector<std::string> element_names;
  std::vector<std::string> fields_not_modelled;
  std::vector<std::string> notes;  ///< settings unlike their documented defaults (a CAN rate unlike the DBC's)
};

/// Project version and git revision compiled into this build.
const char* package_version();
const char* git_revision();

/// A run's provenance from its model's layout and its configuration (the stamp origin and the
/// tolerances are the caller's to set).
inline Provenance make_provenance(const model::OutputLayout& layout, const std::string& config_file,
                                  const std::string& config_sha256, const std::string& engine_name,
                                  double sample_rate_hz, const std::string& integrator) {
  Provenance p;
  p.package_version = package_version();
  p.git_revision = git_revision();
  p.config_file = config_file;
  p.config_sha256 = config_sha256;
  p.engine_name = engine_name;
  p.model = layout.model_name;
  p.model_description = layout.model_description;
  p.sample_rate_hz = sample_rate_hz;
  p.integrator = integrator;
  p.element_names = layout.element_names;
  p.fields_not_modelled = layout.fields_not_modelled;
  return p;
}

}  // namespace valvetrain_hil::output
