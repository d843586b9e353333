// One recorded channel as the comparison sees it, whatever it was read from: samples with
// their time, split into contiguous runs wherever samples were lost (found from the batch
// indices or the stamps, never interpolated over), and the cam-angle reference if the
// recording has one.
#pragma once

#include <string>
#include <vector>

namespace valvetrain_hil::analysis {

struct Gap {
  double start_s = 0.0;   ///< time of the last sample before it
  double length_s = 0.0;
  long long missing = 0;  ///< samples not there
};

struct SampledChannel {
  std::string source;  ///< "BAG:topic"
  std::string type;    ///< message type it came from
  std::string unit;
  double sample_rate_hz = 0.0;
  /// Contiguous runs: time [s] and value of every sample.
  struct Run {
    std::vector<double> time_s, value;
  };
  std::vector<Run> runs;
  std::vector<Gap> gaps;
  std::size_t samples() const {
    std::size_t n = 0;
    for (const auto& r : runs) n += r.value.size();
    return n;
  }
};

struct AngleReference {
  std::string source;
  std::string kind;  ///< "cam_state" (angle readings) or "pulse" (a pulse per revolution or half)
  /// cam_state: each reading's angle, wrapped to [0, 2 pi); pulse: the cam's unwrapped angle
  /// at each pulse (its angle plus a turn, or half a turn for TDC pulses, per pulse).
  std::vector<double> stamp_s, angle_rad;
};

}  // namespace valvetrain_hil::analysis
