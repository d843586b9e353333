#include "valvetrain_hil/analysis/channel_analysis.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace valvetrain_hil::analysis {

ChannelAnalysis::ChannelAnalysis(std::string source, std::string type, int N, std::size_t welch_segment)
    : source_(std::move(source)), type_(std::move(type)), N_(N), welch_segment_(welch_segment), tsa_(N),
      resampler_(N, [this](long long g, double v) { tsa_.push(g, v); }) {}

void ChannelAnalysis::set_sample_rate(double hz) {
  if (!(hz > 0.0)) throw std::invalid_argument(source_ + ": sample rate " + std::to_string(hz));
  if (rate_ == hz) return;
  if (samples_ > 0) throw std::invalid_argument(source_ + ": the sample rate changes during the recording");
  rate_ = hz;
  welch_ = std::make_unique<WelchAccumulator>(hz, welch_segment_);
}

void ChannelAnalysis::sample(double t, double theta, double x) {
  if (!welch_) throw std::invalid_argument(source_ + ": a sample before the sample rate is known");
  if (samples_ == 0) first_t_ = t;
  if (!in_run_) {
    in_run_ = true;
    run_t0_ = t;
    run_theta0_ = theta;
  }
  resampler_.push(theta, x);
  welch_->push(x);
  last_t_ = t;
  last_theta_ = theta;
  ++samples_;
}

void ChannelAnalysis::end_run() {
  if (in_run_) {
    turns_ += (last_theta_ - run_theta0_) / (2 * M_PI);
    seconds_ += last_t_ - run_t0_;
  }
  in_run_ = false;
  resampler_.end_run();
  tsa_.end_run();
  if (welch_) welch_->end_run();
}

SynchronousAverage ChannelAnalysis::average() const {
  try {
    return tsa_.result();
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(source_ + ": holds no whole cam cycle");
  }
}

Spectrum ChannelAnalysis::psd() const {
  if (!welch_) throw std::invalid_argument(source_ + ": no samples");
  try {
    return welch_->result();
  } catch (const std::invalid_argument& e) {
    char why[160];
    std::snprintf(why, sizeof why, " (%.2f s at %.0f Hz) in any run: the recording is too short or its runs between gaps are",
                  static_cast<double>(welch_segment_) / rate_, rate_);
    throw std::invalid_argument(source_ + ": " + e.what() + why);
  }
}

void ReadingAngle::add_reading(double t, double wrapped) {
  if (readings_.empty()) {
    readings_.emplace_back(t, wrapped);
    return;
  }
  if (!(t > readings_.back().first)) return;  // repeated or out-of-order stamp: ignored
  readings_.emplace_back(t, readings_.back().second + std::remainder(wrapped - readings_.back().second, 2 * M_PI));
}

void ReadingAngle::add_unwrapped(double t, double angle) {
  if (!readings_.empty() && !(t > readings_.back().first)) return;
  readings_.emplace_back(t, angle);
}

double ReadingAngle::angle(double t) {
  if (readings_.size() < 2) throw std::invalid_argument("cam angle: fewer than 2 readings");
  while (cursor_ + 2 < readings_.size() && readings_[cursor_ + 1].first < t) ++cursor_;
  // Readings before the bracketing pair are no longer needed: drop them now and then.
  if (cursor_ > 4096) {
    readings_.erase(readings_.begin(), readings_.begin() + static_cast<long>(cursor_));
    cursor_ = 0;
  }
  const auto& a = readings_[cursor_];
  const auto& b = readings_[cursor_ + 1];
  return a.second + (t - a.first) / (b.first - a.first) * (b.second - a.second);
}

}  // namespace valvetrain_hil::analysis
