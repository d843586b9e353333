#include "valvetrain_hil/model/phasing.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace valvetrain_hil::model {

double wrap_angle(double a) {
  constexpr double two_pi = 2.0 * M_PI;
  double w = std::fmod(a, two_pi);
  if (w < 0.0) w += two_pi;
  return w >= two_pi ? 0.0 : w;
}

double firing_tdc_cam_angle(const Phasing& phasing, int cylinder) {
  const auto& order = phasing.firing_order;
  for (std::size_t k = 0; k < order.size(); ++k)
    if (order[k] == cylinder)
      return 2.0 * M_PI * static_cast<double>(k) / static_cast<double>(order.size());
  throw std::invalid_argument("cylinder " + std::to_string(cylinder) +
                              " is not in the firing order");
}

double lobe_centre_cam_angle(const Phasing& phasing, const CamParameters& cam) {
  const double centre = cam.kind == ValveKind::Inlet ? phasing.inlet_lobe_centre_rad
                                                     : phasing.exhaust_lobe_centre_rad;
  return wrap_angle(firing_tdc_cam_angle(phasing, cam.cylinder) + centre);
}

}  // namespace valvetrain_hil::model
