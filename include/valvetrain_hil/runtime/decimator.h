// Decimation by an integer factor after an anti-alias low-pass: a linear-phase FIR
// (Hann-windowed sinc, `taps` long, cut-off `cutoff_fraction` of the output Nyquist
// frequency), so that the 20 kHz model samples become 10 kHz accelerometer samples without
// folding the content between 5 and 10 kHz onto the band. Delay (taps - 1) / 2 input samples.
// Allocation-free after construction.
#pragma once

#include <cmath>
#include <stdexcept>
#include <vector>

namespace valvetrain_hil::runtime {

class Decimator {
 public:
  Decimator(int factor, int taps = 63, double cutoff_fraction = 0.9) : factor_(factor), h_(static_cast<std::size_t>(taps)), x_(h_.size(), 0.0) {
    if (factor < 1 || taps < 1 || taps % 2 == 0) throw std::invalid_argument("decimator: factor >= 1 and an odd tap count");
    const double fc = cutoff_fraction * 0.5 / factor;  // cycles per input sample
    const int mid = taps / 2;
    double sum = 0.0;
    for (int i = 0; i < taps; ++i) {
      const int k = i - mid;
      const double sinc = k == 0 ? 2.0 * fc : std::sin(2.0 * M_PI * fc * k) / (M_PI * k);
      const double hann = 0.5 - 0.5 * std::cos(2.0 * M_PI * i / (taps - 1));
      h_[static_cast<std::size_t>(i)] = sinc * hann;
      sum += h_[static_cast<std::size_t>(i)];
    }
    for (double& c : h_) c /= sum;  // unit gain at DC
  }
  /// The accelerometer streams' filter: 63 taps for the 10 kHz stream (factor 2), 20 per unit
  /// of factor otherwise (801 taps for 500 Hz on classic CAN: flat to 175 Hz, stop band from
  /// 275 Hz, so what folds lands above 225 Hz), -6 dB at 0.9 of the output Nyquist frequency.
  static Decimator anti_alias(int factor) { return Decimator(factor, factor <= 2 ? 63 : 20 * factor + 1, 0.9); }
  /// Feeds one input sample; true (with `out`) on every factor-th one.
  bool push(double x, double& out) {
    x_[head_] = x;
    head_ = head_ + 1 == x_.size() ? 0 : head_ + 1;
    if (++phase_ < factor_) return false;
    phase_ = 0;
    double y = 0.0;
    std::size_t j = head_;  // oldest sample
    for (std::size_t i = h_.size(); i-- > 0;) {
      y += h_[i] * x_[j];
      j = j + 1 == x_.size() ? 0 : j + 1;
    }
    out = y;
    return true;
  }
  double delay_samples() const { return 0.5 * static_cast<double>(h_.size() - 1); }
  const std::vector<double>& taps() const { return h_; }

 private:
  int factor_;
  std::vector<double> h_, x_;
  std::size_t head_ = 0;
  int phase_ = 0;
};

}  // namespace valvetrain_hil::runtime
