#include "engine_arguments.h"

#include <cstdio>
#include <sstream>

namespace valvetrain_hil::cli {

std::optional<config::LoadedEngine> load_engine_reporting(const std::string& path) {
  try {
    auto loaded = config::load_engine_file(path);
    for (const auto& w : loaded.warnings) std::fprintf(stderr, "%s\n", w.format().c_str());
    return loaded;
  } catch (const config::ConfigError& e) {
    for (const auto& m : e.messages()) std::fprintf(stderr, "%s\n", m.format().c_str());
    std::fprintf(stderr, "%s: %zu error(s); the configuration was not accepted\n", path.c_str(),
                 e.messages().size());
    return std::nullopt;
  }
}

std::vector<std::string> active_elements(const Arguments& args, const config::LoadedEngine& e) {
  const auto list = args.value("--active");
  if (!list) return e.engine.active_elements;
  std::vector<std::string> out;
  std::stringstream in(*list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name.empty()) continue;
    bool known = false;
    for (const auto& c : e.engine.cams) known = known || c.name == name;
    if (!known) throw UsageError("--active: '" + name + "' is not a cam in " + e.source);
    out.push_back(name);
  }
  if (out.empty()) throw UsageError("--active '" + *list + "' names no cam (expected e.g. In.2,Ex.2)");
  return out;
}

}  // namespace valvetrain_hil::cli
