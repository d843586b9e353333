#include "valvetrain_hil/ros/bag_sink.h"

#include "valvetrain_hil/model/names.h"
#include "valvetrain_hil/ros/message_conversion.h"
#include "valvetrain_hil/ros/topics.h"

#include <stdexcept>

namespace valvetrain_hil::ros_glue {

/// The stream's messages into the bag, each at its header stamp.
class BagSink::Writer : public MessageEmitter {
 public:
  Writer(rosbag::Bag& bag, std::string ns, const std::vector<std::string>& element_names) : bag_(bag), ns_(std::move(ns)) {
    for (const auto& n : element_names) accel_.push_back(topic(topics::valve_acceleration(model::to_graph_name(n))));
  }
  std::string topic(const std::string& relative) const { return ns_ + "/" + relative; }
  void cam_state(const CamState& m) override { bag_.write(topic(topics::kCamState), m.header.stamp, m); }
  void contacts(const CamContactArray& m) override { bag_.write(topic(topics::kContacts), m.header.stamp, m); }
  void valve_train(const ValveTrainMotionArray& m) override { bag_.write(topic(topics::kValveTrain), m.header.stamp, m); }
  void camshaft_state(const CamshaftState& m) override { bag_.write(topic(topics::kCamshaftState), m.header.stamp, m); }
  void accelerometer(std::size_t k, const AccelerometerBatch& m) override { bag_.write(accel_[k], m.header.stamp, m); }

 private:
  rosbag::Bag& bag_;
  std::string ns_;
  std::vector<std::string> accel_;
};

BagSink::BagSink(const std::string& path, std::string ns, int state_decimation)
    : file_(path), ns_(std::move(ns)), decimation_(state_decimation < 1 ? 1 : state_decimation) {
  while (!ns_.empty() && ns_.back() == '/') ns_.pop_back();
}

BagSink::~BagSink() {
  if (open_) {
    try {
      bag_.close();
    } catch (...) {
    }
  }
}

void BagSink::begin(const model::OutputLayout& layout, const output::Provenance& p) {
  try {
    bag_.open(file_.temporary_path(), rosbag::bagmode::Write);
  } catch (const rosbag::BagException& ex) {
    throw std::runtime_error("cannot create " + file_.temporary_path() + ": " + ex.what());
  }
  open_ = true;
  origin_ = p.model_time_origin_s;
  writer_ = std::make_unique<Writer>(bag_, ns_, layout.element_names);
  stream_ = std::make_unique<MessageStream>(layout, p.sample_rate_hz, decimation_);
  if (!sensor_channels_.empty()) {
    sensors_ = std::make_unique<SensorStream>(sensor_channels_, layout, p.sample_rate_hz, p.sample_rate_hz / decimation_);
    emit_sensor_ = [this](std::size_t k, bool raw, const AccelerometerBatch& m) {
      bag_.write(writer_->topic(SensorStream::topic(sensors_->name(k), raw)), m.header.stamp, m);
    };
  }
  const ros::Time t0 = stamp_of(origin_, 0.0);
  bag_.write(writer_->topic(topics::kMetadata), t0, make_metadata(p, t0));
}

void BagSink::write(const model::Sample& s) {
  stream_->push(s, index_++, origin_, *writer_);
  if (sensors_) sensors_->push(s, origin_, emit_sensor_);
}

void BagSink::finish() {
  if (!open_) throw std::runtime_error("bag output was never started");
  stream_->flush(*writer_);
  if (sensors_) sensors_->flush(emit_sensor_);
  bag_.close();
  open_ = false;
  file_.commit();
}

}  // namespace valvetrain_hil::ros_glue
