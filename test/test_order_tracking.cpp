// Computed order tracking against a signal whose angle law is known: an order-63 tone (the
// seed's 735 Hz at 700 r/min) on a cam whose speed drifts by 10 % becomes a pure order on the
// angle grid; the synchronous average recovers the cycle and its scatter measures the noise.
#include "valvetrain_hil/analysis/order_tracking.h"
#include "valvetrain_hil/analysis/spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace valvetrain_hil::analysis;

namespace {
const double kOmega0 = 700 * M_PI / 30;  // cam, rad/s
// theta(t) = omega0 (t + 0.05 t^2): 10 % faster after one second.
double theta_of(double t) { return kOmega0 * (t + 0.05 * t * t); }
double cycle_shape(double th) { return std::sin(63 * th) + 0.5 * std::cos(3 * th) + 0.2 * std::sin(7 * th + 1.0); }
}  // namespace

TEST(OrderTracking, ADriftingSpeedBecomesPureOrders) {
  const double fs = 20000.0;
  std::vector<double> t, th, x;
  for (int i = 0; i < 20000; ++i) {
    t.push_back(i / fs);
    th.push_back(theta_of(t.back()));
    x.push_back(cycle_shape(th.back()));
  }
  const AngleSignal a = resample_to_angle(th, x, 1024);
  const SynchronousAverage avg = synchronous_average(a);
  EXPECT_EQ(avg.cycles, static_cast<int>(std::floor(theta_of(1.0) / (2 * M_PI))) - 1);
  double worst = 0.0;
  for (int k = 0; k < 1024; ++k) worst = std::max(worst, std::abs(avg.mean[k] - cycle_shape(2 * M_PI * k / 1024)));
  EXPECT_LT(worst, 2e-3);  // cubic interpolation of a tone at 0.23 rad per sample
  EXPECT_LT(avg.scatter, 2e-3);
  const Spectrum s = order_spectrum(avg.mean);
  EXPECT_NEAR(s.value[63], 1.0, 2e-3);
  EXPECT_NEAR(s.value[3], 0.5, 1e-3);
  EXPECT_NEAR(s.value[7], 0.2, 1e-3);
}

TEST(OrderTracking, ScatterMeasuresTheCycleToCycleNoise) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<double> th, x;
  for (int i = 0; i < 40000; ++i) {
    th.push_back(theta_of(i / 20000.0));
    x.push_back(cycle_shape(th.back()) + noise(rng));
  }
  const SynchronousAverage avg = synchronous_average(resample_to_angle(th, x, 512));
  // Each grid point interpolates noisy samples (a Catmull-Rom of white noise keeps 0.6-1 of its
  // standard deviation); the RMS of the cycle shape is sqrt(0.5 + 0.125 + 0.02).
  const double rms = std::sqrt(0.5 + 0.125 + 0.02);
  EXPECT_GT(avg.scatter, 0.06 / rms);
  EXPECT_LT(avg.scatter, 0.11 / rms);
}

TEST(OrderTracking, AngleFromReadingsAndFromPulses) {
  std::vector<double> stamps, wrapped, pulses, times;
  for (int i = 0; i <= 1000; ++i) {
    stamps.push_back(i * 1e-3);
    wrapped.push_back(std::fmod(theta_of(i * 1e-3), 2 * M_PI));
  }
  for (int i = 0; i < 500; ++i) times.push_back(0.0005 + i * 0.0017);
  const auto from_readings = cam_angle_from_readings(stamps, wrapped, times);
  for (std::size_t i = 0; i < times.size(); ++i) EXPECT_NEAR(from_readings[i], theta_of(times[i]), 1e-4);
  // Pulses at each whole turn: t with theta(t) = 2 pi j.
  for (int j = 1; j <= 11; ++j) {
    const double target = 2 * M_PI * j;
    pulses.push_back((-1 + std::sqrt(1 + 4 * 0.05 * target / kOmega0)) / (2 * 0.05));
  }
  const auto from_pulses = cam_angle_from_pulses(pulses, 2 * M_PI, {pulses[2], 0.5 * (pulses[4] + pulses[5])});
  EXPECT_NEAR(from_pulses[0], 6 * M_PI, 1e-9);
  // Linear between pulses while the cam accelerates at alpha: off by at most alpha T^2 / 8.
  const double alpha = 2 * 0.05 * kOmega0, T = pulses[5] - pulses[4];
  EXPECT_NEAR(from_pulses[1], theta_of(0.5 * (pulses[4] + pulses[5])), 1.01 * alpha * T * T / 8);
}

TEST(OrderTracking, BadInputIsRefused) {
  EXPECT_THROW(resample_to_angle({0, 1, 2}, {0, 1, 2}, 64), std::invalid_argument);
  EXPECT_THROW(resample_to_angle({0, 1, 1, 2, 3}, {0, 1, 2, 3, 4}, 64), std::invalid_argument);
  EXPECT_THROW(cam_angle_from_readings({0.0, 0.0}, {0.0, 1.0}, {0.0}), std::invalid_argument);
  std::vector<double> th, x;
  for (int i = 0; i < 100; ++i) {
    th.push_back(0.01 * i);
    x.push_back(i);
  }
  EXPECT_THROW(synchronous_average(resample_to_angle(th, x, 64)), std::invalid_argument);  // under one cycle
}
