// Computed order tracking one sample at a time, in memory that does not grow with the
// recording: a resampler onto the cam-angle grid (Catmull-Rom through the four neighbouring
// samples, as resample_to_angle) feeding an accumulator of the synchronous average (sums and
// sums of squares per grid point, and the power of each order, over whole cycles; a cycle a
// run does not cover whole is in none). resample_to_angle and synchronous_average are these, run over a whole signal.
#pragma once

#include "valvetrain_hil/analysis/order_tracking.h"
#include "valvetrain_hil/analysis/real_fft.h"

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace valvetrain_hil::analysis {

class AngleResampler {
 public:
  /// @param emit called with (grid index, value) for each grid point, in increasing order
  AngleResampler(int points_per_cycle, std::function<void(long long, double)> emit);
  /// The next sample of the run (theta increasing, else std::invalid_argument).
  void push(double theta, double x);
  /// The run ends (a gap, or the end): the next push starts a new one.
  void end_run() { count_ = 0; }
  double step() const { return step_; }

 private:
  double step_;
  std::function<void(long long, double)> emit_;
  std::array<double, 4> t_{}, x_{};
  int count_ = 0;
  long long next_grid_ = 0;
};

class SynchronousAccumulator {
 public:
  explicit SynchronousAccumulator(int points_per_cycle);
  /// Grid point `index` (consecutive within a run) with its value.
  void push(long long index, double value);
  void end_run();
  /// @throws std::invalid_argument when no whole cycle was seen
  SynchronousAverage result() const;
  int cycles() const { return cycles_; }

 private:
  int N_;
  std::vector<double> cycle_, sum_, sum_sq_, order_power_sum_;
  std::shared_ptr<RealFft> fft_;  // one plan per accumulator; shared by copies, used by one at a time
  long long prev_ = 0, first_cycle_ = 0;
  bool has_prev_ = false;
  int filled_ = -1, cycles_ = 0;
};

}  // namespace valvetrain_hil::analysis
