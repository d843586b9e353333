// One virtual sensor channel: the model quantity at its element, through the sensor's own
// dynamics (SensorFilter), its sensitivity, its noise floor (seeded: the same seed gives the
// same noise), a fixed latency, its range (clipping) and its output rate. Fed every sample of
// the model's grid; says when an output sample is due, with the raw model value beside it.
// Allocation-free after construction (the latency line is sized then).
#pragma once

#include "valvetrain_hil/model/simulation_output.h"
#include "valvetrain_hil/sensors/sensor_filter.h"
#include "valvetrain_hil/sensors/sensor_parameters.h"

#include <random>
#include <vector>

namespace valvetrain_hil::sensors {

class VirtualSensor {
 public:
  /// @param element_index the element's index in the samples (OutputLayout::element_names)
  /// @throws std::invalid_argument for an output rate that does not divide the sample rate or a
  ///         latency that is not a whole number of samples (and SensorFilter's)
  VirtualSensor(VirtualSensorParameters p, double sample_rate_hz, int element_index);

  struct Reading {
    double value = 0.0;  ///< the sensor's output [its unit]
    double raw = 0.0;    ///< the model quantity at the same instant [SI], for comparison
    bool clipped = false;
  };
  /// The next sample of the model grid; true when an output sample is due (every
  /// sample_rate / output_rate samples), then `out` holds it.
  bool push(const model::Sample& s, Reading& out);
  /// The same from the quantity's value (what push() takes out of the sample).
  bool push_value(double model_value, Reading& out);
  void reset();

  const VirtualSensorParameters& parameters() const { return p_; }
  const SensorFilter& filter() const { return filter_; }
  int decimation() const { return decimation_; }
  int latency_samples() const { return static_cast<int>(delay_.size()); }

 private:
  double quantity(const model::Sample& s);
  VirtualSensorParameters p_;
  double fs_;
  int element_;
  SensorFilter filter_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  std::vector<double> delay_;  // circular: the latency line
  std::size_t head_ = 0;
  int decimation_ = 1;
  long long count_ = 0;
  double last_angle_ = NAN, last_time_ = NAN;  // the twist's rate at the cam
};

}  // namespace valvetrain_hil::sensors
