// libFuzzer target: our bag-reading path (ros/bag_channels.h, what `valvetrain compare` and the
// comparison node read bags with). The bytes are written to a file and read as a bag in every
// way the comparison does: its topics, its provenance, a reference alone, and an accelerometer
// channel with its reference (AccelerometerBatch + CamState, then Imu + a pulse). Each either
// returns or throws BagReadError with a message that names the file; any other exception, a
// crash, a sanitizer report or a hang is a finding.
#include "valvetrain_hil/ros/bag_channels.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

using namespace valvetrain_hil::ros_glue;

namespace {
template <typename F>
void expect_clean(const std::string& path, F&& read) {
  try {
    read();
  } catch (const BagReadError& e) {
    if (std::string(e.what()).find(path) == std::string::npos && std::string(e.what()).find("axis") == std::string::npos)
      std::abort();  // a message that does not say which file
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/vt_fuzz_bag_" + std::to_string(getpid()) + ".bag";
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    std::abort();
  }
  ReferenceTopic cam{"/valvetrain/cam_state"}, pulse{"/bench/pulse", true};
  expect_clean(path, [&] { (void)bag_topics(path); });
  expect_clean(path, [&] { (void)read_provenance(path); });
  expect_clean(path, [&] { (void)read_reference(path, cam); });
  expect_clean(path, [&] { (void)analyse_accelerometer(path, "/valvetrain/valve_acceleration/in_2", "x", cam, 0.0, 360, 1024); });
  expect_clean(path, [&] { (void)analyse_accelerometer(path, "/bench/imu", "z", pulse, 0.0, 360, 1024); });
  return 0;
}
