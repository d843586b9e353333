// Welch PSD, coherence, order spectrum and peak finding against analytic answers: a sine's
// power A^2 / 2 and frequency, white noise's flat density 2 sigma^2 / fs, the coherence of a
// noisy linear system 1 / (1 + noise / signal), the amplitudes of orders in one cycle, the
// order coherence of noisy cycles (|S|^2 + N sigma^2 / n) / (|S|^2 + N sigma^2).
#include "valvetrain_hil/analysis/spectrum.h"
#include "valvetrain_hil/analysis/streaming_order_tracking.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

using namespace valvetrain_hil::analysis;

namespace {
std::vector<double> sine(double amplitude, double f, double fs, std::size_t n, double phase = 0.0) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = amplitude * std::sin(2 * M_PI * f * i / fs + phase);
  return x;
}
}  // namespace

TEST(WelchPsd, ASineHasItsPowerAtItsFrequency) {
  const double fs = 20000.0, f = 735.0, A = 3.0;
  const auto x = sine(A, f, fs, 200000);
  const Spectrum s = welch_psd(x, fs, 4096);
  EXPECT_EQ(s.segments, 2 * 200000 / 4096 - 1);
  const auto peaks = find_peaks(s, 1, 10.0, 10000.0);
  ASSERT_EQ(peaks.size(), 1u);
  EXPECT_NEAR(peaks[0].frequency, f, 0.25 * s.resolution);
  // The power under the peak (Hann: the main lobe spans 4 bins): A^2 / 2 within 1 %.
  double power = 0.0;
  for (std::size_t k = peaks[0].bin - 3; k <= peaks[0].bin + 3; ++k) power += s.value[k] * s.resolution;
  EXPECT_NEAR(power, A * A / 2, 0.01 * A * A / 2);
}

TEST(WelchPsd, WhiteNoiseIsFlatAtTwoSigmaSquaredOverFs) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 2.0);
  std::vector<double> x(400000);
  for (double& v : x) v = noise(rng);
  const double fs = 20000.0;
  const Spectrum s = welch_psd(x, fs, 1024);
  double mean = 0.0;
  for (std::size_t k = 5; k + 5 < s.value.size(); ++k) mean += s.value[k];
  mean /= static_cast<double>(s.value.size() - 10);
  EXPECT_NEAR(mean, 2 * 4.0 / fs, 0.02 * 2 * 4.0 / fs);
}

TEST(Coherence, ANoisyLinearSystemHasTheCoherenceOfItsSignalToNoise) {
  std::mt19937 rng(11);
  std::normal_distribution<double> unit(0.0, 1.0);
  const std::size_t n = 200000;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = unit(rng);
  for (std::size_t i = 0; i < n; ++i) y[i] = 0.8 * (i >= 3 ? x[i - 3] : 0.0) + 0.4 * unit(rng);  // gain, delay, noise
  const Spectrum c = coherence(x, y, 20000.0, 1024);
  // gamma^2 = g^2 / (g^2 + sigma_n^2) = 0.64 / 0.80 = 0.8
  double mean = 0.0;
  for (std::size_t k = 5; k + 5 < c.value.size(); ++k) mean += c.value[k];
  mean /= static_cast<double>(c.value.size() - 10);
  EXPECT_NEAR(mean, 0.8, 0.02);
  const Spectrum self = coherence(x, x, 20000.0, 1024);
  for (std::size_t k = 1; k + 1 < self.value.size(); ++k) EXPECT_NEAR(self.value[k], 1.0, 1e-9);
}

TEST(OrderSpectrum, ReadsTheAmplitudeOfEachOrder) {
  const int N = 1024;
  std::vector<double> cycle(N);
  for (int i = 0; i < N; ++i) {
    const double th = 2 * M_PI * i / N;
    cycle[i] = 0.5 + 2.0 * std::cos(3 * th + 0.3) + 1.0 * std::sin(7 * th) + 0.25 * std::cos(63 * th);
  }
  const Spectrum s = order_spectrum(cycle);
  EXPECT_NEAR(s.value[0], 0.5, 1e-12);
  EXPECT_NEAR(s.value[3], 2.0, 1e-12);
  EXPECT_NEAR(s.value[7], 1.0, 1e-12);
  EXPECT_NEAR(s.value[63], 0.25, 1e-12);
  EXPECT_NEAR(s.value[5], 0.0, 1e-12);
  const auto peaks = find_peaks(s, 3, 0.5, 100.0);
  ASSERT_EQ(peaks.size(), 3u);
  EXPECT_EQ(peaks[0].bin, 3u);
  EXPECT_EQ(peaks[1].bin, 7u);
  EXPECT_EQ(peaks[2].bin, 63u);
  // Neighbours of a larger peak are skipped: orders 3 and 7 are 4 apart.
  const auto separated = find_peaks(s, 2, 0.5, 100.0, 5.0);
  ASSERT_EQ(separated.size(), 2u);
  EXPECT_EQ(separated[0].bin, 3u);
  EXPECT_EQ(separated[1].bin, 63u);
}

TEST(OrderCoherence, NoisyCyclesHaveTheCoherenceOfTheirSignalToNoise) {
  // Cycles of N points: order 5 of amplitude 1 (|S_5| = N / 2) identical in every cycle, order 9
  // only as noise in the simulation's eyes (there, but different every cycle), white noise of
  // variance sigma^2 (E|noise_k|^2 = N sigma^2) chosen so that signal and noise are equal at
  // order 5: expected (|S|^2 + N sigma^2 / n) / (|S|^2 + N sigma^2) = 0.5 + 1 / (2 n).
  const int N = 256, n = 400;
  const double sigma = std::sqrt(N / 4.0);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, sigma);
  std::uniform_real_distribution<double> phase(0.0, 2 * M_PI);
  SynchronousAccumulator measured(N), simulated(N);
  for (int c = 0; c < n; ++c) {
    const double random_phase = phase(rng);
    for (int k = 0; k < N; ++k) {
      const double th = 2 * M_PI * k / N;
      const double periodic = std::cos(5 * th) + 0.5 * std::cos(9 * th + 0.3);
      measured.push(static_cast<long long>(c) * N + k, std::cos(5 * th) + 2.0 * std::cos(9 * th + random_phase) + noise(rng));
      simulated.push(static_cast<long long>(c) * N + k, periodic);
    }
  }
  const SynchronousAverage m = measured.result(), s = simulated.result();
  const Spectrum coh = order_coherence(m, s);
  ASSERT_EQ(coh.value.size(), static_cast<std::size_t>(N / 2 + 1));
  EXPECT_EQ(coh.segments, n);
  EXPECT_NEAR(coh.value[5], 0.5 + 0.5 / n, 0.05);
  EXPECT_LT(coh.value[9], 10.0 / n);  // random phase every cycle: nothing repeats
  EXPECT_TRUE(std::isnan(coh.value[7]));  // the simulation has no order 7
  const Spectrum self = order_coherence(s, s);
  EXPECT_NEAR(self.value[5], 1.0, 1e-12);
  EXPECT_NEAR(self.value[9], 1.0, 1e-12);
  SynchronousAverage no_power = m;
  no_power.order_power.clear();
  EXPECT_THROW(order_coherence(no_power, s), std::invalid_argument);
}

TEST(Spectrum, BadInputIsRefused) {
  EXPECT_THROW(welch_psd({}, 20000.0, 1024), std::invalid_argument);
  EXPECT_THROW(welch_psd(std::vector<double>(100, 1.0), 0.0, 1024), std::invalid_argument);
  EXPECT_THROW(coherence(std::vector<double>(100), std::vector<double>(99), 1.0, 64), std::invalid_argument);
  // A signal shorter than a segment: one segment of its own length.
  EXPECT_EQ(welch_psd(std::vector<double>(100, 1.0), 1.0, 1024).segment_length, 100u);
}
