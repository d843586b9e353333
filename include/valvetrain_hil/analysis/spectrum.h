// Spectra of a uniformly sampled signal (time or cam angle): Welch's averaged periodogram with
// a Hann window and 50 % overlap, one-sided, as a density (unit^2 per Hz, or per order); the
// cross-spectrum and magnitude-squared coherence of two signals; the order spectrum of one
// synchronous average and the coherence of a recording's cycles with a simulated one; the
// largest local maxima of a spectrum.
#pragma once

#include "valvetrain_hil/analysis/order_tracking.h"

#include <complex>
#include <cstddef>
#include <vector>

namespace valvetrain_hil::analysis {

struct Spectrum {
  std::vector<double> frequency;  ///< Hz (or orders, when the rate is in samples per cycle)
  std::vector<double> value;      ///< density, or amplitude for the order spectrum
  int segments = 0;               ///< averaged (Welch)
  std::size_t segment_length = 0;
  double resolution = 0.0;        ///< bin spacing
};

/// @param rate samples per second (or per cam cycle)
/// @param segment_length samples per segment (the signal is shorter: one segment, zero-padded)
/// @throws std::invalid_argument for an empty signal, a segment below 8 or a rate <= 0
Spectrum welch_psd(const std::vector<double>& x, double rate, std::size_t segment_length);

/// |Pxy|^2 / (Pxx Pyy) per frequency, Welch-averaged like welch_psd (x.size() == y.size()).
Spectrum coherence(const std::vector<double>& x, const std::vector<double>& y, double rate,
                   std::size_t segment_length);

/// Amplitude of each order 0 .. N/2 of one cycle of N points: 2 |X_k| / N (|X_0| / N at 0), so a
/// component a cos(k theta + phi) reads a.
Spectrum order_spectrum(const std::vector<double>& cycle);

/// Magnitude-squared coherence, per order k = 0 .. N/2, of a recording's cycles with a
/// simulation's synchronous average, estimated over the recording's cycles paired in cam
/// angle: |sum_i X_i conj(Y)|^2 / (sum_i |X_i|^2 * n |Y|^2) = |mean X_i|^2 / mean |X_i|^2. So 1
/// where the order repeats identically every cycle (the part a periodic simulation can
/// explain), about 1/n where it is noise; NaN at orders the simulation does not have (|Y| below
/// 1e-9 of its largest order).
/// @throws std::invalid_argument when the two are on different angle grids or lack order_power
Spectrum order_coherence(const SynchronousAverage& recording, const SynchronousAverage& simulation);

struct SpectralPeak {
  double frequency = 0.0;  ///< refined by a parabola through the three bins around the maximum
  double value = 0.0;
  std::size_t bin = 0;
};
/// The `count` largest local maxima between `from` and `to` (frequency units), largest first,
/// none within `min_separation` of a larger one (a line spectrum's neighbouring harmonics are
/// one resonance).
std::vector<SpectralPeak> find_peaks(const Spectrum& s, std::size_t count, double from, double to,
                                     double min_separation = 0.0);

}  // namespace valvetrain_hil::analysis
