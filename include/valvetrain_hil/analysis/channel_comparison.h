// One measured accelerometer channel against the simulation of it, in the angle domain: both
// resampled onto the same cam-angle grid (from their references; a measurement without one is
// given the simulation's mean speed and aligned by cross-correlation over one cam cycle, which
// the result says), averaged over whole cycles, compared by the metrics of
// comparison_metrics.h; their Welch spectra and order spectra with the main peaks and which
// match; per order, the coherence of the measured cycles with the simulation. No ROS here: the channels come from sampled_channel.h.
#pragma once

#include "valvetrain_hil/analysis/channel_analysis.h"
#include "valvetrain_hil/analysis/comparison_metrics.h"
#include "valvetrain_hil/analysis/order_tracking.h"
#include "valvetrain_hil/analysis/resonance_fit.h"
#include "valvetrain_hil/analysis/sampled_channel.h"
#include "valvetrain_hil/analysis/spectrum.h"

#include <optional>
#include <string>
#include <vector>

namespace valvetrain_hil::analysis {

struct ComparisonOptions {
  int points_per_cycle = 1024;
  std::size_t welch_segment = 8192;  ///< Hann, 50 % overlap
  double max_frequency_hz = 5000.0;  ///< peaks searched below this (and above 20 Hz)
  std::size_t peaks = 6;
  double peak_match_tolerance = 0.03;  ///< relative frequency difference for two peaks to match
  double peak_separation_hz = 100.0;   ///< PSD peaks closer than this to a larger one are one
  int max_order = 10;                  ///< order peaks searched in orders 1 .. max_order
};

struct PeakMatch {
  SpectralPeak measured;
  std::optional<SpectralPeak> simulated;  ///< the nearest within the tolerance
};

struct ChannelComparison {
  std::string measured_source, simulated_source;
  std::string alignment;  ///< how the measured cam angle was found
  bool aligned_by_correlation = false;
  double mean_speed_rpm = 0.0;            ///< measured, cam
  double simulated_mean_speed_rpm = 0.0;
  /// The valve-train mode where it rings freely (resonance_fit.h), each side at its own speed.
  ResonanceFit measured_mode, simulated_mode;
  double measured_mode_hz = 0.0, simulated_mode_hz = 0.0;
  SynchronousAverage measured, simulated;
  CurveMetrics metrics;
  Spectrum measured_psd, simulated_psd, measured_orders, simulated_orders;
  std::vector<PeakMatch> psd_peaks, order_peaks;
  /// Per order: the measured cycles' coherence with the simulated average (order_coherence),
  /// and the same of the simulation's cycles with their own average (how periodic it is).
  Spectrum coherence, simulated_periodicity;
  /// The coherence at the order nearest `hz` at the measured mean speed (NaN beyond the grid).
  double coherence_at_hz(double hz) const;
  std::vector<Gap> measured_gaps, simulated_gaps;
};

/// The two sides accumulated (streaming); `measured_alignment` says where the measured cam
/// angle came from, empty when it was the simulation's mean speed (then the phase is found by
/// correlation and the measured average moved by it).
/// @throws std::invalid_argument naming the side that holds no whole cam cycle
/// `half_turn_ambiguous`: the measured cam angle is known up to half a revolution (a TDC
/// pulse comes once per crank revolution): the measured average is also tried moved by 180 deg,
/// and the one that correlates better with the simulation is kept, which the alignment says.
ChannelComparison compare_analyses(const ChannelAnalysis& measured, const ChannelAnalysis& simulated,
                                   const std::string& measured_alignment, const ComparisonOptions& o = ComparisonOptions(),
                                   bool half_turn_ambiguous = false);

/// Mean cam speed [rad/s] over a reference's readings.
double mean_speed_of(const AngleReference& ref);

/// The same from channels in memory (the live node's windows, tests).
/// @param measured_ref the measurement's cam-angle reference, if it has one
ChannelComparison compare_channels(const SampledChannel& measured, const AngleReference* measured_ref,
                                   const SampledChannel& simulated, const AngleReference& simulated_ref,
                                   const ComparisonOptions& o = ComparisonOptions());

}  // namespace valvetrain_hil::analysis
