// The drive torque as a bench motor controller may apply it to real hardware: the model's
// torque clamped to +-max, low-pass filtered (first order, `bandwidth_hz`) and slew-limited;
// while the output is not allowed (degraded, stopped, reset, the bench's frames lost) it moves
// to the safe value at the slew limit and the valid flag is cleared, and when allowed again it
// comes back at the slew limit. Updated at a fixed rate (the cam-state frame's), allocation-free.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::runtime {

struct SafeTorqueOptions {
  double max_abs_Nm = 50.0;        ///< clamp
  double slew_Nm_per_s = 2000.0;   ///< rate limit
  double bandwidth_hz = 200.0;     ///< first-order low-pass corner
  double safe_value_Nm = 0.0;
};

class SafeTorque {
 public:
  struct Output {
    double torque_Nm = 0.0;
    bool valid = false;
  };

  SafeTorque(SafeTorqueOptions o, double rate_hz) : o_(o), dt_(1.0 / rate_hz) {
    if (!(rate_hz > 0) || !(o.max_abs_Nm > 0) || !(o.slew_Nm_per_s > 0) || !(o.bandwidth_hz > 0))
      throw std::invalid_argument("safe torque: rate, clamp, slew limit and bandwidth must be > 0");
    alpha_ = 1.0 - std::exp(-2.0 * M_PI * o.bandwidth_hz * dt_);  // exact discretisation of the lag
    out_.torque_Nm = filtered_ = o.safe_value_Nm;
  }

  /// One update with the model's torque; `allowed` false sends the output to the safe value.
  Output update(double model_torque_Nm, bool allowed) {
    double target = o_.safe_value_Nm;
    if (allowed && std::isfinite(model_torque_Nm)) {
      const double clamped = std::clamp(model_torque_Nm, -o_.max_abs_Nm, o_.max_abs_Nm);
      filtered_ += alpha_ * (clamped - filtered_);
      target = filtered_;
    } else {
      filtered_ = out_.torque_Nm;  // the filter restarts from where the output stands
    }
    const double step = o_.slew_Nm_per_s * dt_;
    out_.torque_Nm += std::clamp(target - out_.torque_Nm, -step, step);
    out_.valid = allowed && std::isfinite(model_torque_Nm);
    return out_;
  }
  const SafeTorqueOptions& options() const { return o_; }

 private:
  SafeTorqueOptions o_;
  double dt_, alpha_ = 1.0, filtered_ = 0.0;
  Output out_;
};

}  // namespace valvetrain_hil::runtime
