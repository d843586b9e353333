#include "valvetrain_hil/model/periodic_smoothing_spline.h"

#include "function_clones.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace valvetrain_hil::model {

namespace {
std::size_t wrap_index(std::ptrdiff_t i, std::size_t n) {
  const auto ni = static_cast<std::ptrdiff_t>(n);
  return static_cast<std::size_t>(((i % ni) + ni) % ni);
}
}  // namespace

PeriodicSmoothingSpline::PeriodicSmoothingSpline(std::vector<double> x, std::vector<double> y,
                                                 double period, double lambda)
    : x_(std::move(x)), period_(period) {
  const std::size_t n = x_.size();
  if (n < 4) throw std::invalid_argument("periodic spline needs at least 4 points");
  if (y.size() != n) throw std::invalid_argument("periodic spline: x and y differ in length");
  if (!(period > 0.0) || !std::isfinite(period))
    throw std::invalid_argument("periodic spline: period must be positive and finite");
  if (!(lambda >= 0.0) || !std::isfinite(lambda))
    throw std::invalid_argument("periodic spline: smoothing weight must be >= 0 and finite");
  h_.resize(n);
  for (std::size_t i = 0; i + 1 < n; ++i) h_[i] = x_[i + 1] - x_[i];
  h_[n - 1] = x_[0] + period - x_[n - 1];
  for (std::size_t i = 0; i < n; ++i) {
    if (!(h_[i] > 0.0))
      throw std::invalid_argument("periodic spline: abscissae must increase strictly within one "
                                  "period (interval " + std::to_string(i) + ")");
  }
  const double h_mean = period / static_cast<double>(n);
  uniform_ = std::all_of(h_.begin(), h_.end(),
                         [&](double h) { return std::abs(h - h_mean) <= 1e-9 * h_mean; });

  // Q (symmetric here, cyclic tridiagonal) maps values to jumps of slope; R maps second
  // derivatives to the same jumps; W holds the quadrature weights.
  using Triplet = Eigen::Triplet<double>;
  std::vector<Triplet> q_entries, r_entries;
  Eigen::VectorXd w_inv(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t im = wrap_index(static_cast<std::ptrdiff_t>(i) - 1, n);
    const std::size_t ip = wrap_index(static_cast<std::ptrdiff_t>(i) + 1, n);
    const double hm = h_[im], hi = h_[i];
    q_entries.emplace_back(i, im, 1.0 / hm);
    q_entries.emplace_back(i, i, -1.0 / hm - 1.0 / hi);
    q_entries.emplace_back(i, ip, 1.0 / hi);
    r_entries.emplace_back(i, im, hm / 6.0);
    r_entries.emplace_back(i, i, (hm + hi) / 3.0);
    r_entries.emplace_back(i, ip, hi / 6.0);
    w_inv[static_cast<Eigen::Index>(i)] = 2.0 / (hm + hi);
  }
  const auto nn = static_cast<Eigen::Index>(n);
  Eigen::SparseMatrix<double> q(nn, nn), r(nn, nn);
  q.setFromTriplets(q_entries.begin(), q_entries.end());  // duplicates (n small) are summed
  r.setFromTriplets(r_entries.begin(), r_entries.end());

  Eigen::Map<const Eigen::VectorXd> yv(y.data(), nn);
  // (R + lambda Q W^-1 Q) gamma = Q y ;  a = y - lambda W^-1 Q gamma   (Green & Silverman 2.1)
  Eigen::SparseMatrix<double> system = r + lambda * (q * w_inv.asDiagonal() * q);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(system);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("periodic spline: factorisation failed");
  const Eigen::VectorXd gamma = solver.solve(q * yv);
  const Eigen::VectorXd a = yv - lambda * (w_inv.asDiagonal() * (q * gamma));

  a_.assign(a.data(), a.data() + n);
  c_.assign(gamma.data(), gamma.data() + n);
  b_.resize(n);
  d_.resize(n);
  double sum_sq = 0.0;
  residual_max_ = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t ip = wrap_index(static_cast<std::ptrdiff_t>(i) + 1, n);
    const double hi = h_[i];
    d_[i] = (c_[ip] - c_[i]) / (6.0 * hi);
    b_[i] = (a_[ip] - a_[i]) / hi - hi * (2.0 * c_[i] + c_[ip]) / 6.0;
    const double res = y[i] - a_[i];
    sum_sq += res * res;
    residual_max_ = std::max(residual_max_, std::abs(res));
  }
  residual_rms_ = std::sqrt(sum_sq / static_cast<double>(n));
}

double PeriodicSmoothingSpline::min_step() const { return *std::min_element(h_.begin(), h_.end()); }

std::size_t PeriodicSmoothingSpline::interval_of(double xw) const {
  const std::size_t n = x_.size();
  if (uniform_) {
    const auto i = static_cast<std::size_t>((xw - x_[0]) / (period_ / static_cast<double>(n)));
    return std::min(i, n - 1);
  }
  const auto it = std::upper_bound(x_.begin(), x_.end(), xw);
  return static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - x_.begin()) - 1));
}

SplinePoint PeriodicSmoothingSpline::evaluate(double x) const {
  std::size_t hint = x_.size();  // none: binary search
  return evaluate(x, hint);
}

VT_CLONES SplinePoint PeriodicSmoothingSpline::evaluate(double x, std::size_t& hint) const {
  double xw = x - x_[0];
  if (xw < 0.0 || xw >= period_) xw -= period_ * std::floor(xw / period_);
  if (xw >= period_) xw = 0.0;  // rounding at the top of the period
  xw += x_[0];
  const std::size_t n = x_.size();
  std::size_t i;
  const auto upper = [&](std::size_t k) { return k + 1 < n ? x_[k + 1] : x_[0] + period_; };
  if (hint < n && xw >= x_[hint] && xw < upper(hint)) {
    i = hint;
  } else if (hint + 1 < n && xw >= x_[hint + 1] && xw < upper(hint + 1)) {
    i = hint + 1;
  } else {
    i = interval_of(xw);
  }
  hint = i;
  const double t = xw - x_[i];
  SplinePoint p;
  p.value = a_[i] + t * (b_[i] + t * (0.5 * c_[i] + t * d_[i]));
  p.d1 = b_[i] + t * (c_[i] + 3.0 * d_[i] * t);
  p.d2 = c_[i] + 6.0 * d_[i] * t;
  p.d3 = 6.0 * d_[i];
  return p;
}

}  // namespace valvetrain_hil::model
