// A SampledChannel assembled message by message, as a bag is read or a topic arrives: batches
// with their first_sample_index (a jump in it is a gap) or single samples with their stamps
// (an interval over 1.5 times the nominal period is a gap). Shared by the bag reader and the
// live comparison node, so both find the same gaps.
#pragma once

#include "valvetrain_hil/analysis/sampled_channel.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace valvetrain_hil::analysis {

class ChannelBuilder {
 public:
  explicit ChannelBuilder(std::string source, std::string type) {
    channel_.source = std::move(source);
    channel_.type = std::move(type);
  }

  /// A batch of samples from `first_index` at `rate_hz`, the first stamped `t0_s`.
  /// @throws std::invalid_argument for a rate <= 0 or indices that go backwards
  template <typename Samples>
  void add_batch(double t0_s, std::uint64_t first_index, double rate_hz, const Samples& samples) {
    if (!(rate_hz > 0.0)) throw std::invalid_argument(channel_.source + ": a batch with sample rate " + std::to_string(rate_hz));
    if (channel_.sample_rate_hz == 0.0) channel_.sample_rate_hz = rate_hz;
    const auto first = static_cast<long long>(first_index);
    if (next_ >= 0 && first != next_) {
      if (first < next_)
        throw std::invalid_argument(channel_.source + ": batches out of order or repeated at sample " + std::to_string(first));
      const double last_t = channel_.runs.back().time_s.back();
      channel_.gaps.push_back({last_t, t0_s - last_t, first - next_});
    }
    if (channel_.runs.empty() || first != next_) channel_.runs.emplace_back();
    auto& run = channel_.runs.back();
    std::size_t i = 0;
    for (const auto v : samples) {
      run.time_s.push_back(t0_s + static_cast<double>(i++) / rate_hz);
      run.value.push_back(static_cast<double>(v));
    }
    next_ = first + static_cast<long long>(i);
  }

  /// One sample stamped `t_s`; `period_s` is the nominal sample period (> 0).
  /// @throws std::invalid_argument for stamps that do not advance
  void add_sample(double t_s, double value, double period_s) {
    if (!channel_.runs.empty()) {
      const double last = channel_.runs.back().time_s.back();
      const double dt = t_s - last;
      if (!(dt > 0.0)) throw std::invalid_argument(channel_.source + ": stamps do not advance at " + std::to_string(t_s));
      if (dt > 1.5 * period_s) {
        channel_.gaps.push_back({last, dt, static_cast<long long>(std::llround(dt / period_s)) - 1});
        channel_.runs.emplace_back();
      }
    } else {
      channel_.runs.emplace_back();
    }
    if (channel_.sample_rate_hz == 0.0) channel_.sample_rate_hz = 1.0 / period_s;
    channel_.runs.back().time_s.push_back(t_s);
    channel_.runs.back().value.push_back(value);
  }

  void set_unit(const std::string& unit) { channel_.unit = unit; }
  const SampledChannel& channel() const { return channel_; }
  SampledChannel take() {
    SampledChannel out = std::move(channel_);
    channel_ = SampledChannel{out.source, out.type, out.unit, out.sample_rate_hz, {}, {}};
    next_ = -1;
    return out;
  }

 private:
  SampledChannel channel_;
  long long next_ = -1;
};

}  // namespace valvetrain_hil::analysis
