#include "reduction_arguments.h"

#include <cmath>

namespace valvetrain_hil::cli {

void apply_reduction_arguments(const Arguments& args, model::RealtimeModelOptions& o) {
  o.cutoff_hz = args.number("--cutoff-hz", 0.0).value_or(o.cutoff_hz);
  if (const auto support = args.number("--shaft-support", -HUGE_VAL)) {
    if (!(*support >= 1.0))
      throw UsageError("--shaft-support " + *args.value("--shaft-support") + ": expected 1 or more (1: no support modes)");
    o.shaft_support_factor = *support;
  }
}

}  // namespace valvetrain_hil::cli
