// Model samples -> ROS messages (no ROS calls beyond message types).
#pragma once

#include "valvetrain_hil/AccelerometerBatch.h"
#include "valvetrain_hil/CamContactArray.h"
#include "valvetrain_hil/CamState.h"
#include "valvetrain_hil/CamshaftState.h"
#include "valvetrain_hil/SimulationMetadata.h"
#include "valvetrain_hil/ValveTrainMotionArray.h"
#include "valvetrain_hil/model/simulation_output.h"
#include "valvetrain_hil/output/provenance.h"

#include <ros/time.h>

namespace valvetrain_hil::ros_glue {

/// Header stamp of a model instant: origin + model time.
ros::Time stamp_of(double model_time_origin_s, double model_time_s);

void fill_cam_state(const model::Sample& s, const ros::Time& stamp, CamState& msg);
void fill_contacts(const model::Sample& s, const model::OutputLayout& layout,
                   const ros::Time& stamp, CamContactArray& msg);
void fill_valve_train(const model::Sample& s, const model::OutputLayout& layout,
                      const ros::Time& stamp, ValveTrainMotionArray& msg);
void fill_camshaft_state(const model::Sample& s, const model::OutputLayout& layout,
                         const ros::Time& stamp, CamshaftState& msg);
SimulationMetadata make_metadata(const output::Provenance& p, const ros::Time& stamp);

}  // namespace valvetrain_hil::ros_glue
