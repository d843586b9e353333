// Reading YAML maps field by field while collecting precise messages (private to
// src/config). Each MapReader remembers which keys were read, so that the keys nobody
// asked for are reported as unknown when it is finished.
#pragma once

#include "valvetrain_hil/config/config_error.h"

#include <yaml-cpp/yaml.h>

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace valvetrain_hil::config::detail {

/// Collects messages for one file.
class Diagnostics {
 public:
  explicit Diagnostics(std::string file) : file_(std::move(file)) {}
  void error(const YAML::Mark& mark, const std::string& path, const std::string& text);
  void warning(const YAML::Mark& mark, const std::string& path, const std::string& text);
  const std::vector<ConfigMessage>& errors() const { return errors_; }
  const std::vector<ConfigMessage>& warnings() const { return warnings_; }
  const std::string& file() const { return file_; }

 private:
  ConfigMessage make(ConfigMessage::Severity s, const YAML::Mark& m, const std::string& path,
                     const std::string& text) const;
  std::string file_;
  std::vector<ConfigMessage> errors_;
  std::vector<ConfigMessage> warnings_;
};

/// A configuration file's whole text, at most kMaxConfigBytes (engine_loader.h).
/// @throws ConfigError naming the file: missing, a directory, unreadable, too large
std::string read_config_text(const std::string& path);

/// The document of a file's text: its nesting checked first (no deeper than 64 levels: yaml-cpp
/// recurses), then parsed. @throws ConfigError with the place of a syntax error
YAML::Node parse_document(const std::string& text, Diagnostics& diag);

/// An admissible range of a number and the words that say what was expected.
struct Range {
  double lo = -INFINITY;
  double hi = INFINITY;
  bool lo_open = false;
  bool hi_open = false;
  const char* expected = "a finite number";

  bool contains(double v) const;
};
Range positive();            ///< (0, inf)
Range non_negative();        ///< [0, inf)
Range any_finite();          ///< (-inf, inf)
Range damping_ratio();       ///< [0, 1)
Range open_interval(double lo, double hi, const char* expected);

/// Formats a number for a message (shortest round-trip-ish, %.6g).
std::string fmt(double v);

class MapReader {
 public:
  /// Reports an error (and reads nothing) if `node` is not a map.
  MapReader(const YAML::Node& node, std::string path, Diagnostics& diag);
  ~MapReader() = default;
  MapReader(const MapReader&) = delete;
  MapReader& operator=(const MapReader&) = delete;

  bool is_map() const { return is_map_; }
  const std::string& path() const { return path_; }
  std::string path_of(const std::string& key) const;
  YAML::Mark mark() const { return node_.Mark(); }
  bool has(const std::string& key) const;

  /// Required number in range; NaN (and an error) when missing or bad.
  double number(const std::string& key, const Range& range);
  /// Optional number: `fallback` when the key is absent.
  double number_or(const std::string& key, const Range& range, double fallback);
  /// Required integer in [lo, hi].
  int integer(const std::string& key, int lo, int hi);
  int integer_or(const std::string& key, int lo, int hi, int fallback);
  /// Required non-empty string.
  std::string string(const std::string& key);
  /// Required string out of `choices`.
  std::string choice(const std::string& key, const std::vector<std::string>& choices);
  /// Optional true / false: `fallback` when the key is absent.
  bool boolean_or(const std::string& key, bool fallback);
  /// A sub-node (marked as read). Missing and required: error, returns an undefined node.
  YAML::Node child(const std::string& key, bool required = true);
  /// A required sequence of finite numbers; empty on error.
  std::vector<double> number_list(const std::string& key, const Range& range);

  /// Reports every key that was not read as unknown, naming the known ones.
  void finish(const std::vector<std::string>& also_allowed = {});

  Diagnostics& diag() { return diag_; }

 private:
  std::optional<double> read_number(const YAML::Node& n, const std::string& path,
                                    const Range& range);
  YAML::Node get(const std::string& key, bool required);

  YAML::Node node_;
  std::string path_;
  Diagnostics& diag_;
  bool is_map_ = false;
  std::set<std::string> read_;
};

/// Parses a scalar as a finite double; nullopt if it is not one.
std::optional<double> as_finite_double(const YAML::Node& n);

}  // namespace valvetrain_hil::config::detail
