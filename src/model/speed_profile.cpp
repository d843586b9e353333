#include "valvetrain_hil/model/speed_profile.h"

#include <algorithm>
#include <stdexcept>

namespace valvetrain_hil::model {

SpeedProfile SpeedProfile::constant(double w, double a0) { return SpeedProfile({0.0}, {w}, a0); }

void SpeedProfile::reserve_for_commands() {
  for (auto* v : {&t_, &w_, &angle_at_}) v->reserve(std::max<std::size_t>(v->size(), 2));
}

void SpeedProfile::command(double t, double target, double ramp) {
  if (!(ramp > 0.0)) throw std::invalid_argument("speed command: the ramp rate must be > 0 rad/s^2");
  const DriveState now = at(t);
  t_.clear();
  w_.clear();
  angle_at_.clear();
  t_.push_back(t);
  w_.push_back(now.speed_rad_s);
  angle_at_.push_back(now.angle_rad);
  angle0_ = now.angle_rad - now.speed_rad_s * t;  // before t: held at the present speed
  const double change = target - now.speed_rad_s;
  if (change == 0.0) return;
  const double t_end = t + std::abs(change) / ramp;
  t_.push_back(t_end);
  w_.push_back(target);
  angle_at_.push_back(now.angle_rad + 0.5 * (now.speed_rad_s + target) * (t_end - t));
}

SpeedProfile::SpeedProfile(std::vector<double> t, std::vector<double> w, double a0)
    : t_(std::move(t)), w_(std::move(w)), angle0_(a0) {
  if (t_.empty() || t_.size() != w_.size())
    throw std::invalid_argument("speed profile: needs matching, non-empty time and speed columns");
  for (std::size_t i = 1; i < t_.size(); ++i)
    if (!(t_[i] > t_[i - 1]))
      throw std::invalid_argument("speed profile: times must increase strictly (row " +
                                  std::to_string(i + 1) + ")");
  // Angles at the breakpoints, measured from t = 0 (the speed before t_[0] is w_[0]).
  angle_at_.resize(t_.size());
  angle_at_[0] = a0 + w_[0] * t_[0];
  for (std::size_t i = 1; i < t_.size(); ++i)
    angle_at_[i] = angle_at_[i - 1] + 0.5 * (w_[i] + w_[i - 1]) * (t_[i] - t_[i - 1]);
}

DriveState SpeedProfile::at(double t) const {
  if (t < t_.front() || t_.size() == 1) return {angle0_ + w_.front() * t, w_.front(), 0.0};
  if (t >= t_.back()) return {angle_at_.back() + w_.back() * (t - t_.back()), w_.back(), 0.0};
  const auto i = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
  const double dt = t - t_[i], slope = (w_[i + 1] - w_[i]) / (t_[i + 1] - t_[i]);
  return {angle_at_[i] + w_[i] * dt + 0.5 * slope * dt * dt, w_[i] + slope * dt, slope};
}

}  // namespace valvetrain_hil::model
