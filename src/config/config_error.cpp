#include "valvetrain_hil/config/config_error.h"

#include <sstream>

namespace valvetrain_hil::config {

std::string ConfigMessage::format() const {
  std::ostringstream out;
  out << file;
  if (line > 0) out << ':' << line;
  if (line > 0 && column > 0) out << ':' << column;
  out << ": " << (severity == Severity::Error ? "error" : "warning") << ": ";
  if (!key_path.empty()) out << key_path << ": ";
  out << text;
  return out.str();
}

namespace {
std::string summarise(const std::vector<ConfigMessage>& messages) {
  std::string s;
  for (const auto& m : messages) {
    if (!s.empty()) s += '\n';
    s += m.format();
  }
  return s.empty() ? std::string("invalid configuration") : s;
}
}  // namespace

ConfigError::ConfigError(std::vector<ConfigMessage> messages)
    : std::runtime_error(summarise(messages)), messages_(std::move(messages)) {}

}  // namespace valvetrain_hil::config
