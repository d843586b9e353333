// Phase lock to the bench: where a real camshaft or drive turns on the bench, the model's input
// angle is held in phase with the bench's measured angle (bench_angle frames, or the node's
// ~bench_angle topic), not only at its speed. README, "Phase lock to the bench", has the law.
//
//  - Tracker: the measured angle (stamped by its reception, wall clock) drives a second-order
//    tracking loop (a PLL: bandwidth f_t, damping 0.7) whose state is the bench's angle and
//    speed; it rides through the stamps' jitter and gives the bench angle at any instant.
//  - Re-index: a measured angle further than `reindex_rad` from the tracker's prediction (an
//    encoder re-indexing on its zero mark) re-anchors the tracker there, keeping its speed;
//    counted and reported.
//  - Lock: the speed command for the model is the bench's tracked speed plus a correction
//    K e + K_i int e, e = bench angle - model angle at the same instant (wrapped to +-pi),
//    bounded to +-max_correction (the integral held while bounded); the integral takes out the
//    tracked speed's lag while the bench accelerates (2 zeta a / w_t). The model takes every
//    command through its speed ramp, so the model speed never steps. |e| below the lock band:
//    locked. A frame's known transport delay (angle_latency_s) is taken off its stamp.
//  - Loss: no valid angle for `timeout_s`: lost; the lock stops commanding, the tracked speed
//    is held (speed following; a fresh bench_speed frame takes over as without the lock) until
//    angles come again: the tracker re-anchors on the first and goes on from its held speed.
#pragma once

#include <cmath>
#include <cstdint>

namespace valvetrain_hil::runtime {

struct PhaseLockOptions {
  double gain_1_s = 8.0;                  ///< K: speed correction per radian of phase error
  double integral_gain_1_s2 = 16.0;       ///< K_i (K^2 / 4: the loop critically damped)
  double angle_latency_s = 0.0;           ///< measurement to reception of a bench_angle frame
  double max_correction_rad_s = 2.0;      ///< |K e| at most this
  double lock_band_rad = 0.5 * M_PI / 180;  ///< locked below this |e|
  double timeout_s = 0.05;                ///< no valid angle this long: lost
  double reindex_rad = 10.0 * M_PI / 180;  ///< a jump this large against the tracker: re-index
  double tracker_bandwidth_hz = 20.0;     ///< natural frequency of the tracking loop
};

class PhaseLock {
 public:
  enum class State : std::uint8_t { Off = 0, Locking = 1, Locked = 2, Lost = 3 };
  struct Counts {
    std::uint64_t angles = 0, reindexes = 0, losses = 0;
  };
  struct Output {
    bool commanding = false;      ///< false: Off or Lost (the lock gives no command)
    double speed_rad_s = 0.0;     ///< the command: tracked bench speed + correction
    double phase_error_rad = 0.0;  ///< bench minus model at the model's instant
    double correction_rad_s = 0.0;
  };

  explicit PhaseLock(PhaseLockOptions o = PhaseLockOptions()) : o_(o) {}

  /// A valid measured cam angle [rad] received at stamp_s (CLOCK_REALTIME).
  void on_angle(double stamp_s, double angle_rad);
  /// The model's cam angle at stamp_s (its sample's wall-clock stamp) and the time now: the
  /// command for the model. Call at the cam-state rate.
  Output update(double now_s, double model_angle_rad, double model_stamp_s);

  State state() const { return state_; }
  const Counts& counts() const { return counts_; }
  /// The bench's tracked speed [rad/s] (held while lost).
  double bench_speed_rad_s() const { return speed_; }
  const Output& last() const { return last_; }
  const PhaseLockOptions& options() const { return o_; }
  /// The bench's tracked angle at stamp_s [rad, unwrapped].
  double bench_angle_at(double stamp_s) const { return angle_ + speed_ * (stamp_s - stamp_); }

 private:
  PhaseLockOptions o_;
  State state_ = State::Off;
  Counts counts_;
  Output last_;
  int seen_ = 0;
  double angle_ = 0.0, speed_ = 0.0, stamp_ = 0.0;  // tracker state at its last update
  double integral_ = 0.0, last_update_s_ = NAN;      // the controller's
};

const char* to_string(PhaseLock::State s);
/// x wrapped to [-pi, pi).
double wrap_pi(double x);

}  // namespace valvetrain_hil::runtime
