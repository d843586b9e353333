#include "valvetrain_hil/analysis/order_tracking.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace valvetrain_hil::analysis {

namespace {
constexpr double kTwoPi = 2.0 * M_PI;

/// Piecewise-linear interpolation of (t, a) at `times`, extrapolating with the end intervals.
std::vector<double> interpolate(const std::vector<double>& t, const std::vector<double>& a,
                                const std::vector<double>& times) {
  std::vector<double> out(times.size());
  std::size_t j = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double x = times[i];
    while (j + 2 < t.size() && t[j + 1] < x) ++j;
    while (j > 0 && t[j] > x) --j;
    const double u = (x - t[j]) / (t[j + 1] - t[j]);
    out[i] = a[j] + u * (a[j + 1] - a[j]);
  }
  return out;
}

void check_increasing(const std::vector<double>& t, const char* what) {
  if (t.size() < 2) throw std::invalid_argument(std::string(what) + ": fewer than 2 readings");
  for (std::size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1])) throw std::invalid_argument(std::string(what) + ": stamps not increasing");
}
}  // namespace

std::vector<double> cam_angle_from_readings(const std::vector<double>& stamps, const std::vector<double>& angles,
                                            const std::vector<double>& times) {
  check_increasing(stamps, "cam angle readings");
  if (angles.size() != stamps.size()) throw std::invalid_argument("cam angle readings: stamps and angles differ in count");
  // Unwrap: the cam turns forward less than half a turn between readings.
  std::vector<double> unwrapped(angles.size());
  unwrapped[0] = angles[0];
  for (std::size_t i = 1; i < angles.size(); ++i) {
    double d = std::remainder(angles[i] - angles[i - 1], kTwoPi);
    unwrapped[i] = unwrapped[i - 1] + d;
  }
  return interpolate(stamps, unwrapped, times);
}

std::vector<double> cam_angle_from_pulses(const std::vector<double>& pulse_stamps, double pulse_angle_rad,
                                          const std::vector<double>& times) {
  check_increasing(pulse_stamps, "cam pulses");
  std::vector<double> angle(pulse_stamps.size());
  for (std::size_t i = 0; i < angle.size(); ++i) angle[i] = pulse_angle_rad + kTwoPi * static_cast<double>(i);
  return interpolate(pulse_stamps, angle, times);
}

SpeedTable speed_from_readings(const std::vector<double>& stamps, const std::vector<double>& angles, double step_s) {
  if (!(step_s > 0.0)) throw std::invalid_argument("speed from readings: the step must be > 0");
  check_increasing(stamps, "cam angle readings");
  SpeedTable out;
  std::vector<double> at;
  for (double t = stamps.front(); t <= stamps.back() + 1e-12; t += step_s) at.push_back(t);
  if (at.size() < 2) throw std::invalid_argument("speed from readings: the readings span less than one step");
  const std::vector<double> a = cam_angle_from_readings(stamps, angles, at);
  for (std::size_t i = 0; i + 1 < at.size(); ++i) {
    out.time_s.push_back(0.5 * (at[i] + at[i + 1]));
    out.speed_rad_s.push_back((a[i + 1] - a[i]) / (at[i + 1] - at[i]));
  }
  return out;
}

AngleSignal resample_to_angle(const std::vector<double>& theta, const std::vector<double>& x, int points_per_cycle) {
  if (theta.size() != x.size()) throw std::invalid_argument("resample: angles and values differ in count");
  if (x.size() < 4) throw std::invalid_argument("resample: fewer than 4 samples");
  if (points_per_cycle < 8) throw std::invalid_argument("resample: fewer than 8 points per cycle");
  for (std::size_t i = 1; i < theta.size(); ++i)
    if (!(theta[i] > theta[i - 1]))
      throw std::invalid_argument("resample: the cam angle does not increase at sample " + std::to_string(i));
  const double step = kTwoPi / points_per_cycle;
  AngleSignal s;
  s.points_per_cycle = points_per_cycle;
  // Grid points strictly inside the second and the second-last samples (four neighbours each).
  const long long first = static_cast<long long>(std::ceil(theta[1] / step));
  const long long last = static_cast<long long>(std::floor(theta[theta.size() - 2] / step));
  s.first_angle_rad = static_cast<double>(first) * step;
  if (last < first) return s;
  s.value.reserve(static_cast<std::size_t>(last - first + 1));
  std::size_t j = 1;  // theta[j] <= a < theta[j + 1]
  for (long long g = first; g <= last; ++g) {
    const double a = static_cast<double>(g) * step;
    while (j + 2 < theta.size() && theta[j + 1] <= a) ++j;
    // Catmull-Rom on a non-uniform abscissa: Hermite with finite-difference slopes.
    const double t0 = theta[j - 1], t1 = theta[j], t2 = theta[j + 1], t3 = theta[std::min(j + 2, theta.size() - 1)];
    const double x0 = x[j - 1], x1 = x[j], x2 = x[j + 1], x3 = x[std::min(j + 2, x.size() - 1)];
    const double h = t2 - t1;
    const double m1 = (x2 - x0) / (t2 - t0) * h;
    const double m2 = (t3 > t1 ? (x3 - x1) / (t3 - t1) : (x2 - x1) / h) * h;
    const double u = (a - t1) / h, u2 = u * u, u3 = u2 * u;
    s.value.push_back((2 * u3 - 3 * u2 + 1) * x1 + (u3 - 2 * u2 + u) * m1 + (-2 * u3 + 3 * u2) * x2 + (u3 - u2) * m2);
  }
  return s;
}

SynchronousAverage synchronous_average(const AngleSignal& s) { return synchronous_average(std::vector<AngleSignal>{s}); }

SynchronousAverage synchronous_average(const std::vector<AngleSignal>& runs) {
  if (runs.empty() || runs.front().points_per_cycle <= 0) throw std::invalid_argument("synchronous average: no angle grid");
  const int N = runs.front().points_per_cycle;
  // Each run's whole cycles: the first grid index that is a multiple of N, then N at a time.
  std::vector<const double*> cycles;
  SynchronousAverage out;
  bool first = true;
  for (const AngleSignal& s : runs) {
    if (s.points_per_cycle != N) throw std::invalid_argument("synchronous average: runs on different angle grids");
    const long long first_index = std::llround(s.first_angle_rad / (kTwoPi / N));
    const long long start_cycle = static_cast<long long>(std::ceil(static_cast<double>(first_index) / N));
    const long long offset = start_cycle * N - first_index;
    const long long available = static_cast<long long>(s.value.size()) - offset;
    const long long whole = available > 0 ? available / N : 0;
    if (whole > 0 && first) {
      out.first_cycle = start_cycle;
      first = false;
    }
    for (long long c = 0; c < whole; ++c) cycles.push_back(s.value.data() + offset + c * N);
  }
  out.cycles = static_cast<int>(cycles.size());
  if (out.cycles == 0) throw std::invalid_argument("synchronous average: the signal holds no whole cam cycle");
  out.mean.assign(static_cast<std::size_t>(N), 0.0);
  out.std_dev.assign(static_cast<std::size_t>(N), 0.0);
  for (const double* c : cycles)
    for (int k = 0; k < N; ++k) out.mean[k] += c[k];
  for (double& m : out.mean) m /= out.cycles;
  double var_sum = 0.0, mean_sq = 0.0;
  for (int k = 0; k < N; ++k) {
    double v = 0.0;
    for (const double* c : cycles) v += (c[k] - out.mean[k]) * (c[k] - out.mean[k]);
    v = out.cycles > 1 ? v / (out.cycles - 1) : 0.0;
    out.std_dev[k] = std::sqrt(v);
    var_sum += v;
    mean_sq += out.mean[k] * out.mean[k];
  }
  out.scatter = mean_sq > 0.0 ? std::sqrt(var_sum / mean_sq) : 0.0;
  return out;
}

}  // namespace valvetrain_hil::analysis
