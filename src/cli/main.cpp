// valvetrain: offline command-line tool (no ROS master needed).
#include "arguments.h"
#include "commands.h"
#include "valvetrain_hil/output/provenance.h"

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {
const char* kUsage =
    "usage: valvetrain COMMAND [ARGS]\n"
    "\n"
    "commands:\n"
    "  check CONFIG             validate an engine description; exit 0, or 2 with messages\n"
    "  simulate CONFIG --cam-rpm RPM --duration S --out FILE.bag|FILE.csv [...]\n"
    "                           offline run, as fast as it goes (simulate --help)\n"
    "  modes CONFIG [--json] [--camshaft-only] [--export-matrices DIR]\n"
    "                           natural frequencies of the linearised system (modes --help)\n"
    "  run CONFIG --can IFACE [--duration S] [--log FILE.candump]\n"
    "                           the real-time model paced to the wall clock on a CAN bus,\n"
    "                           without ROS (run --help)\n"
    "  bus-load [--can-profile fd|classic] [--elements N]\n"
    "                           expected CAN bus load of our frames (bus-load --help)\n"
    "  compare --measured BAG --simulated BAG --report DIR\n"
    "                           a bench recording against a simulation (compare --help)\n"
    "  sweep CONFIG --cam-rpm FROM:TO:STEP --out DIR\n"
    "                           a speed sweep: Campbell, waterfall, peaks against speed (sweep --help)\n"
    "  sensors SENSORS.yaml --config CONFIG [--response DIR]\n"
    "                           check and list virtual sensors, their frequency responses (sensors --help)\n"
    "  bench-stub --can IFACE   a stand-in bench controller: checks our heartbeat and cam state,\n"
    "                           answers with bench_status (bench-stub --help)\n"
    "  version                  print the version and git revision\n";
}

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  using namespace valvetrain_hil;
  try {
    if (command == "check") return cli::run_check(args);
    if (command == "simulate") return cli::run_simulate(args);
    if (command == "modes") return cli::run_modes(args);
    if (command == "run") return cli::run_run(args);
    if (command == "bus-load") return cli::run_bus_load(args);
    if (command == "compare") return cli::run_compare(args);
    if (command == "sweep") return cli::run_sweep(args);
    if (command == "sensors") return cli::run_sensors(args);
    if (command == "bench-stub") return cli::run_bench_stub(args);
    if (command == "version") {
      std::printf("valvetrain_hil %s (git %s)\n", output::package_version(), output::git_revision());
      return 0;
    }
    std::fprintf(stderr, "valvetrain: unknown command '%s'\n\n%s", command.c_str(), kUsage);
    return 2;
  } catch (const cli::UsageError& e) {
    std::fprintf(stderr, "valvetrain %s: %s\n", command.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "valvetrain %s: error: %s\n", command.c_str(), e.what());
    return 1;
  }
}
