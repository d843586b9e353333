#include "valvetrain_hil/config/engine_loader.h"

#include "engine_reader.h"
#include "engine_validation.h"
#include "valvetrain_hil/model/phasing.h"

#include <openssl/evp.h>

#include <fstream>
#include <iomanip>
#include <sstream>

namespace valvetrain_hil::config {

namespace {

std::string sha256_hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &len, EVP_sha256(), nullptr);
  std::ostringstream out;
  for (unsigned int i = 0; i < len; ++i)
    out << std::hex << std::setw(2) << std::setfill('0') << static_cast<int>(digest[i]);
  return out.str();
}

[[noreturn]] void fail(const std::string& file, const std::string& text) {
  ConfigMessage m;
  m.file = file;
  m.text = text;
  throw ConfigError({m});
}

}  // namespace

LoadedEngine load_engine_text(const std::string& text, const std::string& label) {
  if (text.size() > kMaxConfigBytes)
    fail(label, "file is " + std::to_string(text.size()) + " bytes (expected at most " +
                    std::to_string(kMaxConfigBytes) + ")");
  detail::Diagnostics diag(label);
  const YAML::Node root = detail::parse_document(text, diag);
  LoadedEngine out;
  detail::SourceMarks marks;
  try {
    out.engine = detail::read_engine(root, diag, marks);
    detail::validate_engine(out.engine, marks, diag);
  } catch (const YAML::Exception& ex) {
    diag.error(ex.mark, "", std::string("unreadable YAML node: ") + ex.msg);
  }
  if (!diag.errors().empty()) throw ConfigError(diag.errors());
  for (auto& cam : out.engine.cams)
    cam.lobe_centre_cam_angle_rad = model::lobe_centre_cam_angle(out.engine.phasing, cam);
  out.warnings = diag.warnings();
  out.source = label;
  out.content_sha256 = sha256_hex(text);
  return out;
}

LoadedEngine load_engine_file(const std::string& path) {
  return load_engine_text(detail::read_config_text(path), path);
}

}  // namespace valvetrain_hil::config
