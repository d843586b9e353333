// The bus contract in code: CRC-8 SAE J1850 and alive counters, the frames made from model
// samples (through the cantools-generated codec: rounding, saturation, CRC), the checks on the
// bench's frames, the in-memory bus, and the accelerometers' anti-alias decimator.
#include "valvetrain_hil/can/crc8_j1850.h"
#include "valvetrain_hil/can/in_memory_bus.h"
#include "valvetrain_hil/runtime/can_frames.h"
#include "valvetrain_hil/runtime/decimator.h"
#include "valvetrain_hil.h"  // the generated codec

#include "bench_frames.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace valvetrain_hil;

namespace {
model::OutputLayout two_elements() {
  model::OutputLayout l;
  l.element_names = {"In.2", "Ex.2"};
  return l;
}
model::Sample sample() {
  model::Sample s;
  s.time_s = 1.234567;
  s.cam_angle_rad = 123.456 * M_PI / 180;
  s.cam_speed_rad_s = 73.3038;
  s.drive_torque_Nm = 9.17;
  s.elements.resize(2);
  s.elements[0].normal_force_N = 677.03;
  s.elements[0].friction_force_N = -32.71;
  s.elements[0].cam_torque_Nm = 5.718;
  s.elements[0].film_thickness_m = 4.72e-7;
  s.elements[1].film_thickness_m = NAN;
  return s;
}
}  // namespace

TEST(Crc8J1850, CatalogueCheckValue) {
  const char* check = "123456789";  // CRC-8/SAE-J1850: check 0x4B
  EXPECT_EQ(can::crc8_j1850(reinterpret_cast<const std::uint8_t*>(check), 9), 0x4B);
}

TEST(AliveCounterCheck, AcceptsTheNextValueAndWraps) {
  can::AliveCounterCheck c;
  EXPECT_TRUE(c.accept(14));
  EXPECT_TRUE(c.accept(15));
  EXPECT_TRUE(c.accept(0));  // wraps
  EXPECT_FALSE(c.accept(2));  // skipped 1
  EXPECT_TRUE(c.accept(3));   // follows the last one seen
  EXPECT_FALSE(c.accept(3));  // repeated
}

TEST(CanFrameEncoder, CamStateRoundsSaturatesCountsAndProtects) {
  runtime::CanFrameEncoder enc(two_elements());
  model::Sample s = sample();
  const can::CanFrame f = enc.cam_state(s);
  EXPECT_EQ(f.id, 0x100u);
  EXPECT_EQ(f.length, 12);
  EXPECT_TRUE(f.fd);
  EXPECT_EQ(f.data[0], can::frame_crc(runtime::kCamStateDataId, f.data.data(), f.length));
  valvetrain_hil_vt_cam_state_t m{};
  ASSERT_EQ(valvetrain_hil_vt_cam_state_unpack(&m, f.data.data(), f.length), 0);
  EXPECT_NEAR(valvetrain_hil_vt_cam_state_cam_angle_decode(m.cam_angle), 123.456, 0.005);
  EXPECT_NEAR(valvetrain_hil_vt_cam_state_cam_speed_decode(m.cam_speed), 73.3038, 0.005);
  EXPECT_NEAR(valvetrain_hil_vt_cam_state_drive_torque_decode(m.drive_torque), 9.17, 0.005);
  EXPECT_NEAR(valvetrain_hil_vt_cam_state_model_time_decode(m.model_time), 1.234567, 1e-6);
  EXPECT_EQ(m.alive_counter, 0);
  s.drive_torque_Nm = 1e6;  // beyond the signal: held at its end, never wrapped
  const can::CanFrame g = enc.cam_state(s);
  valvetrain_hil_vt_cam_state_unpack(&m, g.data.data(), g.length);
  EXPECT_NEAR(valvetrain_hil_vt_cam_state_drive_torque_decode(m.drive_torque), 327.67, 1e-9);
  EXPECT_EQ(m.alive_counter, 1);
  for (int i = 0; i < 15; ++i) enc.cam_state(s);
  const can::CanFrame h = enc.cam_state(s);
  valvetrain_hil_vt_cam_state_unpack(&m, h.data.data(), h.length);
  EXPECT_EQ(m.alive_counter, 1);  // 17 frames later: wrapped through 15 -> 0
}

TEST(CanFrameEncoder, ContactFramesOfEveryElementShareOneLayout) {
  // The encoder packs every contact frame with vt_contact_in_1's code: the DBC must keep the
  // eight layouts equal.
  const double v[4] = {677.0, -32.6, 5.71, 4.7e-7};
  std::uint8_t ref[8] = {}, other[8] = {};
  valvetrain_hil_vt_contact_in_1_t a{};
  a.normal_force = valvetrain_hil_vt_contact_in_1_normal_force_encode(v[0]);
  a.friction_force = valvetrain_hil_vt_contact_in_1_friction_force_encode(v[1]);
  a.cam_torque = valvetrain_hil_vt_contact_in_1_cam_torque_encode(v[2]);
  a.film_thickness = valvetrain_hil_vt_contact_in_1_film_thickness_encode(v[3]);
  valvetrain_hil_vt_contact_in_1_pack(ref, &a, 8);
#define VT_SAME_LAYOUT(e)                                                          \
  {                                                                                \
    valvetrain_hil_vt_contact_##e##_t b{};                                         \
    b.normal_force = valvetrain_hil_vt_contact_##e##_normal_force_encode(v[0]);     \
    b.friction_force = valvetrain_hil_vt_contact_##e##_friction_force_encode(v[1]); \
    b.cam_torque = valvetrain_hil_vt_contact_##e##_cam_torque_encode(v[2]);         \
    b.film_thickness = valvetrain_hil_vt_contact_##e##_film_thickness_encode(v[3]); \
    valvetrain_hil_vt_contact_##e##_pack(other, &b, 8);                            \
    EXPECT_EQ(std::memcmp(ref, other, 8), 0) << #e;                                \
  }
  VT_SAME_LAYOUT(ex_1) VT_SAME_LAYOUT(in_2) VT_SAME_LAYOUT(ex_2) VT_SAME_LAYOUT(in_3)
  VT_SAME_LAYOUT(ex_3) VT_SAME_LAYOUT(in_4) VT_SAME_LAYOUT(ex_4)
#undef VT_SAME_LAYOUT
  runtime::CanFrameEncoder enc(two_elements());
  const model::Sample s = sample();
  const can::CanFrame f = enc.contact(s, 0), g = enc.contact(s, 1);
  EXPECT_EQ(f.id, 0x112u);  // In.2
  EXPECT_EQ(g.id, 0x113u);  // Ex.2
  valvetrain_hil_vt_contact_in_2_t m{};
  valvetrain_hil_vt_contact_in_2_unpack(&m, f.data.data(), f.length);
  EXPECT_NEAR(valvetrain_hil_vt_contact_in_2_normal_force_decode(m.normal_force), 677.03, 0.1);
  EXPECT_NEAR(valvetrain_hil_vt_contact_in_2_film_thickness_decode(m.film_thickness), 4.72e-7, 5e-9);
  valvetrain_hil_vt_contact_ex_2_t n{};
  valvetrain_hil_vt_contact_ex_2_unpack(&n, g.data.data(), g.length);
  EXPECT_EQ(n.film_thickness, 0xFFFF);  // not available
  EXPECT_THROW(runtime::CanFrameEncoder([] {
                 model::OutputLayout l;
                 l.element_names = {"In.9"};
                 return l;
               }()),
               std::invalid_argument);
}

TEST(BenchFrameDecoder, AcceptsGoodFramesAndNamesWhatIsWrongWithBadOnes) {
  runtime::BenchFrameDecoder d;
  runtime::BenchSpeed s;
  EXPECT_EQ(d.speed(bench_speed_frame(3, 1400.0), s), runtime::RxVerdict::Ok);
  EXPECT_NEAR(s.motor_speed_rpm, 1400.0, 0.125);
  EXPECT_TRUE(s.valid);
  can::CanFrame bad = bench_speed_frame(4, 1500.0);
  bad.data[2] ^= 0x01;  // a bit flipped on the bus
  EXPECT_EQ(d.speed(bad, s), runtime::RxVerdict::BadCrc);
  EXPECT_NEAR(s.motor_speed_rpm, 1400.0, 0.125);  // unchanged
  EXPECT_EQ(d.speed(bench_speed_frame(6, 1500.0), s), runtime::RxVerdict::BadCounter);  // 4 was lost
  EXPECT_EQ(d.speed(bench_speed_frame(7, 1500.0), s), runtime::RxVerdict::Ok);
  can::CanFrame short_frame = bench_speed_frame(8, 1500.0);
  short_frame.length = 6;
  EXPECT_EQ(d.speed(short_frame, s), runtime::RxVerdict::WrongLength);
  can::CanFrame other = bench_speed_frame(8, 1500.0);
  other.id = 0x300;
  EXPECT_EQ(d.speed(other, s), runtime::RxVerdict::NotOurs);
}

TEST(InMemoryBus, DeliversInOrderAndInjectsBackpressure) {
  can::InMemoryBus bus;
  can::CanFrame f;
  for (std::uint32_t id : {0x100u, 0x112u, 0x1F0u}) {
    f.id = id;
    EXPECT_EQ(bus.a().send(f), can::SendResult::Sent);
  }
  bus.fail_sends(1, can::SendResult::Backpressure);
  EXPECT_EQ(bus.a().send(f), can::SendResult::Backpressure);
  can::CanFrame r;
  for (std::uint32_t id : {0x100u, 0x112u, 0x1F0u}) {
    ASSERT_TRUE(bus.b().receive(r));
    EXPECT_EQ(r.id, id);
  }
  EXPECT_FALSE(bus.b().receive(r));
  EXPECT_FALSE(bus.a().receive(r));  // nothing came back to the sender
  bus.inject_error_frame(0, can::CanFrame());
  ASSERT_TRUE(bus.a().receive(r));
  EXPECT_TRUE(r.error_frame);
}

TEST(Decimator, PassesTheBandAndStopsWhatWouldFold) {
  // A sine through it, 20 kHz in, 10 kHz out: the band up to 3.5 kHz within 0.5 dB (the
  // valve-train content), what would fold onto it (above 6.5 kHz) down by 40 dB or more.
  auto gain = [](double f_hz) {
    runtime::Decimator d(2);
    double peak = 0.0, out = 0.0;
    for (int k = 0; k < 4000; ++k)
      if (d.push(std::sin(2 * M_PI * f_hz * k / 20000.0), out) && k > 200) peak = std::max(peak, std::abs(out));
    return 20 * std::log10(peak);
  };
  for (double f : {100.0, 735.0, 2000.0, 3500.0}) EXPECT_NEAR(gain(f), 0.0, 0.5) << f << " Hz";
  for (double f : {6500.0, 8000.0, 9500.0}) EXPECT_LT(gain(f), -40.0) << f << " Hz";
  runtime::Decimator d(2);
  double out = 0.0;
  int n = 0;
  for (int k = 0; k < 100; ++k) n += d.push(1.0, out);
  EXPECT_EQ(n, 50);
  EXPECT_NEAR(out, 1.0, 1e-12);  // unit gain at DC
}

#include "valvetrain_hil/can/socketcan_bus.h"

TEST(SocketCanBus, AnInterfaceThatCannotBeOpenedIsNamedWithTheReason) {
  // This machine's kernel has no CAN support, and no interface of this name exists anywhere:
  // the error names the interface and the reason (the SocketCAN path itself runs in the VM).
  try {
    can::SocketCanBus bus("vtnosuch0");
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("vtnosuch0"), std::string::npos) << what;
    EXPECT_TRUE(what.find("no CAN support") != std::string::npos || what.find("no such interface") != std::string::npos)
        << what;
  }
  EXPECT_THROW(can::SocketCanBus("a_name_far_too_long_for_linux"), std::invalid_argument);
  EXPECT_THROW(can::SocketCanBus(""), std::invalid_argument);
}
