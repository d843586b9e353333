// Solver trouble and overload in the paced loop with its CAN side (issue 9), through a
// fault-injecting decorator around the real-time model: a NaN put into the right-hand side (the
// oil temperature every contact's viscosity follows), a speed no valve train survives (its
// contact forces leave the range), and a per-sample delay (the compute of a tick past its
// deadline). Each must be reported with time and element, flagged degraded on the status and on
// the CAN status frame, leave the loop and the bus alive, keep model time continuous, and clear
// by the documented way (reset; the load going).
#include "valvetrain_hil/runtime/can_bridge.h"
#include "valvetrain_hil/runtime/clocks.h"

#include "valvetrain_hil/can/in_memory_bus.h"
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil.h"  // the generated codec

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

using namespace valvetrain_hil;
using namespace valvetrain_hil::runtime;

namespace {
model::EngineParameters engine() {
  return config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
}

/// The real-time model with faults switched on from the test's thread.
class FaultySimulation : public Simulation {
 public:
  explicit FaultySimulation(std::unique_ptr<Simulation> inner) : inner_(std::move(inner)) {}
  std::atomic<double> nan_from_s{INFINITY};   ///< model time from which the oil temperature is NaN
  std::atomic<double> delay_per_sample_s{0.0};
  const model::OutputLayout& layout() const override { return inner_->layout(); }
  void sample_at(double t, model::Sample& out) override {
    if (t >= nan_from_s.load() && !poisoned_) {
      inner_->set_oil_temperature(NAN);
      poisoned_ = true;
    }
    if (const double d = delay_per_sample_s.load(); d > 0.0) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(d);
      while (std::chrono::steady_clock::now() < until) {
      }
    }
    inner_->sample_at(t, out);
  }
  solver::Statistics statistics() const override { return inner_->statistics(); }
  bool command_speed(double t, double target, double ramp) override { return inner_->command_speed(t, target, ramp); }
  bool reset() override {
    clear();
    return inner_->reset();
  }
  bool restart(double t, const model::DriveState& d) override {
    clear();
    return inner_->restart(t, d);
  }
  bool set_oil_temperature(double k) override { return inner_->set_oil_temperature(k); }
  void clear() {  // a reset: the injected fault is gone, the oil at its configured temperature
    if (!poisoned_) return;
    inner_->set_oil_temperature(engine_oil_K_);
    poisoned_ = false;
    nan_from_s = INFINITY;
  }

 private:
  std::unique_ptr<Simulation> inner_;
  bool poisoned_ = false;
  double engine_oil_K_ = engine().lubricant.temperature_K;
};

struct Rig {
  SpeedArbiter speed{700 * M_PI / 30};
  can::InMemoryBus bus;
  FaultySimulation* faults = nullptr;
  std::unique_ptr<PacedSimulation> loop;
  std::unique_ptr<CanBridge> bridge;
  explicit Rig(RunMode mode, double cam_rpm = 700, const model::EngineParameters& e = engine()) {
    PacedOptions o;
    o.mode = mode;
    o.ring_seconds = 0.5;
    auto sim = std::make_unique<FaultySimulation>(make_simulation(
        ModelKind::Realtime, e, {"In.2"}, model::SpeedProfile::constant(cam_rpm * M_PI / 30), solver::Settings()));
    faults = sim.get();
    speed.command(SpeedSource::Parameter, cam_rpm * M_PI / 30);
    loop = std::make_unique<PacedSimulation>(std::move(sim), speed, o);
    bridge = std::make_unique<CanBridge>(*loop, speed, bus.a(), CanBridgeOptions());
  }
  /// Runs the bridge for `seconds` of wall time; the last status frame's degraded flag and
  /// reason, and whether the sample indices stayed contiguous.
  struct Seen {
    int status_frames = 0, degraded = -1, reason = -1, state = -1;
  };
  Seen pump(double seconds) {
    Seen seen;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      bridge->poll(realtime_s());
      can::CanFrame f;
      while (bus.b().receive(f)) {
        if (f.id == VALVETRAIN_HIL_VT_STATUS_FRAME_ID) {
          valvetrain_hil_vt_status_t m{};
          valvetrain_hil_vt_status_unpack(&m, f.data.data(), f.length);
          ++seen.status_frames;
          seen.degraded = m.degraded;
          seen.reason = m.degraded_reason;
        }
        if (f.id == VALVETRAIN_HIL_VT_CAM_STATE_FRAME_ID) {
          valvetrain_hil_vt_cam_state_t m{};
          valvetrain_hil_vt_cam_state_unpack(&m, f.data.data(), f.length);
          const double t = valvetrain_hil_vt_cam_state_model_time_decode(m.model_time);
          if (last_cam_time >= 0 && std::abs(t - last_cam_time - 0.001) > 1e-6) continuous = false;
          last_cam_time = t;
        }
      }
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
    return seen;
  }
  double last_cam_time = -1;
  bool continuous = true;
};
}  // namespace

TEST(FaultHandling, ANanInTheRightHandSideIsReportedWithTimeAndElementAndClearsByReset) {
  Rig rig(RunMode::Fast);
  rig.faults->nan_from_s = 0.05;
  rig.loop->start();
  Rig::Seen seen = rig.pump(1.5);
  PacedStatus st = rig.loop->status();
  ASSERT_TRUE(st.degraded);
  EXPECT_EQ(st.degraded_reason, DegradedReason::SolverError);
  EXPECT_EQ(st.solver_errors, 1u);
  const std::string error = st.last_error;
  EXPECT_NE(error.find("non-finite"), std::string::npos) << error;
  EXPECT_NE(error.find("In.2"), std::string::npos) << error;
  // The NaN viscosity enters where the cam contact carries load: at 0.05 s, or a little later
  // if the tappet is off its cam just then (1.15 ms later at the default step, measured).
  const auto at = error.find("t = ");
  ASSERT_NE(at, std::string::npos) << error;
  const double failed_at = std::stod(error.substr(at + 4));
  EXPECT_GE(failed_at, 0.05) << error;
  EXPECT_LT(failed_at, 0.06) << error;
  EXPECT_NEAR(st.model_time_s, failed_at, 1e-3);  // held where it failed, not skipped
  // The loop and the bus are alive: ticks go on, the status frame says degraded (solver error).
  const auto ticks = st.ticks;
  seen = rig.pump(0.3);
  EXPECT_GT(rig.loop->status().ticks, ticks);
  EXPECT_GT(seen.status_frames, 0);
  EXPECT_EQ(seen.degraded, 1);
  EXPECT_EQ(seen.reason, static_cast<int>(DegradedReason::SolverError));
  // Reset recovers: no longer degraded, model time goes on from where it stood.
  ASSERT_TRUE(rig.loop->reset());
  seen = rig.pump(0.5);
  st = rig.loop->status();
  rig.loop->stop();
  EXPECT_FALSE(st.degraded) << st.last_error;
  EXPECT_GT(st.model_time_s, 0.1);
  EXPECT_EQ(seen.degraded, 0);
  EXPECT_TRUE(rig.continuous);  // one cam-state frame per millisecond of model time throughout
}

TEST(FaultHandling, ASpeedNoValveTrainSurvivesIsAFailureNamingTheContactAndASaferSpeedResetRecovers) {
  Rig rig(RunMode::Fast, 10000);  // 9 times the rated speed: the contact forces run away
  rig.loop->start();
  rig.pump(1.5);
  PacedStatus st = rig.loop->status();
  ASSERT_TRUE(st.degraded);
  EXPECT_EQ(st.degraded_reason, DegradedReason::SolverError);
  const std::string error = st.last_error;
  EXPECT_NE(error.find("left the range of a valve train: In.2"), std::string::npos) << error;
  EXPECT_NE(error.find(" at t = "), std::string::npos) << error;
  rig.speed.command(SpeedSource::Service, 700 * M_PI / 30);
  rig.pump(0.05);
  ASSERT_TRUE(rig.loop->reset());
  rig.pump(0.5);
  st = rig.loop->status();
  rig.loop->stop();
  EXPECT_FALSE(st.degraded) << st.last_error;
}

TEST(FaultHandling, AContactThatInterpenetratesIsAFailureNamingItsElement) {
  model::EngineParameters soft = engine();
  for (auto& vt : soft.valve_trains) vt.contacts.cam_tappet_stiffness_N_m = 1e5;  // 3000 times too soft
  Rig rig(RunMode::Fast, 700, soft);
  rig.loop->start();
  rig.pump(1.0);
  const PacedStatus st = rig.loop->status();
  rig.loop->stop();
  ASSERT_TRUE(st.degraded);
  EXPECT_EQ(st.degraded_reason, DegradedReason::SolverError);
  const std::string error = st.last_error;
  EXPECT_NE(error.find("the cam-tappet contact of In.2 interpenetrates by"), std::string::npos) << error;
  EXPECT_NE(error.find(" at t = "), std::string::npos) << error;
}

TEST(FaultHandling, AnOverloadIsCountedReportedKeepsModelTimeContinuousAndClearsWhenTheLoadGoes) {
  Rig rig(RunMode::Realtime);
  rig.loop->start();
  rig.pump(0.3);
  const PacedStatus before = rig.loop->status();
  // 20 samples per 1 ms tick at 100 us each: every tick takes twice its period.
  rig.faults->delay_per_sample_s = 100e-6;
  Rig::Seen seen = rig.pump(0.4);
  const PacedStatus loaded = rig.loop->status();
  EXPECT_GT(loaded.deadline_misses, before.deadline_misses + 50);
  EXPECT_TRUE(loaded.degraded);
  EXPECT_TRUE(loaded.degraded_reason == DegradedReason::Backlog ||
              loaded.degraded_reason == DegradedReason::ConsecutiveMisses);
  EXPECT_EQ(seen.degraded, 1);
  EXPECT_LT(loaded.real_time_factor, 0.9);
  rig.faults->delay_per_sample_s = 0.0;
  // The load gone, the loop catches up its backlog (max_catch_up ticks' worth per tick) and clears.
  seen = rig.pump(1.5);
  const PacedStatus after = rig.loop->status();
  rig.loop->stop();
  EXPECT_FALSE(after.degraded) << to_string(after.degraded_reason);
  EXPECT_EQ(seen.degraded, 0);
  EXPECT_EQ(after.ring_drops, 0u);
  EXPECT_TRUE(rig.continuous);  // no model time skipped, however late the ticks were
}
