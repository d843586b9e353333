#include "valvetrain_hil/analysis/comparison_metrics.h"

#include "valvetrain_hil/analysis/real_fft.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::analysis {

namespace {
double pearson(const std::vector<double>& m, const std::vector<double>& c, std::size_t shift) {
  const std::size_t n = m.size();
  double mm = 0.0, mc = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mm += m[i];
    mc += c[i];
  }
  mm /= static_cast<double>(n);
  mc /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dm = m[i] - mm, dc = c[(i + shift) % n] - mc;
    sxy += dm * dc;
    sxx += dm * dm;
    syy += dc * dc;
  }
  return sxx > 0.0 && syy > 0.0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}
}  // namespace

CurveMetrics compare_curves(const std::vector<double>& m, const std::vector<double>& c) {
  const std::size_t n = m.size();
  if (c.size() != n) throw std::invalid_argument("compare: the two curves differ in length");
  if (n < 8) throw std::invalid_argument("compare: fewer than 8 points per cycle");
  double m2 = 0.0, c2 = 0.0, cm = 0.0, e2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    m2 += m[i] * m[i];
    c2 += c[i] * c[i];
    cm += c[i] * m[i];
    e2 += (c[i] - m[i]) * (c[i] - m[i]);
  }
  if (!(m2 > 0.0)) throw std::invalid_argument("compare: the measured curve is zero everywhere");
  CurveMetrics r;
  r.pearson_r = pearson(m, c, 0);
  r.nrmse = std::sqrt(e2 / m2);
  const auto [m_lo, m_hi] = std::minmax_element(m.begin(), m.end());
  const auto [c_lo, c_hi] = std::minmax_element(c.begin(), c.end());
  r.peak_to_peak_ratio = *m_hi > *m_lo ? (*c_hi - *c_lo) / (*m_hi - *m_lo) : 0.0;
  r.sg_magnitude = std::sqrt(c2 / m2) - 1.0;
  const double cosine = c2 > 0.0 ? std::clamp(cm / std::sqrt(c2 * m2), -1.0, 1.0) : 0.0;
  r.sg_phase = std::acos(cosine) / M_PI;
  r.sg_comprehensive = std::hypot(r.sg_magnitude, r.sg_phase);

  // Circular cross-correlation of the mean-removed curves by FFT: xc[s] = sum m[i] c[i + s].
  std::vector<double> dm(m), dc(c);
  double mean_m = 0.0, mean_c = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mean_m += m[i];
    mean_c += c[i];
  }
  for (std::size_t i = 0; i < n; ++i) {
    dm[i] -= mean_m / static_cast<double>(n);
    dc[i] -= mean_c / static_cast<double>(n);
  }
  RealFft fft(n);
  const std::vector<std::complex<double>> M = fft.forward(dm);
  std::vector<std::complex<double>> X = fft.forward(dc);
  for (std::size_t k = 0; k < X.size(); ++k) X[k] *= std::conj(M[k]);
  const std::vector<double> xc = fft.inverse(X);
  const std::size_t best = static_cast<std::size_t>(std::max_element(xc.begin(), xc.end()) - xc.begin());
  const double y0 = xc[(best + n - 1) % n], y1 = xc[best], y2 = xc[(best + 1) % n];
  const double denom = y0 - 2.0 * y1 + y2;
  const double delta = denom != 0.0 ? 0.5 * (y0 - y2) / denom : 0.0;
  double shift = static_cast<double>(best) + delta;
  if (shift > 0.5 * static_cast<double>(n)) shift -= static_cast<double>(n);
  r.shift_rad = 2.0 * M_PI * shift / static_cast<double>(n);
  r.pearson_r_shifted = pearson(m, c, best);
  return r;
}

const char* verdict(const CurveMetrics& m) {
  if (m.pearson_r >= 0.9 && m.sg_comprehensive <= 0.2) return "good";
  if (m.pearson_r >= 0.7 && m.sg_comprehensive <= 0.4) return "fair";
  return "poor";
}

}  // namespace valvetrain_hil::analysis
