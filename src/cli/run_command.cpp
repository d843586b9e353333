// valvetrain run CONFIG --can IFACE: the simulator on a CAN bus without ROS. The real-time model
// runs paced to the wall clock (runtime::PacedSimulation) and its outputs go on the bus as the
// frames of config/valvetrain_hil.dbc (runtime::CanBridge); the bench's speed, angle and
// commands come back. A scenario (--scenario) drives the model and injects output faults.
// Stops after --duration, at the scenario's end or at SIGINT / SIGTERM, printing what was sent
// and received.
#include "arguments.h"
#include "can_arguments.h"
#include "candump_sink.h"
#include "commands.h"
#include "engine_arguments.h"
#include "valvetrain_hil/can/in_memory_bus.h"
#include "valvetrain_hil/can/socketcan_bus.h"
#include "valvetrain_hil/config/scenario.h"
#include "valvetrain_hil/config/sensor_loader.h"
#include "valvetrain_hil/output/atomic_file.h"
#include "valvetrain_hil/output/csv_sink.h"
#include "valvetrain_hil/runtime/can_bridge.h"
#include "valvetrain_hil/runtime/clocks.h"
#include "valvetrain_hil/runtime/paced_simulation.h"

#include <cmath>
#include <csignal>
#include <limits>
#include <optional>
#include <cstdio>
#include <ctime>
#include <thread>

namespace valvetrain_hil::cli {

namespace {
const std::string kHelp = std::string(
    "usage: valvetrain run CONFIG --can IFACE [--duration S] [--cam-rpm RPM] [--active In.2,Ex.2]\n"
    "                      [--mode realtime|fast] [--cutoff-hz F] [--log FILE.candump] [--csv FILE.csv]\n"
    "                      [--scenario FILE.yaml] [--fault-log FILE.txt] [--phase-lock]\n"
    "  --can IFACE            SocketCAN interface (can0, vcan0), CAN FD; `memory`: no bus, the\n"
    "                         frames go to --log only (a dry run, a scenario's frames on any machine)\n"
    "  --duration S           wall-clock seconds to run (default: until SIGINT or SIGTERM, or the\n"
    "                         scenario's end_s)\n"
    "  --scenario FILE        speed set-points and ramps, oil temperature, pause, reset, valve\n"
    "                         deactivation and injected output faults at model times or cam cycles\n"
    "                         (README, Scenario files); the same file and seed give the same frames\n"
    "  --fault-log FILE       every injected fault's start and end with its model and wall time\n"
    "                         (they are also comment lines in --log)\n"
    "  --sensors FILE         virtual sensors (config/virtual_sensors.yaml): the channels with\n"
    "                         can: true go on the bus as vt_sensor_0..3 (README, Virtual sensors)\n"
    "  --phase-lock           lock the cam angle to the bench's bench_angle frames (README, Phase\n"
    "                         lock to the bench); --phase-gain K [1/s], --phase-max-correction W [rad/s]\n"
    "  --cam-rpm RPM          start speed until the bench speed frame takes over (default 700)\n"
    "  --active LIST          elements to drive (default: the config's active_elements)\n"
    "  --mode NAME            realtime (default, paced to the wall clock) or fast\n"
    "  --cutoff-hz F          the real-time model keeps the modes below F (default 4000; lower is\n"
    "                         cheaper: a slow CPU keeps up)\n"
    "  --log FILE.candump     every frame sent and received, candump -l format\n"
    "  --speed-ratio R        bench motor speed / cam speed (default 2: the motor drives the crank)\n"
    "  --bench-timeout-ms T   bench speed frame missing this long: fallback (default 50)\n"
    "  --fallback NAME        hold, ramp (to zero, default) or stop, when the bench speed is lost\n"
    "  --max-backlog-ms T     overload policy: degraded when the model is this far behind the wall\n"
    "                         clock (default 10)\n"
    "  --max-consecutive-misses N  ... or after N ticks in a row past their deadline (default 10)\n"
    "  --csv FILE.csv         the model samples the frames are made of (valvetrain simulate's columns)\n"
    "  --csv-every N          every N-th sample only (default 1: all 20 000 per second)\n") +
    kCanProfileHelp;

using runtime::realtime_s;

std::string describe(const config::ScenarioAction& a) {
  using K = config::ScenarioActionKind;
  char text[160];
  switch (a.kind) {
    case K::Speed: std::snprintf(text, sizeof text, "speed %.1f r/min", a.speed_rad_s * 30.0 / M_PI); break;
    case K::Ramp:
      std::snprintf(text, sizeof text, "ramp to %.1f r/min at %.1f r/min/s", a.speed_rad_s * 30.0 / M_PI,
                    a.ramp_rad_s2 * 30.0 / M_PI);
      break;
    case K::OilTemperature: std::snprintf(text, sizeof text, "oil temperature %.1f C", a.temperature_K - 273.15); break;
    case K::Pause: std::snprintf(text, sizeof text, "pause %.3f s", a.pause_s); break;
    case K::Reset: std::snprintf(text, sizeof text, "reset"); break;
    case K::Deactivate:
    case K::Activate: {
      std::string names;
      for (const auto& e : a.elements) names += (names.empty() ? "" : ",") + e;
      std::snprintf(text, sizeof text, "%s %s", a.kind == K::Deactivate ? "deactivate" : "activate", names.c_str());
      break;
    }
    case K::Fault: std::snprintf(text, sizeof text, "fault %s", config::to_string(a.fault.kind)); break;
  }
  return std::string(text) + " (" + a.where + ")";
}
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int run_run(const std::vector<std::string>& argv) {
  if (!argv.empty() && (argv[0] == "--help" || argv[0] == "-h")) {
    std::fputs(kHelp.c_str(), stdout);
    return 0;
  }
  std::vector<std::string> options = can_profile_options();
  for (const char* o : {"--can", "--duration", "--cam-rpm", "--active", "--mode", "--log", "--cutoff-hz", "--csv",
                                 "--speed-ratio", "--bench-timeout-ms", "--fallback", "--csv-every",
                        "--max-backlog-ms", "--max-consecutive-misses", "--scenario", "--fault-log",
                        "--phase-gain", "--phase-max-correction", "--sensors"})
    options.push_back(o);
  const Arguments args(argv, options, {"--phase-lock"});
  if (args.positional().size() != 1) throw UsageError("expected one CONFIG\n" + kHelp);
  if (!args.has("--can")) throw UsageError("--can IFACE is required\n" + kHelp);
  runtime::CanBridgeOptions bridge_options;
  bridge_options.profile = can_profile(args);
  const auto loaded = load_engine_reporting(args.positional()[0]);
  if (!loaded) return 2;
  std::optional<config::Scenario> scenario;
  if (const auto file = args.value("--scenario")) {
    try {
      std::vector<std::string> names;
      for (const auto& cam : loaded->engine.cams) names.push_back(cam.name);
      scenario = config::load_scenario_file(*file, names);
    } catch (const config::ConfigError& e) {
      for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.format().c_str());
      return 2;
    }
    if (!scenario->elements.empty() && args.has("--active"))
      throw UsageError("--active and the scenario's elements both name the elements: give one");
  }
  const auto active = scenario && !scenario->elements.empty() ? scenario->elements : active_elements(args, *loaded);
  bridge_options.phase_lock = args.flag("--phase-lock");
  if (bridge_options.phase_lock) bridge_options.profile.rates.bench_angle_hz = 1000.0;
  auto& pl = bridge_options.phase_lock_options;
  pl.gain_1_s = args.number("--phase-gain", 0.0).value_or(pl.gain_1_s);
  pl.max_correction_rad_s = args.number("--phase-max-correction", 0.0).value_or(pl.max_correction_rad_s);
  if (scenario) bridge_options.fault_seed = scenario->seed;
  if (const auto file = args.value("--sensors")) {
    try {
      for (const auto& c : config::load_sensors_file(*file, active, runtime::PacedOptions().sample_rate_hz))
        if (c.on_can) {
          bridge_options.can_sensors.push_back(c);
          bridge_options.profile.rates.sensor_hz.push_back(c.output_rate_hz);
        }
    } catch (const config::ConfigError& e) {
      for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.format().c_str());
      return 2;
    }
    if (bridge_options.can_sensors.empty())
      std::fprintf(stderr, "valvetrain run: %s has no channel with can: true: no vt_sensor_* frames\n", file->c_str());
  }
  try {
    runtime::check_bus_load(bridge_options.profile, active.size());
    (void)runtime::can_cadence(bridge_options.profile, runtime::PacedOptions().sample_rate_hz);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "valvetrain run: %s\n", e.what());
    return 2;
  }
  for (const auto& d : runtime::rates_unlike_the_dbc(bridge_options.profile))
    std::fprintf(stderr, "valvetrain run: configured rate: %s\n", d.c_str());
  const double rpm = args.number("--cam-rpm", 0.0).value_or(700.0);
  const double duration = args.number("--duration", 0.0).value_or(0.0);
  runtime::PacedOptions o;
  try {
    o.mode = runtime::run_mode_from_name(args.value("--mode").value_or("realtime"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--mode: ") + e.what());
  }
  // What the bus and the log read: no frame reads the shaft's nodes or the elements' details
  // (Sample::want_element_details) but a sensor's on its element; a CSV log every detail.
  if (!args.has("--csv")) o.shaft_nodes_every = o.element_details_every = std::numeric_limits<int>::max();
  o.element_details_always = sensors::elements_read_in_detail(bridge_options.can_sensors, active);
  o.overload.max_backlog_s = args.number("--max-backlog-ms", 0.0).value_or(1e3 * o.overload.max_backlog_s) * 1e-3;
  o.overload.max_consecutive_misses = static_cast<int>(
      args.number("--max-consecutive-misses", 0.5).value_or(o.overload.max_consecutive_misses));
  const std::string iface = *args.value("--can");
  std::unique_ptr<can::SocketCanBus> socket_bus;
  can::InMemoryBus memory_bus;
  if (iface != "memory") {
    try {
      can::SocketCanOptions co;
      co.receive_ids = {0x200, 0x201, 0x202, 0x203};  // bench_speed, _command, _angle, _status (the DBC)
      co.fd = bridge_options.profile.kind == runtime::CanBusKind::Fd;
      socket_bus = std::make_unique<can::SocketCanBus>(iface, co);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "valvetrain run: %s\n", e.what());
      return 2;
    }
  }
  can::CanBus& bus = socket_bus ? static_cast<can::CanBus&>(*socket_bus) : memory_bus.a();
  const double w = rpm * M_PI / 30.0;
  runtime::SpeedArbiter speed(w);
  model::RealtimeModelOptions realtime;
  realtime.cutoff_hz = args.number("--cutoff-hz", 0.0).value_or(realtime.cutoff_hz);
  runtime::PacedSimulation loop(runtime::make_simulation(runtime::ModelKind::Realtime, loaded->engine, active,
                                                         model::SpeedProfile::constant(w), solver::Settings(),
                                                         realtime),
                                speed, o);
  try {
    if (scenario) loop.set_scenario(*scenario);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "valvetrain run: %s\n", e.what());
    return 2;
  }
  std::unique_ptr<output::CsvSink> csv;
  if (args.has("--csv")) {
    csv = std::make_unique<output::CsvSink>(*args.value("--csv"),
                                            static_cast<int>(args.number("--csv-every", 0.5).value_or(1.0)));
    auto prov = output::make_provenance(loop.layout(), args.positional()[0], loaded->content_sha256, loaded->engine.name,
                                        o.sample_rate_hz, "realtime");
    for (const auto& d : runtime::rates_unlike_the_dbc(bridge_options.profile)) prov.notes.push_back("CAN: " + d);
    csv->begin(loop.layout(), prov);
  }
  // The logs are written to a temporary and committed at the end (a run cut short leaves none).
  const auto open_log = [&](const char* option, std::unique_ptr<output::AtomicFile>& file) -> std::FILE* {
    if (!args.has(option)) return nullptr;
    file = std::make_unique<output::AtomicFile>(*args.value(option));
    std::FILE* f = std::fopen(file->temporary_path().c_str(), "w");
    if (!f) throw std::runtime_error("cannot create " + file->temporary_path());
    return f;
  };
  std::unique_ptr<output::AtomicFile> log_file, fault_log_file;
  std::FILE *log = nullptr, *fault_log = nullptr;
  try {
    log = open_log("--log", log_file);
    fault_log = open_log("--fault-log", fault_log_file);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "valvetrain run: %s\n", e.what());
    if (log) std::fclose(log);
    return 1;
  }
  if (fault_log) std::fprintf(fault_log, "# model_time_s wall_time_s event\n");
  auto& bench = bridge_options.bench_speed;
  bench.motor_per_cam = args.number("--speed-ratio", 1e-6).value_or(bench.motor_per_cam);
  bench.timeout_s = args.number("--bench-timeout-ms", 1.0).value_or(1e3 * bench.timeout_s) * 1e-3;
  if (const auto f = args.value("--fallback")) {
    if (*f == "hold")
      bench.fallback = runtime::BenchSpeedFallback::HoldLast;
    else if (*f == "ramp")
      bench.fallback = runtime::BenchSpeedFallback::RampToZero;
    else if (*f == "stop")
      bench.fallback = runtime::BenchSpeedFallback::Stop;
    else
      throw UsageError("--fallback '" + *f + "': expected hold, ramp or stop");
  }

  runtime::CanLog can_log;
  can_log.frame = [&](const can::CanFrame& f, bool sent, const char* fault) {
    if (!log) return;
    if (fault) write_candump_comment(log, std::string("fault ") + fault);
    write_candump_line(log, sent ? realtime_s() : f.receive_time_s, iface, f);
  };
  can_log.note = [&](double model_t, double wall_t, const std::string& text) {
    char stamp[64];
    std::snprintf(stamp, sizeof stamp, "%.6f %.6f ", model_t, wall_t);
    if (log) write_candump_comment(log, std::string(stamp) + text);
    if (fault_log) std::fprintf(fault_log, "%s%s\n", stamp, text.c_str());
    if (text.find(" withheld") == std::string::npos)  // each withheld frame: in the logs only
      std::fprintf(stderr, "valvetrain run: t = %.6f s: %s\n", model_t, text.c_str());
  };
  std::unique_ptr<runtime::CanBridge> bridge_ptr;
  try {
    bridge_ptr = std::make_unique<runtime::CanBridge>(loop, speed, bus, bridge_options, can_log);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "valvetrain run: %s\n", e.what());
    return 2;
  }
  runtime::CanBridge& bridge = *bridge_ptr;
  try {
    if (scenario) bridge.schedule_faults(*scenario);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "valvetrain run: %s\n", e.what());
    return 2;
  }
  const double end_s = scenario ? scenario->end_s : NAN;
  std::size_t next_applied = 0;  // the scenario's model actions, reported as the loop applies them
  auto report_scenario = [&] {
    if (!scenario) return;
    for (; next_applied < scenario->actions.size(); ++next_applied) {
      const auto& a = scenario->actions[next_applied];
      if (a.kind == config::ScenarioActionKind::Fault) continue;  // the bridge's notes say those
      const double t = loop.scenario_applied_at(next_applied);
      if (std::isnan(t) || t > end_s) break;
      can_log.note(t, realtime_s(), "scenario " + describe(a));
    }
  };
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const double started = realtime_s();
  const auto report = loop.start();
  for (const auto& r : report.refused) std::fprintf(stderr, "valvetrain run: real-time set-up refused: %s\n", r.c_str());
  std::fprintf(stderr, "valvetrain run: %zu element(s) on %s (%s profile, bus load %.1f %%), %s mode\n",
               active.size(), iface.c_str(), bridge_options.profile.name(),
               100.0 * runtime::bus_load(bridge_options.profile, active.size()).total, runtime::to_string(o.mode));
  // The samples go to the bus and, with --csv, to the file: the same ones.
  bool ended = false;
  auto drain = [&] {
    loop.service_scenario();
    report_scenario();
    if (!socket_bus)
      for (can::CanFrame f; memory_bus.b().receive(f);) {
      }  // nobody listens on the memory bus: its far end is emptied
    bridge.receive(realtime_s());
    auto& ring = loop.ring();
    for (std::size_t n = ring.size(); n > 0; --n) {  // what is there now: a slow consumer still returns
      const runtime::StampedSample* slot = ring.consumer_slot();
      if (!slot) break;
      // A scenario's end is a sample: the loop may have run ahead of it, those are not sent.
      if (!(slot->sample.time_s > end_s + 1e-12)) {
        bridge.on_sample(*slot);
        if (csv) csv->write(slot->sample);
        if (slot->sample.time_s >= end_s - 1e-12) ended = true;
      }
      ring.pop();
    }
  };
  const double t0 = realtime_s();
  while (!g_stop && !ended && (duration <= 0.0 || realtime_s() - t0 < duration)) {
    drain();
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  loop.stop();
  const double wall = realtime_s() - started;
  drain();
  if (csv) csv->finish();
  const auto st = loop.status();
  const auto& c = bridge.counts();
  const auto& b = bridge.bench_speed().counts();
  std::printf("valvetrain run: model time %.3f s in %.3f s wall time, deadline misses %llu, ring drops %llu\n",
              st.model_time_s, wall, static_cast<unsigned long long>(st.deadline_misses),
              static_cast<unsigned long long>(st.ring_drops));
  std::printf("  frames sent %llu, back-pressure %llu, dropped %llu, bus down %llu; received %llu, error frames %llu, "
              "commands %llu\n",
              static_cast<unsigned long long>(c.sent), static_cast<unsigned long long>(c.backpressure),
              static_cast<unsigned long long>(c.dropped), static_cast<unsigned long long>(c.bus_down),
              static_cast<unsigned long long>(c.received), static_cast<unsigned long long>(c.error_frames),
              static_cast<unsigned long long>(c.commands));
  std::printf("  bench speed: %llu accepted, %llu bad CRC, %llu bad counter, %llu wrong length, %llu timeouts\n",
              static_cast<unsigned long long>(b.accepted), static_cast<unsigned long long>(b.bad_crc),
              static_cast<unsigned long long>(b.bad_counter), static_cast<unsigned long long>(b.wrong_length),
              static_cast<unsigned long long>(b.timeouts));
  const auto bench_state = bridge.bench_speed().state();
  std::printf("  bench speed at the end: %s; socket reopened %llu time(s)\n",
              bench_state == runtime::BenchSpeedInput::State::Fresh  ? "fresh"
              : bench_state == runtime::BenchSpeedInput::State::Lost ? "lost"
                                                                       : "never seen",
              static_cast<unsigned long long>(socket_bus ? socket_bus->reopens() : 0));
  if (bridge_options.phase_lock) {
    const auto& p = bridge.phase_lock();
    std::printf("  phase lock: %s, phase error %.3f deg, %llu angles, %llu rejected, %llu re-index, %llu losses\n",
                runtime::to_string(p.state()), p.last().phase_error_rad * 180.0 / M_PI,
                static_cast<unsigned long long>(c.angles), static_cast<unsigned long long>(c.angles_rejected),
                static_cast<unsigned long long>(p.counts().reindexes), static_cast<unsigned long long>(p.counts().losses));
  }
  if (scenario)
    std::printf("  scenario %s: %zu fault event(s), %llu frames faulted, %llu withheld; bench status %llu (%llu with an alarm)\n",
                scenario->name.c_str(), bridge.fault_events().size(), static_cast<unsigned long long>(c.faulted),
                static_cast<unsigned long long>(c.withheld), static_cast<unsigned long long>(c.bench_status),
                static_cast<unsigned long long>(c.bench_alarms));
  for (auto& [file, f] : {std::pair{log_file.get(), log}, std::pair{fault_log_file.get(), fault_log}}) {
    if (!f) continue;
    if (std::fclose(f) != 0) {
      std::fprintf(stderr, "valvetrain run: cannot write %s\n", file->temporary_path().c_str());
      return 1;
    }
    file->commit();
  }
  return 0;
}

}  // namespace valvetrain_hil::cli
