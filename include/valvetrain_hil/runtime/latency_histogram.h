// Percentiles of a latency without storing samples or allocating: counts in logarithmic bins
// (10 per decade from 100 ns to 10 s, so a percentile is resolved to 26 %), plus the exact
// maximum. Written by one thread; read a copy for reporting.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace valvetrain_hil::runtime {

class LatencyHistogram {
 public:
  static constexpr int kBinsPerDecade = 10;
  static constexpr double kFloor_s = 1e-7;
  static constexpr int kBins = 8 * kBinsPerDecade;  // 1e-7 .. 1e1 s

  void add(double seconds) {
    ++count_;
    if (seconds > max_) max_ = seconds;
    int bin = 0;
    if (seconds > kFloor_s) bin = static_cast<int>(std::floor(kBinsPerDecade * std::log10(seconds / kFloor_s))) + 1;
    if (bin >= kBins) bin = kBins - 1;
    ++bins_[static_cast<std::size_t>(bin)];
  }
  std::uint64_t count() const { return count_; }
  double max() const { return max_; }
  /// Upper edge of the bin holding quantile q (0..1); 0 when empty.
  double quantile(double q) const {
    if (count_ == 0) return 0.0;
    const double want = q * static_cast<double>(count_);
    std::uint64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += bins_[static_cast<std::size_t>(b)];
      if (static_cast<double>(seen) >= want && seen > 0) return std::fmin(upper_edge(b), max_);
    }
    return max_;
  }
  void clear() { *this = LatencyHistogram(); }

 private:
  static double upper_edge(int bin) { return kFloor_s * std::pow(10.0, static_cast<double>(bin) / kBinsPerDecade); }
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

}  // namespace valvetrain_hil::runtime
