// Messages about a configuration file, each pinned to a file, line, column and key path.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace valvetrain_hil::config {

struct ConfigMessage {
  enum class Severity { Error, Warning };
  Severity severity = Severity::Error;
  std::string file;
  int line = 0;    ///< 1-based; 0 when unknown
  int column = 0;  ///< 1-based; 0 when unknown
  std::string key_path;  ///< e.g. "camshaft.journals[1].position_m"
  std::string text;      ///< what is wrong and what was expected

  /// "file:line:col: error: key.path: text" (the GCC layout editors jump to).
  std::string format() const;
};

/// Thrown when a configuration has at least one error; carries all of them.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<ConfigMessage> messages);
  const std::vector<ConfigMessage>& messages() const { return messages_; }

 private:
  std::vector<ConfigMessage> messages_;
};

}  // namespace valvetrain_hil::config
