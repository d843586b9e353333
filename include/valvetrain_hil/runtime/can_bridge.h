// The simulator on a CAN bus, without ROS: the consumer of the paced loop's samples that turns
// them into the frames of config/valvetrain_hil.dbc at the profile's rates (FD: cam state with
// the safe drive torque 1 kHz, contacts 200 Hz, accelerometers 10 kHz after the anti-alias
// decimator, status 10 Hz; classic: can_profile.h), and the receiver of the bench's frames (speed with its watchdog and
// priority, run/pause/reset commands). Back-pressure is counted, never fatal; a bus that is down
// is counted and retried by the transport. Drives both the CAN entry point (`valvetrain run
// --can`) and, later, the node's CAN side.
#pragma once

#include "valvetrain_hil/can/can_bus.h"
#include "valvetrain_hil/runtime/bench_speed_input.h"
#include "valvetrain_hil/runtime/can_frames.h"
#include "valvetrain_hil/runtime/can_profile.h"
#include "valvetrain_hil/runtime/decimator.h"
#include "valvetrain_hil/runtime/paced_simulation.h"
#include "valvetrain_hil/runtime/safe_torque.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <mutex>
#include <vector>

namespace valvetrain_hil::runtime {

struct CanBridgeOptions {
  CanProfile profile;  ///< FD (default) or classic, with the rates of the frames
  BenchSpeedOptions bench_speed;
  SafeTorqueOptions torque;
  bool require_bench_speed = false;  ///< torque valid only while the bench speed is fresh
};

class CanBridge {
 public:
  struct Counts {
    std::uint64_t sent = 0, backpressure = 0, bus_down = 0, received = 0, error_frames = 0, commands = 0;
    std::uint64_t dropped = 0;  ///< frames given up under back-pressure (the oldest of lower priority first)
    std::uint64_t bus_off = 0, error_passive = 0, controller_errors = 0;  ///< from error frames
  };
  /// @param log called with every frame sent and received (a candump log), may be empty
  CanBridge(PacedSimulation& loop, SpeedArbiter& speed, can::CanBus& bus, CanBridgeOptions options,
            std::function<void(const can::CanFrame&, bool sent)> log = {});

  /// Drains the loop's ring into frames and handles what the bus received; call it often (a
  /// consumer thread, every 0.5 ms). `now_s`: CLOCK_REALTIME, the clock of the receive stamps.
  void poll(double now_s);
  /// For a consumer that also does other things with the samples (the node's publisher
  /// thread): one sample's frames, and what the bus received.
  void on_sample(const StampedSample& sample);
  void receive(double now_s);
  /// Frames one receive() takes at most (a flood is taken in bites, the samples go on).
  static constexpr std::size_t kMaxFramesPerReceive = 256;

  const Counts& counts() const { return counts_; }
  /// A consistent copy for another thread (updated at every receive()).
  struct Snapshot {
    Counts counts;
    BenchSpeedInput::Counts bench;
    BenchSpeedInput::State bench_state = BenchSpeedInput::State::NeverSeen;
    bool degraded = false;
    can::BusState bus_state = can::BusState::Active;
  };
  Snapshot snapshot() const {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    return snapshot_;
  }
  const BenchSpeedInput& bench_speed() const { return bench_; }
  bool degraded() const { return can_degraded_; }
  /// The controller's state by its error frames; bus-off degrades the CAN side (status reason
  /// can_bus) until the controller says it restarted or a frame goes out again.
  can::BusState bus_state() const { return bus_state_; }

 private:
  /// Priority of a frame under back-pressure: safety frames (cam state, status) first, then the
  /// contacts, then the accelerometers.
  enum Priority : int { kAccel = 0, kContact = 1, kSafety = 2 };
  void send(const can::CanFrame& f, Priority p);
  bool try_send(const can::CanFrame& f);
  void flush_pending();
  struct Pending {
    can::CanFrame frame;
    Priority priority;
    std::uint64_t order;
  };
  static constexpr std::size_t kPendingCapacity = 64;
  std::vector<Pending> pending_;  // frames the bus refused, retried before new ones
  std::uint64_t pending_order_ = 0;
  PacedSimulation& loop_;
  SpeedArbiter& speed_;
  can::CanBus& bus_;
  CanBridgeOptions options_;
  std::function<void(const can::CanFrame&, bool)> log_;
  CanFrameEncoder encoder_;
  std::vector<Decimator> decimators_;
  SafeTorque torque_;
  BenchSpeedInput bench_;
  BenchFrameDecoder command_decoder_;
  Counts counts_;
  CanCadence cadence_;
  bool can_degraded_ = false;
  can::BusState bus_state_ = can::BusState::Active;
  void on_error_frame(const can::CanFrame& f);
  void send_status();  ///< from the loop's status, now
  double now_s_ = 0.0, last_status_wall_s_ = NAN;  // poll()'s clock
  mutable std::mutex snapshot_mutex_;
  Snapshot snapshot_;
  BenchSpeedInput::State last_bench_state_ = BenchSpeedInput::State::NeverSeen;
};

}  // namespace valvetrain_hil::runtime
