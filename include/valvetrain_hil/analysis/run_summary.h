// Running extremes of a simulation, for the summary printed after a run.
#pragma once

#include "valvetrain_hil/model/simulation_output.h"

#include <string>
#include <vector>

namespace valvetrain_hil::analysis {

/// The largest value of one quantity seen so far, with where and when it occurred.
struct Peak {
  double value = 0.0;
  bool seen = false;
  std::string element;
  double time_s = 0.0;
  double cam_angle_rad = 0.0;
};

class RunSummary {
 public:
  explicit RunSummary(std::vector<std::string> element_names);
  /// Takes one sample; NaN values (not modelled, unloaded film) are skipped.
  void add(const model::Sample& s);

  const Peak& peak_normal_force() const { return normal_force_; }
  const Peak& peak_abs_valve_accel() const { return valve_accel_; }
  const Peak& max_film_thickness() const { return film_; }
  const Peak& peak_drive_torque() const { return drive_torque_; }
  long long samples() const { return samples_; }
  double duration_s() const { return last_time_ - first_time_; }

 private:
  static void update(Peak& p, double v, const std::string& element, const model::Sample& s);
  std::vector<std::string> names_;
  Peak normal_force_, valve_accel_, film_, drive_torque_;
  long long samples_ = 0;
  double first_time_ = 0.0, last_time_ = 0.0;
};

}  // namespace valvetrain_hil::analysis
