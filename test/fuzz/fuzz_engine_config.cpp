// libFuzzer target: the engine YAML loader. Whatever the bytes, it returns an engine or throws
// ConfigError whose every message names the file and says something; any other exception, a
// crash, a sanitizer report or a hang is a finding.
#include "valvetrain_hil/config/engine_loader.h"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using valvetrain_hil::config::ConfigError;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)valvetrain_hil::config::load_engine_text(text, "fuzz.yaml");
  } catch (const ConfigError& e) {
    if (e.messages().empty()) std::abort();
    for (const auto& m : e.messages())
      if (m.file != "fuzz.yaml" || m.text.empty()) std::abort();
  }
  return 0;
}
