#include "valvetrain_hil/analysis/welch_accumulator.h"

#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::analysis {

WelchAccumulator::WelchAccumulator(double rate, std::size_t L)
    : rate_(rate), L_(L), window_(L), buffer_(L), work_(L), sum_(L / 2 + 1, 0.0), fft_(std::max<std::size_t>(L, 2)) {
  if (!(rate > 0.0)) throw std::invalid_argument("spectrum: the sample rate must be > 0");
  if (L < 8) throw std::invalid_argument("spectrum: segments of at least 8 samples");
  for (std::size_t i = 0; i < L; ++i) {
    window_[i] = 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(i) / static_cast<double>(L));
    window_power_ += window_[i] * window_[i];
  }
}

void WelchAccumulator::push(double x) {
  buffer_[filled_++] = x;
  if (filled_ < L_) return;
  segment();
  // Keep the second half: the next segment overlaps this one by half.
  const std::size_t half = L_ / 2;
  for (std::size_t i = 0; i < L_ - half; ++i) buffer_[i] = buffer_[i + half];
  filled_ = L_ - half;
}

void WelchAccumulator::segment() {
  double mean = 0.0;
  for (double v : buffer_) mean += v;
  mean /= static_cast<double>(L_);
  for (std::size_t i = 0; i < L_; ++i) work_[i] = (buffer_[i] - mean) * window_[i];
  const auto& X = fft_.forward(work_);
  for (std::size_t k = 0; k < X.size(); ++k) sum_[k] += std::norm(X[k]);
  ++segments_;
}

Spectrum WelchAccumulator::result() const {
  if (segments_ == 0) throw std::invalid_argument("spectrum: no whole segment of " + std::to_string(L_) + " samples");
  Spectrum s;
  s.segments = segments_;
  s.segment_length = L_;
  s.resolution = rate_ / static_cast<double>(L_);
  s.frequency.resize(sum_.size());
  s.value.resize(sum_.size());
  for (std::size_t k = 0; k < sum_.size(); ++k) {
    const bool edge = k == 0 || (L_ % 2 == 0 && k == L_ / 2);
    s.frequency[k] = s.resolution * static_cast<double>(k);
    s.value[k] = sum_[k] * (edge ? 1.0 : 2.0) / (rate_ * window_power_ * segments_);
  }
  return s;
}

}  // namespace valvetrain_hil::analysis
