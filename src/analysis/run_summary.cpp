#include "valvetrain_hil/analysis/run_summary.h"

#include <cmath>

namespace valvetrain_hil::analysis {

RunSummary::RunSummary(std::vector<std::string> element_names) : names_(std::move(element_names)) {}

void RunSummary::update(Peak& p, double v, const std::string& element, const model::Sample& s) {
  if (std::isnan(v)) return;
  if (!p.seen || v > p.value) p = Peak{v, true, element, s.time_s, s.cam_angle_rad};
}

void RunSummary::add(const model::Sample& s) {
  // Revolutions by the unwrapped input angle.
  if (samples_ == 0) {
    last_angle_ = s.cam_angle_rad;
    current_peaks_.assign(s.elements.size() + 1, 0.0);
  }
  double d = s.cam_angle_rad - last_angle_;
  if (d < -M_PI) d += 2 * M_PI;
  if (d > M_PI) d -= 2 * M_PI;
  unwrapped_ += d;
  last_angle_ = s.cam_angle_rad;
  if (unwrapped_ >= 2 * M_PI) {
    revolution_peaks_.push_back(current_peaks_);
    std::fill(current_peaks_.begin(), current_peaks_.end(), 0.0);
    unwrapped_ -= 2 * M_PI;
  }
  for (std::size_t k = 0; k < s.elements.size() && k + 1 < current_peaks_.size(); ++k)
    current_peaks_[k] = std::max(current_peaks_[k], s.elements[k].normal_force_N);
  if (!current_peaks_.empty())
    current_peaks_.back() = std::max(current_peaks_.back(), std::abs(s.drive_torque_Nm));
  if (samples_ == 0) first_time_ = s.time_s;
  last_time_ = s.time_s;
  ++samples_;
  update(drive_torque_, std::abs(s.drive_torque_Nm), "", s);
  for (std::size_t k = 0; k < s.elements.size() && k < names_.size(); ++k) {
    const auto& e = s.elements[k];
    update(normal_force_, e.normal_force_N, names_[k], s);
    update(valve_accel_, std::abs(e.valve_accel_mps2), names_[k], s);
    update(film_, e.film_thickness_m, names_[k], s);
  }
}

RunSummary::Settling RunSummary::settling(double tol) const {
  Settling out;
  out.complete_revolutions = static_cast<int>(revolution_peaks_.size());
  for (std::size_t r = 1; r < revolution_peaks_.size(); ++r) {
    double change = 0.0;
    for (std::size_t k = 0; k < revolution_peaks_[r].size(); ++k) {
      const double a = revolution_peaks_[r][k], b = revolution_peaks_[r - 1][k];
      if (std::max(a, b) > 0) change = std::max(change, std::abs(a - b) / std::max(a, b));
    }
    out.last_change = change;
    if (change <= tol && out.settled_from_revolution < 0)
      out.settled_from_revolution = static_cast<int>(r) + 1;
    else if (change > tol)
      out.settled_from_revolution = -1;
  }
  return out;
}

}  // namespace valvetrain_hil::analysis
