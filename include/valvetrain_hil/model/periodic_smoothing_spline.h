// Periodic cubic smoothing spline (Reinsch's construction, periodic form).
//
// Given samples y_i at strictly increasing abscissae x_i covering one period
// [x_0, x_0 + P) (the closing point x_0 + P is not passed), the spline f minimises
//
//     sum_i w_i (y_i - f(x_i))^2  +  lambda * integral_period f''(x)^2 dx
//
// with trapezoid weights w_i = (h_{i-1} + h_i) / 2, so the first term approximates
// integral (y - f)^2 dx and the result does not depend on the sampling density.
// For a harmonic of angular order n (period 2 pi) the continuous form of this filter has
// gain 1 / (1 + lambda n^4): lambda = n_c^-4 puts the half-power point at order n_c.
// lambda = 0 gives the interpolating periodic cubic spline.
// Reference: Green & Silverman, Nonparametric Regression and Generalized Linear Models
// (1994), ch. 2 (value/second-derivative form, Q and R matrices).
#pragma once

#include <cstddef>
#include <vector>

namespace valvetrain_hil::model {

/// Value and the first three derivatives of a spline at one abscissa.
struct SplinePoint {
  double value = 0.0;
  double d1 = 0.0;
  double d2 = 0.0;
  double d3 = 0.0;
};

class PeriodicSmoothingSpline {
 public:
  /// @param x strictly increasing, x.back() < x.front() + period, at least 4 points.
  /// @param y samples, same length as x.
  /// @param period the period P (> x.back() - x.front()).
  /// @param lambda smoothing weight >= 0 (units of x^4).
  /// @throws std::invalid_argument when a precondition is violated.
  PeriodicSmoothingSpline(std::vector<double> x, std::vector<double> y, double period,
                          double lambda);

  /// Evaluates at any x (wrapped into the period).
  SplinePoint evaluate(double x) const;
  /// The same, starting the interval search at `hint` (the interval of the caller's previous
  /// point, updated): a caller that moves along the curve finds its interval in one or two
  /// comparisons instead of a binary search (the real-time model, every step).
  SplinePoint evaluate(double x, std::size_t& hint) const;

  /// RMS of y_i - f(x_i): how far smoothing moved the curve from the table.
  double residual_rms() const { return residual_rms_; }
  /// Largest |y_i - f(x_i)|.
  double residual_max() const { return residual_max_; }

  double period() const { return period_; }
  double min_step() const;
  double x0() const { return x_.front(); }
  std::size_t size() const { return x_.size(); }

 private:
  std::size_t interval_of(double wrapped_x) const;

  std::vector<double> x_;  // knots, x_[0] .. x_[N-1]
  std::vector<double> h_;  // h_[i] = x_[i+1] - x_[i], periodic (h_[N-1] closes the period)
  std::vector<double> a_;  // spline values at the knots
  std::vector<double> b_;  // first derivative at the knots
  std::vector<double> c_;  // second derivative at the knots
  std::vector<double> d_;  // third derivative / 6 on each interval
  double period_ = 0.0;
  bool uniform_ = false;
  double residual_rms_ = 0.0;
  double residual_max_ = 0.0;
};

}  // namespace valvetrain_hil::model
