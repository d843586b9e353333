// The one mapping between people's names of cams and valve-train elements ("In.1", "Ex.4":
// CSV, JSON, plots, docs) and graph names ("in_1", "ex_4": ROS topics, parameters, DBC and
// C identifiers, which cannot hold a dot).
#pragma once

#include <string>

namespace valvetrain_hil::model {

/// "In.1" -> "in_1": lower case, '.' and any other character outside [a-z0-9_] -> '_'.
std::string to_graph_name(const std::string& display_name);

/// True if display_name is a usable cam name: starts with a letter, then letters, digits,
/// '.' or '_', at most 32 characters.
bool is_valid_display_name(const std::string& display_name);

}  // namespace valvetrain_hil::model
