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

}  // namespace valvetrain_hil::cli
