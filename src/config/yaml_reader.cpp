#include "yaml_reader.h"

#include "valvetrain_hil/config/engine_loader.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

namespace valvetrain_hil::config::detail {

std::string read_config_text(const std::string& path) {
  const auto fail = [&](const std::string& text) {
    ConfigMessage m;
    m.file = path;
    m.text = text;
    throw ConfigError({m});
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot open the file for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) fail("cannot read the file (is it a directory?)");
  if (static_cast<std::size_t>(size) > kMaxConfigBytes)
    fail("file is " + std::to_string(size) + " bytes (expected at most " + std::to_string(kMaxConfigBytes) + ")");
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in.read(text.data(), size)) fail("cannot read the file");
  return text;
}

namespace {
/// yaml-cpp parses nesting by recursion (its guard stops the parser at 2000 levels, but building
/// and destroying the node tree recurse too, with frames a sanitizer build makes large): refuse
/// before parsing what no configuration needs, flow collections ([ {) or block sequences
/// (- - -) nested deeper than kMaxNesting on a line, or indentation beyond kMaxIndent.
constexpr int kMaxNesting = 64, kMaxIndent = 512;
void check_nesting(const std::string& text, const std::string& label) {
  const auto fail = [&](const std::string& file, const std::string& what, int line) {
    ConfigMessage m;
    m.file = file;
    m.line = line;
    m.text = what;
    throw ConfigError({m});
  };
  int flow = 0, line = 1, indent = 0, dashes = 0;
  bool line_start = true;
  char quote = 0;
  for (const char c : text) {
    if (c == '\n') {
      if (quote == '\n') quote = 0;
      ++line;
      line_start = true;
      indent = dashes = 0;
      continue;
    }
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (line_start && (c == ' ' || c == '-')) {
      if (c == ' ') ++indent; else ++dashes;
    } else {
      line_start = false;
    }
    if (c == '"' || c == '\'') quote = c;
    if (c == '#') quote = '\n';  // a comment runs to the end of the line
    if (c == '[' || c == '{') ++flow;
    if ((c == ']' || c == '}') && flow > 0) --flow;
    if (flow > kMaxNesting || dashes > kMaxNesting || indent > kMaxIndent)
      fail(label,
           "nesting deeper than " + std::to_string(kMaxNesting) + " levels (or indented beyond " +
               std::to_string(kMaxIndent) + " columns); an engine description needs fewer than 8",
           line);
  }
}

}  // namespace

YAML::Node parse_document(const std::string& text, Diagnostics& diag) {
  check_nesting(text, diag.file());
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& ex) {
    // ParserException (syntax) and DeepRecursion (nesting too deep) carry the place.
    diag.error(ex.mark, "", "YAML syntax: " + ex.msg);
    throw ConfigError(diag.errors());
  }
}

ConfigMessage Diagnostics::make(ConfigMessage::Severity s, const YAML::Mark& m,
                                const std::string& path, const std::string& text) const {
  ConfigMessage msg;
  msg.severity = s;
  msg.file = file_;
  if (!m.is_null()) {
    msg.line = m.line + 1;
    msg.column = m.column + 1;
  }
  msg.key_path = path;
  msg.text = text;
  return msg;
}

void Diagnostics::error(const YAML::Mark& m, const std::string& path, const std::string& text) {
  errors_.push_back(make(ConfigMessage::Severity::Error, m, path, text));
}

void Diagnostics::warning(const YAML::Mark& m, const std::string& path,
                          const std::string& text) {
  warnings_.push_back(make(ConfigMessage::Severity::Warning, m, path, text));
}

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

Range positive() { return Range{0.0, INFINITY, true, true, "a positive number"}; }
Range non_negative() { return Range{0.0, INFINITY, false, true, "a number >= 0"}; }
Range any_finite() { return Range{}; }
Range damping_ratio() { return Range{0.0, 1.0, false, true, "a damping ratio in [0, 1)"}; }
Range open_interval(double lo, double hi, const char* expected) {
  return Range{lo, hi, true, true, expected};
}

std::string fmt(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::optional<double> as_finite_double(const YAML::Node& n) {
  if (!n.IsScalar()) return std::nullopt;
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v)) return std::nullopt;
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

namespace {
const char* type_name(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Scalar: return "a scalar";
    default: return "nothing";
  }
}
}  // namespace

MapReader::MapReader(const YAML::Node& node, std::string path, Diagnostics& diag)
    : node_(node), path_(std::move(path)), diag_(diag) {
  is_map_ = node.IsDefined() && node.IsMap();
  if (node.IsDefined() && !is_map_) {
    diag_.error(node.Mark(), path_, std::string("expected a map of keys, found ") +
                                        type_name(node));
    return;
  }
  if (!is_map_) return;
  // yaml-cpp keeps duplicate keys silently; a duplicated key is almost always a mistake.
  std::map<std::string, int> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) {
      diag_.error(kv.first.Mark(), path_, "keys must be plain names");
      continue;
    }
    const std::string k = kv.first.Scalar();
    if (++seen[k] == 2) diag_.error(kv.first.Mark(), path_of(k), "duplicate key");
  }
}

std::string MapReader::path_of(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool MapReader::has(const std::string& key) const {
  if (!is_map_) return false;
  for (const auto& kv : node_)
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return true;
  return false;
}

YAML::Node MapReader::get(const std::string& key, bool required) {
  read_.insert(key);
  if (!is_map_) return YAML::Node(YAML::NodeType::Undefined);
  for (const auto& kv : node_)
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.second;
  if (required) diag_.error(node_.Mark(), path_of(key), "missing required key");
  return YAML::Node(YAML::NodeType::Undefined);
}

std::optional<double> MapReader::read_number(const YAML::Node& n, const std::string& path,
                                             const Range& range) {
  if (!n.IsScalar()) {
    diag_.error(n.Mark(), path, std::string("expected ") + range.expected + ", found " +
                                    type_name(n));
    return std::nullopt;
  }
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v)) {
    diag_.error(n.Mark(), path, "'" + n.Scalar() + "' is not a number (expected " +
                                    range.expected + ")");
    return std::nullopt;
  }
  if (!std::isfinite(v)) {
    diag_.error(n.Mark(), path, "'" + n.Scalar() + "' is not finite (expected " +
                                    range.expected + ")");
    return std::nullopt;
  }
  if (!range.contains(v)) {
    diag_.error(n.Mark(), path, fmt(v) + " is out of range (expected " + range.expected + ")");
    return std::nullopt;
  }
  return v;
}

double MapReader::number(const std::string& key, const Range& range) {
  const YAML::Node n = get(key, true);
  if (!n.IsDefined()) return NAN;
  return read_number(n, path_of(key), range).value_or(NAN);
}

double MapReader::number_or(const std::string& key, const Range& range, double fallback) {
  const YAML::Node n = get(key, false);
  if (!n.IsDefined()) return fallback;
  return read_number(n, path_of(key), range).value_or(NAN);
}

int MapReader::integer(const std::string& key, int lo, int hi) {
  const YAML::Node n = get(key, true);
  if (!n.IsDefined()) return 0;
  return integer_or(key, lo, hi, 0);
}

int MapReader::integer_or(const std::string& key, int lo, int hi, int fallback) {
  const YAML::Node n = get(key, false);
  if (!n.IsDefined()) return fallback;
  const std::string expected =
      "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  int v = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) {
    diag_.error(n.Mark(), path_of(key),
                (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string(type_name(n))) +
                    " is not " + expected);
    return fallback;
  }
  if (v < lo || v > hi) {
    diag_.error(n.Mark(), path_of(key), std::to_string(v) + " is out of range (expected " +
                                            expected + ")");
    return fallback;
  }
  return v;
}

std::string MapReader::string(const std::string& key) {
  const YAML::Node n = get(key, true);
  if (!n.IsDefined()) return {};
  if (!n.IsScalar() || n.Scalar().empty()) {
    diag_.error(n.Mark(), path_of(key),
                std::string("expected a non-empty text, found ") + type_name(n));
    return {};
  }
  return n.Scalar();
}

std::string MapReader::choice(const std::string& key, const std::vector<std::string>& choices) {
  const YAML::Node n = get(key, true);
  if (!n.IsDefined()) return {};
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  if (n.IsScalar())
    for (const auto& c : choices)
      if (n.Scalar() == c) return c;
  diag_.error(n.Mark(), path_of(key),
              (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string(type_name(n))) +
                  " is not one of: " + list);
  return {};
}

YAML::Node MapReader::child(const std::string& key, bool required) { return get(key, required); }

bool MapReader::boolean_or(const std::string& key, bool fallback) {
  if (!has(key)) return fallback;
  const std::string v = choice(key, {"true", "false"});
  return v.empty() ? fallback : v == "true";
}

std::vector<double> MapReader::number_list(const std::string& key, const Range& range) {
  const YAML::Node n = get(key, true);
  std::vector<double> out;
  if (!n.IsDefined()) return out;
  if (!n.IsSequence()) {
    diag_.error(n.Mark(), path_of(key), std::string("expected a list of numbers, found ") +
                                            type_name(n));
    return out;
  }
  out.reserve(n.size());
  bool bad = false;
  std::size_t i = 0;
  for (const auto& item : n) {
    const auto v = read_number(item, path_of(key) + "[" + std::to_string(i) + "]", range);
    if (!v) bad = true;
    out.push_back(v.value_or(NAN));
    ++i;
  }
  if (bad) out.clear();
  return out;
}

void MapReader::finish(const std::vector<std::string>& also_allowed) {
  if (!is_map_) return;
  std::set<std::string> known = read_;
  known.insert(also_allowed.begin(), also_allowed.end());
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) continue;
    const std::string k = kv.first.Scalar();
    if (!known.count(k))
      diag_.error(kv.first.Mark(), path_of(k), "unknown key (expected one of: " + list + ")");
  }
}

}  // namespace valvetrain_hil::config::detail
