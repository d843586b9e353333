// A destination of a run's samples (CSV file, bag, topics). Files are written under a
// temporary name and appear under their own name only when finish() succeeds, so a crash
// or an error never leaves a half-written file that looks complete.
#pragma once

#include "valvetrain_hil/model/simulation_output.h"
#include "valvetrain_hil/output/provenance.h"

namespace valvetrain_hil::output {

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  /// Called once before the first sample.
  virtual void begin(const model::OutputLayout& layout, const Provenance& provenance) = 0;
  /// Called for every sample on the internal grid, in time order.
  virtual void write(const model::Sample& sample) = 0;
  /// Completes the output; throws std::runtime_error if it cannot.
  virtual void finish() = 0;
};

}  // namespace valvetrain_hil::output
