// The camshaft input speed over time: piecewise linear between (time, speed) points, held
// constant outside them; the input angle is its exact integral.
#pragma once

#include <string>
#include <vector>

namespace valvetrain_hil::model {

struct DriveState {
  double angle_rad = 0.0;      ///< input angle, not wrapped
  double speed_rad_s = 0.0;
  double accel_rad_s2 = 0.0;
};

class SpeedProfile {
 public:
  /// Constant speed.
  static SpeedProfile constant(double speed_rad_s, double start_angle_rad = 0.0);
  /// @param time_s strictly increasing; @throws std::invalid_argument otherwise
  SpeedProfile(std::vector<double> time_s, std::vector<double> speed_rad_s,
               double start_angle_rad = 0.0);

  DriveState at(double t) const;
  /// Times where the speed's slope changes (integration restarts there, tstop).
  const std::vector<double>& breakpoints() const { return t_; }

 private:
  std::vector<double> t_, w_, angle_at_;  // angle_at_[i] = angle at t_[i]
  double angle0_ = 0.0;
};

}  // namespace valvetrain_hil::model
