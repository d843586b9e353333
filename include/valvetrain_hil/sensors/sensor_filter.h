// The discrete form of a sensor's dynamics (SensorDynamics) on the model's sample grid. The
// bilinear transform is no good here: a sensor's defining frequency is a sizeable fraction of
// the 20 kHz grid, and its warping put the response 1.8-2.4 dB and up to 17 degrees off the
// analog one below 4 kHz (measured for the default channels). So: the analog poles mapped
// exactly (z = e^{sT}: a resonance keeps its frequency and damping at any rate), and a
// 16-tap numerator fitted by least squares to the analog response (relative error on
// 0..0.3 x the sample rate, a small weight above up to Nyquist, DC gain exact): within
// 0.25 dB and 1.5 degrees of the analog sensor up to 0.3 x the sample rate (6 kHz at 20 kHz,
// above everything the real-time model keeps), departing above (test_virtual_sensors;
// README, "Virtual sensors"). Run as the numerator's FIR followed by the poles as all-pole
// second-order sections (robust at high orders).
#pragma once

#include "valvetrain_hil/sensors/sensor_parameters.h"

#include <array>
#include <complex>
#include <stdexcept>
#include <vector>

namespace valvetrain_hil::sensors {

class SensorFilter {
 public:
  static constexpr int kTaps = 16;
  static constexpr double kFitBand = 0.3;  ///< of the sample rate

  /// @throws std::invalid_argument when the defining frequency is not below 0.45 x the sample
  ///         rate, the damping ratio not in (0, 1], or the order not in 1..8
  SensorFilter(const SensorDynamics& d, double sample_rate_hz);
  double step(double x);
  void reset();
  bool ideal() const { return poles_.empty(); }
  /// H(j 2 pi f) of the configured analog sensor.
  std::complex<double> analog_response(double hz) const;
  /// H(e^{j 2 pi f / fs}) of this discrete filter.
  std::complex<double> digital_response(double hz) const;

 private:
  struct Section {  // 1 / (1 + a1 z^-1 + a2 z^-2)
    double a1 = 0.0, a2 = 0.0, y1 = 0.0, y2 = 0.0;
  };
  double fs_;
  std::vector<std::complex<double>> poles_;  // analog [rad/s]
  std::array<double, kTaps> b_{};
  std::array<double, kTaps> x_{};  // the FIR's input history, x_[0] newest
  std::vector<Section> sections_;
};

}  // namespace valvetrain_hil::sensors
