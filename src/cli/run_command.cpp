// valvetrain run CONFIG --can IFACE: the simulator on a CAN bus without ROS. The real-time model
// runs paced to the wall clock (runtime::PacedSimulation) and its outputs go on the bus as the
// frames of config/valvetrain_hil.dbc (runtime::CanBridge); the bench's speed and commands come
// back. Stops after --duration or at SIGINT / SIGTERM, printing what was sent and received.
#include "arguments.h"
#include "candump_sink.h"
#include "commands.h"
#include "engine_arguments.h"
#include "valvetrain_hil/can/socketcan_bus.h"
#include "valvetrain_hil/output/atomic_file.h"
#include "valvetrain_hil/runtime/can_bridge.h"
#include "valvetrain_hil/runtime/clocks.h"
#include "valvetrain_hil/runtime/paced_simulation.h"

#include <csignal>
#include <cstdio>
#include <ctime>
#include <thread>

namespace valvetrain_hil::cli {

namespace {
const char* const kHelp =
    "usage: valvetrain run CONFIG --can IFACE [--duration S] [--cam-rpm RPM] [--active In.2,Ex.2]\n"
    "                      [--mode realtime|fast] [--log FILE.candump]\n"
    "  --can IFACE            SocketCAN interface (can0, vcan0), CAN FD\n"
    "  --duration S           wall-clock seconds to run (default: until SIGINT or SIGTERM)\n"
    "  --cam-rpm RPM          start speed until the bench speed frame takes over (default 700)\n"
    "  --active LIST          elements to drive (default: the config's active_elements)\n"
    "  --mode NAME            realtime (default, paced to the wall clock) or fast\n"
    "  --log FILE.candump     every frame sent and received, candump -l format\n";

using runtime::realtime_s;
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int run_run(const std::vector<std::string>& argv) {
  if (!argv.empty() && (argv[0] == "--help" || argv[0] == "-h")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const Arguments args(argv, {"--can", "--duration", "--cam-rpm", "--active", "--mode", "--log"}, {});
  if (args.positional().size() != 1) throw UsageError(std::string("expected one CONFIG\n") + kHelp);
  if (!args.has("--can")) throw UsageError(std::string("--can IFACE is required\n") + kHelp);
  const auto loaded = load_engine_reporting(args.positional()[0]);
  if (!loaded) return 2;
  const auto active = active_elements(args, *loaded);
  const double rpm = args.number("--cam-rpm", 0.0).value_or(700.0);
  const double duration = args.number("--duration", 0.0).value_or(0.0);
  runtime::PacedOptions o;
  try {
    o.mode = runtime::run_mode_from_name(args.value("--mode").value_or("realtime"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--mode: ") + e.what());
  }
  const std::string iface = *args.value("--can");
  std::unique_ptr<can::SocketCanBus> bus;
  try {
    can::SocketCanOptions co;
    co.receive_ids = {0x200, 0x201};  // bench_speed, bench_command (config/valvetrain_hil.dbc)
    bus = std::make_unique<can::SocketCanBus>(iface, co);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "valvetrain run: %s\n", e.what());
    return 2;
  }
  const double w = rpm * M_PI / 30.0;
  runtime::SpeedArbiter speed(w);
  runtime::PacedSimulation loop(runtime::make_simulation(runtime::ModelKind::Realtime, loaded->engine, active,
                                                         model::SpeedProfile::constant(w), solver::Settings()),
                                speed, o);
  std::unique_ptr<output::AtomicFile> log_file;
  std::FILE* log = nullptr;
  if (args.has("--log")) {
    log_file = std::make_unique<output::AtomicFile>(*args.value("--log"));
    log = std::fopen(log_file->temporary_path().c_str(), "w");
    if (!log) {
      std::fprintf(stderr, "valvetrain run: cannot create %s\n", log_file->temporary_path().c_str());
      return 1;
    }
  }
  runtime::CanBridge bridge(loop, speed, *bus, runtime::CanBridgeOptions(), [&](const can::CanFrame& f, bool sent) {
    if (log) write_candump_line(log, sent ? realtime_s() : f.receive_time_s, iface, f);
  });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto report = loop.start();
  for (const auto& r : report.refused) std::fprintf(stderr, "valvetrain run: real-time set-up refused: %s\n", r.c_str());
  std::fprintf(stderr, "valvetrain run: %zu element(s) on %s, %s mode\n", active.size(), iface.c_str(),
               runtime::to_string(o.mode));
  const double t0 = realtime_s();
  while (!g_stop && (duration <= 0.0 || realtime_s() - t0 < duration)) {
    bridge.poll(realtime_s());
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  loop.stop();
  bridge.poll(realtime_s());
  const auto st = loop.status();
  const auto& c = bridge.counts();
  const auto& b = bridge.bench_speed().counts();
  std::printf("valvetrain run: model time %.3f s, deadline misses %llu, ring drops %llu\n", st.model_time_s,
              static_cast<unsigned long long>(st.deadline_misses), static_cast<unsigned long long>(st.ring_drops));
  std::printf("  frames sent %llu, back-pressure %llu, bus down %llu; received %llu, error frames %llu\n",
              static_cast<unsigned long long>(c.sent), static_cast<unsigned long long>(c.backpressure),
              static_cast<unsigned long long>(c.bus_down), static_cast<unsigned long long>(c.received),
              static_cast<unsigned long long>(c.error_frames));
  std::printf("  bench speed: %llu accepted, %llu bad CRC, %llu bad counter, %llu wrong length, %llu timeouts\n",
              static_cast<unsigned long long>(b.accepted), static_cast<unsigned long long>(b.bad_crc),
              static_cast<unsigned long long>(b.bad_counter), static_cast<unsigned long long>(b.wrong_length),
              static_cast<unsigned long long>(b.timeouts));
  if (log) {
    const bool ok = std::fclose(log) == 0;
    if (!ok) {
      std::fprintf(stderr, "valvetrain run: cannot write the log\n");
      return 1;
    }
    log_file->commit();
  }
  return 0;
}

}  // namespace valvetrain_hil::cli
