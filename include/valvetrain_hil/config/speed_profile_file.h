// Reads a camshaft speed profile from CSV: a header line naming the columns time_s and
// cam_speed_rad_s (others are ignored; '#' lines are comments), then one row per point,
// times strictly increasing. Errors name the file, line and column.
#pragma once

#include "valvetrain_hil/config/config_error.h"
#include "valvetrain_hil/model/speed_profile.h"

#include <string>

namespace valvetrain_hil::config {

/// @throws ConfigError
model::SpeedProfile load_speed_profile(const std::string& path, double start_angle_rad);

}  // namespace valvetrain_hil::config
