// The bench drive's measured speed from its CAN frame, with a watchdog: frames with a bad CRC,
// a wrong alive counter or the wrong length are counted and ignored; a frame older than the
// timeout (by its receive stamp, wall clock) means the input is lost: the configured fallback
// applies (hold the last speed, ramp to zero, or stop the model) and the run is degraded;
// valid frames resume control. While fresh and valid it is the speed command in force, above
// the ROS topic and service (SpeedArbiter::set_priority).
#pragma once

#include "valvetrain_hil/can/can_bus.h"
#include "valvetrain_hil/runtime/can_frames.h"

#include <cmath>
#include <cstdint>

namespace valvetrain_hil::runtime {

enum class BenchSpeedFallback : std::uint8_t { HoldLast = 0, RampToZero = 1, Stop = 2 };

struct BenchSpeedOptions {
  double timeout_s = 0.05;       ///< 50 cycles of the 1 ms frame
  double motor_per_cam = 2.0;    ///< speed ratio (2: the motor drives the crank)
  BenchSpeedFallback fallback = BenchSpeedFallback::RampToZero;
};

class BenchSpeedInput {
 public:
  enum class State : std::uint8_t { NeverSeen, Fresh, Lost };
  struct Counts {
    std::uint64_t accepted = 0, bad_crc = 0, bad_counter = 0, wrong_length = 0, invalid_flag = 0, timeouts = 0;
  };

  explicit BenchSpeedInput(BenchSpeedOptions o = BenchSpeedOptions()) : o_(o) {}

  /// A received frame (any ID: others are ignored), stamped by its reception.
  void on_frame(const can::CanFrame& f) {
    if (!BenchFrameDecoder::is_speed(f)) return;
    BenchSpeed s;
    switch (decoder_.speed(f, s)) {
      case RxVerdict::Ok:
        if (!s.valid) {
          ++counts_.invalid_flag;
          return;
        }
        ++counts_.accepted;
        cam_speed_rad_s_ = s.motor_speed_rpm * M_PI / 30.0 / o_.motor_per_cam;
        last_s_ = f.receive_time_s;
        if (state_ != State::Fresh) state_ = State::Fresh;
        return;
      case RxVerdict::BadCrc: ++counts_.bad_crc; return;
      case RxVerdict::BadCounter: ++counts_.bad_counter; return;
      case RxVerdict::WrongLength: ++counts_.wrong_length; return;
      case RxVerdict::NotOurs: return;
    }
  }
  /// The watchdog at wall-clock time now [s, CLOCK_REALTIME like the receive stamps].
  State poll(double now_s) {
    if (state_ == State::Fresh && now_s - last_s_ > o_.timeout_s) {
      state_ = State::Lost;
      ++counts_.timeouts;
    }
    return state_;
  }
  State state() const { return state_; }
  double cam_speed_rad_s() const { return cam_speed_rad_s_; }
  /// The speed command while lost, by the fallback (Stop: the caller pauses the model).
  double fallback_speed_rad_s() const { return o_.fallback == BenchSpeedFallback::HoldLast ? cam_speed_rad_s_ : 0.0; }
  const BenchSpeedOptions& options() const { return o_; }
  const Counts& counts() const { return counts_; }

 private:
  BenchSpeedOptions o_;
  BenchFrameDecoder decoder_;
  State state_ = State::NeverSeen;
  double cam_speed_rad_s_ = 0.0, last_s_ = 0.0;
  Counts counts_;
};

}  // namespace valvetrain_hil::runtime
