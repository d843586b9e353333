// Reading the comparison's inputs out of a bag with the rosbag C++ API: an accelerometer
// channel (our AccelerometerBatch, or sensor_msgs/Imu with one message per sample and a
// chosen axis) streamed into one side of the comparison with its cam-angle reference (our
// CamState, or a pulse), and a reference alone (the speed profile for --model). Gaps
// are found from the batches' first_sample_index (or, for Imu, stamp intervals over 1.5 times
// the median of the first 200) and reported.
// Errors say what was wrong and what to do: the bag missing or not a bag, unindexed (reindex a
// copy), the topic not there (with the topics that are), a type we cannot read, no messages.
#pragma once

#include "valvetrain_hil/analysis/channel_analysis.h"
#include "valvetrain_hil/analysis/sampled_channel.h"

#include <optional>
#include <stdexcept>
#include <string>

namespace valvetrain_hil::ros_glue {

struct BagReadError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The cam-angle reference of a recording: its topic ("" for none), and whether it is our
/// CamState or a once-per-cam-revolution pulse (sensor_msgs/TimeReference, its header stamp
/// the moment the cam passes `pulse_angle_rad`).
struct ReferenceTopic {
  std::string topic;
  bool pulse = false;
  double pulse_angle_rad = 0.0;
  /// A TDC pulse: once per crank revolution, so the cam turns half a revolution between
  /// pulses and which of them is cylinder 1's firing TDC is not known (resolved later).
  bool tdc = false;
};

/// A recording's reference alone (the speed profile for --model): CamState readings, or the
/// pulses with the cam's unwrapped angle at each.
/// @throws BagReadError
analysis::AngleReference read_reference(const std::string& bag, const ReferenceTopic& reference);

/// One side of a comparison read in one pass over the bag, in memory that does not grow with
/// the recording (ChannelAnalysis): the channel and, if the reference has a topic, its readings
/// interleaved; without one the angle is speed x (t - first stamp).
/// @throws BagReadError
analysis::ChannelAnalysis analyse_accelerometer(const std::string& bag, const std::string& topic, const std::string& axis,
                                                const ReferenceTopic& reference, double assumed_speed_rad_s,
                                                int points_per_cycle, std::size_t welch_segment);

/// What a simulated bag says about its origin (its SimulationMetadata, on whatever topic).
struct BagProvenance {
  std::string config_file, config_sha256, model;
};
/// @return nullopt when the bag holds no SimulationMetadata
/// @throws BagReadError when the bag cannot be read
std::optional<BagProvenance> read_provenance(const std::string& bag);

/// The topics of a bag with their types, "topic (type)" per entry, sorted.
std::vector<std::string> bag_topics(const std::string& bag);

}  // namespace valvetrain_hil::ros_glue
