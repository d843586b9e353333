// A run's samples as the simulator's messages: state messages (cam state, contacts, valve
// train, camshaft) every `state_decimation` samples, and each element's valve acceleration of
// every sample batched into AccelerometerBatch messages of `state_decimation` samples, stamped
// origin + model time. The bag writer and the node share it, so a bag recorded from the node
// and one written by `valvetrain simulate` carry the same messages.
#pragma once

#include "valvetrain_hil/AccelerometerBatch.h"
#include "valvetrain_hil/CamContactArray.h"
#include "valvetrain_hil/CamState.h"
#include "valvetrain_hil/CamshaftState.h"
#include "valvetrain_hil/ValveTrainMotionArray.h"
#include "valvetrain_hil/model/simulation_output.h"

#include <cstdint>
#include <vector>

namespace valvetrain_hil::ros_glue {

/// Where the messages go (a bag, publishers).
class MessageEmitter {
 public:
  virtual ~MessageEmitter() = default;
  virtual void cam_state(const CamState& m) = 0;
  virtual void contacts(const CamContactArray& m) = 0;
  virtual void valve_train(const ValveTrainMotionArray& m) = 0;
  virtual void camshaft_state(const CamshaftState& m) = 0;
  /// element: index in the layout's element_names
  virtual void accelerometer(std::size_t element, const AccelerometerBatch& m) = 0;
};

class MessageStream {
 public:
  MessageStream(const model::OutputLayout& layout, double sample_rate_hz, int state_decimation);
  /// Sample number `index` on the grid; stamped stamp_origin_s + its model time.
  void push(const model::Sample& s, std::uint64_t index, double stamp_origin_s, MessageEmitter& out);
  /// Emits the partly filled accelerometer batches (at the end of a run).
  void flush(MessageEmitter& out);
  int decimation() const { return decimation_; }

 private:
  model::OutputLayout layout_;
  int decimation_;
  std::vector<AccelerometerBatch> batches_;
  CamState cam_;
  CamContactArray contacts_;
  ValveTrainMotionArray train_;
  CamshaftState shaft_;
};

}  // namespace valvetrain_hil::ros_glue
