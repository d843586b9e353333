// A number as a message shows it (%g): "9000", not std::to_string's "9000.000000".
#pragma once

#include <cstdio>
#include <string>

namespace valvetrain_hil::sensors::detail {

inline std::string number_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace valvetrain_hil::sensors::detail
