// Running extremes of a simulation, for the summary printed after a run.
#pragma once

#include "valvetrain_hil/model/simulation_output.h"

#include <cmath>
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

  /// Whether the run has settled from its start: the peak normal force of every element and
  /// the peak |drive torque| in a cam revolution repeat those of the revolution before
  /// within `tolerance` (relative). Needs two complete revolutions.
  struct Settling {
    int complete_revolutions = 0;
    int settled_from_revolution = -1;  ///< 1-based; -1: not settled (or too short to tell)
    double last_change = NAN;          ///< largest relative change between the last two
  };
  Settling settling(double tolerance = 0.01) const;

 private:
  static void update(Peak& p, double v, const std::string& element, const model::Sample& s);
  std::vector<std::string> names_;
  // Per completed revolution: peak normal force per element, then the peak |drive torque|.
  std::vector<std::vector<double>> revolution_peaks_;
  std::vector<double> current_peaks_;
  double revolution_start_angle_ = NAN, unwrapped_ = 0.0, last_angle_ = NAN;
  Peak normal_force_, valve_accel_, film_, drive_torque_;
  long long samples_ = 0;
  double first_time_ = 0.0, last_time_ = 0.0;
};

}  // namespace valvetrain_hil::analysis
