// valvetrain bench-stub --can IFACE: a stand-in bench controller on the bus (runtime/
// bench_controller_stub.h): it checks the simulator's heartbeat and cam state, answers with
// bench_status at 10 Hz and prints every change of its alarms with the wall-clock time. The
// example integration test runs it against a scenario; a user's own controller takes its place.
#include "arguments.h"
#include "commands.h"
#include "valvetrain_hil/can/socketcan_bus.h"
#include "valvetrain_hil/runtime/bench_controller_stub.h"
#include "valvetrain_hil/runtime/clocks.h"

#include <csignal>
#include <cstdio>
#include <thread>

namespace valvetrain_hil::cli {

namespace {
const char* const kHelp =
    "usage: valvetrain bench-stub --can IFACE [--duration S] [--heartbeat-timeout-ms T]\n"
    "                             [--cam-state-timeout-ms T] [--latch-ms T]\n"
    "A stand-in bench controller: checks vt_status (the heartbeat) and vt_cam_state for their\n"
    "timeouts, lengths, CRCs and alive counters, sends bench_status at 10 Hz with its alarms, and\n"
    "prints each alarm change as 'ALARM <wall time> <name> 0|1'.\n"
    "  --heartbeat-timeout-ms T   no valid vt_status this long: heartbeat_lost (default 300)\n"
    "  --cam-state-timeout-ms T   no valid vt_cam_state this long: cam_state_late (default 20)\n"
    "  --latch-ms T               a bad CRC or counter stays alarmed this long (default 100)\n"
    "  --duration S               wall-clock seconds (default: until SIGINT or SIGTERM)\n";
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int run_bench_stub(const std::vector<std::string>& argv) {
  if (!argv.empty() && (argv[0] == "--help" || argv[0] == "-h")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const Arguments args(argv, {"--can", "--duration", "--heartbeat-timeout-ms", "--cam-state-timeout-ms", "--latch-ms"}, {});
  if (!args.has("--can")) throw UsageError(std::string("--can IFACE is required\n") + kHelp);
  runtime::BenchControllerStubOptions o;
  o.heartbeat_timeout_s = 1e-3 * args.number("--heartbeat-timeout-ms", 1.0).value_or(1e3 * o.heartbeat_timeout_s);
  o.cam_state_timeout_s = 1e-3 * args.number("--cam-state-timeout-ms", 1.0).value_or(1e3 * o.cam_state_timeout_s);
  o.latch_s = 1e-3 * args.number("--latch-ms", 1.0).value_or(1e3 * o.latch_s);
  const double duration = args.number("--duration", 0.0).value_or(0.0);
  std::unique_ptr<can::SocketCanBus> bus;
  try {
    can::SocketCanOptions co;
    co.receive_ids = {0x100, 0x1F0};  // vt_cam_state, vt_status
    bus = std::make_unique<can::SocketCanBus>(*args.value("--can"), co);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "valvetrain bench-stub: %s\n", e.what());
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  runtime::BenchControllerStub stub(o);
  const double t0 = runtime::realtime_s();
  std::uint64_t sent = 0;
  while (!g_stop && (duration <= 0.0 || runtime::realtime_s() - t0 < duration)) {
    for (can::CanFrame f; bus->receive(f);) stub.on_frame(f);
    can::CanFrame out;
    if (stub.poll(runtime::realtime_s(), out) && bus->send(out) == can::SendResult::Sent) ++sent;
    for (const auto& e : stub.take_events()) std::printf("ALARM %.6f %s\n", e.time_s, e.text.c_str());
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const auto& s = stub.status();
  std::printf("bench-stub: %u frames checked, %u faults seen, %llu bench_status sent\n", s.frames_checked, s.faults_seen,
              static_cast<unsigned long long>(sent));
  return 0;
}

}  // namespace valvetrain_hil::cli
