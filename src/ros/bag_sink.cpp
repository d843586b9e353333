#include "valvetrain_hil/ros/bag_sink.h"

#include "valvetrain_hil/model/names.h"
#include "valvetrain_hil/ros/message_conversion.h"
#include "valvetrain_hil/ros/topics.h"

#include <stdexcept>

namespace valvetrain_hil::ros_glue {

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

std::string BagSink::topic(const std::string& relative) const { return ns_ + "/" + relative; }

void BagSink::begin(const model::OutputLayout& layout, const output::Provenance& p) {
  try {
    bag_.open(file_.temporary_path(), rosbag::bagmode::Write);
  } catch (const rosbag::BagException& ex) {
    throw std::runtime_error("cannot create " + file_.temporary_path() + ": " + ex.what());
  }
  open_ = true;
  layout_ = layout;
  origin_ = p.model_time_origin_s;
  sample_rate_ = p.sample_rate_hz;
  const ros::Time t0 = stamp_of(origin_, 0.0);
  bag_.write(topic(topics::kMetadata), t0, make_metadata(p, t0));
  batches_.resize(layout.element_names.size());
  accel_topics_.clear();
  for (std::size_t k = 0; k < batches_.size(); ++k) {
    const std::string g = model::to_graph_name(layout.element_names[k]);
    accel_topics_.push_back(topic(topics::valve_acceleration(g)));
    auto& b = batches_[k];
    b.channel = g;
    b.unit = "m/s^2";
    b.measurement_point = "valve (lower mass), along the valve axis";
    b.sample_rate = sample_rate_;
    b.samples.reserve(static_cast<std::size_t>(decimation_));
  }
}

void BagSink::flush_batches() {
  for (std::size_t k = 0; k < batches_.size(); ++k) {
    auto& b = batches_[k];
    if (b.samples.empty()) continue;
    bag_.write(accel_topics_[k], b.header.stamp, b);
    b.samples.clear();
  }
}

void BagSink::write(const model::Sample& s) {
  const ros::Time stamp = stamp_of(origin_, s.time_s);
  if (index_ % static_cast<unsigned long long>(decimation_) == 0) {
    flush_batches();
    for (auto& b : batches_) {
      b.header.stamp = stamp;
      b.first_sample_index = index_;
    }
    CamState cam;
    fill_cam_state(s, stamp, cam);
    bag_.write(topic(topics::kCamState), stamp, cam);
    CamContactArray contacts;
    fill_contacts(s, layout_, stamp, contacts);
    bag_.write(topic(topics::kContacts), stamp, contacts);
    ValveTrainMotionArray train;
    fill_valve_train(s, layout_, stamp, train);
    bag_.write(topic(topics::kValveTrain), stamp, train);
    CamshaftState shaft;
    fill_camshaft_state(s, layout_, stamp, shaft);
    bag_.write(topic(topics::kCamshaftState), stamp, shaft);
  }
  for (std::size_t k = 0; k < batches_.size() && k < s.elements.size(); ++k)
    batches_[k].samples.push_back(static_cast<float>(s.elements[k].valve_accel_mps2));
  ++index_;
}

void BagSink::finish() {
  if (!open_) throw std::runtime_error("bag output was never started");
  flush_batches();
  bag_.close();
  open_ = false;
  file_.commit();
}

}  // namespace valvetrain_hil::ros_glue
