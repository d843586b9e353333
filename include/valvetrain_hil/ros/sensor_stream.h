// The virtual sensors of a run as messages: each channel's output samples batched into
// AccelerometerBatch messages (channel = the sensor's name, its unit and what it measures,
// sample_rate = its output rate) on sensors/<name>, and the raw model value at the same
// instants (SI unit) on sensors/<name>/raw; a batch every state period (or every output
// sample, for a channel slower than the state rate). Shared by the bag writer and the node.
#pragma once

#include "valvetrain_hil/AccelerometerBatch.h"
#include "valvetrain_hil/model/simulation_output.h"
#include "valvetrain_hil/sensors/virtual_sensor.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace valvetrain_hil::ros_glue {

class SensorStream {
 public:
  /// emit(channel index, raw?, message)
  using Emit = std::function<void(std::size_t, bool, const AccelerometerBatch&)>;
  /// @throws std::invalid_argument (VirtualSensor's)
  SensorStream(const std::vector<sensors::VirtualSensorParameters>& channels, const model::OutputLayout& layout,
               double sample_rate_hz, double state_rate_hz);
  void push(const model::Sample& s, double stamp_origin_s, const Emit& emit);
  void flush(const Emit& emit);
  std::size_t size() const { return channels_.size(); }
  /// "sensors/<name>" and "sensors/<name>/raw"
  static std::string topic(const std::string& name, bool raw);
  const std::string& name(std::size_t k) const { return channels_[k].sensor.parameters().name; }

 private:
  struct Channel {
    sensors::VirtualSensor sensor;
    AccelerometerBatch out, raw;
    std::size_t per_batch = 1;
    std::uint64_t outputs = 0;  // output samples so far
  };
  std::vector<Channel> channels_;
};

}  // namespace valvetrain_hil::ros_glue
