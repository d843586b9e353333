#include "valvetrain_hil/analysis/spectrum.h"

#include "valvetrain_hil/analysis/real_fft.h"
#include "valvetrain_hil/analysis/welch_accumulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::analysis {

namespace {
std::vector<double> hann(std::size_t n) {
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(i) / static_cast<double>(n));
  return w;
}

/// Welch's segments of x (and y), each mean-removed and windowed, through `visit(X, Y)`.
template <typename Visit>
int for_each_segment(const std::vector<double>& x, const std::vector<double>* y, std::size_t L, Visit visit) {
  const std::vector<double> w = hann(L);
  RealFft fft_x(L), fft_y(L);
  std::vector<double> seg(L);
  const std::size_t step = L / 2;
  int count = 0;
  for (std::size_t start = 0; start + L <= x.size(); start += step) {
    auto prepare = [&](const std::vector<double>& v) {
      double mean = 0.0;
      for (std::size_t i = 0; i < L; ++i) mean += v[start + i];
      mean /= static_cast<double>(L);
      for (std::size_t i = 0; i < L; ++i) seg[i] = (v[start + i] - mean) * w[i];
      return seg;
    };
    const auto& X = fft_x.forward(prepare(x));
    if (y)
      visit(X, fft_y.forward(prepare(*y)));
    else
      visit(X, X);
    ++count;
  }
  return count;
}

std::size_t checked_length(std::size_t n, double rate, std::size_t L) {
  if (!(rate > 0.0)) throw std::invalid_argument("spectrum: the sample rate must be > 0");
  if (L < 8) throw std::invalid_argument("spectrum: segments of at least 8 samples");
  if (n < 8) throw std::invalid_argument("spectrum: the signal has fewer than 8 samples");
  return std::min(L, n);
}

Spectrum axis(std::size_t L, double rate) {
  Spectrum s;
  s.segment_length = L;
  s.resolution = rate / static_cast<double>(L);
  s.frequency.resize(L / 2 + 1);
  for (std::size_t k = 0; k < s.frequency.size(); ++k) s.frequency[k] = s.resolution * static_cast<double>(k);
  s.value.assign(s.frequency.size(), 0.0);
  return s;
}
}  // namespace

Spectrum welch_psd(const std::vector<double>& x, double rate, std::size_t segment_length) {
  WelchAccumulator w(rate, checked_length(x.size(), rate, segment_length));
  for (double v : x) w.push(v);
  return w.result();
}

Spectrum coherence(const std::vector<double>& x, const std::vector<double>& y, double rate, std::size_t segment_length) {
  if (x.size() != y.size()) throw std::invalid_argument("coherence: the two signals differ in length");
  const std::size_t L = checked_length(x.size(), rate, segment_length);
  Spectrum s = axis(L, rate);
  std::vector<std::complex<double>> pxy(s.value.size());
  std::vector<double> pxx(s.value.size()), pyy(s.value.size());
  s.segments = for_each_segment(x, &y, L, [&](const auto& X, const auto& Y) {
    for (std::size_t k = 0; k < X.size(); ++k) {
      pxy[k] += std::conj(X[k]) * Y[k];
      pxx[k] += std::norm(X[k]);
      pyy[k] += std::norm(Y[k]);
    }
  });
  for (std::size_t k = 0; k < s.value.size(); ++k)
    s.value[k] = pxx[k] > 0.0 && pyy[k] > 0.0 ? std::norm(pxy[k]) / (pxx[k] * pyy[k]) : 0.0;
  return s;
}

Spectrum order_spectrum(const std::vector<double>& cycle) {
  const std::size_t N = cycle.size();
  if (N < 8) throw std::invalid_argument("order spectrum: fewer than 8 points per cycle");
  Spectrum s = axis(N, static_cast<double>(N));  // one bin per order
  RealFft fft(N);
  const auto& X = fft.forward(cycle);
  for (std::size_t k = 0; k < X.size(); ++k) {
    const bool edge = k == 0 || (N % 2 == 0 && k == N / 2);
    s.value[k] = (edge ? 1.0 : 2.0) * std::abs(X[k]) / static_cast<double>(N);
  }
  s.segments = 1;
  return s;
}

Spectrum order_coherence(const SynchronousAverage& recording, const SynchronousAverage& simulation) {
  const std::size_t N = recording.mean.size();
  if (N < 8 || simulation.mean.size() != N)
    throw std::invalid_argument("order coherence: the two averages are on different angle grids");
  if (recording.order_power.size() != N / 2 + 1)
    throw std::invalid_argument("order coherence: the recording's average has no order power");
  Spectrum s = axis(N, static_cast<double>(N));
  RealFft fft(N);
  const std::vector<std::complex<double>> X = fft.forward(recording.mean);
  const std::vector<std::complex<double>> Y = fft.forward(simulation.mean);
  double y_max = 0.0;
  for (std::size_t k = 1; k < Y.size(); ++k) y_max = std::max(y_max, std::abs(Y[k]));
  for (std::size_t k = 0; k < X.size(); ++k)
    s.value[k] = std::abs(Y[k]) > 1e-9 * y_max && recording.order_power[k] > 0.0
                     ? std::min(1.0, std::norm(X[k]) / recording.order_power[k])
                     : NAN;
  s.segments = recording.cycles;
  return s;
}

std::vector<SpectralPeak> find_peaks(const Spectrum& s, std::size_t count, double from, double to, double min_separation) {
  std::vector<SpectralPeak> peaks;
  const auto& v = s.value;
  for (std::size_t k = 1; k + 1 < v.size(); ++k) {
    if (s.frequency[k] < from || s.frequency[k] > to) continue;
    if (!(v[k] > v[k - 1] && v[k] >= v[k + 1])) continue;
    const double denom = v[k - 1] - 2.0 * v[k] + v[k + 1];
    const double delta = denom != 0.0 ? 0.5 * (v[k - 1] - v[k + 1]) / denom : 0.0;
    peaks.push_back({s.frequency[k] + delta * s.resolution, v[k], k});
  }
  std::sort(peaks.begin(), peaks.end(), [](const SpectralPeak& a, const SpectralPeak& b) { return a.value > b.value; });
  std::vector<SpectralPeak> kept;
  for (const SpectralPeak& p : peaks) {
    if (kept.size() == count) break;
    bool near = false;
    for (const SpectralPeak& k : kept) near = near || std::abs(k.frequency - p.frequency) < min_separation;
    if (!near) kept.push_back(p);
  }
  return kept;
}

}  // namespace valvetrain_hil::analysis
