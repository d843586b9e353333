#include "valvetrain_hil/model/cam_profile.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace valvetrain_hil::model {

namespace {
constexpr double kTwoPi = 2.0 * M_PI;

PeriodicSmoothingSpline make_spline(const LiftTable& t) {
  if (t.angle_rad.size() != t.lift_m.size())
    throw std::invalid_argument("lift table: angle and lift columns differ in length");
  if (t.angle_rad.size() < 5)
    throw std::invalid_argument("lift table: needs at least 5 points");
  // The closing point (first + 2 pi) is part of the table for clarity; the spline takes
  // one open period.
  std::vector<double> x(t.angle_rad.begin(), t.angle_rad.end() - 1);
  std::vector<double> y(t.lift_m.begin(), t.lift_m.end() - 1);
  return PeriodicSmoothingSpline(std::move(x), std::move(y), kTwoPi, t.smoothing_lambda_rad4);
}
}  // namespace

CamProfile::CamProfile(const LiftTable& table) : spline_(make_spline(table)) {}

CamLift CamProfile::at(double angle) const {
  const SplinePoint p = spline_.evaluate(angle);
  return CamLift{p.value, p.d1, p.d2, p.d3};
}

CamLift CamProfile::at(double angle, std::size_t& hint) const {
  const SplinePoint p = spline_.evaluate(angle, hint);
  return CamLift{p.value, p.d1, p.d2, p.d3};
}

CamProfile::Extremum CamProfile::min_lift_plus_pseudo_accel(int n_grid) const {
  Extremum e{INFINITY, 0.0};
  for (int k = 0; k < n_grid; ++k) {
    const double a = spline_.x0() + kTwoPi * k / n_grid;
    const CamLift l = at(a);
    const double v = l.lift_m + l.pseudo_accel_m_rad2;
    if (v < e.value) e = {v, a};
  }
  return e;
}

}  // namespace valvetrain_hil::model
