// Writes a run into a rosbag with the simulator's topics: state topics (cam state, contacts,
// valve train, camshaft) every `state_decimation` samples, the valve accelerations of every
// sample batched into AccelerometerBatch messages of `state_decimation` samples, and the
// metadata once at the start. Written as "<path>.partial" and renamed when closed.
#pragma once

#include "valvetrain_hil/ros/message_stream.h"
#include "valvetrain_hil/ros/sensor_stream.h"
#include "valvetrain_hil/output/atomic_file.h"
#include "valvetrain_hil/output/sample_sink.h"

#include <rosbag/bag.h>

#include <memory>
#include <string>
#include <vector>

namespace valvetrain_hil::ros_glue {

class BagSink : public output::SampleSink {
 public:
  /// @param ns topic namespace, e.g. "/valvetrain"
  /// @param state_decimation samples per state message and per accelerometer batch
  BagSink(const std::string& path, std::string ns, int state_decimation);
  ~BagSink() override;
  void begin(const model::OutputLayout& layout, const output::Provenance& p) override;
  void write(const model::Sample& s) override;
  void finish() override;
  /// Virtual sensor channels written beside the model's topics (sensor_stream.h); before begin().
  void set_sensors(std::vector<sensors::VirtualSensorParameters> channels) { sensor_channels_ = std::move(channels); }

 private:
  class Writer;
  output::AtomicFile file_;
  std::string ns_;
  int decimation_;
  rosbag::Bag bag_;
  bool open_ = false;
  double origin_ = 0.0;
  unsigned long long index_ = 0;
  std::unique_ptr<Writer> writer_;
  std::unique_ptr<MessageStream> stream_;
  std::vector<sensors::VirtualSensorParameters> sensor_channels_;
  std::unique_ptr<SensorStream> sensors_;
  SensorStream::Emit emit_sensor_;
};

}  // namespace valvetrain_hil::ros_glue
