#include "valvetrain_hil/sensors/sensor_filter.h"

#include <Eigen/Dense>

#include "number_text.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace valvetrain_hil::sensors {

using cd = std::complex<double>;

using detail::number_text;

SensorFilter::SensorFilter(const SensorDynamics& d, double sample_rate_hz) : fs_(sample_rate_hz) {
  b_[0] = 1.0;
  if (d.kind == SensorDynamics::Kind::Ideal) return;
  const bool resonance = d.kind == SensorDynamics::Kind::Resonance;
  const double f0 = resonance ? d.natural_hz : d.corner_hz;
  if (!(f0 > 0.0 && f0 < 0.45 * fs_))
    throw std::invalid_argument(std::string(resonance ? "natural_hz " : "corner_hz ") + number_text(f0) + " must be in (0, " +
                                number_text(0.45 * fs_) + ") Hz: below 0.45 x the sample rate " + number_text(fs_) +
                                " Hz (a higher --sample-rate emulates it)");
  const double w = 2 * M_PI * f0;
  if (resonance) {
    if (!(d.damping_ratio > 0.0 && d.damping_ratio <= 1.0))
      throw std::invalid_argument("damping_ratio " + number_text(d.damping_ratio) + " must be in (0, 1]");
    const double z = d.damping_ratio;
    const cd p = w * cd(-z, std::sqrt(std::max(0.0, 1 - z * z)));
    poles_ = {p, std::conj(p)};
  } else {
    if (d.order < 1 || d.order > 8) throw std::invalid_argument("order " + std::to_string(d.order) + " must be 1..8");
    for (int k = 1; k <= d.order; ++k) poles_.push_back(w * std::exp(cd(0.0, M_PI * (2 * k + d.order - 1) / (2.0 * d.order))));
  }
  // The poles as all-pole sections: conjugate pairs (upper half-plane taken), a real one alone.
  const double T = 1.0 / fs_;
  for (const cd& p : poles_) {
    if (p.imag() < -1e-9 * w) continue;
    const cd zp = std::exp(p * T);
    Section s;
    if (std::abs(p.imag()) <= 1e-9 * w) {
      s.a1 = -zp.real();
    } else {
      s.a1 = -2 * zp.real();
      s.a2 = std::norm(zp);
    }
    sections_.push_back(s);
  }
  // The numerator: sum_k b_k e^{-j W k} = H_a(W) A(e^{jW}), relative error, on the fit band.
  const auto denominator = [&](double hz) {
    const cd zi = std::exp(cd(0.0, -2 * M_PI * hz * T));
    cd a = 1.0;
    for (const Section& s : sections_) a *= 1.0 + s.a1 * zi + s.a2 * zi * zi;
    return a;
  };
  // Above the fit band up to Nyquist too, with a small weight: left free, the numerator put
  // +40 dB there, and a model signal's sample-to-sample jumps rang at Nyquist (found by
  // test_virtual_sensors_cli's comparison with scipy).
  constexpr int kGrid = 400;
  constexpr double kAboveBandWeight = 0.01;
  Eigen::MatrixXd m(2 * kGrid + 1, kTaps);
  Eigen::VectorXd rhs(2 * kGrid + 1);
  for (int i = 0; i < kGrid; ++i) {
    const double hz = 0.5 * fs_ * i / kGrid;
    const cd ha = analog_response(hz), target = ha * denominator(hz);
    // Relative error in the band; above it, relative where the sensor still passes (|H| > 0.1)
    // and absolute below that.
    const double weight = hz <= kFitBand * fs_ ? 1.0 / std::max(std::abs(ha), 1e-12)
                                               : kAboveBandWeight / std::max(std::abs(ha), 0.1);
    for (int k = 0; k < kTaps; ++k) {
      const cd e = std::exp(cd(0.0, -2 * M_PI * hz * T * k)) * weight;
      m(2 * i, k) = e.real();
      m(2 * i + 1, k) = e.imag();
    }
    rhs(2 * i) = (target * weight).real();
    rhs(2 * i + 1) = (target * weight).imag();
  }
  constexpr double kDcWeight = 1e6;  // the DC gain exact: sum b = A(1)
  m.row(2 * kGrid).setConstant(kDcWeight);
  rhs(2 * kGrid) = kDcWeight * denominator(0.0).real();
  const Eigen::VectorXd b = m.colPivHouseholderQr().solve(rhs);
  for (int k = 0; k < kTaps; ++k) b_[static_cast<std::size_t>(k)] = b(k);
}

double SensorFilter::step(double x) {
  if (poles_.empty()) return x;
  for (int k = kTaps - 1; k > 0; --k) x_[static_cast<std::size_t>(k)] = x_[static_cast<std::size_t>(k - 1)];
  x_[0] = x;
  double y = 0.0;
  for (int k = 0; k < kTaps; ++k) y += b_[static_cast<std::size_t>(k)] * x_[static_cast<std::size_t>(k)];
  for (Section& s : sections_) {
    const double out = y - s.a1 * s.y1 - s.a2 * s.y2;
    s.y2 = s.y1;
    s.y1 = out;
    y = out;
  }
  return y;
}

void SensorFilter::reset() {
  x_.fill(0.0);
  for (Section& s : sections_) s.y1 = s.y2 = 0.0;
}

cd SensorFilter::analog_response(double hz) const {
  const cd s(0.0, 2 * M_PI * hz);
  cd h = 1.0;
  for (const cd& p : poles_) h *= -p / (s - p);  // unity at DC
  return h;
}

cd SensorFilter::digital_response(double hz) const {
  if (poles_.empty()) return 1.0;
  const cd zi = std::exp(cd(0.0, -2 * M_PI * hz / fs_));
  cd num = 0.0, den = 1.0;
  for (int k = kTaps - 1; k >= 0; --k) num = num * zi + b_[static_cast<std::size_t>(k)];
  for (const Section& s : sections_) den *= 1.0 + s.a1 * zi + s.a2 * zi * zi;
  return num / den;
}

}  // namespace valvetrain_hil::sensors
