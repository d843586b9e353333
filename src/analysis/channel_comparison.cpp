#include "valvetrain_hil/analysis/channel_comparison.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace valvetrain_hil::analysis {

namespace {
/// One side from memory: each run with its angles, then the gaps.
template <typename AngleOf>
ChannelAnalysis analyse(const SampledChannel& ch, const ComparisonOptions& o, AngleOf angle_of) {
  ChannelAnalysis a(ch.source, ch.type, o.points_per_cycle, o.welch_segment);
  a.set_sample_rate(ch.sample_rate_hz);
  for (const auto& run : ch.runs) {
    if (run.value.size() >= 4) {
      const std::vector<double> theta = angle_of(run.time_s);
      for (std::size_t i = 0; i < run.value.size(); ++i) a.sample(run.time_s[i], theta[i], run.value[i]);
    }
    a.end_run();
  }
  for (const Gap& g : ch.gaps) a.add_gap(g);
  return a;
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

std::vector<double> rotated(const std::vector<double>& v, double shift_rad) {
  // v moved forward by shift (whole grid points): out[k] = v[k - s].
  const long long n = static_cast<long long>(v.size());
  const long long s = std::llround(shift_rad / (2 * M_PI) * static_cast<double>(n));
  std::vector<double> out(v.size());
  for (long long k = 0; k < n; ++k) out[static_cast<std::size_t>(k)] = v[static_cast<std::size_t>(((k - s) % n + n) % n)];
  return out;
}
}  // namespace

ChannelComparison compare_analyses(const ChannelAnalysis& measured, const ChannelAnalysis& simulated,
                                   const std::string& measured_alignment, const ComparisonOptions& o,
                                   bool half_turn_ambiguous) {
  ChannelComparison r;
  r.measured_source = measured.source();
  r.simulated_source = simulated.source();
  r.measured_gaps = measured.gaps();
  r.simulated_gaps = simulated.gaps();
  r.simulated = simulated.average();
  r.measured = measured.average();
  r.mean_speed_rpm = measured.mean_speed_rpm();
  r.simulated_mean_speed_rpm = simulated.mean_speed_rpm();
  r.metrics = compare_curves(r.measured.mean, r.simulated.mean);
  r.alignment = measured_alignment;
  if (half_turn_ambiguous && !measured_alignment.empty()) {
    const std::vector<double> half = rotated(r.measured.mean, M_PI);
    const CurveMetrics other = compare_curves(half, r.simulated.mean);
    const bool moved = other.pearson_r > r.metrics.pearson_r;
    char text[200];
    std::snprintf(text, sizeof text,
                  "; TDC pulse: the cam phase is ambiguous by 180 deg, resolved by correlation with the simulation "
                  "(r %.3f as recorded, %.3f moved by 180 deg: %s)",
                  r.metrics.pearson_r, other.pearson_r, moved ? "moved" : "kept");
    r.alignment += text;
    if (moved) {
      r.measured.mean = half;
      r.measured.std_dev = rotated(r.measured.std_dev, M_PI);
      r.metrics = other;
    }
  }
  if (measured_alignment.empty()) {
    // Move the measurement by the shift found, so that the curves (and the metrics) compare
    // like with like; the shift itself says where the measurement's cycle starts.
    r.aligned_by_correlation = true;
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
  r.measured_psd = measured.psd();
  r.simulated_psd = simulated.psd();
  r.measured_orders = order_spectrum(r.measured.mean);
  r.simulated_orders = order_spectrum(r.simulated.mean);
  r.psd_peaks = match(find_peaks(r.measured_psd, o.peaks, 20.0, o.max_frequency_hz, o.peak_separation_hz),
                      find_peaks(r.simulated_psd, 3 * o.peaks, 20.0, o.max_frequency_hz, o.peak_separation_hz),
                      o.peak_match_tolerance);
  r.coherence = order_coherence(r.measured, r.simulated);
  r.simulated_periodicity = order_coherence(r.simulated, r.simulated);
  r.order_peaks = match(find_peaks(r.measured_orders, 3, 0.5, o.max_order + 0.5),
                        find_peaks(r.simulated_orders, 6, 0.5, o.max_order + 0.5), 0.01);
  return r;
}

double ChannelComparison::coherence_at_hz(double hz) const {
  const double order = mean_speed_rpm > 0.0 ? hz / (mean_speed_rpm / 60.0) : -1.0;
  const long long k = std::llround(order);
  if (k < 0 || k >= static_cast<long long>(coherence.value.size())) return NAN;
  return coherence.value[static_cast<std::size_t>(k)];
}

double mean_speed_of(const AngleReference& ref) {
  const double span = ref.stamp_s.back() - ref.stamp_s.front();
  const auto a = cam_angle_at(ref, {ref.stamp_s.front(), ref.stamp_s.back()});
  return (a[1] - a[0]) / span;
}

ChannelComparison compare_channels(const SampledChannel& measured, const AngleReference* measured_ref,
                                   const SampledChannel& simulated, const AngleReference& simulated_ref,
                                   const ComparisonOptions& o) {
  const ChannelAnalysis sim =
      analyse(simulated, o, [&](const std::vector<double>& t) { return cam_angle_at(simulated_ref, t); });
  if (measured_ref) {
    const ChannelAnalysis meas =
        analyse(measured, o, [&](const std::vector<double>& t) { return cam_angle_at(*measured_ref, t); });
    return compare_analyses(meas, sim, "cam angle from " + measured_ref->source + " (" + measured_ref->kind + ")", o);
  }
  // No reference: the simulation's mean speed, the phase by correlation.
  const double omega = mean_speed_of(simulated_ref);
  const double t0 = measured.runs.front().time_s.front();
  const ChannelAnalysis meas = analyse(measured, o, [&](const std::vector<double>& t) {
    std::vector<double> a(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) a[i] = omega * (t[i] - t0);
    return a;
  });
  return compare_analyses(meas, sim, "", o);
}

}  // namespace valvetrain_hil::analysis
