// What the bench's hardware sees and sends: the safe drive-torque output (clamp, slew limit,
// first-order low-pass against its analytic response, safe value when not allowed), the bench
// speed input with its watchdog (CRC, counter, timeout, fallback), and the precedence of the
// bench speed over the ROS commands.
#include "valvetrain_hil/runtime/bench_speed_input.h"
#include "valvetrain_hil/runtime/safe_torque.h"
#include "valvetrain_hil/runtime/speed_arbiter.h"
#include "valvetrain_hil.h"  // the generated codec, to build the bench's frames

#include "bench_frames.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil;
using namespace valvetrain_hil::runtime;

TEST(SafeTorque, ClampsAndLimitsTheSlew) {
  SafeTorqueOptions o;
  o.max_abs_Nm = 50;
  o.slew_Nm_per_s = 2000;  // 2 N m per 1 ms update
  o.bandwidth_hz = 1e6;    // filter out of the way
  SafeTorque t(o, 1000.0);
  double prev = 0;
  for (int k = 0; k < 100; ++k) {
    const auto out = t.update(1000.0, true);
    EXPECT_LE(out.torque_Nm - prev, 2.0 + 1e-9);
    EXPECT_TRUE(out.valid);
    prev = out.torque_Nm;
  }
  EXPECT_DOUBLE_EQ(prev, 50.0);  // held at the clamp
}

TEST(SafeTorque, LowPassMatchesTheFirstOrderResponse) {
  // A small sine (slew never limits) at the corner frequency: gain 1/sqrt(2) within 0.3 dB
  // (the exact discretisation of the lag at 1 kHz; the half-sample delay of the update moves
  // the gain by less than that at 50 Hz).
  SafeTorqueOptions o;
  o.bandwidth_hz = 50;
  o.slew_Nm_per_s = 1e9;
  SafeTorque t(o, 1000.0);
  double peak = 0;
  for (int k = 0; k < 4000; ++k) {
    const double y = t.update(std::sin(2 * M_PI * 50.0 * k / 1000.0), true).torque_Nm;
    if (k > 2000) peak = std::max(peak, std::abs(y));
  }
  EXPECT_NEAR(20 * std::log10(peak), -3.01, 0.3);
}

TEST(SafeTorque, GoesToTheSafeValueWhenNotAllowedAndComesBack) {
  SafeTorqueOptions o;
  o.slew_Nm_per_s = 1000;  // 1 N m per update
  o.bandwidth_hz = 1e6;
  SafeTorque t(o, 1000.0);
  for (int k = 0; k < 20; ++k) t.update(10.0, true);
  auto out = t.update(10.0, false);
  EXPECT_FALSE(out.valid);
  EXPECT_NEAR(out.torque_Nm, 9.0, 1e-9);  // toward 0 at the slew limit, no jump
  for (int k = 0; k < 20; ++k) out = t.update(10.0, false);
  EXPECT_DOUBLE_EQ(out.torque_Nm, 0.0);
  out = t.update(NAN, true);
  EXPECT_FALSE(out.valid);  // a non-finite model torque is never passed on
  EXPECT_DOUBLE_EQ(out.torque_Nm, 0.0);
  out = t.update(10.0, true);
  EXPECT_TRUE(out.valid);
  EXPECT_NEAR(out.torque_Nm, 1.0, 1e-9);  // back at the slew limit
}

TEST(BenchSpeedInput, FollowsValidFramesCountsBadOnesAndFallsBackOnTimeout) {
  BenchSpeedOptions o;
  o.timeout_s = 0.05;
  o.motor_per_cam = 2.0;
  BenchSpeedInput in(o);
  EXPECT_EQ(in.poll(0.0), BenchSpeedInput::State::NeverSeen);
  in.on_frame(bench_speed_frame(0, 1400.0, 1.000));
  EXPECT_EQ(in.poll(1.001), BenchSpeedInput::State::Fresh);
  EXPECT_NEAR(in.cam_speed_rad_s(), 1400.0 * M_PI / 30 / 2, 1e-2);
  can::CanFrame bad = bench_speed_frame(1, 3000.0, 1.002);
  bad.data[3] ^= 0x40;
  in.on_frame(bad);  // corrupted: ignored, the speed does not jump
  EXPECT_NEAR(in.cam_speed_rad_s(), 1400.0 * M_PI / 30 / 2, 1e-2);
  in.on_frame(bench_speed_frame(3, 3000.0, 1.003));  // counter 1 and 2 missing: ignored
  EXPECT_NEAR(in.cam_speed_rad_s(), 1400.0 * M_PI / 30 / 2, 1e-2);
  in.on_frame(bench_speed_frame(4, 1500.0, 1.004));
  EXPECT_NEAR(in.cam_speed_rad_s(), 1500.0 * M_PI / 30 / 2, 1e-2);
  in.on_frame(bench_speed_frame(5, 9000.0, 1.005, false));  // flagged invalid by the bench
  EXPECT_NEAR(in.cam_speed_rad_s(), 1500.0 * M_PI / 30 / 2, 1e-2);
  EXPECT_EQ(in.counts().bad_crc, 1u);
  EXPECT_EQ(in.counts().bad_counter, 1u);
  EXPECT_EQ(in.counts().invalid_flag, 1u);
  EXPECT_EQ(in.poll(1.04), BenchSpeedInput::State::Fresh);
  EXPECT_EQ(in.poll(1.06), BenchSpeedInput::State::Lost);  // 56 ms after the last good frame
  EXPECT_EQ(in.counts().timeouts, 1u);
  EXPECT_DOUBLE_EQ(in.fallback_speed_rad_s(), 0.0);  // ramp to zero
  in.on_frame(bench_speed_frame(6, 1500.0, 1.07));
  EXPECT_EQ(in.poll(1.071), BenchSpeedInput::State::Fresh);  // valid frames resume control
}

TEST(SpeedArbiter, TheBenchSpeedWinsWhileItHasPriority) {
  SpeedArbiter a(10.0);
  a.set_priority(true, SpeedSource::Can);
  EXPECT_TRUE(a.command(SpeedSource::Can, 20.0));
  EXPECT_FALSE(a.command(SpeedSource::Topic, 30.0));
  EXPECT_FALSE(a.command(SpeedSource::Service, 40.0));
  EXPECT_DOUBLE_EQ(a.current().speed_rad_s, 20.0);
  EXPECT_EQ(a.current().source, SpeedSource::Can);
  EXPECT_EQ(a.refused(), 2u);
  a.set_priority(false);
  EXPECT_TRUE(a.command(SpeedSource::Topic, 30.0));
  EXPECT_EQ(a.current().source, SpeedSource::Topic);
}
