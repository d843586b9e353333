// Topic names, relative to the simulator's namespace. `valvetrain simulate` writes bags with
// these names under its --namespace (default /valvetrain), and the simulator node publishes
// them in its own namespace, so a recorded bag and an offline bag look the same.
#pragma once

#include <string>

namespace valvetrain_hil::ros_glue::topics {

inline constexpr const char* kCamState = "cam_state";            // CamState
inline constexpr const char* kContacts = "contacts";             // CamContactArray
inline constexpr const char* kValveTrain = "valve_train";        // ValveTrainMotionArray
inline constexpr const char* kCamshaftState = "camshaft_state";  // CamshaftState
inline constexpr const char* kMetadata = "metadata";             // SimulationMetadata, latched
/// AccelerometerBatch per element: "valve_acceleration/in_2".
std::string valve_acceleration(const std::string& graph_name);

}  // namespace valvetrain_hil::ros_glue::topics
