#include "valvetrain_hil/ros/sensor_stream.h"

#include "valvetrain_hil/ros/message_conversion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::ros_glue {

namespace {
std::string dynamics_text(const sensors::SensorDynamics& d) {
  char b[96];
  switch (d.kind) {
    case sensors::SensorDynamics::Kind::Ideal: return "ideal";
    case sensors::SensorDynamics::Kind::Resonance:
      std::snprintf(b, sizeof b, "mounted resonance %g Hz, damping ratio %g", d.natural_hz, d.damping_ratio);
      return b;
    case sensors::SensorDynamics::Kind::LowPass:
      std::snprintf(b, sizeof b, "Butterworth low-pass order %d, %g Hz", d.order, d.corner_hz);
      return b;
  }
  return "?";
}
}  // namespace

std::string SensorStream::topic(const std::string& name, bool raw) { return "sensors/" + name + (raw ? "/raw" : ""); }

SensorStream::SensorStream(const std::vector<sensors::VirtualSensorParameters>& channels, const model::OutputLayout& layout,
                           double sample_rate_hz, double state_rate_hz) {
  channels_.reserve(channels.size());
  for (const auto& p : channels) {
    const auto it = std::find(layout.element_names.begin(), layout.element_names.end(), p.element);
    if (it == layout.element_names.end())
      throw std::invalid_argument("virtual sensor '" + p.name + "': element '" + p.element + "' is not driven in this run");
    Channel c{sensors::VirtualSensor(p, sample_rate_hz, static_cast<int>(it - layout.element_names.begin())), {}, {}, 1, 0};
    c.per_batch = static_cast<std::size_t>(std::max(1.0, std::round(p.output_rate_hz / state_rate_hz)));
    const std::string what = std::string(sensors::to_string(p.quantity)) + " at " + p.element;
    c.out.channel = c.raw.channel = p.name;
    c.out.unit = p.unit;
    c.raw.unit = sensors::unit_of(p.quantity);
    c.out.measurement_point = what + " (virtual sensor: " + dynamics_text(p.dynamics) + ")";
    c.raw.measurement_point = what + " (the model value, at the sensor's output instants)";
    c.out.sample_rate = c.raw.sample_rate = p.output_rate_hz;
    c.out.samples.reserve(c.per_batch);
    c.raw.samples.reserve(c.per_batch);
    channels_.push_back(std::move(c));
  }
}

void SensorStream::push(const model::Sample& s, double origin, const Emit& emit) {
  for (std::size_t k = 0; k < channels_.size(); ++k) {
    Channel& c = channels_[k];
    sensors::VirtualSensor::Reading r;
    if (!c.sensor.push(s, r)) continue;
    if (c.out.samples.empty()) {
      c.out.header.stamp = c.raw.header.stamp = stamp_of(origin, s.time_s);
      c.out.first_sample_index = c.raw.first_sample_index = c.outputs;
    }
    c.out.samples.push_back(static_cast<float>(r.value));
    c.raw.samples.push_back(static_cast<float>(r.raw));
    ++c.outputs;
    if (c.out.samples.size() >= c.per_batch) {
      emit(k, false, c.out);
      emit(k, true, c.raw);
      c.out.samples.clear();
      c.raw.samples.clear();
    }
  }
}

void SensorStream::flush(const Emit& emit) {
  for (std::size_t k = 0; k < channels_.size(); ++k) {
    Channel& c = channels_[k];
    if (c.out.samples.empty()) continue;
    emit(k, false, c.out);
    emit(k, true, c.raw);
    c.out.samples.clear();
    c.raw.samples.clear();
  }
}

}  // namespace valvetrain_hil::ros_glue
