// The stand-in bench controller against the simulator's frames as the fault injector leaves
// them: quiet on a clean stream, heartbeat_lost once the status frames have been missing for its
// timeout (and clear at the next one), bad_crc and counter latched for their 100 ms, its own
// bench_status frames valid for our decoder.
#include "valvetrain_hil/runtime/bench_controller_stub.h"

#include "valvetrain_hil/runtime/output_faults.h"
#include "valvetrain_hil.h"

#include <gtest/gtest.h>

using namespace valvetrain_hil;
using namespace valvetrain_hil::runtime;

namespace {
struct Seen {
  std::vector<BenchControllerStub::Event> events;
  std::vector<BenchStatus> reports;
};

/// 1 kHz cam state and 10 Hz status over `duration` s through the injector into the stub,
/// received 100 us after they are sent; the stub polled every millisecond.
Seen run(OutputFaultInjector& inj, double duration) {
  model::OutputLayout layout;
  layout.element_names = {"In.2"};
  CanFrameEncoder enc(layout);
  model::Sample s;
  s.elements.resize(1);
  BenchControllerStub stub;
  BenchFrameDecoder decoder;
  Seen seen;
  double t = 0.0;
  const auto emit = [&](const can::CanFrame& f, const char*, bool send) {
    if (!send) return;
    can::CanFrame r = f;
    r.receive_time_s = t + 1e-4;
    stub.on_frame(r);
  };
  for (int k = 0; k <= static_cast<int>(duration * 1000 + 0.5); ++k) {
    t = k * 1e-3;
    s.time_s = t;
    inj.advance(t, 0.0, t, emit);
    inj.process(enc.cam_state(s), emit);
    if (k % 100 == 0) inj.process(enc.status(CanStatus()), emit);
    can::CanFrame out;
    if (stub.poll(t + 5e-4, out)) {
      BenchStatus b;
      EXPECT_EQ(decoder.bench_status(out, b), RxVerdict::Ok);
      seen.reports.push_back(b);
    }
    for (const auto& e : stub.take_events()) seen.events.push_back(e);
  }
  return seen;
}

config::OutputFaultSpec fault(config::OutputFaultKind k, double for_s) {
  config::OutputFaultSpec f;
  f.kind = k;
  f.duration = {for_s, false};
  return f;
}
}  // namespace

TEST(BenchControllerStub, QuietOnACleanStreamAndReportsAtTenHertz) {
  OutputFaultInjector inj(CanBusKind::Fd);
  const Seen s = run(inj, 1.0);
  EXPECT_TRUE(s.events.empty());
  EXPECT_EQ(s.reports.size(), 11u);
  EXPECT_EQ(s.reports.back().faults_seen, 0);
  EXPECT_EQ(s.reports.back().frames_checked, 1001 + 11);
}

TEST(BenchControllerStub, AlarmsOnTheHeartbeatGapAndTheCorruptedFrames) {
  OutputFaultInjector inj(CanBusKind::Fd);
  inj.schedule(fault(config::OutputFaultKind::HeartbeatStop, 0.4), {0.5, false}, "test");
  inj.schedule(fault(config::OutputFaultKind::BadCrc, 0.05), {1.2, false}, "test");
  inj.schedule(fault(config::OutputFaultKind::FreezeCounter, 0.05), {1.6, false}, "test");
  const Seen s = run(inj, 2.0);
  auto when = [&](const std::string& text) {
    std::vector<double> t;
    for (const auto& e : s.events)
      if (e.text == text) t.push_back(e.time_s);
    return t;
  };
  // The last status before the gap at 0.4 s (+0.1 ms): lost 300 ms later, back with 0.9's.
  ASSERT_EQ(when("heartbeat_lost 1").size(), 1u);
  EXPECT_NEAR(when("heartbeat_lost 1")[0], 0.4001 + 0.3, 1.1e-3);
  ASSERT_EQ(when("heartbeat_lost 0").size(), 1u);
  EXPECT_NEAR(when("heartbeat_lost 0")[0], 0.9005, 1e-9);
  // bad_crc from the first corrupted frame to 100 ms after the last; the cam state is late
  // meanwhile (no valid one for 20 ms), and the first valid frame after it skips 50 counts.
  ASSERT_EQ(when("bad_crc 1").size(), 1u);
  EXPECT_NEAR(when("bad_crc 1")[0], 1.2005, 1e-9);
  EXPECT_NEAR(when("bad_crc 0")[0], 1.249 + 1e-4 + 0.1 + 1e-3, 1.1e-3);
  ASSERT_EQ(when("cam_state_late 1").size(), 1u);
  // Counter faults: the status counter skips the four withheld frames when the heartbeat is
  // back, the cam state's skips 50 after the CRC window, and the frozen one stands.
  ASSERT_EQ(when("counter 1").size(), 3u);
  EXPECT_NEAR(when("counter 1")[0], 0.9005, 1e-9);
  EXPECT_NEAR(when("counter 1")[1], 1.2505, 1e-9);
  // The frozen counter: counter errors from its second frame, latched past its end.
  EXPECT_NEAR(when("counter 1").back(), 1.6015, 1e-9);
  EXPECT_NEAR(when("counter 0").back(), 1.65 + 1e-4 + 0.1 + 1e-3, 1.1e-3);
  EXPECT_EQ(s.reports.back().faults_seen, 1 + 50 + 1 + 50);  // status skip; 50 CRCs and the skip; 49 frozen + the jump
}
