// Scenario files: the loader reads every action and refuses bad ones naming file, line, key and
// what was expected; the paced loop applies the model's actions at the sample they fall on
// (speed and ramp from their own time, a pause holding model time, a reset, a cycle-stamped
// oil temperature, valve deactivation from the next base circle) and two runs of one scenario
// give the same samples.
#include "valvetrain_hil/config/scenario.h"

#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/runtime/paced_simulation.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

using namespace valvetrain_hil;
using config::ScenarioActionKind;

namespace {
const std::vector<std::string> kElements = {"In.1", "Ex.1", "In.2", "Ex.2", "In.3", "Ex.3", "In.4", "Ex.4"};

config::Scenario load(const std::string& text) { return config::load_scenario_text(text, "s.yaml", kElements); }

std::string first_error(const std::string& text) {
  try {
    load(text);
  } catch (const config::ConfigError& e) {
    return e.messages().at(0).format();
  }
  return "";
}

model::EngineParameters engine() {
  return config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
}

/// Runs the scenario on the real-time model in fast mode to model time `until`; every sample.
std::vector<model::Sample> play(const config::Scenario& s, double until, const std::vector<std::string>& active = {"In.2"},
                                runtime::PacedStatus* status = nullptr) {
  runtime::SpeedArbiter speed(700 * M_PI / 30);
  runtime::PacedOptions o;
  o.mode = runtime::RunMode::Fast;
  o.ring_seconds = 0.05;
  runtime::PacedSimulation loop(runtime::make_simulation(runtime::ModelKind::Realtime, engine(), active,
                                                         model::SpeedProfile::constant(700 * M_PI / 30),
                                                         solver::Settings()),
                                speed, o);
  loop.set_scenario(s);
  std::vector<model::Sample> out;
  loop.start();
  while (out.empty() || out.back().time_s < until) {
    loop.service_scenario();
    auto& ring = loop.ring();
    while (const runtime::StampedSample* slot = ring.consumer_slot()) {
      out.push_back(slot->sample);
      ring.pop();
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  loop.stop();
  if (status) *status = loop.status();
  return out;
}

const model::Sample& at(const std::vector<model::Sample>& v, double t) {
  for (const auto& s : v)
    if (s.time_s >= t - 1e-9) return s;
  return v.back();
}
}  // namespace

TEST(ScenarioFile, ReadsEveryKindOfAction) {
  const auto s = load(R"(schema_version: 1
name: all
seed: 5
elements: [In.2, Ex.2]
end_s: 3
actions:
  - {at_s: 0, speed_rpm: 600}
  - {at_s: 0.5, ramp_to_rpm: 900, ramp_rpm_per_s: 300}
  - {at_cycle: 4, oil_temperature_C: 100}
  - {at_s: 1, pause_s: 0.25}
  - {at_s: 1.5, reset: true}
  - {at_s: 2, deactivate: [Ex.2]}
  - {at_s: 2.5, activate: [Ex.2]}
  - {at_s: 0.1, fault: drop, frame: vt_status, rate: 0.5, for_cycles: 3}
  - {at_s: 0.2, fault: delay, delay_ms: 4, once: true, for_s: 1}
  - {at_s: 0.3, fault: bus_load, load: 0.25, for_s: 0.5}
  - {at_s: 0.4, fault: wrong_length, length: 5}
)");
  EXPECT_EQ(s.name, "all");
  EXPECT_EQ(s.seed, 5u);
  EXPECT_EQ(s.elements, (std::vector<std::string>{"In.2", "Ex.2"}));
  EXPECT_DOUBLE_EQ(s.end_s, 3.0);
  ASSERT_EQ(s.actions.size(), 11u);
  EXPECT_EQ(s.actions[0].kind, ScenarioActionKind::Speed);
  EXPECT_NEAR(s.actions[0].speed_rad_s, 600 * M_PI / 30, 1e-12);
  EXPECT_NEAR(s.actions[1].ramp_rad_s2, 300 * M_PI / 30, 1e-12);
  EXPECT_TRUE(s.actions[2].at.cycles);
  EXPECT_NEAR(s.actions[2].temperature_K, 373.15, 1e-12);
  EXPECT_DOUBLE_EQ(s.actions[3].pause_s, 0.25);
  EXPECT_EQ(s.actions[4].kind, ScenarioActionKind::Reset);
  EXPECT_EQ(s.actions[5].elements, (std::vector<std::string>{"Ex.2"}));
  EXPECT_EQ(s.actions[7].fault.kind, config::OutputFaultKind::Drop);
  EXPECT_TRUE(s.actions[7].fault.duration.cycles);
  EXPECT_DOUBLE_EQ(s.actions[7].fault.rate, 0.5);
  EXPECT_DOUBLE_EQ(s.actions[8].fault.delay_s, 0.004);
  EXPECT_TRUE(s.actions[8].fault.once);
  EXPECT_DOUBLE_EQ(s.actions[9].fault.load, 0.25);
  EXPECT_EQ(s.actions[10].fault.length, 5);
  EXPECT_TRUE(std::isinf(s.actions[10].fault.duration.value));  // to the end of the run
  EXPECT_EQ(s.actions[6].where, "s.yaml:13");
}

TEST(ScenarioFile, BadActionsAreNamedWithFileLineKeyAndWhatWasExpected) {
  const std::string head = "schema_version: 1\nactions:\n";
  EXPECT_EQ(first_error(head + "  - {speed_rpm: 600}\n"),
            "s.yaml:3:5: error: actions[0]: give the time of the action: at_s (model time) or at_cycle (cam revolutions), one of them");
  EXPECT_NE(first_error(head + "  - {at_s: 1, speed_rpm: 600, reset: true}\n").find("more than one action (speed_rpm, reset)"),
            std::string::npos);
  EXPECT_NE(first_error(head + "  - {at_s: 1}\n").find("no action: expected one of speed_rpm"), std::string::npos);
  EXPECT_NE(first_error(head + "  - {at_s: 1, fault: explode}\n").find("actions[0].fault"), std::string::npos);
  EXPECT_NE(first_error(head + "  - {at_s: 1, deactivate: [Ex.9]}\n").find("'Ex.9' is not an element of the engine"),
            std::string::npos);
  EXPECT_NE(first_error(head + "  - {at_s: 1, fault: drop, delay_ms: 3}\n").find("only a delay fault takes delay_ms"),
            std::string::npos);
  EXPECT_NE(first_error(head + "  - {at_s: -1, speed_rpm: 600}\n").find("actions[0].at_s"), std::string::npos);
  EXPECT_NE(first_error(head + "  - {at_s: 1, ramp_to_rpm: 900}\n").find("actions[0].ramp_rpm_per_s: missing required key"),
            std::string::npos);
  EXPECT_NE(first_error(head + "  - {at_s: 1, speed_rpm: 600, for_s: 2}\n").find("for_s"), std::string::npos);
  EXPECT_NE(first_error(head + "  - {at_s: 1, fault: bus_load, load: 1.5}\n").find("a share of the bus in (0, 1)"),
            std::string::npos);
  EXPECT_NE(first_error("schema_version: 1\nactions: []\n").find("expected a list of actions (at least one)"),
            std::string::npos);
}

TEST(ScenarioPlayer, AppliesSpeedPauseAndOilAtTheirSamplesAndReproduces) {
  const auto s = load(R"(schema_version: 1
actions:
  - {at_s: 0.0, speed_rpm: 600}
  - {at_s: 0.1, ramp_to_rpm: 660, ramp_rpm_per_s: 600}
  - {at_s: 0.3, pause_s: 0.05}
  - {at_cycle: 3, oil_temperature_C: 120}
)");
  runtime::PacedStatus st;
  const auto a = play(s, 0.45, {"In.2"}, &st);
  const double w660 = 660 * M_PI / 30;
  // The start speed (700 r/min) ramps to 600 at the loop's live ramp (50 rad/s^2) ...
  EXPECT_NEAR(at(a, 0.1).cam_speed_rad_s, 700 * M_PI / 30 - 50 * 0.1, 1e-6);
  // ... then the scenario's ramp from t = 0.1 at 600 r/min/s = 62.8 rad/s^2 toward 660.
  // 68.3 -> 69.1 rad/s at 62.8 rad/s^2: there 13 ms later.
  EXPECT_NEAR(at(a, 0.105).cam_speed_rad_s, at(a, 0.1).cam_speed_rad_s + 600 * M_PI / 30 * 0.005, 1e-6);
  EXPECT_NEAR(at(a, 0.15).cam_speed_rad_s, w660, 1e-9);
  // The pause held model time: no sample is lost, the samples go on from 0.3 (fast mode would
  // otherwise run through 0.05 s of model time in a few milliseconds).
  for (std::size_t i = 1; i < a.size(); ++i) ASSERT_NEAR(a[i].time_s - a[i - 1].time_s, 5e-5, 1e-9);
  EXPECT_NEAR(st.oil_temperature_K, 393.15, 1e-9);
  EXPECT_EQ(st.speed_source, runtime::SpeedSource::Scenario);
  // Reproducible: the same samples again.
  const auto b = play(s, 0.45);
  ASSERT_GE(std::min(a.size(), b.size()), 9000u);
  for (std::size_t i = 0; i < 9000; ++i) {
    ASSERT_EQ(a[i].time_s, b[i].time_s);
    ASSERT_EQ(a[i].elements[0].normal_force_N, b[i].elements[0].normal_force_N) << i;
  }
}

TEST(ScenarioPlayer, DeactivatedValveStaysShutFromTheNextBaseCircleAndComesBack) {
  const auto s = load(R"(schema_version: 1
actions:
  - {at_s: 0.02, deactivate: [In.2]}
  - {at_s: 0.4, activate: [In.2]}
)");
  const auto a = play(s, 0.6);
  double lift_off = 0.0, lift_on = 0.0, cam_lift_off = 0.0;
  for (const auto& x : a) {
    const auto& e = x.elements[0];
    // 700 r/min: a cam revolution takes 86 ms; from 0.12 s the deactivation holds whatever the lobe.
    if (x.time_s > 0.12 && x.time_s < 0.4) {
      lift_off = std::max(lift_off, e.valve_disp_m);
      cam_lift_off = std::max(cam_lift_off, e.lift_kin_m);
    }
    if (x.time_s > 0.5) lift_on = std::max(lift_on, e.valve_disp_m);
  }
  EXPECT_GT(cam_lift_off, 3e-3);  // the lobe went on lifting
  EXPECT_LT(lift_off, 2e-5);      // the valve did not (it stays on its seat)
  EXPECT_GT(lift_on, 3e-3);       // and opens again once activated
}

TEST(ScenarioPlayer, AResetRestartsTheModelAtItsSample) {
  const auto s = load(R"(schema_version: 1
actions:
  - {at_s: 0.1, reset: true}
)");
  runtime::PacedStatus st;
  const auto a = play(s, 0.2, {"In.2"}, &st);
  for (std::size_t i = 1; i < a.size(); ++i) ASSERT_NEAR(a[i].time_s - a[i - 1].time_s, 5e-5, 1e-9);
  EXPECT_NEAR(at(a, 0.15).cam_speed_rad_s, 700 * M_PI / 30, 1e-9);
  EXPECT_EQ(st.solver_errors, 0u);
}

TEST(ScenarioPlayer, RefusesElementsTheRunDoesNotDrive) {
  const auto s = load(R"(schema_version: 1
actions:
  - {at_s: 0.1, deactivate: [Ex.4]}
)");
  runtime::SpeedArbiter speed(70);
  runtime::PacedSimulation loop(runtime::make_simulation(runtime::ModelKind::Realtime, engine(), {"In.2"},
                                                         model::SpeedProfile::constant(70), solver::Settings()),
                                speed, runtime::PacedOptions());
  try {
    loop.set_scenario(s);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "s.yaml:3: Ex.4 is not driven in this run (In.2)");
  }
}

TEST(ScenarioPlayer, APauseHoldsTheModelForItsWallClockTimeInRealtimeMode) {
  const auto s = load(R"(schema_version: 1
actions:
  - {at_s: 0.1, pause_s: 0.4}
)");
  runtime::SpeedArbiter speed(700 * M_PI / 30);
  runtime::PacedOptions o;  // realtime
  o.overload.max_backlog_s = 1e3;  // this busy test machine may fall behind: not the point here
  o.overload.max_consecutive_misses = 1000000;
  runtime::PacedSimulation loop(runtime::make_simulation(runtime::ModelKind::Realtime, engine(), {"In.2"},
                                                         model::SpeedProfile::constant(700 * M_PI / 30),
                                                         solver::Settings()),
                                speed, o);
  loop.set_scenario(s);
  loop.start();
  bool saw_paused = false;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(1000)) {
    auto& ring = loop.ring();
    while (ring.consumer_slot()) ring.pop();
    const auto st = loop.status();
    if (st.mode == runtime::RunMode::Paused) {
      saw_paused = true;
      EXPECT_NEAR(st.model_time_s, 0.1, 1e-9);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double model_t = loop.status().model_time_s;
  loop.stop();
  EXPECT_TRUE(saw_paused);
  // 1 s of wall clock, 0.4 s of it paused: 0.6 s of model time at most (0.60 measured; less on
  // a machine too busy for the pace, which this test does not judge).
  EXPECT_LT(model_t, 0.6 + 0.03);
  EXPECT_GT(model_t, 0.3);
  EXPECT_NEAR(loop.scenario_applied_at(0), 0.1, 1e-9);
}
