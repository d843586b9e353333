#include "valvetrain_hil/config/speed_profile_file.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

namespace valvetrain_hil::config {

namespace {
[[noreturn]] void fail(const std::string& file, int line, const std::string& column,
                       const std::string& text) {
  ConfigMessage m;
  m.file = file;
  m.line = line;
  m.column = line > 0 ? 1 : 0;
  m.key_path = column;
  m.text = text;
  throw ConfigError({m});
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string f;
  while (std::getline(in, f, ',')) {
    const auto a = f.find_first_not_of(" \t\r"), b = f.find_last_not_of(" \t\r");
    out.push_back(a == std::string::npos ? "" : f.substr(a, b - a + 1));
  }
  return out;
}
}  // namespace

model::SpeedProfile load_speed_profile(const std::string& path, double start_angle_rad) {
  std::ifstream in(path);
  if (!in) fail(path, 0, "", "cannot open the file for reading");
  std::string line;
  int n = 0, it = -1, iw = -1;
  std::vector<double> t, w;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    const auto fields = split(line);
    if (it < 0) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i] == "time_s") it = static_cast<int>(i);
        if (fields[i] == "cam_speed_rad_s") iw = static_cast<int>(i);
      }
      if (it < 0 || iw < 0)
        fail(path, n, "", "header '" + line + "' lacks the columns time_s and cam_speed_rad_s");
      continue;
    }
    auto number = [&](int col, const char* name) {
      if (col >= static_cast<int>(fields.size())) fail(path, n, name, "missing value");
      char* end = nullptr;
      const double v = std::strtod(fields[col].c_str(), &end);
      if (fields[col].empty() || *end != '\0' || !std::isfinite(v))
        fail(path, n, name, "'" + fields[col] + "' is not a finite number");
      return v;
    };
    const double tv = number(it, "time_s"), wv = number(iw, "cam_speed_rad_s");
    if (!t.empty() && !(tv > t.back()))
      fail(path, n, "time_s", std::to_string(tv) + " s is not after the previous row (" +
                                  std::to_string(t.back()) + " s): times must increase");
    t.push_back(tv);
    w.push_back(wv);
  }
  if (t.empty()) fail(path, n, "", "no data rows (expected a header and at least one row)");
  return model::SpeedProfile(t, w, start_angle_rad);
}

}  // namespace valvetrain_hil::config
