// One side of a comparison, accumulated sample by sample in memory that does not grow with
// the recording (a bench bag of hours is read once, streaming): the synchronous average
// (streaming_order_tracking.h), the Welch PSD over every run (welch_accumulator.h), the gaps,
// and the turns and seconds covered (the mean speed). Samples come with their unwrapped cam
// angle; the angle itself comes from the caller (a reference, or an assumed speed).
#pragma once

#include "valvetrain_hil/analysis/sampled_channel.h"
#include "valvetrain_hil/analysis/streaming_order_tracking.h"
#include "valvetrain_hil/analysis/welch_accumulator.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace valvetrain_hil::analysis {

class ChannelAnalysis {
 public:
  ChannelAnalysis(std::string source, std::string type, int points_per_cycle, std::size_t welch_segment);

  /// The sample rate, before the first sample (the Welch spectrum is made at it).
  void set_sample_rate(double hz);
  /// The next sample of the current run: time, unwrapped cam angle, value.
  void sample(double t_s, double theta_rad, double x);
  /// A gap (recorded) or the end of a run.
  void end_run();
  void add_gap(const Gap& g) { gaps_.push_back(g); }

  const std::string& source() const { return source_; }
  const std::string& type() const { return type_; }
  double sample_rate_hz() const { return rate_; }
  std::size_t samples() const { return samples_; }
  const std::vector<Gap>& gaps() const { return gaps_; }
  /// @throws std::invalid_argument naming the source when no whole cycle was seen
  SynchronousAverage average() const;
  Spectrum psd() const;  ///< @throws std::invalid_argument when no whole Welch segment was seen
  double mean_speed_rpm() const { return seconds_ > 0.0 ? 60.0 * turns_ / seconds_ : 0.0; }
  double first_time_s() const { return first_t_; }
  double last_time_s() const { return last_t_; }

 private:
  std::string source_, type_;
  int N_;
  std::size_t welch_segment_;
  double rate_ = 0.0;
  SynchronousAccumulator tsa_;
  AngleResampler resampler_;
  std::unique_ptr<WelchAccumulator> welch_;
  std::vector<Gap> gaps_;
  std::size_t samples_ = 0;
  bool in_run_ = false;
  double first_t_ = 0.0, run_t0_ = 0.0, run_theta0_ = 0.0, last_t_ = 0.0, last_theta_ = 0.0, turns_ = 0.0, seconds_ = 0.0;
};

/// The angle of samples from cam-angle readings that arrive interleaved with them (a bag read
/// in time order): samples wait until a reading at or after their stamp is there, then go on
/// with their interpolated angle; old readings are dropped as samples pass them.
class ReadingAngle {
 public:
  void add_reading(double t_s, double wrapped_rad);
  /// A reading already unwrapped (a once-per-revolution pulse: the angle counts turns).
  void add_unwrapped(double t_s, double angle_rad);
  /// Whether the angle at t can be interpolated now.
  bool ready(double t_s) const { return readings_.size() >= 2 && readings_.back().first >= t_s; }
  /// Interpolated (or, past the readings, extrapolated) unwrapped angle; t non-decreasing over calls.
  double angle(double t_s);
  bool empty() const { return readings_.size() < 2; }

 private:
  std::vector<std::pair<double, double>> readings_;  // (stamp, unwrapped)
  std::size_t cursor_ = 0;
};

}  // namespace valvetrain_hil::analysis
