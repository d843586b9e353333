// The simulator on an in-memory CAN bus: frames at the DBC's cycle times from the paced loop's
// samples, the bench speed taking over (and the ROS commands refused) while fresh, the watchdog
// falling back and flagging degraded on the bus with the safe torque's valid flag cleared, and
// back-pressure counted without harm.
#include "valvetrain_hil/runtime/can_bridge.h"

#include "valvetrain_hil/can/in_memory_bus.h"
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/runtime/clocks.h"
#include "valvetrain_hil.h"  // the generated codec

#include "bench_frames.h"

#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <thread>

using namespace valvetrain_hil;
using namespace valvetrain_hil::runtime;

namespace {
model::EngineParameters engine() {
  return config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
}
struct Rig {
  SpeedArbiter speed{700 * M_PI / 30};
  can::InMemoryBus bus;
  std::unique_ptr<PacedSimulation> loop;
  std::unique_ptr<CanBridge> bridge;
  Rig() {
    PacedOptions o;
    o.mode = RunMode::Fast;
    o.ring_seconds = 0.01;
    loop = std::make_unique<PacedSimulation>(
        make_simulation(ModelKind::Realtime, engine(), {"In.2"}, model::SpeedProfile::constant(700 * M_PI / 30),
                        solver::Settings()),
        speed, o);
    bridge = std::make_unique<CanBridge>(*loop, speed, bus.a(), CanBridgeOptions());
  }
  /// Polls until the loop's model time passes t.
  void run_to(double t, double now) {
    while (loop->status().model_time_s < t) {
      bridge->poll(now);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    bridge->poll(now);
  }
};
}  // namespace

TEST(CanBridge, SendsEveryFrameAtItsCycleTime) {
  Rig rig;
  rig.loop->start();
  rig.run_to(0.2, 0.0);
  rig.loop->stop();
  rig.bridge->poll(0.0);
  std::map<std::uint32_t, int> n;
  can::CanFrame f;
  double last_time = -1;
  bool in_order = true;
  while (rig.bus.b().receive(f)) {
    ++n[f.id];
    if (f.id == VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID) {
      valvetrain_hil_vt_cam_state_t m{};
      valvetrain_hil_vt_cam_state_unpack(&m, f.data.data(), f.length);
      const double t = valvetrain_hil_vt_cam_state_model_time_decode(m.model_time);
      if (last_time >= 0 && std::abs(t - last_time - 0.001) > 1e-6) in_order = false;
      last_time = t;
    }
  }
  const double t_end = rig.loop->status().model_time_s;
  EXPECT_TRUE(in_order);  // one cam-state frame per millisecond of model time, none lost
  EXPECT_NEAR(n[VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID], t_end * 1000, 2);
  EXPECT_NEAR(n[VALVETRAIN_HIL_VT_CONTACT_IN_2_FRAME_ID], t_end * 200, 2);
  EXPECT_NEAR(n[VALVETRAIN_HIL_VT_ACCEL_IN_2_FRAME_ID], t_end * 10000.0 / kFdAccelBatch, 3);
  EXPECT_NEAR(n[VALVETRAIN_HIL_VT_STATUS_FRAME_ID], t_end * 10, 1.5);
  EXPECT_EQ(n[VALVETRAIN_HIL_VT_CONTACT_EX_2_FRAME_ID], 0);  // not active
  EXPECT_EQ(rig.bridge->counts().backpressure, 0u);
}

TEST(CanBridge, TheBenchSpeedTakesOverAndItsLossFallsBackDegradedWithTheSafeTorque) {
  Rig rig;
  rig.loop->start();
  const double cam_target = 80.0, rpm = cam_target * 30 / M_PI * 2;  // the motor drives the crank
  double now = 100.0;
  std::uint8_t counter = 0;
  for (int k = 0; k < 20; ++k) {
    rig.bus.b().send(bench_speed_frame(counter++, rpm, now));
    rig.bridge->poll(now);
    now += 0.001;
  }
  EXPECT_FALSE(rig.speed.command(SpeedSource::Topic, 10.0));  // the bench speed is in force
  EXPECT_EQ(rig.speed.current().source, SpeedSource::Can);
  EXPECT_NEAR(rig.speed.current().speed_rad_s, cam_target, 0.01);
  rig.bus.fail_sends(5, can::SendResult::Backpressure);  // the bus is full for a moment
  rig.run_to(rig.loop->status().model_time_s + 0.05, now);
  EXPECT_EQ(rig.bridge->counts().backpressure, 5u);
  // The bench goes quiet: 60 ms later the watchdog falls back (ramp to zero) and flags it.
  now += 0.06;
  rig.bridge->poll(now);
  EXPECT_TRUE(rig.bridge->degraded());
  EXPECT_NEAR(rig.speed.current().speed_rad_s, 0.0, 1e-12);
  EXPECT_TRUE(rig.speed.command(SpeedSource::Topic, 10.0));  // priority released
  can::CanFrame f;
  while (rig.bus.b().receive(f)) {
  }
  rig.run_to(rig.loop->status().model_time_s + 0.3, now);
  rig.loop->stop();
  bool saw_status = false, saw_cam = false;
  while (rig.bus.b().receive(f)) {
    if (f.id == VALVETRAIN_HIL_VT_STATUS_FRAME_ID) {
      valvetrain_hil_vt_status_t m{};
      valvetrain_hil_vt_status_unpack(&m, f.data.data(), f.length);
      EXPECT_EQ(m.degraded, 1);
      EXPECT_EQ(m.degraded_reason, 4);  // bench_speed_lost
      saw_status = true;
    }
    if (f.id == VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID) {
      valvetrain_hil_vt_cam_state_t m{};
      valvetrain_hil_vt_cam_state_unpack(&m, f.data.data(), f.length);
      EXPECT_EQ(m.drive_torque_valid, 0);
      saw_cam = true;
    }
  }
  EXPECT_TRUE(saw_status);
  EXPECT_TRUE(saw_cam);
  EXPECT_EQ(rig.bridge->bench_speed().counts().timeouts, 1u);
}

TEST(CanBridge, UnderBackPressureTheSafetyFramesGoFirstAndTheOldestAccelerometerFramesAreDropped) {
  Rig rig;
  rig.loop->start();
  rig.run_to(0.02, 0.0);
  can::CanFrame f;
  while (rig.bus.b().receive(f)) {
  }
  // The bus refuses the next 100 sends (about 60 ms of frames): the pending queue (64) fills,
  // the oldest accelerometer frames make room for newer safety and contact frames.
  rig.bus.fail_sends(100, can::SendResult::Backpressure);
  rig.run_to(rig.loop->status().model_time_s + 0.05, 0.0);
  const auto dropped = rig.bridge->counts().dropped;
  EXPECT_GT(dropped, 0u);
  rig.run_to(rig.loop->status().model_time_s + 0.05, 0.0);
  rig.loop->stop();
  // After it clears, every cam-state frame that was kept arrives in order of model time.
  double last = -1;
  int cam = 0;
  bool in_order = true;
  while (rig.bus.b().receive(f))
    if (f.id == VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID) {
      valvetrain_hil_vt_cam_state_t m{};
      valvetrain_hil_vt_cam_state_unpack(&m, f.data.data(), f.length);
      const double t = valvetrain_hil_vt_cam_state_model_time_decode(m.model_time);
      in_order = in_order && t > last;
      last = t;
      ++cam;
    }
  EXPECT_TRUE(in_order);
  EXPECT_GE(cam, 95);  // ~0.1 s of cam-state frames at 1 kHz: none of them dropped
  EXPECT_EQ(rig.bridge->counts().backpressure, 100u);
}

TEST(CanBridge, ErrorFramesTellTheBusStateAndBusOffDegradesTheStatusFrame) {
  Rig rig;
  rig.loop->start();
  rig.run_to(0.05, 0.0);
  can::CanFrame e;
  e.id = can::error_class::kController;
  e.data[1] = can::controller_status::kTxPassive;
  rig.bus.inject_error_frame(0, e);
  rig.run_to(0.1, 0.0);
  EXPECT_EQ(rig.bridge->bus_state(), can::BusState::Passive);
  EXPECT_EQ(rig.bridge->counts().error_passive, 1u);
  EXPECT_FALSE(rig.bridge->degraded());  // error-passive still talks
  e = can::CanFrame();
  e.id = can::error_class::kBusOff;
  rig.bus.inject_error_frame(0, e);
  rig.bus.fail_sends(1000000, can::SendResult::Down);  // a bus-off controller sends nothing
  rig.run_to(0.15, 0.0);
  EXPECT_EQ(rig.bridge->bus_state(), can::BusState::BusOff);
  EXPECT_EQ(rig.bridge->counts().bus_off, 1u);
  EXPECT_TRUE(rig.bridge->degraded());
  EXPECT_TRUE(rig.bridge->snapshot().degraded);
  // The controller restarts: frames go out again, the last status frame says can_bus until then.
  rig.bus.fail_sends(0, can::SendResult::Down);
  e = can::CanFrame();
  e.id = can::error_class::kRestarted;
  rig.bus.inject_error_frame(0, e);
  can::CanFrame f;
  while (rig.bus.b().receive(f)) {
  }
  rig.run_to(0.45, 0.0);
  rig.loop->stop();
  EXPECT_EQ(rig.bridge->bus_state(), can::BusState::Active);
  EXPECT_FALSE(rig.bridge->degraded());
  bool saw_status = false;
  while (rig.bus.b().receive(f))
    if (f.id == VALVETRAIN_HIL_VT_STATUS_FRAME_ID) {
      valvetrain_hil_vt_status_t m{};
      valvetrain_hil_vt_status_unpack(&m, f.data.data(), f.length);
      EXPECT_NE(m.degraded_reason, 5);  // no longer can_bus
      saw_status = true;
    }
  EXPECT_TRUE(saw_status);
}

TEST(CanBridge, AFloodOfBadFramesIsTakenInBitesCountedAndNeverMovesTheSpeed) {
  Rig rig;
  rig.loop->start();
  const double before = rig.speed.current().speed_rad_s;
  // 20 000 frames at once: the speed frame's ID with a bad CRC, with the wrong length, and other IDs.
  constexpr int kFlood = 20000;
  for (int k = 0; k < kFlood; ++k) {
    can::CanFrame f = bench_speed_frame(static_cast<std::uint8_t>(k), 3000.0, 100.0);
    if (k % 3 == 0) f.data[0] ^= 0xA5;                 // bad CRC
    if (k % 3 == 1) f.length = 5;                      // wrong length
    if (k % 3 == 2) f.id = 0x300 + static_cast<std::uint32_t>(k % 64);  // not ours
    rig.bus.b().send(f);
  }
  rig.bridge->receive(100.0);
  EXPECT_EQ(rig.bridge->counts().received, CanBridge::kMaxFramesPerReceive);  // one bite
  int calls = 1;
  while (rig.bridge->counts().received < static_cast<std::uint64_t>(kFlood)) {
    rig.bridge->poll(100.0);  // the samples' frames go out between bites
    ++calls;
  }
  EXPECT_GE(calls, kFlood / static_cast<int>(CanBridge::kMaxFramesPerReceive));
  const auto& bench = rig.bridge->bench_speed().counts();
  EXPECT_EQ(bench.accepted, 0u);
  EXPECT_EQ(bench.bad_crc, static_cast<std::uint64_t>((kFlood + 2) / 3));
  EXPECT_EQ(bench.wrong_length, static_cast<std::uint64_t>((kFlood + 1) / 3));
  EXPECT_EQ(rig.speed.current().speed_rad_s, before);
  EXPECT_NE(rig.speed.current().source, SpeedSource::Can);
  rig.loop->stop();
}

TEST(CanBridge, ThePhaseLockHoldsTheModelOnTheBenchAngleAndFallsBackWhenItStops) {
  // Realtime: the bench angle is stamped by the wall clock, as SocketCAN stamps it. The bench
  // turns at 650 r/min, 90 degrees ahead of the model's start; its angle frames come every
  // millisecond from this thread, then stop.
  SpeedArbiter speed(700 * M_PI / 30);
  can::InMemoryBus bus;
  PacedOptions o;
  o.mode = RunMode::Realtime;
  PacedSimulation loop(make_simulation(ModelKind::Realtime, engine(), {"In.2"},
                                       model::SpeedProfile::constant(700 * M_PI / 30), solver::Settings()),
                       speed, o);
  CanBridgeOptions bo;
  bo.phase_lock = true;
  CanBridge bridge(loop, speed, bus.a(), bo);
  const double w = 650 * M_PI / 30;
  loop.start();
  const double t0 = realtime_s();
  std::uint8_t counter = 0;
  std::uint64_t sent = 0;
  double worst_late = 0.0;
  while (realtime_s() - t0 < 2.5) {
    const double now = realtime_s();
    const double deg = std::fmod((90.0 * M_PI / 180 + w * (now - t0)) * 180 / M_PI, 360.0);
    bus.b().send(bench_angle_frame(counter++, deg, now));
    ++sent;
    bridge.poll(realtime_s());
    if (now - t0 > 2.0) worst_late = std::max(worst_late, std::abs(bridge.snapshot().phase.phase_error_rad));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const auto locked = bridge.snapshot();
  // The model's speed command is the lock's: near the bench's 68.07 rad/s.
  EXPECT_NEAR(loop.status().commanded_speed_rad_s, w, 0.5);
  EXPECT_EQ(locked.phase_counts.reindexes, 0u);
  EXPECT_GT(sent, 500u);  // a frame a millisecond or so (fewer on a slow, busy machine)
  EXPECT_EQ(locked.counts.angles, sent);  // every one taken
  // Locked within a degree over the last half second (the stamps of this busy test thread jitter
  // by up to a millisecond: 4 degrees of angle at this speed, filtered by the tracker).
  EXPECT_LT(worst_late, 1.0 * M_PI / 180);
  // The frames stop: lost after 50 ms, the model held at the tracked speed.
  const double stop = realtime_s();
  while (realtime_s() - stop < 0.3) {
    bridge.poll(realtime_s());
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const auto lost = bridge.snapshot();
  EXPECT_EQ(lost.phase_state, PhaseLock::State::Lost);
  EXPECT_EQ(lost.phase_counts.losses, 1u);
  EXPECT_NEAR(loop.status().commanded_speed_rad_s, w, 0.5);
  loop.stop();
  bridge.poll(realtime_s());
  // vt_phase_lock went out at the status rate and says the same.
  int n = 0;
  can::CanFrame f;
  valvetrain_hil_vt_phase_lock_t last{};
  while (bus.b().receive(f))
    if (f.id == VALVETRAIN_HIL_VT_PHASE_LOCK_FRAME_ID) {
      valvetrain_hil_vt_phase_lock_unpack(&last, f.data.data(), f.length);
      ++n;
    }
  EXPECT_NEAR(n, 10 * loop.status().model_time_s, 3);
  EXPECT_EQ(last.state, static_cast<int>(PhaseLock::State::Lost));
}
