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
  /// Live use: from time t on, ramp the speed from its value at t toward target at ramp_rad_s2
  /// (> 0), then hold it; whatever was planned after t is replaced and the angle stays
  /// continuous. Allocates nothing after reserve_for_commands() (from then on the profile has
  /// at most two points). @throws std::invalid_argument for ramp_rad_s2 <= 0
  void command(double t, double target_rad_s, double ramp_rad_s2);
  /// Room for command()'s two points (a copy does not keep a vector's capacity: the owner
  /// calls this on its own copy).
  void reserve_for_commands();
  /// Times where the speed's slope changes (integration restarts there, tstop).
  const std::vector<double>& breakpoints() const { return t_; }

 private:
  std::vector<double> t_, w_, angle_at_;  // angle_at_[i] = angle at t_[i]
  double angle0_ = 0.0;
};

}  // namespace valvetrain_hil::model
