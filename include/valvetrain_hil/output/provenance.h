// Where a run's data came from: carried by every output (bag, CSV, report).
#pragma once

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
};

/// Project version and git revision compiled into this build.
const char* package_version();
const char* git_revision();

}  // namespace valvetrain_hil::output
