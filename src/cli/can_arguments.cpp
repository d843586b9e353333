#include "can_arguments.h"

#include <cstdio>
#include <stdexcept>

namespace valvetrain_hil::cli {

const std::vector<std::string>& can_profile_options() {
  static const std::vector<std::string> names = {"--can-profile", "--cam-state-hz", "--contact-hz", "--accel-hz",
                                                 "--status-hz", "--bus-load-limit"};
  return names;
}

const char* const kCanProfileHelp =
    "  --can-profile NAME     fd (default: 1/5 Mbit/s, the DBC's rates) or classic (500 kbit/s:\n"
    "                         cam state 200 Hz, contacts 50 Hz, accelerometers 500 Hz)\n"
    "  --cam-state-hz F, --contact-hz F, --accel-hz F, --status-hz F\n"
    "                         frame rates (each must divide the 20 kHz sample rate; accelerometer:\n"
    "                         samples per second and element)\n"
    "  --bus-load-limit X     refuse a bus load above X (default 0.70)\n";

runtime::CanProfile can_profile(const Arguments& args) {
  runtime::CanProfile p;
  try {
    p = runtime::CanProfile::from_name(args.value("--can-profile").value_or("fd"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--can-profile: ") + e.what());
  }
  p.rates.cam_state_hz = args.number("--cam-state-hz", 0.0).value_or(p.rates.cam_state_hz);
  p.rates.contact_hz = args.number("--contact-hz", 0.0).value_or(p.rates.contact_hz);
  p.rates.accel_hz = args.number("--accel-hz", 0.0).value_or(p.rates.accel_hz);
  p.rates.status_hz = args.number("--status-hz", 0.0).value_or(p.rates.status_hz);
  p.load_limit = args.number("--bus-load-limit", 0.0).value_or(p.load_limit);
  return p;
}

std::vector<std::string> rates_unlike_the_dbc(const runtime::CanProfile& p) {
  // The DBC's GenMsgCycleTime of the frames each rate drives (test_can_profile.py checks
  // these against config/valvetrain_hil.dbc).
  const bool fd = p.kind == runtime::CanBusKind::Fd;
  struct Row {
    const char* what;
    double rate, dbc_ms;
  };
  const Row rows[] = {{fd ? "cam state (vt_cam_state)" : "cam state (vt_cam_state_classic, vt_cam_time_classic)",
                       p.rates.cam_state_hz, fd ? 1.0 : 5.0},
                      {"contacts (vt_contact_*)", p.rates.contact_hz, 5.0},
                      {fd ? "accelerometers (vt_accel_*)" : "accelerometers (vt_accel_classic_*)",
                       p.rates.accel_hz / p.accel_batch(), fd ? 3.0 : 6.0},
                      {"status (vt_status)", p.rates.status_hz, 100.0}};
  std::vector<std::string> out;
  for (const Row& r : rows) {
    const double dbc_hz = 1000.0 / r.dbc_ms;
    if (std::abs(r.rate - dbc_hz) > 1e-6 * dbc_hz) {
      char line[200];
      std::snprintf(line, sizeof line, "%s at %g frames/s (the DBC's GenMsgCycleTime: %g ms, %g frames/s)", r.what,
                    r.rate, r.dbc_ms, dbc_hz);
      out.push_back(line);
    }
  }
  return out;
}

}  // namespace valvetrain_hil::cli
