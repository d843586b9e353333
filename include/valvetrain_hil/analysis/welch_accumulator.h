// Welch's averaged periodogram one sample at a time (Hann window, 50 % overlap, each segment
// mean-removed), in memory of one segment: a recording of any length. Segments lie within a
// run; end_run() drops the partial one at a gap. welch_psd is this over one signal.
#pragma once

#include "valvetrain_hil/analysis/real_fft.h"
#include "valvetrain_hil/analysis/spectrum.h"

#include <vector>

namespace valvetrain_hil::analysis {

class WelchAccumulator {
 public:
  /// @throws std::invalid_argument for a rate <= 0 or a segment below 8
  WelchAccumulator(double rate, std::size_t segment_length);
  void push(double x);
  void end_run() { filled_ = 0; }
  int segments() const { return segments_; }
  /// One-sided density; @throws std::invalid_argument when not one segment was complete
  Spectrum result() const;

 private:
  void segment();
  double rate_;
  std::size_t L_;
  std::vector<double> window_, buffer_, work_, sum_;
  std::size_t filled_ = 0;
  int segments_ = 0;
  double window_power_ = 0.0;
  RealFft fft_;
};

}  // namespace valvetrain_hil::analysis
