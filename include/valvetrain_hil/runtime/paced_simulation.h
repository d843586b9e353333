// A model run on a dedicated thread, paced to the wall clock or as fast as possible, whose
// samples reach a consumer through a preallocated lock-free ring. ROS-free: the simulator
// node and the CAN entry point drive the same loop.
//
// Realtime mode: the thread wakes on absolute deadlines (clock_nanosleep, CLOCK_MONOTONIC,
// TIMER_ABSTIME) at the loop rate and integrates model time up to that tick's deadline on the
// sample grid. A tick whose compute runs past the next deadline is a miss; what it did not
// reach is backlog, integrated on the following ticks (at most max_catch_up ticks' worth per
// tick): model time is never skipped (OverloadMonitor). A full ring drops the sample (counted)
// but not the model time. Fast mode: no sleeping; a full ring makes the thread wait, it never
// drops. Paused: the thread wakes at the loop rate and integrates nothing.
//
// After start() the thread allocates nothing, takes no lock and logs nothing (the Simulation
// must not either: the real-time model does not; the reference model's SUNDIALS and KLU do).
// Changes that allocate (reset) run on the caller's thread while the loop is parked.
#pragma once

#include "valvetrain_hil/config/scenario.h"
#include "valvetrain_hil/model/simulation_output.h"
#include "valvetrain_hil/runtime/cam_cycles.h"
#include "valvetrain_hil/runtime/latency_histogram.h"
#include "valvetrain_hil/runtime/overload_monitor.h"
#include "valvetrain_hil/runtime/realtime_setup.h"
#include "valvetrain_hil/runtime/simulation.h"
#include "valvetrain_hil/runtime/speed_arbiter.h"
#include "valvetrain_hil/runtime/spsc_ring.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace valvetrain_hil::runtime {

enum class RunMode : std::uint8_t { Realtime = 0, Fast = 1, Paused = 2 };
const char* to_string(RunMode m);
/// "realtime", "fast", "paused"; throws std::invalid_argument naming the choices.
RunMode run_mode_from_name(const std::string& name);

struct PacedOptions {
  double loop_rate_hz = 1000.0;
  double sample_rate_hz = 20000.0;  ///< a whole multiple of the loop rate
  double ring_seconds = 1.0;        ///< ring capacity in model time
  double max_catch_up = 2.0;        ///< ticks' worth of samples one tick may integrate
  double speed_ramp_rad_s2 = 50.0;  ///< live speed changes ramp at this rate
  RunMode mode = RunMode::Realtime;
  /// The shaft's node profile (CamshaftState) on every n-th sample only; the node sets its
  /// state-rate decimation (the other samples' node vectors are not filled).
  int shaft_nodes_every = 1;
  /// The elements' details (Sample::want_element_details) on every n-th sample only; the node
  /// sets its state-rate decimation.
  int element_details_every = 1;
  /// Per element (layout order): its details at every sample all the same (a virtual sensor
  /// reads one there; Sample::element_details_always). Empty: none.
  std::vector<char> element_details_always;
  OverloadPolicy overload;
  RealtimeSetupRequest realtime;
};

/// The loop's state as it produced a sample (what the CAN status frame says of that sample:
/// taken with the sample, so a run's frames do not depend on when the consumer reads them).
struct LoopState {
  RunMode mode = RunMode::Realtime;
  bool degraded = false;
  DegradedReason degraded_reason = DegradedReason::None;
  SpeedSource speed_source = SpeedSource::Parameter;
  std::uint64_t deadline_misses = 0, solver_errors = 0, ring_drops = 0;
};

/// One sample on the ring: the model's sample, its index on the grid, the wall-clock
/// (CLOCK_REALTIME) time of model time zero for its stamp, and the loop's state.
struct StampedSample {
  model::Sample sample;
  std::uint64_t index = 0;
  double stamp_origin_s = 0.0;
  LoopState loop;
};

/// What the loop reports (a consistent copy).
struct PacedStatus {
  RunMode mode = RunMode::Realtime;
  double model_time_s = 0.0;
  std::uint64_t ticks = 0, deadline_misses = 0, ring_drops = 0, samples = 0, solver_errors = 0;
  int consecutive_misses = 0;
  double backlog_s = 0.0;
  bool degraded = false;
  DegradedReason degraded_reason = DegradedReason::None;
  SpeedSource speed_source = SpeedSource::Parameter;
  double commanded_speed_rad_s = 0.0, model_speed_rad_s = 0.0;
  bool live_speed = true;  ///< false: the model ignores speed commands (reference model)
  double oil_temperature_K = 0.0;  ///< last applied live oil temperature (0: the configured one)
  bool live_oil_temperature = true;  ///< false: the model ignores it
  LatencyHistogram wake_latency, compute;  ///< per tick [s]
  double period_s = 0.0;
  double real_time_factor = 0.0;  ///< model time over wall time since start
  solver::Statistics solver;      ///< the model's integrator counters (every 100 ticks)
  char last_error[256] = {0};
};

class PacedSimulation {
 public:
  /// @throws std::invalid_argument for inconsistent rates
  PacedSimulation(std::unique_ptr<Simulation> sim, SpeedArbiter& speed, PacedOptions options);
  ~PacedSimulation();
  PacedSimulation(const PacedSimulation&) = delete;
  PacedSimulation& operator=(const PacedSimulation&) = delete;

  /// Starts the thread; the report says what real-time set-up held.
  RealtimeSetupReport start();
  void stop();

  void set_mode(RunMode m);
  /// Parks the loop, resets the model to its quasi-static start at the present model time,
  /// clears a solver error, and resumes. False if the model cannot reset.
  bool reset();
  /// Parks the loop, runs f on the caller's thread with the Simulation, resumes.
  void with_parked(const std::function<void(Simulation&)>& f);
  /// Replaces the running model by `next` (a reloaded configuration), which takes over at the
  /// present model time, cam angle and speed. Refused (the running model untouched) when its
  /// outputs are laid out differently (other elements or shaft nodes: the ring's slots and the
  /// topics are sized for them) or it cannot take over. Returns "" or the reason.
  std::string replace(std::unique_ptr<Simulation> next);
  /// Live oil temperature [K], applied by the loop on its next tick.
  void set_oil_temperature(double temperature_K) { oil_command_K_.store(temperature_K, std::memory_order_release); }

  /// A scenario's model actions (speed, ramp, oil temperature, pause, reset, valve
  /// deactivation), each applied by the loop before the first sample at or after its time (or
  /// after the sample that completes its cam cycle), so that a run is reproducible; its faults
  /// belong to the CAN bridge (CanBridge::schedule_faults, with the same origin). Before
  /// start() its times count from the run's start; on a running loop (parked for it) from the
  /// model time and cam cycles it stands at, which it returns; it replaces any earlier one.
  /// @throws std::invalid_argument naming the action (file:line): an element the run does not
  ///         drive, a deactivation the model cannot do
  config::ScenarioTime::Origin set_scenario(const config::Scenario& scenario);
  /// A scenario's reset stops the loop at its sample until the owner's thread does it (a reset
  /// allocates): call this from the consumer loop. True when it reset.
  bool service_scenario();
  /// The model time at which scenario action k (file order) was applied; NaN while it waits.
  double scenario_applied_at(std::size_t k) const;
  std::size_t scenario_actions() const { return scenario_size_; }

  SpscRing<StampedSample>& ring() { return *ring_; }
  const model::OutputLayout& layout() const { return layout_; }
  PacedStatus status() const;
  const PacedOptions& options() const { return options_; }
  /// Called by the loop after it reads the allocation-sensitive state each tick; for tests.
  std::uint64_t ticks() const { return ticks_.load(std::memory_order_relaxed); }

 private:
  void run();
  void tick(double deadline_s);
  void park_if_requested();
  void anchor(double now_s);
  bool produce(std::uint64_t index);
  /// Scenario actions due before sample `index`; false when one holds the loop (pause, reset).
  bool apply_scenario(std::uint64_t index);
  void command_model(double t, double target_rad_s, double ramp_rad_s2, SpeedSource source);
  void publish_status(double now_s);

  std::unique_ptr<Simulation> sim_;
  SpeedArbiter& speed_;
  PacedOptions options_;
  model::OutputLayout layout_;
  std::unique_ptr<SpscRing<StampedSample>> ring_;
  StampedSample scratch_;  // where a sample goes when the ring is full (realtime mode)
  int samples_per_tick_ = 20;
  double period_s_ = 1e-3;

  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<RunMode> mode_{RunMode::Realtime};
  std::atomic<bool> park_request_{false}, parked_{false};
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<double> oil_command_K_{0.0};  // 0: none yet
  double oil_applied_K_ = 0.0;
  double last_angle_rad_ = 0.0;
  RealtimeSetupReport setup_report_;
  std::atomic<bool> started_{false};

  // Scenario (built before start, read by the RT thread; applied_at_ is written by it).
  struct LoopAction {
    config::ScenarioActionKind kind;
    double at = 0.0, speed_rad_s = 0.0, ramp_rad_s2 = 0.0, temperature_K = 0.0;
    std::uint64_t pause_ticks = 0;
    std::vector<std::size_t> elements;
    std::size_t index = 0;  // in the scenario's actions
  };
  std::vector<LoopAction> by_time_, by_cycle_;  // each in order of its trigger
  std::size_t next_by_time_ = 0, next_by_cycle_ = 0, scenario_size_ = 0;
  std::unique_ptr<std::atomic<double>[]> applied_at_;
  std::uint64_t pause_ticks_left_ = 0;
  std::atomic<bool> reset_due_{false};
  CamCycleCounter cycles_;
  // The speed command in force, from whichever source (re-applied after the loop was parked,
  // the restart speed of a reset).
  double command_target_rad_s_ = 0.0, command_ramp_rad_s2_ = 0.0;
  bool reapply_command_ = false;

  // Loop state (RT thread only).
  std::uint64_t next_index_ = 1;  // next sample to integrate (0 is the start, pushed at start)
  double anchor_wall_s_ = 0.0;    // monotonic time at which ...
  std::uint64_t anchor_index_ = 0;  // ... the loop stood at this sample
  double stamp_origin_s_ = 0.0;   // CLOCK_REALTIME of model time 0
  double start_wall_s_ = 0.0, start_model_s_ = 0.0;
  std::uint64_t applied_speed_seq_ = ~0ull;
  RunMode last_mode_ = RunMode::Realtime;
  OverloadMonitor monitor_;
  PacedStatus local_;  // the RT thread's working copy

  // Status hand-over: the RT thread copies local_ here when try_lock succeeds (it never
  // waits: a reader holding the lock costs it one tick's update).
  mutable std::mutex status_mutex_;
  PacedStatus shared_;
};

}  // namespace valvetrain_hil::runtime
