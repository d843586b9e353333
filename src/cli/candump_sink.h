// `valvetrain simulate --out run.candump`: the frames the simulator would send on the bench bus
// for this run (config/valvetrain_hil.dbc, at the profile's rates: FD by default, cam state
// 1 kHz, contacts 200 Hz, accelerometers 10 kHz after the anti-alias decimator, status 10 Hz), in `candump -l` format
// stamped origin + model time, so `canplayer` replays it and cantools decodes it.
#pragma once

#include "valvetrain_hil/output/atomic_file.h"
#include "valvetrain_hil/output/sample_sink.h"
#include "valvetrain_hil/runtime/can_frames.h"
#include "valvetrain_hil/runtime/decimator.h"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace valvetrain_hil::cli {

/// One `candump -l` line: "(stamp) interface ID##flagsDATA" (FD) or "ID#DATA" (classic).
void write_candump_line(std::FILE* out, double stamp_s, const std::string& interface, const can::CanFrame& f);
/// A comment line ("# text"): canplayer skips every line that does not begin with '(', cantools
/// every line that is not a frame.
void write_candump_comment(std::FILE* out, const std::string& text);

class CandumpSink : public output::SampleSink {
 public:
  /// @param interface the interface name written in each line (candump's second field)
  CandumpSink(const std::string& path, std::string interface = "vcan0",
              runtime::CanProfile profile = runtime::CanProfile::fd());
  ~CandumpSink() override;
  void begin(const model::OutputLayout& layout, const output::Provenance& p) override;
  void write(const model::Sample& s) override;
  void finish() override;

 private:
  void line(double model_time_s, const can::CanFrame& f);
  output::AtomicFile file_;
  std::string interface_;
  std::FILE* out_ = nullptr;
  std::unique_ptr<runtime::CanFrameEncoder> encoder_;
  std::vector<runtime::Decimator> decimators_;
  double origin_ = 0.0, sample_rate_ = 0.0;
  unsigned long long index_ = 0;
  runtime::CanProfile profile_;
  runtime::CanCadence cadence_;
};

}  // namespace valvetrain_hil::cli
