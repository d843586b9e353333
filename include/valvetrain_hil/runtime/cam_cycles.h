// Cam revolutions since the run started, from the wrapped cam angle of successive samples
// (a sample moves the cam far less than half a turn): what cycle-stamped scenario actions and
// faults are timed by.
#pragma once

#include <cmath>

namespace valvetrain_hil::runtime {

class CamCycleCounter {
 public:
  /// The next sample's cam angle [rad, wrapped]; returns the revolutions so far.
  double update(double angle_rad) {
    if (!std::isnan(last_)) {
      double d = angle_rad - last_;
      if (d < -M_PI) d += 2.0 * M_PI;
      if (d > M_PI) d -= 2.0 * M_PI;
      cycles_ += d / (2.0 * M_PI);
    }
    last_ = angle_rad;
    return cycles_;
  }
  double cycles() const { return cycles_; }

 private:
  double last_ = NAN, cycles_ = 0.0;
};

}  // namespace valvetrain_hil::runtime
