// How well a computed curve c follows a measured one m over one cam cycle (two synchronous
// averages on the same angle grid, periodic). Definitions (README, "Comparing with a
// measurement"), sums over the N points of the cycle:
//   Pearson r = sum (m - mean m)(c - mean c) / sqrt(sum (m - mean m)^2 sum (c - mean c)^2)
//   NRMSE     = sqrt(mean (c - m)^2) / sqrt(mean m^2)
//   p2p ratio = (max c - min c) / (max m - min m)
//   Sprague-Geers magnitude  M = sqrt(sum c^2 / sum m^2) - 1
//                 phase      P = arccos(sum c m / sqrt(sum c^2 sum m^2)) / pi
//                 comprehensive C = sqrt(M^2 + P^2)
//   shift: the angle by which c must be moved back to correlate best with m (circular
//          cross-correlation; positive: c lags m), refined between grid points by a parabola.
#pragma once

#include <vector>

namespace valvetrain_hil::analysis {

struct CurveMetrics {
  double pearson_r = 0.0;
  double nrmse = 0.0;
  double peak_to_peak_ratio = 0.0;
  double sg_magnitude = 0.0, sg_phase = 0.0, sg_comprehensive = 0.0;
  double shift_rad = 0.0;        ///< cam angle, in (-pi, pi]
  double pearson_r_shifted = 0.0;  ///< r at the best shift (whole grid points)
};

/// @throws std::invalid_argument for curves of different length, fewer than 8 points, or a
///         measured curve that is all zero
CurveMetrics compare_curves(const std::vector<double>& measured, const std::vector<double>& computed);

/// "good" (r >= 0.9 and C <= 0.2), "fair" (r >= 0.7 and C <= 0.4), else "poor" (README).
const char* verdict(const CurveMetrics& m);

}  // namespace valvetrain_hil::analysis
