// The bench's frames as a test builds them: through the generated codec, with the alive
// counter, the receive stamp and the CRC of config/valvetrain_hil.dbc.
#pragma once

#include "valvetrain_hil/can/can_bus.h"
#include "valvetrain_hil/can/crc8_j1850.h"
#include "valvetrain_hil/runtime/can_frames.h"
#include "valvetrain_hil.h"  // the generated codec

inline valvetrain_hil::can::CanFrame bench_speed_frame(std::uint8_t counter, double motor_rpm, double stamp_s = 0.0,
                                                       bool valid = true) {
  valvetrain_hil_bench_speed_t m{};
  m.alive_counter = counter & 0x0F;
  m.speed_valid = valid;
  m.motor_speed = valvetrain_hil_bench_speed_motor_speed_encode(motor_rpm);
  valvetrain_hil::can::CanFrame f;
  f.id = VALVETRAIN_HIL_BENCH_SPEED_FRAME_ID;
  f.length = VALVETRAIN_HIL_BENCH_SPEED_LENGTH;
  f.fd = true;
  f.receive_time_s = stamp_s;
  valvetrain_hil_bench_speed_pack(f.data.data(), &m, f.length);
  f.data[0] = valvetrain_hil::can::frame_crc(valvetrain_hil::runtime::kBenchSpeedDataId, f.data.data(), f.length);
  return f;
}

inline valvetrain_hil::can::CanFrame bench_angle_frame(std::uint8_t counter, double cam_angle_deg, double stamp_s,
                                                       bool valid = true) {
  valvetrain_hil_bench_angle_t m{};
  m.alive_counter = counter & 0x0F;
  m.angle_valid = valid;
  m.cam_angle = valvetrain_hil_bench_angle_cam_angle_encode(cam_angle_deg);
  valvetrain_hil::can::CanFrame f;
  f.id = VALVETRAIN_HIL_BENCH_ANGLE_FRAME_ID;
  f.length = VALVETRAIN_HIL_BENCH_ANGLE_LENGTH;
  f.fd = true;
  f.receive_time_s = stamp_s;
  valvetrain_hil_bench_angle_pack(f.data.data(), &m, f.length);
  f.data[0] = valvetrain_hil::can::frame_crc(valvetrain_hil::runtime::kBenchAngleDataId, f.data.data(), f.length);
  return f;
}
