// Virtual sensors (issue 10): each chain's frequency response measured with stepped sines
// through it against the configured analog dynamics (gain within 0.25 dB, phase within 1.5 degrees,
// latency included, up to 0.3 x the sample rate), and against the digital filter's own transfer
// function (to 0.01 dB: the implementation is what it says); noise level and reproducibility by
// seed, clipping, latency, the output rate; ideal = the model value exactly; the file's checks.
#include "valvetrain_hil/config/sensor_loader.h"
#include "valvetrain_hil/sensors/virtual_sensor.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

using namespace valvetrain_hil;
using namespace valvetrain_hil::sensors;

namespace {
constexpr double kFs = 20000.0;
const std::vector<std::string> kElements = {"In.1", "Ex.1", "In.2", "Ex.2", "In.3", "Ex.3", "In.4", "Ex.4"};

/// Gain and phase of the chain (sensitivity divided out) at f from a sine through it.
std::complex<double> measured_response(VirtualSensorParameters p, double f) {
  p.noise_rms = 0.0;
  p.range_min = -INFINITY;
  p.range_max = INFINITY;
  VirtualSensor s(p, kFs, 0);
  // Settled to 1e-6 of the slowest pole's transient before the fit.
  const SensorDynamics& d = p.dynamics;
  const double decay = d.kind == SensorDynamics::Kind::Resonance ? d.damping_ratio * 2 * M_PI * d.natural_hz
                       : d.kind == SensorDynamics::Kind::LowPass ? std::sin(M_PI / (2 * d.order)) * 2 * M_PI * d.corner_hz
                                                                 : 1e3;
  const int settle = static_cast<int>(std::max(0.02, 14.0 / decay) * kFs), n = settle + static_cast<int>(0.2 * kFs);
  std::vector<double> t, y;
  VirtualSensor::Reading r;
  for (int k = 0; k < n; ++k)
    if (s.push_value(std::sin(2 * M_PI * f * k / kFs), r) && k >= settle) {
      t.push_back(k / kFs);
      y.push_back(r.value / p.sensitivity);
    }
  Eigen::MatrixXd m(static_cast<Eigen::Index>(t.size()), 2);
  Eigen::VectorXd v(static_cast<Eigen::Index>(t.size()));
  for (std::size_t i = 0; i < t.size(); ++i) {
    m(static_cast<Eigen::Index>(i), 0) = std::sin(2 * M_PI * f * t[i]);
    m(static_cast<Eigen::Index>(i), 1) = std::cos(2 * M_PI * f * t[i]);
    v(static_cast<Eigen::Index>(i)) = y[i];
  }
  const Eigen::Vector2d ab = m.colPivHouseholderQr().solve(v);
  return {ab(0), ab(1)};
}

double db(double x) { return 20 * std::log10(x); }
double degrees(double rad) { return rad * 180 / M_PI; }

void expect_response_matches(const VirtualSensorParameters& p) {
  const SensorFilter filter(p.dynamics, kFs);
  // Up to the fit band, and below the output's own Nyquist frequency (what a decimated channel
  // shows of a faster sine is its alias).
  const double top = std::min(SensorFilter::kFitBand * kFs, 0.45 * p.output_rate_hz);
  std::vector<double> freqs;
  for (int i = 0; i < 24; ++i) freqs.push_back(20.0 * std::pow(top / 20.0, i / 23.0));
  if (p.dynamics.kind == SensorDynamics::Kind::Resonance && p.dynamics.natural_hz < top)
    freqs.push_back(p.dynamics.natural_hz);
  double worst_db = 0, worst_deg = 0;
  for (double f : freqs) {
    if (std::abs(filter.analog_response(f)) < 1e-5) continue;  // 100 dB down: nothing left to measure
    const std::complex<double> got = measured_response(p, f);
    const std::complex<double> lag = std::exp(std::complex<double>(0.0, -2 * M_PI * f * p.latency_s));
    const std::complex<double> analog = filter.analog_response(f) * lag, digital = filter.digital_response(f) * lag;
    EXPECT_NEAR(db(std::abs(got) / std::abs(digital)), 0.0, 0.01) << p.name << " at " << f << " Hz";
    worst_db = std::max(worst_db, std::abs(db(std::abs(got) / std::abs(analog))));
    worst_deg = std::max(worst_deg, std::abs(degrees(std::arg(got / analog))));
  }
  EXPECT_LT(worst_db, 0.25) << p.name;
  EXPECT_LT(worst_deg, 1.5) << p.name;
  const SensorDynamics& d = p.dynamics;
  std::printf("  %-20s (%s %.0f Hz, %s %g) within %.3f dB and %.2f deg of the configured dynamics up to %.0f Hz\n",
              p.name.c_str(), d.kind == SensorDynamics::Kind::Resonance ? "resonance" : "low-pass",
              d.kind == SensorDynamics::Kind::Resonance ? d.natural_hz : d.corner_hz,
              d.kind == SensorDynamics::Kind::Resonance ? "zeta" : "order",
              d.kind == SensorDynamics::Kind::Resonance ? d.damping_ratio : d.order, worst_db, worst_deg, top);
}

VirtualSensorParameters plain(SensorDynamics d) {
  VirtualSensorParameters p;
  p.name = "probe";
  p.dynamics = d;
  p.sensitivity = 1.0;
  p.output_rate_hz = kFs;
  return p;
}
}  // namespace

TEST(VirtualSensors, EachDefaultChannelsFrequencyResponseIsItsConfiguredDynamics) {
  const auto channels = config::load_sensors_file(std::string(VT_CONFIG_DIR) + "/virtual_sensors.yaml", kElements, kFs);
  ASSERT_EQ(channels.size(), 4u);
  for (const auto& c : channels) expect_response_matches(c);
}

TEST(VirtualSensors, OtherDynamicsAcrossTheirRangeMatchToo) {
  for (int order : {1, 2, 3, 4, 6, 8}) {
    SensorDynamics d;
    d.kind = SensorDynamics::Kind::LowPass;
    d.order = order;
    for (double fc : {300.0, 2500.0, 7000.0}) {
      d.corner_hz = fc;
      expect_response_matches(plain(d));
    }
  }
  SensorDynamics r;
  r.kind = SensorDynamics::Kind::Resonance;
  for (auto [fn, zeta] : {std::pair{1000.0, 0.01}, {4000.0, 0.05}, {8500.0, 0.02}, {3000.0, 1.0}}) {
    r.natural_hz = fn;
    r.damping_ratio = zeta;
    expect_response_matches(plain(r));
  }
}

TEST(VirtualSensors, IdealIsTheModelValueExactly) {
  VirtualSensorParameters p = plain(SensorDynamics());
  VirtualSensor s(p, kFs, 0);
  VirtualSensor::Reading r;
  for (int k = 0; k < 1000; ++k) {
    const double x = std::sin(0.37 * k) * 1234.5 + 1e-9 * k;
    ASSERT_TRUE(s.push_value(x, r));
    EXPECT_EQ(r.value, x);  // bit for bit
    EXPECT_EQ(r.raw, x);
  }
}

TEST(VirtualSensors, AQuantityReadsTheElementDetailsExactlyWhenItSaysSo) {
  // The node fills the elements' details (model::Sample::want_element_details) at every sample
  // only for sensors that read one: each quantity must move with a detail field if and only if
  // reads_element_details says it does (else a sensor would read a value left from the last
  // state-rate sample).
  for (Quantity q : {Quantity::ValveAcceleration, Quantity::ValveDisplacement, Quantity::PushrodForce,
                     Quantity::CamNormalForce, Quantity::CamAngularSpeed}) {
    VirtualSensorParameters p = plain(SensorDynamics());
    p.quantity = q;
    VirtualSensor a(p, kFs, 0), b(p, kFs, 0);
    model::Sample s;
    s.elements.resize(1);
    model::ElementSample& e = s.elements[0];
    e.normal_force_N = 800.0;
    e.valve_accel_mps2 = -120.0;
    e.valve_disp_m = 4e-3;
    e.pushrod_force_N = 700.0;
    e.angular_deviation_rad = 1e-3;
    model::Sample moved = s;
    model::ElementSample& m = moved.elements[0];  // every detail field changed
    m.tappet_disp_m += 1e-4;
    m.pushrod_force_N += 10.0;
    m.spring_force_N += 10.0;
    m.valve_disp_m += 1e-4;
    m.valve_vel_m_s += 0.1;
    m.deflection_normal_m += 1e-5;
    m.deflection_tangential_m += 1e-5;
    m.angular_deviation_rad += 1e-4;
    m.bending_slope_rad += 1e-4;
    bool differs = false;
    for (int k = 0; k < 3; ++k) {  // the angular speed is a difference of two samples
      s.time_s = moved.time_s = k / kFs;
      m.angular_deviation_rad += 1e-4;
      VirtualSensor::Reading ra, rb;
      ASSERT_TRUE(a.push(s, ra) && b.push(moved, rb));
      differs = differs || ra.raw != rb.raw;
    }
    EXPECT_EQ(differs, reads_element_details(q)) << to_string(q);
  }
}

TEST(VirtualSensors, TheElementsReadInDetailAreTheDetailChannelsOwn) {
  const auto channel = [](Quantity q, const char* element) {
    VirtualSensorParameters p = plain(SensorDynamics());
    p.quantity = q;
    p.element = element;
    return p;
  };
  const std::vector<std::string> layout = {"In.1", "Ex.1", "In.2"};
  EXPECT_EQ(elements_read_in_detail({channel(Quantity::PushrodForce, "In.2"), channel(Quantity::ValveAcceleration, "In.1"),
                                     channel(Quantity::CamNormalForce, "In.1")},
                                    layout),
            (std::vector<char>{0, 0, 1}));
  EXPECT_EQ(elements_read_in_detail({channel(Quantity::CamAngularSpeed, "Ex.1"), channel(Quantity::ValveDisplacement, "Ex.1")},
                                    layout),
            (std::vector<char>{0, 1, 0}));
  EXPECT_EQ(elements_read_in_detail({channel(Quantity::ValveAcceleration, "Ex.1")}, layout), (std::vector<char>{0, 0, 0}));
  // A detail channel whose element the layout does not have: every element, rather than none.
  EXPECT_EQ(elements_read_in_detail({channel(Quantity::PushrodForce, "")}, layout), (std::vector<char>{1, 1, 1}));
}

TEST(VirtualSensors, NoiseHasItsLevelAndItsSeed) {
  VirtualSensorParameters p = plain(SensorDynamics());
  p.noise_rms = 0.05;
  p.seed = 7;
  VirtualSensor a(p, kFs, 0), b(p, kFs, 0);
  p.seed = 8;
  VirtualSensor c(p, kFs, 0);
  VirtualSensor::Reading ra, rb, rc;
  double sum2 = 0, mean = 0;
  int same = 0, differs = 0;
  constexpr int n = 200000;
  for (int k = 0; k < n; ++k) {
    a.push_value(0.0, ra);
    b.push_value(0.0, rb);
    c.push_value(0.0, rc);
    sum2 += ra.value * ra.value;
    mean += ra.value;
    same += ra.value == rb.value;
    differs += ra.value != rc.value;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.05, 0.05 * 0.01);  // 1 %: the RMS of 2e5 samples is within 0.3 % (2 sigma)
  EXPECT_NEAR(mean / n, 0.0, 0.05 * 0.01);
  EXPECT_EQ(same, n);     // the same seed, the same noise
  EXPECT_GT(differs, n - 10);
  a.reset();  // and again from the start after a reset
  VirtualSensor d(VirtualSensorParameters(a.parameters()), kFs, 0);
  for (int k = 0; k < 100; ++k) {
    a.push_value(0.0, ra);
    d.push_value(0.0, rb);
    EXPECT_EQ(ra.value, rb.value);
  }
}

TEST(VirtualSensors, ClippingLatencyAndOutputRateAreWhatTheFileSays) {
  VirtualSensorParameters p = plain(SensorDynamics());
  p.sensitivity = 2.0;
  p.range_min = -1.0;
  p.range_max = 3.0;
  p.latency_s = 0.00035;  // 7 samples
  p.output_rate_hz = 5000;  // every 4th sample
  VirtualSensor s(p, kFs, 0);
  EXPECT_EQ(s.latency_samples(), 7);
  EXPECT_EQ(s.decimation(), 4);
  VirtualSensor::Reading r;
  std::vector<int> due;
  std::vector<double> out;
  for (int k = 0; k < 40; ++k) {
    const double x = k == 8 ? 1.0 : (k == 12 ? 5.0 : (k == 16 ? -4.0 : 0.0));
    if (s.push_value(x, r)) {
      due.push_back(k);
      out.push_back(r.value);
      EXPECT_EQ(r.raw, x);  // the model value now, beside the delayed output
      EXPECT_EQ(r.clipped, r.value == 3.0 || r.value == -1.0);
    }
  }
  EXPECT_EQ(due, (std::vector<int>{0, 4, 8, 12, 16, 20, 24, 28, 32, 36}));
  // The inputs at 8, 12, 16 come out 7 samples later (15, 19, 23): at the output instants 16,
  // 20, 24 they are gone; shift them onto the grid: put them at 9, 13, 17 instead.
  VirtualSensor s2(p, kFs, 0);
  out.clear();
  for (int k = 0; k < 40; ++k) {
    const double x = k == 9 ? 1.0 : (k == 13 ? 5.0 : (k == 17 ? -4.0 : 0.0));
    if (s2.push_value(x, r)) out.push_back(r.value);
  }
  EXPECT_EQ(out, (std::vector<double>{0, 0, 0, 0, 2.0, 3.0, -1.0, 0, 0, 0}));  // x 2, clipped to [-1, 3]
}

TEST(VirtualSensors, TheFilesMistakesAreNamedWithTheirPlace) {
  const auto error_of = [](const std::string& text) {
    try {
      config::load_sensors_text(text, "s.yaml", kElements, kFs);
    } catch (const config::ConfigError& e) {
      std::string all;
      for (const auto& m : e.messages()) all += m.format() + "\n";
      return all;
    }
    return std::string("accepted");
  };
  const std::string head = "schema_version: 1\nsensors:\n  - name: a\n    quantity: valve_acceleration\n    element: In.2\n";
  const std::string tail = "    sensitivity: 1\n    unit: V\n    output_rate_hz: 20000\n";
  EXPECT_EQ(error_of(head + "    dynamics: {type: ideal}\n" + tail), "accepted");
  EXPECT_NE(error_of(head + "    dynamics: {type: resonance, natural_hz: 9500, damping_ratio: 0.03}\n" + tail)
                .find("s.yaml:3:5: error: sensors[0]: natural_hz 9500 must be in (0, 9000) Hz"), std::string::npos);
  EXPECT_NE(error_of(head + "    dynamics: {type: lowpass, order: 9, corner_hz: 100}\n" + tail).find("dynamics.order"),
            std::string::npos);
  EXPECT_NE(error_of(head + "    dynamics: {type: bandpass}\n" + tail).find("dynamics.type"), std::string::npos);
  std::string e = error_of("schema_version: 1\nsensors:\n  - name: a\n    quantity: rocker_acceleration\n    element: In.9\n"
                           "    dynamics: {type: ideal}\n" + tail);
  EXPECT_NE(e.find("s.yaml:4:15: error: sensors[0].quantity: 'rocker_acceleration' is not modelled"), std::string::npos) << e;
  EXPECT_NE(e.find("sensors[0].element: 'In.9' is not an element the run drives"), std::string::npos) << e;
  e = error_of(head + "    dynamics: {type: ideal}\n    sensitivity: 1\n    unit: V\n    output_rate_hz: 7000\n    latency_s: 0.00001\n");
  EXPECT_NE(e.find("output_rate_hz 7000"), std::string::npos) << e;
  e = error_of(head + "    dynamics: {type: ideal}\n" + tail + "    range: [3, 1]\n    colour: red\n");
  EXPECT_NE(e.find("sensors[0].range: expected [min, max]"), std::string::npos) << e;
  EXPECT_NE(e.find("colour"), std::string::npos) << e;
  e = error_of(head + "    dynamics: {type: ideal}\n" + tail + "  - name: a\n    quantity: pushrod_force\n    element: In.2\n"
               "    dynamics: {type: ideal}\n" + tail);
  EXPECT_NE(e.find("a second sensor named 'a'"), std::string::npos) << e;
}
