// The simulator on a CAN bus, without ROS: the consumer of the paced loop's samples that turns
// them into the frames of config/valvetrain_hil.dbc at the profile's rates (FD: cam state with
// the safe drive torque 1 kHz, contacts 200 Hz, accelerometers 10 kHz after the anti-alias
// decimator, status 10 Hz; classic: can_profile.h), and the receiver of the bench's frames (speed with its watchdog and
// priority, run/pause/reset commands, with the phase lock on the bench's angle and the bench
// controller's status). Back-pressure is counted, never fatal; a bus that is down is counted and
// retried by the transport. Every frame leaves through the output fault injector (nothing
// scheduled: untouched). Drives both the CAN entry point (`valvetrain run --can`) and the
// node's CAN side.
#pragma once

#include "valvetrain_hil/can/can_bus.h"
#include "valvetrain_hil/config/scenario.h"
#include "valvetrain_hil/runtime/bench_speed_input.h"
#include "valvetrain_hil/runtime/cam_cycles.h"
#include "valvetrain_hil/runtime/can_frames.h"
#include "valvetrain_hil/runtime/can_profile.h"
#include "valvetrain_hil/runtime/decimator.h"
#include "valvetrain_hil/runtime/output_faults.h"
#include "valvetrain_hil/runtime/paced_simulation.h"
#include "valvetrain_hil/runtime/phase_lock.h"
#include "valvetrain_hil/sensors/virtual_sensor.h"
#include "valvetrain_hil/runtime/safe_torque.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace valvetrain_hil::runtime {

struct CanBridgeOptions {
  CanProfile profile;  ///< FD (default) or classic, with the rates of the frames
  BenchSpeedOptions bench_speed;
  SafeTorqueOptions torque;
  bool require_bench_speed = false;  ///< torque valid only while the bench speed is fresh
  /// Lock the model's angle to the bench_angle frames (phase_lock.h); off: they are ignored.
  bool phase_lock = false;
  PhaseLockOptions phase_lock_options;
  std::uint64_t fault_seed = 0;  ///< the injected faults' draws (a scenario's seed)
  /// Virtual sensors on the bus (the channels with can: true, at most 4, FD only), each as
  /// vt_sensor_<k> after the same chain as its topic (sensors/virtual_sensor.h).
  std::vector<sensors::VirtualSensorParameters> can_sensors;
};

/// Where the bridge's traffic is logged (either may be empty): every frame sent and received,
/// with the name of the injected fault that touched it (kDuringFault: untouched, but sent
/// while a fault window is open; nullptr: none), and the notes: each
/// fault window's start and end, each frame a fault withheld, the bench controller's alarms.
/// The mark of a frame sent untouched while a fault window is open (one object: compare the
/// pointer).
extern const char kDuringFault[];

struct CanLog {
  std::function<void(const can::CanFrame&, bool sent, const char* fault)> frame;
  std::function<void(double model_time_s, double wall_time_s, const std::string& text)> note;
};

class CanBridge {
 public:
  struct Counts {
    std::uint64_t sent = 0, backpressure = 0, bus_down = 0, received = 0, error_frames = 0, commands = 0;
    std::uint64_t dropped = 0;  ///< frames given up under back-pressure (the oldest of lower priority first)
    std::uint64_t bus_off = 0, error_passive = 0, controller_errors = 0;  ///< from error frames
    std::uint64_t angles = 0, angles_rejected = 0;  ///< bench_angle frames taken / refused (CRC, counter, length, invalid)
    std::uint64_t bench_status = 0, bench_alarms = 0;  ///< bench_status frames, and those with an alarm set
    std::uint64_t faulted = 0, withheld = 0;  ///< frames a fault changed or delayed / withheld
  };
  /// @throws std::invalid_argument for virtual sensors it cannot send (more than 4, classic
  ///         profile, an element the run does not drive)
  CanBridge(PacedSimulation& loop, SpeedArbiter& speed, can::CanBus& bus, CanBridgeOptions options, CanLog log = {});

  /// A scenario's faults, each started by the sample its time or cam cycle (counted from
  /// `origin`: PacedSimulation::set_scenario's) falls on. Any thread.
  /// @throws std::invalid_argument naming the action (file:line) for a fault it cannot inject
  void schedule_faults(const config::Scenario& scenario, config::ScenarioTime::Origin origin = {});
  /// The same checks without scheduling anything (before a scenario changes the model).
  /// @throws std::invalid_argument naming the action (file:line)
  void check_faults(const config::Scenario& scenario) const;
  /// A measured bench angle from elsewhere than the bus (the node's ~bench_angle topic), for
  /// the phase lock; any thread (taken at the next receive()).
  void take_bench_angle(double stamp_s, double angle_rad);
  /// A fault from the next sample on (any thread: a command from the node's service).
  /// @throws std::invalid_argument for a fault it cannot inject
  void inject(const config::OutputFaultSpec& fault, const std::string& origin);
  /// Every fault window's start and end so far (a copy, any thread).
  std::vector<OutputFaultInjector::Event> fault_events() const;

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
    PhaseLock::State phase_state = PhaseLock::State::Off;
    PhaseLock::Output phase;
    PhaseLock::Counts phase_counts;
    double bench_tracked_speed_rad_s = 0.0;
    BenchStatus bench_status;  ///< the last one received
    bool faults_active = false;
  };
  Snapshot snapshot() const {
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    return snapshot_;
  }
  const BenchSpeedInput& bench_speed() const { return bench_; }
  const PhaseLock& phase_lock() const { return phase_; }
  bool degraded() const { return can_degraded_; }
  /// The controller's state by its error frames; bus-off degrades the CAN side (status reason
  /// can_bus) until the controller says it restarted or a frame goes out again.
  can::BusState bus_state() const { return bus_state_; }

 private:
  /// Priority of a frame under back-pressure: safety frames (cam state, status) first, then the
  /// contacts, then the accelerometers.
  enum Priority : int { kAccel = 0, kContact = 1, kSafety = 2 };
  void send(const can::CanFrame& f, Priority p);  ///< through the fault injector
  void enqueue(const can::CanFrame& f, Priority p, const char* fault);
  bool try_send(const can::CanFrame& f, const char* fault);
  void flush_pending();
  void take_fault_events();
  void on_bench_status(const can::CanFrame& f);
  void update_priority();
  struct Pending {
    can::CanFrame frame;
    Priority priority;
    std::uint64_t order;
    const char* fault;
  };
  static constexpr std::size_t kPendingCapacity = 64;
  std::vector<Pending> pending_;  // frames the bus refused, retried before new ones
  std::uint64_t pending_order_ = 0;
  PacedSimulation& loop_;
  SpeedArbiter& speed_;
  can::CanBus& bus_;
  CanBridgeOptions options_;
  CanLog log_;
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
  void send_status();  ///< from the loop's status, now (no samples flow)
  void send_status(const LoopState& st);
  double now_s_ = 0.0, last_status_wall_s_ = NAN, last_sample_wall_s_ = NAN;  // receive()'s clock
  mutable std::mutex snapshot_mutex_;
  Snapshot snapshot_;
  BenchSpeedInput::State last_bench_state_ = BenchSpeedInput::State::NeverSeen;
  // Phase lock (consumer thread) and the bench controller's status.
  PhaseLock phase_;
  bool phase_commanding_ = false, priority_on_ = false;
  BenchStatus bench_status_;
  bool bench_alarm_ = false;
  // Virtual sensors on CAN: each chain and the batch it fills.
  struct SensorChannel {
    sensors::VirtualSensor sensor;
    std::uint64_t next = 0;  // output sample index
    std::uint64_t first = 0;
    int count = 0;
    bool clipped = false;
    float samples[kSensorBatch] = {};
  };
  std::vector<SensorChannel> sensor_channels_;
  // Output faults: the injector runs on the consumer thread; commands from others wait here.
  OutputFaultInjector faults_;
  CamCycleCounter cycles_;
  double sample_t_ = 0.0;
  std::mutex inject_mutex_;
  struct Injection {
    config::OutputFaultSpec spec;
    std::optional<config::ScenarioTime> at;  // none: now
    std::string origin;
    std::uint64_t seed;
  };
  std::vector<std::pair<double, double>> angles_;  // from take_bench_angle (inject_mutex_)
  std::vector<Injection> injections_;
  mutable std::mutex events_mutex_;
  std::vector<OutputFaultInjector::Event> events_;
};

}  // namespace valvetrain_hil::runtime
