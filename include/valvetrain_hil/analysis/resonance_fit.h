// The valve-train mode from one cam cycle's synchronous average: a periodic response only has
// lines at cam orders (1.6 % apart at order 63), so the mode is found where the valve train
// rings freely: a damped sinusoid
//   y(x) = exp(-sigma x) (a cos(w x) + b sin(w x)) + c,   x = cam angle from the window start,
// fitted (Levenberg-Marquardt, Eigen) to every window of `periods` periods along the cycle,
// starting from the largest order-spectrum peak above `min_order`; the window fitted best
// (coefficient of determination), among those ringing at a tenth or more of the strongest, wins.
#pragma once

#include <vector>

namespace valvetrain_hil::analysis {

struct ResonanceFit {
  bool found = false;
  double order = 0.0;          ///< the ringing's frequency in cam orders (w); Hz = order x rpm / 60
  double damping_ratio = 0.0;  ///< sigma / sqrt(sigma^2 + w^2)
  double amplitude = 0.0;      ///< sqrt(a^2 + b^2) at the window start
  double start_rad = 0.0;      ///< window start, cam angle
  double r_squared = 0.0;
};

ResonanceFit fit_resonance(const std::vector<double>& cycle, double min_order = 20.0, int periods = 10);

}  // namespace valvetrain_hil::analysis
