// Which camshaft speed command is in force: the most recent one from any source (the start
// parameter, the speed_command topic, the set_speed service, the CAN bench speed), read by
// the real-time thread without a lock. Producers (any thread) serialise among themselves with
// a mutex; the reader retries a sequence lock, so it never waits on a producer.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>

namespace valvetrain_hil::runtime {

/// Scenario: a scenario file's speed actions, applied by the loop itself (PacedSimulation::
/// set_scenario), not through the arbiter; reported as the source in force.
enum class SpeedSource : std::uint8_t { Parameter = 0, Topic = 1, Service = 2, Can = 3, Scenario = 4 };
const char* to_string(SpeedSource s);

struct SpeedCommand {
  double speed_rad_s = 0.0;
  SpeedSource source = SpeedSource::Parameter;
  std::uint64_t sequence = 0;  ///< increases with every command
};

class SpeedArbiter {
 public:
  explicit SpeedArbiter(double start_speed_rad_s) { command(SpeedSource::Parameter, start_speed_rad_s); }

  /// While set, only commands from `source` take effect (the bench speed over CAN while it is
  /// fresh); the others are refused and counted. Clear it with set_priority(false).
  void set_priority(bool on, SpeedSource source = SpeedSource::Can) {
    std::lock_guard<std::mutex> lock(producers_);
    priority_on_ = on;
    priority_ = source;
  }
  /// False when a priority source holds the command (the command was not taken).
  bool command(SpeedSource source, double speed_rad_s) {
    std::lock_guard<std::mutex> lock(producers_);
    if (priority_on_ && source != priority_) {
      ++refused_;
      return false;
    }
    const std::uint64_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);  // odd: writing
    std::atomic_thread_fence(std::memory_order_release);
    speed_.store(speed_rad_s, std::memory_order_relaxed);
    source_.store(static_cast<std::uint8_t>(source), std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
    return true;
  }
  std::uint64_t refused() const {
    std::lock_guard<std::mutex> lock(producers_);
    return refused_;
  }

  /// The command in force (lock-free, wait-free unless a producer is mid-write).
  SpeedCommand current() const {
    for (;;) {
      const std::uint64_t s0 = seq_.load(std::memory_order_acquire);
      if (s0 & 1u) continue;
      SpeedCommand c;
      c.speed_rad_s = speed_.load(std::memory_order_relaxed);
      c.source = static_cast<SpeedSource>(source_.load(std::memory_order_relaxed));
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s0) {
        c.sequence = s0 / 2;
        return c;
      }
    }
  }

 private:
  mutable std::mutex producers_;
  bool priority_on_ = false;
  SpeedSource priority_ = SpeedSource::Can;
  std::uint64_t refused_ = 0;
  std::atomic<std::uint64_t> seq_{0};
  std::atomic<double> speed_{0.0};
  std::atomic<std::uint8_t> source_{0};
};

}  // namespace valvetrain_hil::runtime
