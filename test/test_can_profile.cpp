// The two CAN profiles: frame lengths on the wire against the bit counts worked out by hand
// from ISO 11898-1 (worst-case stuffing), the default loads within the limit and a refusal
// that names the frames, the classic frames (state and time pair, 3-sample accelerometer
// frames) and the classic accelerometer's anti-alias filter.
#include "valvetrain_hil/can/crc8_j1850.h"
#include "valvetrain_hil/runtime/can_frames.h"
#include "valvetrain_hil/runtime/can_profile.h"
#include "valvetrain_hil/runtime/decimator.h"
#include "valvetrain_hil.h"  // the generated codec

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil;
using runtime::CanBusKind;

TEST(CanProfile, FrameBitsAreTheWorstCaseCountsOfTheStandard) {
  // Classic, 8 bytes: 47 + 64 = 111 bits, stuffed region 34 + 64 = 98 bits -> 24 stuff bits.
  EXPECT_EQ(runtime::frame_bits(CanBusKind::Classic, 8).nominal, 135.0);
  EXPECT_EQ(runtime::frame_bits(CanBusKind::Classic, 0).nominal, 55.0);  // 47 + floor(33 / 4)
  // FD, 8 bytes: 34 nominal; data phase 5 + 64 = 69 bits + 17 stuff + stuff count 4 + CRC-17
  // + 6 fixed stuff bits = 113. 64 bytes: 517 + 129 + 4 + CRC-21 + 7 = 678.
  EXPECT_EQ(runtime::frame_bits(CanBusKind::Fd, 8).nominal, 34.0);
  EXPECT_EQ(runtime::frame_bits(CanBusKind::Fd, 8).data, 113.0);
  EXPECT_EQ(runtime::frame_bits(CanBusKind::Fd, 64).data, 678.0);
}

TEST(CanProfile, DefaultsFitWithEightElementsAndAnOverloadIsRefusedNamingTheFrames) {
  const auto fd = runtime::check_bus_load(runtime::CanProfile::fd(), 8);
  EXPECT_LT(fd.total, 0.70);
  EXPECT_GT(fd.total, 0.60);
  // 8 x 10 kHz / 30 accelerometer frames of 64 bytes: 2666.7 x (34 us + 678 / 5 us).
  EXPECT_NEAR(fd.frames[1].load, 8 * 10000.0 / 30 * (34e-6 + 678 / 5e6), 1e-12);
  const auto classic = runtime::check_bus_load(runtime::CanProfile::classic(), 8);
  EXPECT_LT(classic.total, 0.70);
  auto p = runtime::CanProfile::classic();
  p.rates.accel_hz = 2000.0;
  try {
    runtime::check_bus_load(p, 8);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("over the limit of 70 %"), std::string::npos) << what;
    EXPECT_NE(what.find("vt_accel_classic_*"), std::string::npos) << what;
  }
  p = runtime::CanProfile::fd();
  p.rates.cam_state_hz = 3000.0;  // 20000 / 3000 samples between frames is not whole
  EXPECT_THROW(runtime::can_cadence(p, 20000.0), std::invalid_argument);
  EXPECT_THROW(runtime::CanProfile::from_name("j1939"), std::invalid_argument);
}

TEST(CanProfile, ClassicCamStateAndTimeFramesArePairedByTheirCounter) {
  model::OutputLayout layout;
  layout.element_names = {"In.2"};
  runtime::CanFrameEncoder enc(layout, CanBusKind::Classic);
  model::Sample s;
  s.elements.resize(1);
  for (int k = 0; k < 20; ++k) {
    s.time_s = 0.005 * k;
    s.cam_angle_rad = 0.1 * k;
    s.cam_speed_rad_s = 73.3;
    const can::CanFrame state = enc.cam_state(s, 4.2, true);
    const can::CanFrame time = enc.cam_time();
    ASSERT_FALSE(state.fd);
    ASSERT_EQ(state.length, 8);
    ASSERT_EQ(state.id, VALVETRAIN_HIL_VT_CAM_STATE_CLASSIC_FRAME_ID);
    EXPECT_EQ(state.data[0], can::frame_crc(runtime::kCamStateClassicDataId, state.data.data(), 8));
    EXPECT_EQ(time.data[0], can::frame_crc(runtime::kCamTimeClassicDataId, time.data.data(), 8));
    valvetrain_hil_vt_cam_state_classic_t a{};
    valvetrain_hil_vt_cam_time_classic_t b{};
    valvetrain_hil_vt_cam_state_classic_unpack(&a, state.data.data(), 8);
    valvetrain_hil_vt_cam_time_classic_unpack(&b, time.data.data(), 8);
    EXPECT_EQ(a.alive_counter, k % 16);
    EXPECT_EQ(b.alive_counter, a.alive_counter);
    EXPECT_NEAR(valvetrain_hil_vt_cam_time_classic_model_time_decode(b.model_time), s.time_s, 1e-6);
    EXPECT_NEAR(valvetrain_hil_vt_cam_state_classic_drive_torque_decode(a.drive_torque), 4.2, 0.005);
  }
  can::CanFrame f;
  int frames = 0;
  for (std::uint64_t i = 0; i < 30; ++i) {
    if (!enc.accelerometer(0, i, 10.0 * static_cast<double>(i), f)) continue;
    valvetrain_hil_vt_accel_classic_in_1_t m{};
    valvetrain_hil_vt_accel_classic_in_1_unpack(&m, f.data.data(), 8);
    EXPECT_FALSE(f.fd);
    EXPECT_EQ(f.id, VALVETRAIN_HIL_VT_ACCEL_CLASSIC_IN_2_FRAME_ID);
    EXPECT_EQ(m.sample_index, i - 2);
    EXPECT_NEAR(valvetrain_hil_vt_accel_classic_in_1_sample_2_decode(m.sample_2), 10.0 * static_cast<double>(i), 0.1);
    ++frames;
  }
  EXPECT_EQ(frames, 10);
}

TEST(CanProfile, TheClassicAccelerometerFilterStopsWhatWouldFoldBelow500Hz) {
  // 20 kHz in, 500 Hz out (factor 40, 801 taps): flat to 175 Hz, 40 dB down from 275 Hz, so
  // nothing folds below 225 Hz.
  auto gain = [](double f_hz) {
    runtime::Decimator d = runtime::Decimator::anti_alias(40);
    double peak = 0.0, out = 0.0;
    for (int k = 0; k < 40000; ++k)
      if (d.push(std::sin(2 * M_PI * f_hz * k / 20000.0), out) && k > 2000) peak = std::max(peak, std::abs(out));
    return 20 * std::log10(peak);
  };
  for (double f : {11.67, 46.7, 100.0, 175.0}) EXPECT_NEAR(gain(f), 0.0, 0.5) << f << " Hz";
  for (double f : {275.0, 400.0, 735.0, 2000.0}) EXPECT_LT(gain(f), -40.0) << f << " Hz";
}
