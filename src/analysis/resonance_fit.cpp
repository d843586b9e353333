#include "valvetrain_hil/analysis/resonance_fit.h"

#include "valvetrain_hil/analysis/spectrum.h"

#include <Eigen/Dense>
#include <unsupported/Eigen/LevenbergMarquardt>

#include <algorithm>
#include <cmath>

namespace valvetrain_hil::analysis {

namespace {
// Residuals of the damped sinusoid, parameters (a, b, w, sigma, c).
struct DampedSine : Eigen::DenseFunctor<double> {
  const Eigen::VectorXd& x;
  const Eigen::VectorXd& y;
  DampedSine(const Eigen::VectorXd& x_, const Eigen::VectorXd& y_)
      : Eigen::DenseFunctor<double>(5, static_cast<int>(x_.size())), x(x_), y(y_) {}
  int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double e = std::exp(-p[3] * x[i]);
      r[i] = e * (p[0] * std::cos(p[2] * x[i]) + p[1] * std::sin(p[2] * x[i])) + p[4] - y[i];
    }
    return 0;
  }
  int df(const Eigen::VectorXd& p, Eigen::MatrixXd& J) const {
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double e = std::exp(-p[3] * x[i]), c = std::cos(p[2] * x[i]), s = std::sin(p[2] * x[i]);
      const double osc = p[0] * c + p[1] * s;
      J(i, 0) = e * c;
      J(i, 1) = e * s;
      J(i, 2) = e * x[i] * (-p[0] * s + p[1] * c);
      J(i, 3) = -x[i] * e * osc;
      J(i, 4) = 1.0;
    }
    return 0;
  }
};

/// a, b, c by linear least squares for fixed w, sigma (the starting point of each fit).
Eigen::VectorXd linear_start(const Eigen::VectorXd& x, const Eigen::VectorXd& y, double w, double sigma) {
  Eigen::MatrixXd A(x.size(), 3);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double e = std::exp(-sigma * x[i]);
    A(i, 0) = e * std::cos(w * x[i]);
    A(i, 1) = e * std::sin(w * x[i]);
    A(i, 2) = 1.0;
  }
  const Eigen::Vector3d abc = A.colPivHouseholderQr().solve(y);
  Eigen::VectorXd p(5);
  p << abc[0], abc[1], w, sigma, abc[2];
  return p;
}
}  // namespace

ResonanceFit fit_resonance(const std::vector<double>& cycle, double min_order, int periods) {
  ResonanceFit best;
  const int N = static_cast<int>(cycle.size());
  if (N < 64) return best;
  const Spectrum orders = order_spectrum(cycle);
  const auto peak = find_peaks(orders, 1, min_order, 0.45 * N);
  if (peak.empty()) return best;
  const double w0 = peak.front().frequency;  // orders = rad^-1 of cam angle
  const double dx = 2 * M_PI / N;
  const int window = static_cast<int>(std::ceil(periods * 2 * M_PI / w0 / dx));
  const int step = std::max(1, static_cast<int>(std::round(2 * M_PI / w0 / dx / 2)));  // half a period
  if (window >= N) return best;
  Eigen::VectorXd x(window), y(window);
  for (int i = 0; i < window; ++i) x[i] = i * dx;
  // The strongest ringing (RMS about the window mean) sets the floor for the candidates.
  std::vector<double> rms;
  for (int start = 0; start + window <= N; start += step) {
    double m = 0.0, v = 0.0;
    for (int i = 0; i < window; ++i) m += cycle[static_cast<std::size_t>(start + i)];
    m /= window;
    for (int i = 0; i < window; ++i) v += std::pow(cycle[static_cast<std::size_t>(start + i)] - m, 2);
    rms.push_back(std::sqrt(v / window));
  }
  const double strongest = *std::max_element(rms.begin(), rms.end());
  int k = 0;
  for (int start = 0; start + window <= N; start += step, ++k) {
    if (rms[static_cast<std::size_t>(k)] < 0.1 * strongest) continue;
    for (int i = 0; i < window; ++i) y[i] = cycle[static_cast<std::size_t>(start + i)];
    Eigen::VectorXd p = linear_start(x, y, w0, 0.05 * w0);
    DampedSine f(x, y);
    Eigen::LevenbergMarquardt<DampedSine> lm(f);
    lm.setMaxfev(200);
    lm.minimize(p);
    if (!(p[2] > 0.5 * w0 && p[2] < 1.5 * w0) || !(p[3] >= 0.0)) continue;  // not this mode, or growing
    Eigen::VectorXd r(window);
    f(p, r);
    const double ss_res = r.squaredNorm(), ss_tot = (y.array() - y.mean()).square().sum();
    const double r2 = ss_tot > 0 ? 1.0 - ss_res / ss_tot : 0.0;
    if (r2 > best.r_squared) {
      best.found = true;
      best.order = p[2];
      best.damping_ratio = p[3] / std::hypot(p[3], p[2]);
      best.amplitude = std::hypot(p[0], p[1]);
      best.start_rad = start * dx;
      best.r_squared = r2;
    }
  }
  return best;
}

}  // namespace valvetrain_hil::analysis
