// One CSV row per sample. Columns carry their unit (DESIGN.md): time_s, cam_angle_rad,
// cam_speed_rad_s, drive_torque_Nm, then per element "<name>.<quantity>_<unit>". The file
// starts with "# key: value" lines holding the provenance (pandas: comment='#').
#pragma once

#include "valvetrain_hil/output/atomic_file.h"
#include "valvetrain_hil/output/sample_sink.h"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace valvetrain_hil::output {

/// The per-element column suffixes in order (without the "<name>." prefix).
const std::vector<std::string>& csv_element_columns();

class CsvSink : public SampleSink {
 public:
  /// @param decimation write every n-th sample (1 = all)
  explicit CsvSink(const std::string& path, int decimation = 1);
  ~CsvSink() override;
  void begin(const model::OutputLayout& layout, const Provenance& provenance) override;
  void write(const model::Sample& sample) override;
  void finish() override;

 private:
  AtomicFile file_;
  std::FILE* out_ = nullptr;
  int decimation_;
  long long count_ = 0;
};

}  // namespace valvetrain_hil::output
