#include "valvetrain_hil/sensors/virtual_sensor.h"

#include <algorithm>
#include "number_text.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace valvetrain_hil::sensors {

using detail::number_text;

const char* to_string(Quantity q) {
  switch (q) {
    case Quantity::ValveAcceleration: return "valve_acceleration";
    case Quantity::ValveDisplacement: return "valve_displacement";
    case Quantity::PushrodForce: return "pushrod_force";
    case Quantity::CamNormalForce: return "cam_normal_force";
    case Quantity::CamAngularSpeed: return "cam_angular_speed";
  }
  return "?";
}

const char* unit_of(Quantity q) {
  switch (q) {
    case Quantity::ValveAcceleration: return "m/s^2";
    case Quantity::ValveDisplacement: return "m";
    case Quantity::PushrodForce:
    case Quantity::CamNormalForce: return "N";
    case Quantity::CamAngularSpeed: return "rad/s";
  }
  return "?";
}

bool reads_element_details(Quantity q) {
  switch (q) {
    case Quantity::ValveAcceleration:
    case Quantity::CamNormalForce: return false;
    case Quantity::ValveDisplacement:
    case Quantity::PushrodForce:
    case Quantity::CamAngularSpeed: return true;  // the twist at the cam
  }
  return true;
}

std::vector<char> elements_read_in_detail(const std::vector<VirtualSensorParameters>& channels,
                                          const std::vector<std::string>& elements) {
  std::vector<char> wanted(elements.size(), 0);
  for (const auto& c : channels) {
    if (!reads_element_details(c.quantity)) continue;
    const auto at = std::find(elements.begin(), elements.end(), c.element);
    if (at == elements.end()) return std::vector<char>(elements.size(), 1);  // to be safe
    wanted[static_cast<std::size_t>(at - elements.begin())] = 1;
  }
  return wanted;
}

VirtualSensor::VirtualSensor(VirtualSensorParameters p, double sample_rate_hz, int element_index)
    : p_(std::move(p)), fs_(sample_rate_hz), element_(element_index), filter_(p_.dynamics, sample_rate_hz),
      rng_(p_.seed), noise_(0.0, 1.0) {
  const double ratio = fs_ / p_.output_rate_hz;
  if (!(p_.output_rate_hz > 0.0) || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio || ratio < 1.0)
    throw std::invalid_argument("output_rate_hz " + number_text(p_.output_rate_hz) + " must divide the sample rate " + number_text(fs_) +
                                " Hz");
  decimation_ = static_cast<int>(std::lround(ratio));
  const double lag = p_.latency_s * fs_;
  if (!(lag >= 0.0) || std::abs(lag - std::round(lag)) > 1e-6)
    throw std::invalid_argument("latency_s " + number_text(p_.latency_s) + " must be a whole number of samples (" +
                                number_text(1e6 / fs_) + " us at " + number_text(fs_) + " Hz)");
  delay_.assign(static_cast<std::size_t>(std::lround(lag)), 0.0);
}

void VirtualSensor::reset() {
  filter_.reset();
  std::fill(delay_.begin(), delay_.end(), 0.0);
  head_ = 0;
  count_ = 0;
  rng_.seed(p_.seed);
  noise_.reset();
  last_angle_ = last_time_ = NAN;
}

double VirtualSensor::quantity(const model::Sample& s) {
  const model::ElementSample& e = s.elements[static_cast<std::size_t>(element_)];
  switch (p_.quantity) {
    case Quantity::ValveAcceleration: return e.valve_accel_mps2;
    case Quantity::ValveDisplacement: return e.valve_disp_m;
    case Quantity::PushrodForce: return e.pushrod_force_N;
    case Quantity::CamNormalForce: return e.normal_force_N;
    case Quantity::CamAngularSpeed: {
      // The input speed plus the rate of the twist at this cam (backward difference).
      const double rate = std::isnan(last_time_) || !(s.time_s > last_time_)
                              ? 0.0
                              : (e.angular_deviation_rad - last_angle_) / (s.time_s - last_time_);
      last_angle_ = e.angular_deviation_rad;
      last_time_ = s.time_s;
      return s.cam_speed_rad_s + rate;
    }
  }
  return NAN;
}

bool VirtualSensor::push(const model::Sample& s, Reading& out) { return push_value(quantity(s), out); }

bool VirtualSensor::push_value(double x, Reading& out) {
  double y = p_.sensitivity * filter_.step(x);
  if (p_.noise_rms > 0.0) y += p_.noise_rms * noise_(rng_);
  if (!delay_.empty()) {  // the line holds the last `latency` values: take the oldest, put the new
    std::swap(delay_[head_], y);
    head_ = (head_ + 1) % delay_.size();
  }
  const bool due = count_++ % decimation_ == 0;
  if (!due) return false;
  out.raw = x;  // now, not delayed: beside the output it shows the latency
  out.clipped = y < p_.range_min || y > p_.range_max;
  out.value = std::clamp(y, p_.range_min, p_.range_max);
  return true;
}

}  // namespace valvetrain_hil::sensors
