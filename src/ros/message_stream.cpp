#include "valvetrain_hil/ros/message_stream.h"

#include "valvetrain_hil/model/names.h"
#include "valvetrain_hil/ros/message_conversion.h"

namespace valvetrain_hil::ros_glue {

MessageStream::MessageStream(const model::OutputLayout& layout, double sample_rate_hz, int state_decimation)
    : layout_(layout), decimation_(state_decimation < 1 ? 1 : state_decimation) {
  batches_.resize(layout.element_names.size());
  for (std::size_t k = 0; k < batches_.size(); ++k) {
    auto& b = batches_[k];
    b.channel = model::to_graph_name(layout.element_names[k]);
    b.unit = "m/s^2";
    b.measurement_point = "valve (lower mass), along the valve axis";
    b.sample_rate = sample_rate_hz;
    b.samples.reserve(static_cast<std::size_t>(decimation_));
  }
}

void MessageStream::flush(MessageEmitter& out) {
  for (std::size_t k = 0; k < batches_.size(); ++k) {
    auto& b = batches_[k];
    if (b.samples.empty()) continue;
    out.accelerometer(k, b);
    b.samples.clear();
  }
}

void MessageStream::push(const model::Sample& s, std::uint64_t index, double origin, MessageEmitter& out) {
  const ros::Time stamp = stamp_of(origin, s.time_s);
  if (index % static_cast<std::uint64_t>(decimation_) == 0) {
    flush(out);
    for (auto& b : batches_) {
      b.header.stamp = stamp;
      b.first_sample_index = index;
    }
    fill_cam_state(s, stamp, cam_);
    out.cam_state(cam_);
    fill_contacts(s, layout_, stamp, contacts_);
    out.contacts(contacts_);
    fill_valve_train(s, layout_, stamp, train_);
    out.valve_train(train_);
    fill_camshaft_state(s, layout_, stamp, shaft_);
    out.camshaft_state(shaft_);
  } else if (batches_.empty() || batches_[0].samples.empty()) {
    // A stream that starts between state messages: its first batch starts here.
    for (auto& b : batches_) {
      b.header.stamp = stamp;
      b.first_sample_index = index;
    }
  }
  for (std::size_t k = 0; k < batches_.size() && k < s.elements.size(); ++k)
    batches_[k].samples.push_back(static_cast<float>(s.elements[k].valve_accel_mps2));
}

}  // namespace valvetrain_hil::ros_glue
