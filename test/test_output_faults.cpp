// Injected output faults on frames the test builds (the encoder's cam state and status): each
// kind does what it says inside its window and nothing outside it, the CRC of a frozen counter
// is recomputed and a corrupted one fails, a rate is reproducible from the seed and close to its
// share, a delay releases the frame after its time in order, filler frames take the share of
// the bus asked for, every window is an event; and through the CAN bridge on an in-memory bus.
#include "valvetrain_hil/runtime/output_faults.h"

#include "valvetrain_hil/can/in_memory_bus.h"
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/runtime/can_bridge.h"
#include "valvetrain_hil/runtime/can_frames.h"
#include "valvetrain_hil.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

using namespace valvetrain_hil;
using namespace valvetrain_hil::runtime;
using config::OutputFaultKind;
using config::OutputFaultSpec;

namespace {
struct Sent {
  can::CanFrame frame;
  const char* mark;
  bool sent;
  double t;
};

/// Feeds 1 kHz cam-state frames (model time 0..duration) and 10 Hz status frames through the
/// injector, as the bridge would (advance, then the sample's frames).
std::vector<Sent> run(OutputFaultInjector& inj, double duration = 1.0) {
  model::OutputLayout layout;
  layout.element_names = {"In.2"};
  CanFrameEncoder enc(layout);
  model::Sample s;
  s.elements.resize(1);
  std::vector<Sent> out;
  double t = 0.0;
  const auto emit = [&](const can::CanFrame& f, const char* mark, bool sent) { out.push_back({f, mark, sent, t}); };
  for (int k = 0; k <= static_cast<int>(duration * 1000 + 0.5); ++k) {
    t = k * 1e-3;
    s.time_s = t;
    inj.advance(t, t * 10.0, 1000.0 + t, emit);
    inj.process(enc.cam_state(s), emit);
    if (k % 100 == 0) inj.process(enc.status(CanStatus()), emit);
  }
  return out;
}

OutputFaultSpec fault(OutputFaultKind k, double for_s, std::string frame = "") {
  OutputFaultSpec f;
  f.kind = k;
  f.duration = {for_s, false};
  f.frame = std::move(frame);
  return f;
}

bool crc_ok(const can::CanFrame& f) {
  const std::uint8_t id = f.id == VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID ? kCamStateDataId : kStatusDataId;
  return f.data[0] == can::frame_crc(id, f.data.data(), f.length);
}
bool in(double t, double a, double b) { return t >= a - 1e-9 && t < b - 1e-9; }
}  // namespace

TEST(OutputFaults, NothingScheduledPassesEveryFrameUntouched) {
  OutputFaultInjector inj(CanBusKind::Fd);
  const auto out = run(inj);
  ASSERT_EQ(out.size(), 1001u + 11u);
  for (const auto& s : out) {
    EXPECT_TRUE(s.sent);
    EXPECT_EQ(s.mark, nullptr);
    EXPECT_TRUE(crc_ok(s.frame));
  }
}

TEST(OutputFaults, HeartbeatStopWithholdsTheStatusInItsWindowOnly) {
  OutputFaultInjector inj(CanBusKind::Fd);
  inj.schedule(fault(OutputFaultKind::HeartbeatStop, 0.35), {0.2, false}, "test");
  int status_sent = 0, withheld = 0;
  for (const auto& s : run(inj)) {
    if (s.frame.id != VALVETRAIN_HIL_VT_STATUS_FRAME_ID) {
      EXPECT_TRUE(s.sent);
      continue;
    }
    if (in(s.t, 0.2, 0.55)) {
      EXPECT_FALSE(s.sent) << s.t;
      EXPECT_STREQ(s.mark, "heartbeat_stop");
      ++withheld;
    } else {
      EXPECT_TRUE(s.sent) << s.t;
      ++status_sent;
    }
  }
  EXPECT_EQ(withheld, 4);  // 0.2 0.3 0.4 0.5
  EXPECT_EQ(status_sent, 7);
  const auto ev = inj.take_events();
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_DOUBLE_EQ(ev[0].model_time_s, 0.2);
  EXPECT_NE(ev[0].text.find("fault 1 heartbeat_stop on vt_status (0x1F0) (test) starts"), std::string::npos) << ev[0].text;
  EXPECT_NEAR(ev[1].model_time_s, 0.55, 1e-9);
  EXPECT_NE(ev[1].text.find("ends: 4 of 4 frames hit"), std::string::npos) << ev[1].text;
}

TEST(OutputFaults, BadCrcFailsTheCheckAndFreezeKeepsTheCounterWithAValidCrc) {
  OutputFaultInjector inj(CanBusKind::Fd);
  inj.schedule(fault(OutputFaultKind::BadCrc, 0.05, "vt_cam_state"), {0.1, false}, "test");
  inj.schedule(fault(OutputFaultKind::FreezeCounter, 0.05, "vt_cam_state"), {0.3, false}, "test");
  int bad = 0, frozen = 0;
  int frozen_value = -1;
  for (const auto& s : run(inj)) {
    if (s.frame.id != VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID) continue;
    const int counter = s.frame.data[1] & 0x0F;
    if (in(s.t, 0.1, 0.15)) {
      EXPECT_FALSE(crc_ok(s.frame)) << s.t;
      EXPECT_STREQ(s.mark, "bad_crc");
      ++bad;
    } else {
      EXPECT_TRUE(crc_ok(s.frame)) << s.t;
    }
    if (in(s.t, 0.3, 0.35)) {
      if (frozen_value < 0) frozen_value = counter;
      EXPECT_EQ(counter, frozen_value) << s.t;
      EXPECT_STREQ(s.mark, "freeze_counter");
      ++frozen;
    } else if (!in(s.t, 0.1, 0.15)) {
      EXPECT_EQ(s.mark, nullptr);
    }
  }
  EXPECT_EQ(bad, 50);
  EXPECT_EQ(frozen, 50);
}

TEST(OutputFaults, DropAtARateIsReproducibleFromTheSeedAndNearItsShare) {
  auto dropped = [](std::uint64_t seed) {
    OutputFaultInjector inj(CanBusKind::Fd, seed);
    auto f = fault(OutputFaultKind::Drop, 0.8, "vt_cam_state");
    f.rate = 0.25;
    inj.schedule(f, {0.1, false}, "test");
    std::vector<double> times;
    for (const auto& s : run(inj))
      if (!s.sent) times.push_back(s.t);
    return times;
  };
  const auto a = dropped(7), b = dropped(7), c = dropped(8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // 800 frames at 0.25: 200 expected, binomial sigma 12.
  EXPECT_NEAR(static_cast<double>(a.size()), 200.0, 4 * 12.2);
  for (double t : a) EXPECT_TRUE(in(t, 0.1, 0.9)) << t;
}

TEST(OutputFaults, OnceHitsTheFirstFrameOfTheWindow) {
  OutputFaultInjector inj(CanBusKind::Fd);
  auto f = fault(OutputFaultKind::Drop, 0.5, "vt_status");
  f.once = true;
  inj.schedule(f, {0.25, false}, "test");
  std::vector<double> withheld;
  for (const auto& s : run(inj))
    if (!s.sent) withheld.push_back(s.t);
  ASSERT_EQ(withheld.size(), 1u);
  EXPECT_NEAR(withheld[0], 0.3, 1e-9);
}

TEST(OutputFaults, DelayReleasesEachFrameItsDelayLaterInOrder) {
  OutputFaultInjector inj(CanBusKind::Fd);
  auto f = fault(OutputFaultKind::Delay, 0.010, "vt_cam_state");
  f.delay_s = 0.0035;
  inj.schedule(f, {0.5, false}, "test");
  std::vector<std::pair<double, double>> delayed;  // (release time, model time in the frame)
  for (const auto& s : run(inj)) {
    if (s.frame.id != VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID) continue;
    valvetrain_hil_vt_cam_state_t m{};
    valvetrain_hil_vt_cam_state_unpack(&m, s.frame.data.data(), s.frame.length);
    const double stamped = valvetrain_hil_vt_cam_state_model_time_decode(m.model_time);
    if (s.mark) delayed.emplace_back(s.t, stamped);
    else EXPECT_NEAR(s.t, stamped, 1e-6);
  }
  ASSERT_EQ(delayed.size(), 10u);
  for (std::size_t i = 0; i < delayed.size(); ++i) {
    EXPECT_NEAR(delayed[i].second, 0.5 + 1e-3 * static_cast<double>(i), 1e-6);
    // Released by the first sample at or after frame time + delay (1 ms grid: 4 ms later).
    EXPECT_NEAR(delayed[i].first - delayed[i].second, 0.004, 1e-6);
  }
}

TEST(OutputFaults, WrongLengthSendsTheNextShorterValidLengthOrTheOneAsked) {
  OutputFaultInjector inj(CanBusKind::Fd);
  inj.schedule(fault(OutputFaultKind::WrongLength, 0.002, "vt_cam_state"), {0.1, false}, "test");
  auto f = fault(OutputFaultKind::WrongLength, 0.002, "vt_cam_state");
  f.length = 5;
  inj.schedule(f, {0.2, false}, "test");
  std::vector<int> lengths;
  for (const auto& s : run(inj))
    if (s.mark) lengths.push_back(s.frame.length);
  EXPECT_EQ(lengths, (std::vector<int>{8, 8, 5, 5}));  // 12-byte cam state: 8, then as asked
  auto bad = fault(OutputFaultKind::WrongLength, 1.0, "vt_cam_state");
  bad.length = 13;
  EXPECT_THROW(inj.schedule(bad, {0.0, false}, "test"), std::invalid_argument);
}

TEST(OutputFaults, BusLoadSendsFillerFramesAtTheShareOfTheBusAsked) {
  OutputFaultInjector inj(CanBusKind::Fd);
  auto f = fault(OutputFaultKind::BusLoad, 0.5);
  f.load = 0.2;
  inj.schedule(f, {0.25, false}, "test");
  int filler = 0;
  for (const auto& s : run(inj))
    if (s.frame.id == 0x7F0) {
      EXPECT_STREQ(s.mark, "bus_load");
      EXPECT_EQ(s.frame.length, 64);
      EXPECT_TRUE(in(s.t, 0.25, 0.75)) << s.t;
      ++filler;
    }
  // 20 % of a 1/5 Mbit/s bus in 64-byte FD frames, over 0.5 s.
  const FrameBits b = frame_bits(CanBusKind::Fd, 64);
  const double per_s = 0.2 / (b.nominal / 1e6 + b.data / 5e6);
  EXPECT_NEAR(filler, 0.5 * per_s, 2.0);
}

TEST(OutputFaults, SilenceSendsNothingAtAllAndCycleWindowsCount) {
  OutputFaultInjector inj(CanBusKind::Fd);
  auto f = fault(OutputFaultKind::Silence, 0.0);
  f.duration = {2.0, true};  // two cam cycles: 0.2 s of this run (10 cycles per second)
  inj.schedule(f, {3.0, true}, "test");
  for (const auto& s : run(inj)) {
    if (in(s.t, 0.3, 0.5)) ADD_FAILURE() << "a frame left in the silence at " << s.t;
  }
  const auto ev = inj.take_events();
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_NEAR(ev[0].model_time_s, 0.3, 1e-9);
  EXPECT_NEAR(ev[1].model_time_s, 0.5, 1e-9);
}

TEST(OutputFaults, RefusesFramesItCannotActOn) {
  OutputFaultInjector inj(CanBusKind::Fd);
  EXPECT_THROW(inj.schedule(fault(OutputFaultKind::Drop, 1.0, "vt_nonsense"), {0.0, false}, "t"), std::invalid_argument);
  // A CRC fault needs a protected frame.
  EXPECT_THROW(inj.schedule(fault(OutputFaultKind::BadCrc, 1.0, "vt_contact_in_2"), {0.0, false}, "t"),
               std::invalid_argument);
  EXPECT_EQ(inj.scheduled(), 0u);
}

TEST(OutputFaults, TheBridgeInjectsOnCommandAndLogsWhatItDid) {
  const auto e = config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
  SpeedArbiter speed(700 * M_PI / 30);
  can::InMemoryBus bus;
  PacedOptions o;
  o.mode = RunMode::Fast;
  o.ring_seconds = 0.01;
  PacedSimulation loop(make_simulation(ModelKind::Realtime, e, {"In.2"}, model::SpeedProfile::constant(700 * M_PI / 30),
                                       solver::Settings()),
                       speed, o);
  std::vector<std::string> notes;
  int marked = 0;
  CanLog log;
  int during = 0;
  log.frame = [&](const can::CanFrame&, bool sent, const char* fault) {
    marked += sent && fault && fault != kDuringFault;
    during += sent && fault == kDuringFault;
  };
  log.note = [&](double, double, const std::string& text) { notes.push_back(text); };
  CanBridge bridge(loop, speed, bus.a(), CanBridgeOptions(), log);
  OutputFaultSpec f = fault(OutputFaultKind::BadCrc, 0.02, "vt_cam_state");
  bridge.inject(f, "command");
  EXPECT_THROW(bridge.inject(fault(OutputFaultKind::Drop, 1.0, "vt_nothing"), "command"), std::invalid_argument);
  loop.start();
  while (loop.status().model_time_s < 0.1) {
    bridge.poll(0.0);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  loop.stop();
  bridge.poll(0.0);
  int bad = 0;
  can::CanFrame fr;
  while (bus.b().receive(fr))
    if (fr.id == VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID && !crc_ok(fr)) ++bad;
  EXPECT_EQ(bad, 20);
  EXPECT_EQ(marked, 20);
  EXPECT_GE(during, 10);  // the contact (4) and accelerometer (6 or 7) frames of those 20 ms
  EXPECT_EQ(bridge.counts().faulted, 20u);
  ASSERT_EQ(bridge.fault_events().size(), 2u);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("bad_crc on vt_cam_state (0x100) (command) starts"), std::string::npos) << notes[0];
}
