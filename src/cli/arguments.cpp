#include "arguments.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace valvetrain_hil::cli {

Arguments::Arguments(const std::vector<std::string>& args,
                     const std::vector<std::string>& value_options,
                     const std::vector<std::string>& flags) {
  auto known = [](const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  };
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i];
    if (a.rfind("--", 0) != 0 || a == "--") {
      positional_.push_back(a);
      continue;
    }
    std::optional<std::string> inline_value;
    if (const auto eq = a.find('='); eq != std::string::npos) {
      inline_value = a.substr(eq + 1);
      a = a.substr(0, eq);
    }
    if (known(flags, a)) {
      if (inline_value) throw UsageError(a + " takes no value");
      flags_[a] = true;
    } else if (known(value_options, a)) {
      if (inline_value) {
        values_[a].push_back(*inline_value);
      } else {
        if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
        values_[a].push_back(args[++i]);
      }
    } else {
      std::string list;
      for (const auto& o : value_options) list += " " + o;
      for (const auto& o : flags) list += " " + o;
      throw UsageError("unknown option " + a + " (expected one of:" + list + ")");
    }
  }
}

bool Arguments::flag(const std::string& name) const { return flags_.count(name) > 0; }

std::optional<std::string> Arguments::value(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> Arguments::values(const std::string& name) const {
  const auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

std::optional<double> Arguments::number(const std::string& name, double lo) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  char* end = nullptr;
  const double x = std::strtod(v->c_str(), &end);
  if (v->empty() || end != v->c_str() + v->size() || !std::isfinite(x))
    throw UsageError(name + " '" + *v + "' is not a number");
  if (!(x > lo)) {
    char bound[32];
    std::snprintf(bound, sizeof bound, "%g", lo);
    throw UsageError(name + " " + *v + " is out of range (expected a number above " + bound + ")");
  }
  return x;
}

}  // namespace valvetrain_hil::cli
