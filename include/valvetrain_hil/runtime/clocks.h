// The two clocks of the runtime layer, in seconds: CLOCK_MONOTONIC for pacing and deadlines,
// CLOCK_REALTIME for stamps (header stamps, CAN receive stamps).
#pragma once

#include <time.h>

namespace valvetrain_hil::runtime {

inline double monotonic_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline double realtime_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace valvetrain_hil::runtime
