#include "valvetrain_hil/model/names.h"

#include <cctype>

namespace valvetrain_hil::model {

std::string to_graph_name(const std::string& display_name) {
  std::string out;
  out.reserve(display_name.size());
  for (const char ch : display_name) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c))
      out.push_back(static_cast<char>(std::tolower(c)));
    else
      out.push_back('_');
  }
  return out;
}

bool is_valid_display_name(const std::string& n) {
  if (n.empty() || n.size() > 32 || !std::isalpha(static_cast<unsigned char>(n[0]))) return false;
  for (const char ch : n) {
    const auto c = static_cast<unsigned char>(ch);
    if (!std::isalnum(c) && ch != '.' && ch != '_') return false;
  }
  return true;
}

}  // namespace valvetrain_hil::model
