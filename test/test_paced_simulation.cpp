// The runtime layer of the simulator node, without ROS: the sample ring, the latency
// histogram, the overload policy, the speed arbitration and live ramp, and the paced loop
// driving the real-time model (contiguous samples, pacing, no allocation on its thread).
#include "valvetrain_hil/runtime/paced_simulation.h"

#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/speed_profile.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

// Every malloc of the process passes here; while g_window is set the test's own thread only
// sleeps or reads the ring, so what is counted comes from the loop's thread.
extern "C" void* __libc_malloc(std::size_t size);
namespace {
std::atomic<bool> g_window{false};
std::atomic<long> g_allocations{0};
}  // namespace
// AddressSanitizer owns malloc: no interposer there, and the tests that count skip.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define VT_COUNTS_MALLOC 0
#else
#define VT_COUNTS_MALLOC 1
extern "C" void* malloc(std::size_t size) {
  if (g_window.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

using namespace valvetrain_hil;
using namespace valvetrain_hil::runtime;

namespace {
model::EngineParameters engine() {
  return config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
}
std::unique_ptr<Simulation> realtime_model(const std::vector<std::string>& active, double speed) {
  return make_simulation(ModelKind::Realtime, engine(), active, model::SpeedProfile::constant(speed),
                         solver::Settings());
}
/// Drains the ring, checking that indices follow each other; returns how many it read.
std::uint64_t drain(SpscRing<StampedSample>& ring, std::uint64_t& expected_index, bool& contiguous) {
  std::uint64_t n = 0;
  while (const StampedSample* s = ring.consumer_slot()) {
    if (s->index != expected_index) contiguous = false;
    expected_index = s->index + 1;
    ring.pop();
    ++n;
  }
  return n;
}
}  // namespace

TEST(SpscRing, KeepsOrderAcrossThreadsAndReportsFull) {
  SpscRing<int> ring(4, 0);
  for (int i = 0; i < 4; ++i) {
    int* slot = ring.producer_slot();
    ASSERT_NE(slot, nullptr);
    *slot = i;
    ring.push();
  }
  EXPECT_EQ(ring.producer_slot(), nullptr);  // full: the producer must not overwrite
  EXPECT_EQ(ring.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    ASSERT_NE(ring.consumer_slot(), nullptr);
    EXPECT_EQ(*ring.consumer_slot(), i);
    ring.pop();
  }
  EXPECT_EQ(ring.consumer_slot(), nullptr);

  SpscRing<long> big(64, 0);
  constexpr long kCount = 200000;
  std::thread producer([&] {
    for (long i = 0; i < kCount;) {
      if (long* s = big.producer_slot()) {
        *s = i++;
        big.push();
      }
    }
  });
  long expected = 0;
  bool ordered = true;
  while (expected < kCount) {
    if (const long* s = big.consumer_slot()) {
      ordered = ordered && *s == expected;
      ++expected;
      big.pop();
    }
  }
  producer.join();
  EXPECT_TRUE(ordered);
}

TEST(LatencyHistogram, QuantilesWithinOneBin) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.add(i * 1e-6);  // uniform 1 us .. 1 ms
  const double bin = std::pow(10.0, 1.0 / LatencyHistogram::kBinsPerDecade);  // 1.26
  EXPECT_GE(h.quantile(0.5), 500e-6);
  EXPECT_LE(h.quantile(0.5), 500e-6 * bin);
  EXPECT_GE(h.quantile(0.99), 990e-6);
  EXPECT_LE(h.quantile(0.99), 1e-3);  // capped at the exact maximum
  EXPECT_DOUBLE_EQ(h.max(), 1e-3);
  EXPECT_EQ(h.count(), 1000u);
}

TEST(OverloadMonitor, DegradesOnBacklogOrMissesAndClearsWhenCaughtUp) {
  OverloadPolicy p;
  p.max_backlog_s = 0.005;
  p.max_consecutive_misses = 3;
  OverloadMonitor m(p);
  m.tick(true, 0.001);
  m.tick(true, 0.002);
  EXPECT_FALSE(m.degraded());
  m.tick(true, 0.003);
  EXPECT_EQ(m.reason(), DegradedReason::ConsecutiveMisses);
  m.tick(false, 0.001);  // on time but still behind: stays degraded
  EXPECT_TRUE(m.degraded());
  m.tick(false, 0.0);
  EXPECT_FALSE(m.degraded());
  m.tick(false, 0.006);
  EXPECT_EQ(m.reason(), DegradedReason::Backlog);
  EXPECT_EQ(m.misses(), 3u);
  m.solver_error();
  m.tick(false, 0.0);
  EXPECT_EQ(m.reason(), DegradedReason::SolverError);  // only a reset clears it
  m.clear_solver_error();
  EXPECT_FALSE(m.degraded());
}

TEST(SpeedArbiter, TheMostRecentCommandIsInForce) {
  SpeedArbiter a(10.0);
  EXPECT_EQ(a.current().source, SpeedSource::Parameter);
  a.command(SpeedSource::Topic, 20.0);
  a.command(SpeedSource::Service, 30.0);
  EXPECT_DOUBLE_EQ(a.current().speed_rad_s, 30.0);
  EXPECT_EQ(a.current().source, SpeedSource::Service);
  a.command(SpeedSource::Topic, 25.0);
  EXPECT_EQ(a.current().source, SpeedSource::Topic);
  EXPECT_EQ(a.current().sequence, 4u);  // the start parameter was the first
}

TEST(SpeedProfile, ALiveCommandRampsWithoutAStepInSpeedOrAngle) {
  auto p = model::SpeedProfile::constant(50.0, 0.1);
  p.reserve_for_commands();
  const double t0 = 0.2, ramp = 100.0;
  p.command(t0, 80.0, ramp);  // reaches 80 at t0 + 0.3
  const double a0 = 0.1 + 50.0 * t0;
  EXPECT_NEAR(p.at(t0).angle_rad, a0, 1e-12);
  EXPECT_NEAR(p.at(t0 + 0.1).speed_rad_s, 60.0, 1e-12);
  EXPECT_NEAR(p.at(t0 + 0.1).angle_rad, a0 + 50.0 * 0.1 + 0.5 * ramp * 0.01, 1e-12);
  EXPECT_NEAR(p.at(t0 + 0.1).accel_rad_s2, ramp, 1e-9);
  EXPECT_NEAR(p.at(t0 + 1.0).speed_rad_s, 80.0, 1e-12);
  EXPECT_NEAR(p.at(t0 + 1.0).angle_rad, a0 + 0.5 * (50 + 80) * 0.3 + 80 * 0.7, 1e-9);
  // A new command mid-ramp starts from where the ramp stands.
  p.command(t0 + 0.1, 40.0, ramp);
  EXPECT_NEAR(p.at(t0 + 0.1).speed_rad_s, 60.0, 1e-12);
  EXPECT_NEAR(p.at(t0 + 0.3).speed_rad_s, 40.0, 1e-12);
  EXPECT_THROW(p.command(1.0, 10.0, 0.0), std::invalid_argument);
}

TEST(PacedSimulation, FastModeDeliversEverySampleInOrder) {
  PacedOptions o;
  o.mode = RunMode::Fast;
  o.ring_seconds = 0.005;  // a small ring: the loop must wait for the consumer, not drop
  SpeedArbiter speed(1100 * M_PI / 30);
  PacedSimulation loop(realtime_model({"In.2"}, 1100 * M_PI / 30), speed, o);
  loop.start();
  std::uint64_t expected = 0, read = 0;
  bool contiguous = true;
  while (read < 4000) {
    read += drain(loop.ring(), expected, contiguous);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  loop.stop();
  EXPECT_TRUE(contiguous);
  const auto st = loop.status();
  EXPECT_EQ(st.ring_drops, 0u);
  EXPECT_EQ(st.solver_errors, 0u);
}

TEST(PacedSimulation, SamplesAskForTheDetailsTheOptionsName) {
  // The node's choice: the shaft's nodes and the elements' details at its state rate, one
  // element's details at every sample (a sensor there); each sample says so to the model.
  PacedOptions o;
  o.mode = RunMode::Fast;
  o.ring_seconds = 0.005;
  o.shaft_nodes_every = 20;
  o.element_details_every = 10;
  o.element_details_always = {0, 1};
  SpeedArbiter speed(700 * M_PI / 30);
  PacedSimulation loop(realtime_model({"In.2", "Ex.2"}, 700 * M_PI / 30), speed, o);
  loop.start();
  std::uint64_t read = 0;
  int wrong = 0;
  double last_pushrod_ex2 = NAN;
  int ex2_changes = 0;
  while (read < 400) {
    while (const StampedSample* st = loop.ring().consumer_slot()) {
      const model::Sample& s = st->sample;
      if (s.want_shaft_nodes != (st->index % 20 == 0) || s.want_element_details != (st->index % 10 == 0) ||
          s.element_details_always != std::vector<char>{0, 1})
        ++wrong;
      // Ex.2's details are filled at every sample: its pushrod force moves from one to the next.
      if (!s.elements.empty() && s.elements[1].pushrod_force_N != last_pushrod_ex2) ++ex2_changes;
      if (!s.elements.empty()) last_pushrod_ex2 = s.elements[1].pushrod_force_N;
      loop.ring().pop();
      ++read;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  loop.stop();
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(ex2_changes, 300);  // of 400 (at rest on its base circle it may hold a sample or two)
}

TEST(PacedSimulation, RealtimeModeKeepsPaceFollowsTheSpeedAndAllocatesNothing) {
  if (!VT_COUNTS_MALLOC) GTEST_SKIP() << "the sanitizer owns malloc: nothing to count";
  PacedOptions o;
  o.mode = RunMode::Realtime;
  o.speed_ramp_rad_s2 = 200.0;
  const double w0 = 700 * M_PI / 30, w1 = w0 + 20.0;
  SpeedArbiter speed(w0);
  PacedSimulation loop(realtime_model(engine().active_elements, w0), speed, o);  // the default: 8 elements
  loop.start();
  std::uint64_t expected = 0;
  bool contiguous = true;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // warm up (first-touch of pages)
  drain(loop.ring(), expected, contiguous);
  speed.command(SpeedSource::Topic, w1);  // before the window: the arbiter's mutex may allocate
  g_allocations = 0;
  g_window = true;
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t read = 0;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(10000)) {
    read += drain(loop.ring(), expected, contiguous);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  g_window = false;
  const auto st = loop.status();
  loop.stop();
  EXPECT_TRUE(contiguous);
  EXPECT_EQ(g_allocations.load(), 0) << "allocations on the loop's thread in 10 s of realtime running";
  // Pacing: 10 s of wall time is 10 s of model time, within the backlog the policy allows.
  EXPECT_NEAR(static_cast<double>(read) / 20000.0, 10.0, 0.05);
  EXPECT_EQ(st.ring_drops, 0u);
  EXPECT_EQ(st.speed_source, SpeedSource::Topic);
  // 20 rad/s at 200 rad/s^2: reached after 0.1 s.
  EXPECT_NEAR(st.model_speed_rad_s, w1, 1e-9);
  std::printf("10 s realtime, 8 elements: %llu ticks, %llu misses, wake latency p50 %.1f us p99 %.1f us max %.1f us, "
              "compute p99 %.1f us\n", static_cast<unsigned long long>(st.ticks),
              static_cast<unsigned long long>(st.deadline_misses), 1e6 * st.wake_latency.quantile(0.5),
              1e6 * st.wake_latency.quantile(0.99), 1e6 * st.wake_latency.max(), 1e6 * st.compute.quantile(0.99));
}

TEST(PacedSimulation, ResetAndPauseKeepTheLoopRunning) {
  PacedOptions o;
  o.mode = RunMode::Fast;
  SpeedArbiter speed(700 * M_PI / 30);
  PacedSimulation loop(realtime_model({"In.2"}, 700 * M_PI / 30), speed, o);
  loop.start();
  std::uint64_t expected = 0;
  bool contiguous = true;
  while (expected < 2000) drain(loop.ring(), expected, contiguous);
  EXPECT_TRUE(loop.reset());
  loop.set_mode(RunMode::Paused);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  drain(loop.ring(), expected, contiguous);
  const std::uint64_t at_pause = expected;
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  drain(loop.ring(), expected, contiguous);
  EXPECT_EQ(expected, at_pause);  // paused: nothing integrated
  loop.set_mode(RunMode::Fast);
  while (expected < at_pause + 2000) drain(loop.ring(), expected, contiguous);
  loop.stop();
  EXPECT_TRUE(contiguous);  // model time is continuous through reset and pause
  EXPECT_EQ(loop.status().solver_errors, 0u);
}

TEST(PacedSimulation, AReloadTakesOverWhereTheRunningModelStandsAndABadOneIsRefused) {
  PacedOptions o;
  o.mode = RunMode::Fast;
  const double w = 700 * M_PI / 30;
  SpeedArbiter speed(w);
  PacedSimulation loop(realtime_model({"In.2"}, w), speed, o);
  loop.start();
  std::uint64_t expected = 0;
  bool contiguous = true;
  while (expected < 3000) drain(loop.ring(), expected, contiguous);
  // Other elements: refused, the loop runs on.
  EXPECT_NE(loop.replace(realtime_model({"In.2", "Ex.2"}, w)).find("other elements"), std::string::npos);
  // The same layout, a stiffer valve spring: taken over at the present time, angle and speed.
  auto e = engine();
  e.valve_trains[2].spring.rate_N_m *= 1.2;
  auto next = make_simulation(ModelKind::Realtime, e, {"In.2"}, model::SpeedProfile::constant(0.0), solver::Settings());
  EXPECT_EQ(loop.replace(std::move(next)), "");
  double angle_before = 0, angle_after = 0, t_before = 0, t_after = 0;
  const std::uint64_t resume = expected;
  while (expected < resume + 3000) {
    while (const StampedSample* s = loop.ring().consumer_slot()) {
      if (s->index != expected) contiguous = false;
      if (s->index == resume) {
        angle_before = s->sample.cam_angle_rad;
        t_before = s->sample.time_s;
      }
      if (s->index == resume + 2000) {
        angle_after = s->sample.cam_angle_rad;
        t_after = s->sample.time_s;
      }
      expected = s->index + 1;
      loop.ring().pop();
    }
  }
  loop.stop();
  EXPECT_TRUE(contiguous);
  // The cam turns on at the same speed through the hand-over (angles mod 2 pi).
  const double turned = std::remainder(angle_after - angle_before - w * (t_after - t_before), 2 * M_PI);
  EXPECT_NEAR(turned, 0.0, 1e-6);
  EXPECT_EQ(loop.status().solver_errors, 0u);
}

TEST(PacedSimulation, TheReferenceModelsAllocationsAreCountedAndReported) {
  if (!VT_COUNTS_MALLOC) GTEST_SKIP() << "the sanitizer owns malloc: nothing to count";
  // What SUNDIALS and KLU allocate inside the reference model's steps on the loop's thread: a
  // figure to report, not a promise (the reference model is for fast mode and studies).
  PacedOptions o;
  o.mode = RunMode::Fast;
  o.loop_rate_hz = 1000;
  const double w = 700 * M_PI / 30;
  SpeedArbiter speed(w);
  PacedSimulation loop(make_simulation(ModelKind::Reference, engine(), {"In.2"}, model::SpeedProfile::constant(w),
                                       solver::Settings()),
                       speed, o);
  loop.start();
  std::uint64_t expected = 0;
  bool contiguous = true;
  while (expected < 200) drain(loop.ring(), expected, contiguous);
  const std::uint64_t ticks0 = loop.ticks();
  g_allocations = 0;
  g_window = true;
  while (expected < 1200) drain(loop.ring(), expected, contiguous);
  g_window = false;
  const std::uint64_t ticks = loop.ticks() - ticks0;
  loop.stop();
  EXPECT_TRUE(contiguous);
  std::printf("reference model (CVODE BDF + KLU), In.2: %ld allocations in %llu ticks (%.1f per tick)\n",
              g_allocations.load(), static_cast<unsigned long long>(ticks),
              ticks ? static_cast<double>(g_allocations.load()) / static_cast<double>(ticks) : 0.0);
}
