// CSV output: columns as documented, nothing under the final name until complete.
#include "valvetrain_hil/output/csv_sink.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <unistd.h>

using namespace valvetrain_hil;

namespace {
std::string temp_path(const char* name) {
  return std::string("/tmp/vt_test_") + std::to_string(getpid()) + "_" + name;
}
bool exists(const std::string& p) { return std::ifstream(p).good(); }
model::OutputLayout layout() {
  model::OutputLayout l;
  l.model_name = "test";
  l.element_names = {"In.2", "Ex.2"};
  return l;
}
}  // namespace

TEST(CsvSink, WritesHeaderAndRowsAtomically) {
  const std::string path = temp_path("a.csv");
  {
    output::CsvSink sink(path);
    output::Provenance p;
    p.config_sha256 = "abc";
    sink.begin(layout(), p);
    model::Sample s;
    s.elements.resize(2);
    s.elements[1].valve_accel_mps2 = 123.5;
    s.elements[0].film_thickness_m = NAN;
    for (int i = 0; i < 3; ++i) {
      s.time_s = i * 1e-3;
      sink.write(s);
    }
    EXPECT_FALSE(exists(path));  // still under .partial
    EXPECT_TRUE(exists(path + ".partial"));
    sink.finish();
  }
  EXPECT_TRUE(exists(path));
  EXPECT_FALSE(exists(path + ".partial"));
  std::ifstream in(path);
  std::string line, header;
  int rows = 0;
  bool saw_hash = false;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      saw_hash = saw_hash || line.find("config_sha256: abc") != std::string::npos;
      continue;
    }
    if (header.empty()) {
      header = line;
      continue;
    }
    ++rows;
    if (rows == 1) {
      EXPECT_NE(line.find("nan"), std::string::npos);
      EXPECT_NE(line.find("123.5"), std::string::npos);
    }
  }
  EXPECT_TRUE(saw_hash);
  EXPECT_EQ(rows, 3);
  EXPECT_EQ(header.rfind("time_s,cam_angle_rad,cam_speed_rad_s,drive_torque_Nm,In.2.lift_kin_m", 0), 0u);
  EXPECT_NE(header.find("Ex.2.valve_accel_mps2"), std::string::npos);
  const auto columns = std::count(header.begin(), header.end(), ',') + 1;
  EXPECT_EQ(columns, 4 + 2 * static_cast<long>(output::csv_element_columns().size()));
  std::remove(path.c_str());
}

TEST(CsvSink, AbandonedOutputLeavesNothingBehind) {
  const std::string path = temp_path("b.csv");
  {
    output::CsvSink sink(path);
    sink.begin(layout(), output::Provenance{});
    sink.write(model::Sample{});
  }  // destroyed without finish(): an error happened upstream
  EXPECT_FALSE(exists(path));
  EXPECT_FALSE(exists(path + ".partial"));
}
