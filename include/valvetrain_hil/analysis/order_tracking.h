// Computed order tracking: a signal sampled in time, moved onto a uniform cam-angle grid, and
// its time-synchronous average over whole cam cycles. The cam angle of every sample comes
// from a reference (the simulator's cam state, a once-per-cam-revolution pulse) or from an
// estimated speed; the cycles start at cam angle 0 (cylinder 1 firing TDC, DESIGN.md), so the
// averages of a measurement and of a simulation line up by angle.
#pragma once

#include "valvetrain_hil/analysis/sampled_channel.h"

#include <cstddef>
#include <vector>

namespace valvetrain_hil::analysis {

/// Unwrapped cam angle [rad] at `times` from angle readings (wrapped to [0, 2 pi)) at
/// `stamps`, interpolated linearly in time between readings (the speed changes little in one
/// reading interval). Readings must be in time order; times outside them are extrapolated by
/// the nearest interval's speed.
/// @throws std::invalid_argument with fewer than 2 readings or stamps out of order
std::vector<double> cam_angle_from_readings(const std::vector<double>& stamps, const std::vector<double>& angles,
                                            const std::vector<double>& times);

/// Unwrapped cam angle at `times` from the stamps of a once-per-cam-revolution pulse (angle
/// `pulse_angle_rad` at each pulse), linear between pulses.
std::vector<double> cam_angle_from_pulses(const std::vector<double>& pulse_stamps, double pulse_angle_rad,
                                          const std::vector<double>& times);

/// Unwrapped cam angle at `times` from a reference of either kind (cam_angle_from_readings,
/// or linear between pulses).
/// @throws std::invalid_argument with fewer than 2 readings or stamps out of order
std::vector<double> cam_angle_at(const AngleReference& ref, const std::vector<double>& times);

/// The cam speed [rad/s] every `step_s` from a reference: the unwrapped angle's change over
/// each step (a recording's speed profile, for simulating on it).
struct SpeedTable {
  std::vector<double> time_s, speed_rad_s;
};
SpeedTable speed_profile(const AngleReference& ref, double step_s);

struct AngleSignal {
  double first_angle_rad = 0.0;   ///< unwrapped angle of value[0], a multiple of 2 pi / points_per_cycle
  int points_per_cycle = 0;
  std::vector<double> value;
};

/// `x` sampled at increasing unwrapped cam angles `theta` (same length), interpolated onto
/// the uniform grid of `points_per_cycle` points per cam cycle with a cubic (Catmull-Rom)
/// through the four neighbouring samples. The cam must turn forward (theta increasing).
/// @throws std::invalid_argument for mismatched lengths, fewer than 4 samples or theta not
///         increasing
AngleSignal resample_to_angle(const std::vector<double>& theta, const std::vector<double>& x, int points_per_cycle);

struct SynchronousAverage {
  std::vector<double> mean;     ///< one cam cycle from angle 0, points_per_cycle points
  std::vector<double> std_dev;  ///< cycle-to-cycle standard deviation at each angle
  int cycles = 0;               ///< whole cycles averaged
  double scatter = 0.0;         ///< RMS of std_dev over the cycle / RMS of the mean
  long long first_cycle = 0;    ///< index of the first cycle averaged (floor(angle / 2 pi))
  /// Mean over the cycles of |X_k|^2, X the DFT of one cycle, orders k = 0 .. N/2: with the
  /// order spectrum of the mean it says how much of each order repeats from cycle to cycle
  /// (order_coherence in spectrum.h).
  std::vector<double> order_power;
};

/// The average over every whole cycle [2 pi j, 2 pi (j + 1)) in the signal.
/// @throws std::invalid_argument when the signal holds no whole cycle
SynchronousAverage synchronous_average(const AngleSignal& s);
/// ... over the whole cycles of several runs (a recording split at its gaps; a cycle with a
/// gap in it is in none of them). first_cycle: that of the first run with a whole cycle.
SynchronousAverage synchronous_average(const std::vector<AngleSignal>& runs);

}  // namespace valvetrain_hil::analysis
