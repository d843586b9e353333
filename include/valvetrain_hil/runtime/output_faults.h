// Injected faults on the frames the simulator sends, for testing a bench's own controllers and
// loggers (README, "Injected output faults"): stop the heartbeat, freeze an alive counter,
// corrupt a CRC, delay or drop a frame (once or at a rate), send a wrong length, load the bus
// with filler frames, go silent. Off unless asked for: with nothing scheduled every frame passes
// untouched.
//
// A fault is a window that opens at a trigger (model time or cam cycles, from a scenario, or
// "now" on command) and closes after its duration. It is driven by the samples the CAN bridge
// turns into frames, in model time, so a scenario gives the same frames every run; the rate's
// draws come from a generator seeded by the scenario's seed and the fault's number. Every
// window's start and end (with its model and wall-clock time and what it did) is an event for
// the log; every frame a fault touched carries the fault's name (the candump log marks it).
#pragma once

#include "valvetrain_hil/can/can_bus.h"
#include "valvetrain_hil/config/scenario.h"
#include "valvetrain_hil/runtime/can_profile.h"

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

namespace valvetrain_hil::runtime {

/// The identifier a fault acts on: its frame by DBC name, or the kind's default.
/// @throws std::invalid_argument naming the frames a fault can act on
std::uint32_t fault_frame_id(const config::OutputFaultSpec& f, CanBusKind kind);

class OutputFaultInjector {
 public:
  /// A frame to send, with the name of the fault that touched it (nullptr: none); `send` false:
  /// a frame the fault withheld (dropped, heartbeat stopped), for the log only.
  using Emit = std::function<void(const can::CanFrame&, const char* mark, bool send)>;
  struct Event {
    double model_time_s = 0.0, wall_time_s = 0.0;
    std::string text;  ///< "fault 2 bad_crc on 0x100 (scenario.yaml:14) starts"
  };

  explicit OutputFaultInjector(CanBusKind kind, std::uint64_t seed = 0) : kind_(kind), seed_(seed) {}

  /// A fault that starts at `at` (model time or cam cycles; `at` in the past: at the next
  /// sample); `where` names its origin in the events ("scenario.yaml:14", "command").
  /// @throws std::invalid_argument for a frame the fault cannot act on or a bad length
  void schedule(const config::OutputFaultSpec& spec, config::ScenarioTime at, const std::string& where);
  /// ... with the draws of another seed (a scenario started later than the injector).
  void schedule(const config::OutputFaultSpec& spec, config::ScenarioTime at, const std::string& where,
                std::uint64_t seed);
  /// Windows opening and closing, delayed frames now due, filler frames: call before each
  /// sample's frames with the sample's model time and cam cycles.
  void advance(double model_time_s, double cam_cycles, double wall_time_s, const Emit& emit);
  /// A frame the bridge would send now: emitted as it is, changed, held back or not at all.
  void process(const can::CanFrame& f, const Emit& emit);

  bool any_active() const { return active_count_ > 0 || !delayed_.empty(); }
  /// Events since the last call (start and end of each window).
  std::vector<Event> take_events();
  std::size_t scheduled() const { return windows_.size(); }

 private:
  enum class Phase : std::uint8_t { Waiting, Active, Done };
  struct Window {
    config::OutputFaultSpec spec;
    config::ScenarioTime at;
    std::string where;
    int number = 0;
    std::uint32_t id = 0;
    Phase phase = Phase::Waiting;
    double start_t = 0.0, start_cycles = 0.0;
    std::uint64_t hits = 0, seen = 0;
    bool counter_frozen = false;
    std::uint8_t frozen_counter = 0;
    std::uint64_t rng = 0;
    double filler_rate_hz = 0.0;
  };
  struct Held {
    can::CanFrame frame;
    double due_t;
    const char* mark;
  };
  bool draw(Window& w);  // whether this frame is hit (rate, once)
  void event(const Window& w, const char* what);
  std::string describe(const Window& w) const;

  CanBusKind kind_;
  std::uint64_t seed_;
  std::vector<Window> windows_;
  std::deque<Held> delayed_;
  std::vector<Event> events_;
  int active_count_ = 0;
  double t_ = 0.0, wall_ = 0.0;
  std::uint32_t filler_sequence_ = 0;
};

}  // namespace valvetrain_hil::runtime
