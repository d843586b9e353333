#include "valvetrain_hil/analysis/order_tracking.h"

#include "valvetrain_hil/analysis/streaming_order_tracking.h"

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

std::vector<double> cam_angle_at(const AngleReference& ref, const std::vector<double>& times) {
  if (ref.kind != "pulse") return cam_angle_from_readings(ref.stamp_s, ref.angle_rad, times);
  check_increasing(ref.stamp_s, "cam pulses");
  if (ref.angle_rad.size() != ref.stamp_s.size()) throw std::invalid_argument("cam pulses: stamps and angles differ in count");
  return interpolate(ref.stamp_s, ref.angle_rad, times);
}

SpeedTable speed_profile(const AngleReference& ref, double step_s) {
  if (!(step_s > 0.0)) throw std::invalid_argument("speed profile: the step must be > 0");
  check_increasing(ref.stamp_s, "cam angle readings");
  SpeedTable out;
  std::vector<double> at;
  for (double t = ref.stamp_s.front(); t <= ref.stamp_s.back() + 1e-12; t += step_s) at.push_back(t);
  if (at.size() < 2) throw std::invalid_argument("speed profile: the readings span less than one step");
  const std::vector<double> a = cam_angle_at(ref, at);
  for (std::size_t i = 0; i + 1 < at.size(); ++i) {
    out.time_s.push_back(0.5 * (at[i] + at[i + 1]));
    out.speed_rad_s.push_back((a[i + 1] - a[i]) / (at[i + 1] - at[i]));
  }
  return out;
}

AngleSignal resample_to_angle(const std::vector<double>& theta, const std::vector<double>& x, int points_per_cycle) {
  if (theta.size() != x.size()) throw std::invalid_argument("resample: angles and values differ in count");
  if (x.size() < 4) throw std::invalid_argument("resample: fewer than 4 samples");
  AngleSignal s;
  s.points_per_cycle = points_per_cycle;
  bool first = true;
  AngleResampler r(points_per_cycle, [&](long long g, double v) {
    if (first) s.first_angle_rad = static_cast<double>(g) * 2.0 * M_PI / points_per_cycle;
    first = false;
    s.value.push_back(v);
  });
  for (std::size_t i = 0; i < x.size(); ++i) r.push(theta[i], x[i]);
  return s;
}

SynchronousAverage synchronous_average(const AngleSignal& s) { return synchronous_average(std::vector<AngleSignal>{s}); }

SynchronousAverage synchronous_average(const std::vector<AngleSignal>& runs) {
  if (runs.empty() || runs.front().points_per_cycle <= 0) throw std::invalid_argument("synchronous average: no angle grid");
  const int N = runs.front().points_per_cycle;
  SynchronousAccumulator acc(N);
  for (const AngleSignal& s : runs) {
    if (s.points_per_cycle != N) throw std::invalid_argument("synchronous average: runs on different angle grids");
    const long long first = std::llround(s.first_angle_rad / (kTwoPi / N));
    for (std::size_t i = 0; i < s.value.size(); ++i) acc.push(first + static_cast<long long>(i), s.value[i]);
    acc.end_run();
  }
  return acc.result();
}

}  // namespace valvetrain_hil::analysis
