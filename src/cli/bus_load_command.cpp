// valvetrain bus-load: the expected load of our frames on the bus for a profile, its rates and
// the number of elements, with worst-case bit stuffing (runtime/can_profile.h), and whether it
// is within the limit (exit 2 and the frames to slow down when not).
#include "arguments.h"
#include "can_arguments.h"
#include "commands.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <string>

namespace valvetrain_hil::cli {

namespace {
const std::string kHelp = std::string(
    "usage: valvetrain bus-load [--elements N] [--json] [profile options]\n"
    "  --elements N           elements on the bus (default 8)\n"
    "  --json                 the table as JSON\n") + kCanProfileHelp;
}  // namespace

int run_bus_load(const std::vector<std::string>& argv) {
  if (!argv.empty() && (argv[0] == "--help" || argv[0] == "-h")) {
    std::fputs(kHelp.c_str(), stdout);
    return 0;
  }
  std::vector<std::string> options = can_profile_options();
  options.push_back("--elements");
  const Arguments args(argv, options, {"--json"});
  if (!args.positional().empty()) throw UsageError("bus-load takes no positional argument\n" + kHelp);
  const runtime::CanProfile p = can_profile(args);
  const auto elements = static_cast<std::size_t>(args.number("--elements", 0.5).value_or(8.0));
  const runtime::BusLoad load = runtime::bus_load(p, elements);
  if (args.flag("--json")) {
    nlohmann::json j;
    j["profile"] = p.name();
    j["nominal_bitrate"] = p.nominal_bitrate;
    j["data_bitrate"] = p.data_bitrate;
    j["elements"] = elements;
    j["total"] = load.total;
    j["limit"] = p.load_limit;
    for (const auto& f : load.frames)
      j["frames"].push_back({{"name", f.name}, {"bytes", f.bytes}, {"rate_hz", f.rate_hz}, {"time_s", f.time_s},
                             {"load", f.load}});
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s profile, %g/%g Mbit/s, %zu element(s), worst-case bit stuffing\n\n", p.name(),
                p.nominal_bitrate / 1e6, p.data_bitrate / 1e6, elements);
    std::printf("| frame | bytes | frames/s | time on the bus | load |\n|---|---|---|---|---|\n");
    for (const auto& f : load.frames)
      std::printf("| %s | %d | %g | %.1f us | %.2f %% |\n", f.name.c_str(), f.bytes, f.rate_hz, 1e6 * f.time_s,
                  100.0 * f.load);
    std::printf("| all | | | | %.1f %% (limit %.0f %%) |\n", 100.0 * load.total, 100.0 * p.load_limit);
  }
  try {
    runtime::check_bus_load(p, elements);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "valvetrain bus-load: %s\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace valvetrain_hil::cli
