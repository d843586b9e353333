// The phase lock in closed loop with a model input that takes its speed commands through the
// loop's ramp (model::SpeedProfile::command, as the paced loop applies them): a bench angle
// that drifts is followed into the lock band, an encoder re-index is counted and closed at the
// bounded correction, a bench whose angle frames stop is lost after the timeout and held at its
// tracked speed (then locked again), a bench that stops turning is followed to rest; the model
// speed never steps (no change between two 1 ms commands beyond the ramp).
#include "valvetrain_hil/runtime/phase_lock.h"

#include "valvetrain_hil/model/speed_profile.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <string>
#include <random>

using namespace valvetrain_hil;
using runtime::PhaseLock;
using runtime::wrap_pi;

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kRamp = 50.0;  // rad/s^2: PacedOptions::speed_ramp_rad_s2's default

struct Trace {
  std::vector<double> t, error, correction, model_speed;
  std::vector<PhaseLock::State> state;
  double max_speed_jump = 0.0;
};

/// bench(t) gives the bench angle [rad] at t; `frames(t)` false while its frames do not come.
/// Frames every 1 ms received 200 +- 100 us after their measurement (the lock told the 200 us);
/// commands every 1 ms.
Trace run(const std::function<double(double)>& bench, double duration, double model_speed0, double model_angle0,
          const std::function<bool(double)>& frames = [](double) { return true; }, PhaseLock* lock_out = nullptr) {
  runtime::PhaseLockOptions o;
  o.angle_latency_s = 2e-4;
  PhaseLock lock(o);
  auto model = model::SpeedProfile::constant(model_speed0, model_angle0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-1e-4, 1e-4);
  Trace tr;
  double last_speed = model_speed0;
  for (int k = 0; k <= static_cast<int>(duration * 1000); ++k) {
    const double t = k * 1e-3;
    if (frames(t)) lock.on_angle(t + 2e-4 + jitter(rng), std::fmod(bench(t), 2 * M_PI));
    const model::DriveState d = model.at(t);
    const PhaseLock::Output out = lock.update(t, std::fmod(d.angle_rad, 2 * M_PI), t);
    if (out.commanding) model.command(t, out.speed_rad_s, kRamp);
    tr.max_speed_jump = std::max(tr.max_speed_jump, std::abs(d.speed_rad_s - last_speed));
    last_speed = d.speed_rad_s;
    tr.t.push_back(t);
    tr.error.push_back(out.phase_error_rad);
    tr.correction.push_back(out.correction_rad_s);
    tr.model_speed.push_back(d.speed_rad_s);
    tr.state.push_back(lock.state());
  }
  if (lock_out) *lock_out = lock;
  return tr;
}

double rms_error_after(const Trace& tr, double t0) {
  double s = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i)
    if (tr.t[i] >= t0) {
      s += tr.error[i] * tr.error[i];
      ++n;
    }
  return std::sqrt(s / n);
}

double max_abs_error_after(const Trace& tr, double t0, double t1 = 1e9);

/// The figures the README quotes, printed and in the JUnit XML.
void report(const char* what, double rms_rad, double max_rad) {
  std::printf("%s: phase error %.3f deg RMS, %.3f deg peak\n", what, rms_rad / kDeg, max_rad / kDeg);
  ::testing::Test::RecordProperty(std::string(what) + "_rms_deg", std::to_string(rms_rad / kDeg));
  ::testing::Test::RecordProperty(std::string(what) + "_peak_deg", std::to_string(max_rad / kDeg));
}

double max_abs_error_after(const Trace& tr, double t0, double t1) {
  double m = 0.0;
  for (std::size_t i = 0; i < tr.t.size(); ++i)
    if (tr.t[i] >= t0 && tr.t[i] < t1) m = std::max(m, std::abs(tr.error[i]));
  return m;
}
}  // namespace

TEST(PhaseLock, FollowsADriftingBenchIntoTheLockBandWithoutASpeedStep) {
  // The bench at 700 r/min cam with a slow +-1 % speed wander; the model starts 5 % slow and
  // 40 degrees behind.
  const double w = 700 * M_PI / 30;
  auto bench = [&](double t) { return 1.0 + w * t + 0.01 * w / (2 * M_PI * 0.5) * (1 - std::cos(2 * M_PI * 0.5 * t)); };
  PhaseLock lock;
  const Trace tr = run(bench, 6.0, 0.95 * w, 1.0 - 40 * kDeg, [](double) { return true; }, &lock);
  EXPECT_EQ(lock.state(), PhaseLock::State::Locked);
  // The wander followed within the lock band (0.5 deg) at every frame, 0.2 deg RMS, through
  // the stamps' +-100 us jitter (+-0.4 deg of angle at this speed).
  report("wander", rms_error_after(tr, 2.0), max_abs_error_after(tr, 2.0));
  EXPECT_LT(max_abs_error_after(tr, 2.0), lock.options().lock_band_rad);
  EXPECT_LT(rms_error_after(tr, 2.0), 0.2 * kDeg);
  EXPECT_NEAR(tr.error[1], 40 * kDeg, 2 * kDeg);
  for (double c : tr.correction) EXPECT_LE(std::abs(c), lock.options().max_correction_rad_s + 1e-12);
  EXPECT_LE(tr.max_speed_jump, kRamp * 1e-3 + 1e-9);  // the model speed ramps, never steps
  EXPECT_EQ(lock.counts().reindexes, 0u);
}

TEST(PhaseLock, AnEncoderReIndexIsCountedAndClosedAtTheBoundedCorrection) {
  const double w = 80.0;
  auto bench = [&](double t) { return w * t + (t >= 3.0 ? 25 * kDeg : 0.0); };
  PhaseLock lock;
  const Trace tr = run(bench, 6.0, w, 0.0, [](double) { return true; }, &lock);
  EXPECT_EQ(lock.counts().reindexes, 1u);
  EXPECT_LT(max_abs_error_after(tr, 1.0, 3.0), lock.options().lock_band_rad);
  EXPECT_NEAR(max_abs_error_after(tr, 3.0, 3.1), 25 * kDeg, 1 * kDeg);  // reported as it is
  // Closed no faster than the bound allows: 25 deg at 2 rad/s takes 0.22 s at least.
  EXPECT_GT(max_abs_error_after(tr, 3.2, 3.21), 2 * kDeg);
  EXPECT_LT(max_abs_error_after(tr, 4.5), lock.options().lock_band_rad);
  EXPECT_LE(tr.max_speed_jump, kRamp * 1e-3 + 1e-9);
}

TEST(PhaseLock, LostWhenTheAngleFramesStopHeldAtTheTrackedSpeedThenLockedAgain) {
  const double w = 60.0;
  auto bench = [&](double t) { return w * t; };
  auto frames = [](double t) { return t < 2.0 || t >= 3.0; };
  PhaseLock lock;
  const Trace tr = run(bench, 5.5, w, 0.0, frames, &lock);
  const auto at = [&](double t) { return static_cast<std::size_t>(std::lround(t * 1000)); };
  EXPECT_EQ(tr.state[at(2.04)], PhaseLock::State::Locked);  // within the 50 ms timeout
  EXPECT_EQ(tr.state[at(2.06)], PhaseLock::State::Lost);
  EXPECT_EQ(tr.state[at(2.9)], PhaseLock::State::Lost);
  // Speed following: held at the tracked speed (within its +-0.3 % jitter noise) while lost.
  EXPECT_NEAR(tr.model_speed[at(2.9)], w, 0.2);
  EXPECT_DOUBLE_EQ(tr.model_speed[at(2.9)], tr.model_speed[at(2.3)]);
  EXPECT_EQ(lock.counts().losses, 1u);
  EXPECT_EQ(lock.state(), PhaseLock::State::Locked);
  // The model drifted 8 degrees while lost (the held speed 0.2 % off): closed within 1.5 s.
  EXPECT_LT(max_abs_error_after(tr, 4.5), lock.options().lock_band_rad);
}

TEST(PhaseLock, FollowsABenchThatStopsTurningToRestInPhase) {
  // 50 rad/s, braked at 20 rad/s^2 from t = 1 s: at rest from 3.5 s.
  auto bench = [](double t) {
    if (t < 1.0) return 50.0 * t;
    const double tb = std::min(t - 1.0, 2.5);
    return 50.0 + 50.0 * tb - 10.0 * tb * tb;
  };
  PhaseLock lock;
  const Trace tr = run(bench, 6.0, 50.0, 0.0, [](double) { return true; }, &lock);
  EXPECT_LT(std::abs(tr.model_speed.back()), 0.05);
  EXPECT_LT(max_abs_error_after(tr, 5.0), lock.options().lock_band_rad);
  // The braking followed in the lock band once it runs (its onset, a step of 20 rad/s^2, within
  // 2 degrees).
  report("braking", rms_error_after(tr, 2.0), max_abs_error_after(tr, 2.0, 3.5));
  EXPECT_LT(max_abs_error_after(tr, 2.0, 3.5), lock.options().lock_band_rad);
  EXPECT_LT(max_abs_error_after(tr, 0.5), 2.0 * kDeg);
  EXPECT_EQ(lock.counts().reindexes, 0u);
  EXPECT_LE(tr.max_speed_jump, kRamp * 1e-3 + 1e-9);
}

TEST(PhaseLock, WrapsToPlusMinusPi) {
  EXPECT_NEAR(wrap_pi(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_pi(-3 * M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_pi(7.0), 7.0 - 2 * M_PI, 1e-12);
}
