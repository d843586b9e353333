// Speed profile: the angle is the exact integral of the piecewise-linear speed; the CSV
// reader names the file, line and column of a bad value.
#include "valvetrain_hil/config/speed_profile_file.h"
#include "valvetrain_hil/model/speed_profile.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <unistd.h>

using namespace valvetrain_hil;

TEST(SpeedProfile, AngleIsTheExactIntegral) {
  // 70 rad/s until 0.1 s, linear to 120 rad/s at 0.3 s, then held.
  const model::SpeedProfile p({0.1, 0.3}, {70.0, 120.0}, 0.5);
  EXPECT_DOUBLE_EQ(p.at(0.05).speed_rad_s, 70.0);
  EXPECT_NEAR(p.at(0.05).angle_rad, 0.5 + 70.0 * 0.05, 1e-12);
  EXPECT_NEAR(p.at(0.2).speed_rad_s, 95.0, 1e-12);
  EXPECT_NEAR(p.at(0.2).accel_rad_s2, 250.0, 1e-9);
  // Angle at 0.2 s: 0.5 + 70 * 0.1 + (70 * 0.1 + 0.5 * 250 * 0.01)
  EXPECT_NEAR(p.at(0.2).angle_rad, 0.5 + 7.0 + 7.0 + 1.25, 1e-12);
  EXPECT_NEAR(p.at(0.4).angle_rad, 0.5 + 7.0 + 0.5 * (70 + 120) * 0.2 + 120 * 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(p.at(0.4).accel_rad_s2, 0.0);
  // At the breakpoint itself the profile is on its next segment (no jump in acceleration
  // between the initial state and the first step).
  EXPECT_NEAR(p.at(0.1).accel_rad_s2, 250.0, 1e-9);
  EXPECT_THROW(model::SpeedProfile({0.1, 0.1}, {1.0, 2.0}), std::invalid_argument);
}

TEST(SpeedProfileFile, ReadsAndRejectsWithTheLine) {
  const std::string path = "/tmp/vt_speed_" + std::to_string(getpid()) + ".csv";
  std::ofstream(path) << "# bench ramp\ntime_s,cam_speed_rad_s,note\n0,73.3,a\n0.5,115.2,b\n";
  const auto p = config::load_speed_profile(path, 0.0);
  EXPECT_NEAR(p.at(0.25).speed_rad_s, 0.5 * (73.3 + 115.2), 1e-12);
  std::ofstream(path) << "time_s,cam_speed_rad_s\n0,73.3\n0.5,fast\n";
  try {
    config::load_speed_profile(path, 0.0);
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.messages().at(0).line, 3);
    EXPECT_EQ(e.messages().at(0).key_path, "cam_speed_rad_s");
    EXPECT_NE(std::string(e.what()).find("'fast' is not a finite number"), std::string::npos);
  }
  std::ofstream(path) << "t,w\n0,1\n";
  EXPECT_THROW(config::load_speed_profile(path, 0.0), config::ConfigError);
  std::remove(path.c_str());
}
