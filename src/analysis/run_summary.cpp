#include "valvetrain_hil/analysis/run_summary.h"

#include <cmath>

namespace valvetrain_hil::analysis {

RunSummary::RunSummary(std::vector<std::string> element_names) : names_(std::move(element_names)) {}

void RunSummary::update(Peak& p, double v, const std::string& element, const model::Sample& s) {
  if (std::isnan(v)) return;
  if (!p.seen || v > p.value) p = Peak{v, true, element, s.time_s, s.cam_angle_rad};
}

void RunSummary::add(const model::Sample& s) {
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

}  // namespace valvetrain_hil::analysis
