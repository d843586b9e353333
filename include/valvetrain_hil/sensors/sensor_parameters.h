// A virtual sensor as the bench's own would be: which model quantity it measures and where, its
// own dynamics, sensitivity and unit, noise floor, range, latency and output rate
// (config/virtual_sensors.yaml; README, "Virtual sensors").
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace valvetrain_hil::sensors {

/// What the model gives a sensor to measure (at an element, in SI units).
enum class Quantity : std::uint8_t {
  ValveAcceleration,  ///< [m/s^2] along the valve axis
  ValveDisplacement,  ///< [m]
  PushrodForce,       ///< [N] compression: what a strain gauge on the pushrod sees
  CamNormalForce,     ///< [N] cam-tappet contact
  CamAngularSpeed,    ///< [rad/s] the camshaft at the element's cam (input speed + the twist's rate)
};
const char* to_string(Quantity q);
const char* unit_of(Quantity q);
/// Whether q is read from a sample's element details (model::Sample::want_element_details):
/// a sensor measuring it needs them at every sample.
bool reads_element_details(Quantity q);

/// The sensor's own dynamics from its input (the model quantity) to its output.
struct SensorDynamics {
  enum class Kind : std::uint8_t {
    Ideal,      ///< none: the output is the input (times the sensitivity)
    Resonance,  ///< a mounted resonance: w^2 / (s^2 + 2 zeta w s + w^2), unity at DC
    LowPass,    ///< a Butterworth low-pass of the given order and corner (-3 dB)
  };
  Kind kind = Kind::Ideal;
  double natural_hz = 0.0, damping_ratio = 0.0;  ///< Resonance
  int order = 0;                                  ///< LowPass
  double corner_hz = 0.0;                         ///< LowPass
};

/// Channels on the CAN bus at most (vt_sensor_0..3 of config/valvetrain_hil.dbc).
inline constexpr int kMaxCanSensors = 4;

struct VirtualSensorParameters {
  std::string name;     ///< the channel's name (topic and column), e.g. "valve_accel_in_2"
  Quantity quantity = Quantity::ValveAcceleration;
  std::string element;  ///< display name of the element, "In.2"
  SensorDynamics dynamics;
  double sensitivity = 1.0;  ///< output units per SI unit of the quantity
  std::string unit;          ///< of the output, e.g. "V"
  double noise_rms = 0.0;    ///< white noise at the output [output units RMS], seeded
  std::uint64_t seed = 1;
  double range_min = -INFINITY, range_max = INFINITY;  ///< the output clips here [output units]
  double latency_s = 0.0;       ///< a whole number of samples of the model's sample grid
  double output_rate_hz = 0.0;  ///< divides the model's sample rate
  /// Also on the CAN bus, as vt_sensor_<k> (k: its place among the file's CAN channels, at
  /// most 4; FD only): 15 float samples in its unit per frame.
  bool on_can = false;
};

/// Per element of `elements` (a run's layout order): whether one of `channels` reads its details
/// at every sample (model::Sample::element_details_always); a channel without an element known
/// there marks every element.
std::vector<char> elements_read_in_detail(const std::vector<VirtualSensorParameters>& channels,
                                          const std::vector<std::string>& elements);

}  // namespace valvetrain_hil::sensors
