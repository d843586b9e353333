// A scenario: a file of time-stamped (model time) or cam-cycle-stamped actions for a run on the
// bench bus: speed set-points and ramps, oil temperature, pause, reset, valve deactivation, and
// the injected output faults of the CAN side (runtime/output_faults.h). `valvetrain run
// --scenario FILE` and the node (~scenario_file, ~run_scenario) play it; the model's actions
// run in the paced loop at the sample they fall on and the faults in the CAN bridge at the
// sample they fall on, so the same scenario, configuration and seed give the same frames
// (README, "Scenario files"). This is the file's content, checked; the runtime plays it.
#pragma once

#include "valvetrain_hil/config/config_error.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace valvetrain_hil::config {

/// When an action happens or how long a fault lasts: seconds of model time or cam cycles
/// (revolutions of the input end since the run started).
struct ScenarioTime {
  double value = 0.0;
  bool cycles = false;
  /// Where a scenario's times count from: the model time and cam cycles at which it started.
  struct Origin {
    double model_time_s = 0.0, cam_cycles = 0.0;
  };
  ScenarioTime after(const Origin& o) const { return {value + (cycles ? o.cam_cycles : o.model_time_s), cycles}; }
};

enum class OutputFaultKind : std::uint8_t {
  HeartbeatStop,  ///< vt_status not sent
  FreezeCounter,  ///< the alive counter stays at its value, the CRC is recomputed (valid)
  BadCrc,         ///< the CRC byte corrupted
  Delay,          ///< the frame sent delay_s later (model time)
  Drop,           ///< the frame not sent
  WrongLength,    ///< the frame sent shorter (or with `length` bytes)
  BusLoad,        ///< filler frames taking `load` of the bus
  Silence,        ///< nothing sent at all
};
const char* to_string(OutputFaultKind k);
/// Every kind's name, in the order of the enum ("heartbeat_stop", ...).
const std::vector<std::string>& output_fault_names();

struct OutputFaultSpec {
  OutputFaultKind kind = OutputFaultKind::Drop;
  /// The frame it acts on, by its DBC name; empty: the kind's default (vt_status for
  /// heartbeat_stop, the cam state frame for the others; all frames for silence; the filler's
  /// own identifier for bus_load).
  std::string frame;
  ScenarioTime duration{INFINITY, false};  ///< from the moment it starts
  double rate = 1.0;   ///< share of the frames hit (seeded, reproducible); 1: every one
  bool once = false;   ///< only the first frame in the window
  double delay_s = 0.0;
  int length = -1;     ///< wrong_length: bytes sent; -1: the next valid length below the frame's
  double load = 0.0;   ///< bus_load: share of the bus (0, 1)
  std::uint32_t filler_id = 0x7F0;  ///< bus_load's frame identifier (lowest priority: high ID)
};

enum class ScenarioActionKind : std::uint8_t { Speed, Ramp, OilTemperature, Pause, Reset, Deactivate, Activate, Fault };

struct ScenarioAction {
  ScenarioActionKind kind = ScenarioActionKind::Speed;
  ScenarioTime at;
  double speed_rad_s = 0.0;     ///< Speed, Ramp: the target
  double ramp_rad_s2 = 0.0;     ///< Ramp: the rate; Speed: 0 (the loop's live ramp)
  double temperature_K = 0.0;   ///< OilTemperature
  double pause_s = 0.0;         ///< Pause: wall-clock (loop) seconds the model holds
  std::vector<std::string> elements;  ///< Deactivate, Activate
  OutputFaultSpec fault;        ///< Fault
  std::string where;            ///< "file:line" for messages and the fault log
};

struct Scenario {
  std::string file, name;
  std::uint64_t seed = 0;
  std::vector<std::string> elements;  ///< empty: the run's own active elements
  double end_s = NAN;                 ///< model time at which the run stops; NaN: no end
  std::vector<ScenarioAction> actions;  ///< in file order
};

/// @param engine_elements the engine's element names (the actions' elements are checked
///        against them)
/// @throws ConfigError naming the file, line, key and what was expected
Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& engine_elements);
Scenario load_scenario_text(const std::string& text, const std::string& label,
                            const std::vector<std::string>& engine_elements);

}  // namespace valvetrain_hil::config
