#include "valvetrain_hil/analysis/channel_comparison.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::analysis {

namespace {
std::vector<double> angles_for(const AngleReference& ref, const std::vector<double>& times) {
  if (ref.kind == "pulse") return cam_angle_from_pulses(ref.stamp_s, 0.0, times);
  return cam_angle_from_readings(ref.stamp_s, ref.angle_rad, times);
}

/// Angle-domain runs of a channel; `angle_of` gives the unwrapped cam angle at sample times.
template <typename AngleOf>
std::vector<AngleSignal> to_angle(const SampledChannel& ch, int N, AngleOf angle_of) {
  std::vector<AngleSignal> out;
  for (const auto& run : ch.runs) {
    if (run.value.size() < 4) continue;
    AngleSignal a = resample_to_angle(angle_of(run.time_s), run.value, N);
    if (!a.value.empty()) out.push_back(std::move(a));
  }
  return out;
}

const SampledChannel::Run& longest(const SampledChannel& ch) {
  return *std::max_element(ch.runs.begin(), ch.runs.end(),
                           [](const auto& a, const auto& b) { return a.value.size() < b.value.size(); });
}

std::vector<PeakMatch> match(const std::vector<SpectralPeak>& m, const std::vector<SpectralPeak>& s, double tol) {
  std::vector<PeakMatch> out;
  for (const auto& p : m) {
    PeakMatch pm{p, std::nullopt};
    double best = tol;
    for (const auto& q : s) {
      const double d = std::abs(q.frequency - p.frequency) / p.frequency;
      if (d <= best) {
        best = d;
        pm.simulated = q;
      }
    }
    out.push_back(pm);
  }
  return out;
}

/// Mean cam speed over a channel's runs: the turns its angle runs cover over their duration.
double mean_speed_rpm(const SampledChannel& ch, const std::vector<AngleSignal>& runs, int N) {
  double turns = 0.0, seconds = 0.0;
  for (const auto& a : runs) turns += static_cast<double>(a.value.size()) / N;
  for (const auto& run : ch.runs)
    if (run.time_s.size() >= 4) seconds += run.time_s.back() - run.time_s.front();
  return seconds > 0.0 ? 60.0 * turns / seconds : 0.0;
}

std::vector<double> rotated(const std::vector<double>& v, double shift_rad) {
  // v moved forward by shift (whole grid points): out[k] = v[k - s].
  const long long n = static_cast<long long>(v.size());
  const long long s = std::llround(shift_rad / (2 * M_PI) * static_cast<double>(n));
  std::vector<double> out(v.size());
  for (long long k = 0; k < n; ++k) out[static_cast<std::size_t>(k)] = v[static_cast<std::size_t>(((k - s) % n + n) % n)];
  return out;
}
}  // namespace

ChannelComparison compare_channels(const SampledChannel& measured, const AngleReference* measured_ref,
                                   const SampledChannel& simulated, const AngleReference& simulated_ref,
                                   const ComparisonOptions& o) {
  ChannelComparison r;
  r.measured_source = measured.source;
  r.simulated_source = simulated.source;
  r.measured_gaps = measured.gaps;
  r.simulated_gaps = simulated.gaps;
  const int N = o.points_per_cycle;

  const auto sim_runs = to_angle(simulated, N, [&](const std::vector<double>& t) { return angles_for(simulated_ref, t); });
  try {
    r.simulated = synchronous_average(sim_runs);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(simulated.source + ": the simulation holds no whole cam cycle");
  }
  std::vector<AngleSignal> meas_runs;
  if (measured_ref) {
    r.alignment = "cam angle from " + measured_ref->source + " (" + measured_ref->kind + ")";
    meas_runs = to_angle(measured, N, [&](const std::vector<double>& t) { return angles_for(*measured_ref, t); });
  } else {
    // No reference: the simulation's mean speed, phase found by correlation below.
    const auto& ref = simulated_ref;
    const double span = ref.stamp_s.back() - ref.stamp_s.front();
    const auto unwrapped = cam_angle_from_readings(ref.stamp_s, ref.angle_rad, {ref.stamp_s.front(), ref.stamp_s.back()});
    const double omega = (unwrapped[1] - unwrapped[0]) / span;
    const double t0 = measured.runs.front().time_s.front();
    meas_runs = to_angle(measured, N, [&](const std::vector<double>& t) {
      std::vector<double> a(t.size());
      for (std::size_t i = 0; i < t.size(); ++i) a[i] = omega * (t[i] - t0);
      return a;
    });
    r.aligned_by_correlation = true;
  }
  try {
    r.measured = synchronous_average(meas_runs);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(measured.source + ": the measurement holds no whole cam cycle");
  }
  r.mean_speed_rpm = mean_speed_rpm(measured, meas_runs, N);
  r.simulated_mean_speed_rpm = mean_speed_rpm(simulated, sim_runs, N);
  r.metrics = compare_curves(r.measured.mean, r.simulated.mean);
  if (r.aligned_by_correlation) {
    // Move the measurement by the shift found, so that the curves (and the metrics) compare
    // like with like; the shift itself says where the measurement's cycle starts.
    const double shift = r.metrics.shift_rad;
    r.measured.mean = rotated(r.measured.mean, shift);
    r.measured.std_dev = rotated(r.measured.std_dev, shift);
    r.metrics = compare_curves(r.measured.mean, r.simulated.mean);
    r.metrics.shift_rad = shift;
    char text[160];
    std::snprintf(text, sizeof text,
                  "no cam-angle reference: the simulation's mean speed, aligned by cross-correlation over one "
                  "cam cycle (measurement moved by %.2f deg)",
                  shift * 180.0 / M_PI);
    r.alignment = text;
  }

  r.measured_mode = fit_resonance(r.measured.mean);
  r.simulated_mode = fit_resonance(r.simulated.mean);
  r.measured_mode_hz = r.measured_mode.order * r.mean_speed_rpm / 60.0;
  r.simulated_mode_hz = r.simulated_mode.order * r.simulated_mean_speed_rpm / 60.0;

  const auto& mr = longest(measured);
  const auto& sr = longest(simulated);
  r.measured_psd = welch_psd(mr.value, measured.sample_rate_hz, o.welch_segment);
  r.simulated_psd = welch_psd(sr.value, simulated.sample_rate_hz, o.welch_segment);
  r.measured_orders = order_spectrum(r.measured.mean);
  r.simulated_orders = order_spectrum(r.simulated.mean);
  r.psd_peaks = match(find_peaks(r.measured_psd, o.peaks, 20.0, o.max_frequency_hz, o.peak_separation_hz),
                      find_peaks(r.simulated_psd, 3 * o.peaks, 20.0, o.max_frequency_hz, o.peak_separation_hz),
                      o.peak_match_tolerance);
  r.order_peaks = match(find_peaks(r.measured_orders, 3, 0.5, o.max_order + 0.5),
                        find_peaks(r.simulated_orders, 6, 0.5, o.max_order + 0.5), 0.01);
  return r;
}

}  // namespace valvetrain_hil::analysis
