// The virtual sensors file (config/virtual_sensors.yaml; README, "Virtual sensors"), validated
// like the engine file: every problem with file, line, column and key path, all at once.
#pragma once

#include "valvetrain_hil/config/config_error.h"
#include "valvetrain_hil/sensors/sensor_parameters.h"

#include <string>
#include <vector>

namespace valvetrain_hil::config {

/// @param elements the display names of the elements the run drives (a sensor must be at one)
/// @param sample_rate_hz the model's sample grid (output rates divide it, latencies are whole
///        samples of it, a sensor's defining frequency lies below 0.45 x it)
/// @throws ConfigError
std::vector<sensors::VirtualSensorParameters> load_sensors_file(const std::string& path,
                                                                const std::vector<std::string>& elements,
                                                                double sample_rate_hz);
std::vector<sensors::VirtualSensorParameters> load_sensors_text(const std::string& text, const std::string& label,
                                                                const std::vector<std::string>& elements,
                                                                double sample_rate_hz);

}  // namespace valvetrain_hil::config
