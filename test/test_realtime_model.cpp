// The real-time model against the reference model on the same engine file: its linearised
// modes below the cut-off, its outputs over a settled cam revolution, and its promise of no
// allocation per step. Tolerances are the where the model meets them (README,
// "Real-time model": what it does not meet yet, measured).
#include "valvetrain_hil/model/realtime_model.h"

#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/camshaft_fe.h"
#include "valvetrain_hil/model/engine_structure.h"
#include "valvetrain_hil/model/lubricant.h"
#include "valvetrain_hil/model/reference_model.h"
#include "valvetrain_hil/runtime/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

// Every malloc of this process passes here (glibc lets a program interpose malloc), so the
// test can count what one thread allocates over a stretch of steps.
extern "C" void* __libc_malloc(std::size_t size);
namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
}  // namespace
// AddressSanitizer owns malloc: no interposer there, and the tests that count skip.
#if defined(__SANITIZE_ADDRESS__)
#define VT_COUNTS_MALLOC 0
#else
#define VT_COUNTS_MALLOC 1
extern "C" void* malloc(std::size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(size);
}
#endif

using namespace valvetrain_hil;
using namespace valvetrain_hil::model;

namespace {
EngineParameters engine() {
  return config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
}

/// The reference model's quasi-static start (its initial state's outputs) at cam angle `angle`.
Sample reference_start(const EngineParameters& e, const std::vector<std::string>& active, double omega, double angle) {
  ReferenceModel ref(e, active, SpeedProfile::constant(omega, angle));
  auto y = ref.initial_state(0.0);
  std::vector<double> ydot(y.size(), 0.0);
  ref.rhs(0.0, y.data(), ydot.data());
  Sample r;
  ref.output(0.0, y.data(), ydot.data(), r);
  return r;
}

/// Samples at 20 kHz over `revolutions` cam revolutions; only the last one is kept.
std::vector<Sample> last_revolution(runtime::ModelKind kind, const EngineParameters& e,
                                    const std::vector<std::string>& active, double rpm, int revolutions,
                                    const RealtimeModelOptions& options = {}) {
  const double omega = rpm * M_PI / 30, rate = 20000, period = 2 * M_PI / omega;
  auto sim = runtime::make_simulation(kind, e, active, SpeedProfile::constant(omega, 0.0), solver::Settings(), options);
  const int n = static_cast<int>(std::lround(revolutions * period * rate));
  const int keep_from = static_cast<int>(std::lround((revolutions - 1) * period * rate));
  std::vector<Sample> out;
  Sample s;
  for (int k = 1; k <= n; ++k) {
    sim->sample_at(k / rate, s);
    if (k > keep_from) out.push_back(s);
  }
  return out;
}

double peak(const std::vector<Sample>& run, std::size_t el, double ElementSample::*field) {
  double m = 0.0;
  for (const auto& s : run) m = std::max(m, std::abs(s.elements[el].*field));
  return m;
}

/// RMS over the cycle of the film thickness, where it has one: realtime against reference.
double film_rms_ratio(const std::vector<Sample>& rt, const std::vector<Sample>& ref, std::size_t el) {
  const auto rms = [&](const std::vector<Sample>& v) {
    double s2 = 0;
    int n = 0;
    for (const auto& x : v)
      if (std::isfinite(x.elements[el].film_thickness_m)) {
        s2 += x.elements[el].film_thickness_m * x.elements[el].film_thickness_m;
        ++n;
      }
    return std::sqrt(s2 / n);
  };
  return rms(rt) / rms(ref);
}

/// RMS of the difference over the samples where both have a film, relative to the reference's RMS.
double film_rms_difference(const std::vector<Sample>& rt, const std::vector<Sample>& ref, std::size_t el) {
  double d2 = 0, r2 = 0;
  for (std::size_t k = 0; k < std::min(rt.size(), ref.size()); ++k) {
    const double a = rt[k].elements[el].film_thickness_m, b = ref[k].elements[el].film_thickness_m;
    if (std::isnan(a) || std::isnan(b)) continue;
    d2 += (a - b) * (a - b);
    r2 += b * b;
  }
  return std::sqrt(d2 / r2);
}
}  // namespace

TEST(RealtimeModel, StepFollowsTheHighestRetainedFrequencyAndTheDamping) {
  RealtimeModel m(engine(), {"In.2"}, SpeedProfile::constant(700 * M_PI / 30));
  const auto& r = m.retained();
  EXPECT_LT(r.highest_hz, 4000.0);
  EXPECT_GT(r.highest_hz, 3500.0);
  const double per_period = RealtimeModelOptions().steps_per_period;
  EXPECT_LE(m.step_s(), 1.0 / (per_period * r.highest_hz) * (1 + 1e-12));
  EXPECT_LT(2 * M_PI * r.highest_hz * m.step_s(), M_PI / 2);  // the matched scheme's limit is pi
  EXPECT_LE(m.step_s() * r.coupling_damping_1_s, 0.5 * (1 + 1e-12));
  EXPECT_EQ(r.element_hz.size(), 12u);  // the valve train's 12 modes below 4 kHz
}

TEST(RealtimeModel, TheShaftsSupportModesLieBetweenTheCutOffAndTheirFactorAndLeaveTheStep) {
  RealtimeModelOptions o;
  const RealtimeModel with(engine(), {"In.2"}, SpeedProfile::constant(700 * M_PI / 30), o);
  o.shaft_support_factor = 1.0;
  const RealtimeModel without(engine(), {"In.2"}, SpeedProfile::constant(700 * M_PI / 30), o);
  const auto& r = with.retained();
  // The default engine's bending pair near 4.4 kHz, kept in both planes: two coordinates more.
  EXPECT_GT(r.highest_support_hz, 4000.0);
  EXPECT_LT(r.highest_support_hz, 4000.0 * RealtimeModelOptions().shaft_support_factor);
  EXPECT_EQ(without.retained().highest_support_hz, 0.0);
  EXPECT_EQ(r.coordinates, without.retained().coordinates + 2);
  EXPECT_EQ(with.step_s(), without.step_s());
  // Plain Verlet steps them: stable for w h < 2, held at 1.6.
  EXPECT_LE(2 * M_PI * r.highest_support_hz * with.step_s(), 1.6);
  o.shaft_support_factor = 0.9;
  try {
    RealtimeModel m(engine(), {"In.2"}, SpeedProfile::constant(1.0), o);
    ADD_FAILURE() << "a support factor below 1 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shaft_support_factor 0.900000: must be >= 1"), std::string::npos) << e.what();
  }
}

namespace {
/// The reference model's modes below 4 kHz (lumped shaft mass as it uses, bending coupled with
/// the elements, torsion) against the real-time model linearised the same way, paired in order:
/// the largest relative difference.
double worst_linearised_mode_difference(const std::vector<std::string>& active) {
  const auto e = engine();
  RealtimeModel rt(e, active, SpeedProfile::constant(0.0));
  const auto lin = rt.linearised_frequencies_hz();
  std::vector<double> realtime;
  for (double f : lin)
    if (f > 1.0 && f < 4000.0) realtime.push_back(f);
  const EngineStructure s(e, active, MassMatrix::Lumped);
  std::vector<double> reference;
  for (double f : natural_frequencies_hz(s.mass(), s.stiffness(EngineStructure::modal_contacts())))
    if (f > 1.0 && f < 4000.0) reference.push_back(f);
  Eigen::MatrixXd tm = remove_dofs(s.shaft().torsion_mass(), {0}), tk = remove_dofs(s.shaft().torsion_stiffness(), {0});
  for (double f : natural_frequencies_hz(tm, tk))
    if (f < 4000.0) reference.push_back(f);
  std::sort(reference.begin(), reference.end());
  EXPECT_EQ(realtime.size(), reference.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(reference.size(), realtime.size()); ++i) {
    worst = std::max(worst, std::abs(realtime[i] / reference[i] - 1));
    // The overall valve-train mode (the seed's 735 Hz on a rigid shaft; 674 Hz on this shaft).
    if (reference[i] > 600 && reference[i] < 800) {
      EXPECT_NEAR(realtime[i] / reference[i], 1.0, 0.01);
    }
  }
  std::printf("%zu element(s): %zu modes below 4 kHz, largest difference %.2f %%\n", active.size(), reference.size(),
              100 * worst);
  return worst;
}
}  // namespace

TEST(RealtimeModel, LinearisedModesMatchTheReferenceBelowTheCutOff) {
  // The 1 %: measured 0.17 % (0.19 % before the shaft's share of the input's
  // acceleration had its dropped-mode inertia matched at half the cut-off; 0.83 % before the
  // shaft's support modes; 1.5 % before the element's dropped inertia rode on the shaft at the
  // cam: the shaft-element modes near 1.05 and 1.28 kHz were high).
  EXPECT_LT(worst_linearised_mode_difference({"In.2"}), 0.01);
}

TEST(RealtimeModel, LinearisedModesWithEveryElementMatchTheReferenceBelowTheCutOff) {
  // All eight, the 1 %: measured 0.81 % (the reference's 3305 Hz mode at 3332 Hz). With
  // the dropped modes' inertia to first order only (ReducedElement::kInertiaMatchFraction) the
  // reference's 3825 Hz mode came at 3865 Hz, 1.05 %; with the shaft's static residual alone
  // above the cut-off 3.6 % (RealtimeModelOptions::shaft_support_factor: the coupled
  // shaft-element modes at 3.2 and 3.5 kHz were 3.6 and 3.1 % high).
  EXPECT_LT(worst_linearised_mode_difference(engine().active_elements), 0.01);
}

TEST(RealtimeModel, OneElementAt700RpmHoldsTheReferencesForcesFilmAndShaft) {
  const auto e = engine();
  const auto ref = last_revolution(runtime::ModelKind::Reference, e, {"In.2"}, 700, 2);
  const auto rt = last_revolution(runtime::ModelKind::Realtime, e, {"In.2"}, 700, 2);
  ASSERT_EQ(rt.size(), ref.size());
  const double fn = peak(rt, 0, &ElementSample::normal_force_N) / peak(ref, 0, &ElementSample::normal_force_N) - 1;
  // The measure: the film's RMS over the cycle within 5 %. Sample by sample the
  // difference is larger, nearly all of it in the tappet's bounces on the cam after the valve
  // seats (a few samples whose contact the reduced model closes a step early or late).
  const double film = film_rms_ratio(rt, ref, 0) - 1;
  const double film_pointwise = film_rms_difference(rt, ref, 0);
  const double defl = peak(rt, 0, &ElementSample::deflection_normal_m) / peak(ref, 0, &ElementSample::deflection_normal_m) - 1;
  const double phi = peak(rt, 0, &ElementSample::angular_deviation_rad) / peak(ref, 0, &ElementSample::angular_deviation_rad) - 1;
  std::printf("In.2 700 r/min: peak normal force %+.2f %%, film RMS %+.2f %% (sample by sample %.2f %%), peak bending "
              "%+.2f %%, peak angular deviation %+.2f %%\n", 100 * fn, 100 * film, 100 * film_pointwise, 100 * defl, 100 * phi);
  EXPECT_LT(std::abs(fn), 0.03);
  EXPECT_LT(std::abs(film), 0.05);
  EXPECT_LT(film_pointwise, 0.08);  // measured 6.4 %: a regression guard
  EXPECT_LT(std::abs(defl), 0.05);
  EXPECT_LT(std::abs(phi), 0.05);
}

TEST(RealtimeModel, BelowTwoKilohertzTheSeatedCamContactIsHeldAndTheRunHoldsTheReference) {
  // At 1.5 kHz the seated base keeps no mode of the tappet side on the cam, whose contact is
  // then held closed (ReducedElement::held_closed); before, In.2 went non-finite here at
  // 0.047 s, where its valve seats. Measured: peak force -1.3 %, film RMS +2.6 %.
  const auto e = engine();
  RealtimeModelOptions o;
  o.cutoff_hz = 1500.0;
  const auto ref = last_revolution(runtime::ModelKind::Reference, e, {"In.2"}, 700, 2);
  const auto rt = last_revolution(runtime::ModelKind::Realtime, e, {"In.2"}, 700, 2, o);
  ASSERT_EQ(rt.size(), ref.size());
  const double fn = peak(rt, 0, &ElementSample::normal_force_N) / peak(ref, 0, &ElementSample::normal_force_N) - 1;
  const double film = film_rms_ratio(rt, ref, 0) - 1;
  std::printf("In.2 700 r/min, 1.5 kHz cut-off: peak normal force %+.2f %%, film RMS %+.2f %%\n", 100 * fn, 100 * film);
  for (const auto& s : rt) ASSERT_TRUE(std::isfinite(s.elements[0].normal_force_N));
  EXPECT_LT(std::abs(fn), 0.03);
  EXPECT_LT(std::abs(film), 0.05);
}

TEST(RealtimeModel, HalfStepsAfterAValveOpensHoldTheOpeningImpactAtOneStepPerSample) {
  // At the default one 50 us step per 20 kHz sample a whole step spans the opening impact's
  // rise: In.2's peak cam force 7.7 % off at 700 r/min (12 % with plain Verlet). Halving the
  // steps for the default 0.3 ms after each opening (RealtimeModelOptions::opening_window_s)
  // brings it back within the 3 % at a few per cent more steps.
  const auto e = engine();
  const double omega = 700 * M_PI / 30, rate = 20000, period = 2 * M_PI / omega;
  const auto ref = last_revolution(runtime::ModelKind::Reference, e, {"In.2"}, 700, 2);
  auto run = [&](double window, long& steps) {
    RealtimeModelOptions o;
    o.opening_window_s = window;
    RealtimeModel m(e, {"In.2"}, SpeedProfile::constant(omega, 0.0), o);
    const int n = static_cast<int>(std::lround(2 * period * rate)), keep_from = static_cast<int>(std::lround(period * rate));
    std::vector<Sample> out;
    Sample s;
    for (int k = 1; k <= n; ++k) {
      EXPECT_TRUE(m.advance_to(k / rate)) << m.failure_reason();
      m.output(s);
      if (k > keep_from) out.push_back(s);
    }
    steps = m.steps_taken();
    // The step's start is kept only where a valve may open within it (valve_may_open): each
    // opening here was foreseen and taken again in halves.
    EXPECT_EQ(m.unforeseen_openings(), 0);
    return peak(out, 0, &ElementSample::normal_force_N) / peak(ref, 0, &ElementSample::normal_force_N) - 1;
  };
  long whole_steps = 0, windowed_steps = 0;
  const double whole = run(0.0, whole_steps), windowed = run(RealtimeModelOptions().opening_window_s, windowed_steps);
  const long samples = std::lround(2 * period * rate);
  std::printf("In.2 700 r/min at one step per sample: peak normal force %+.1f %% with whole steps, %+.1f %% with half "
              "steps after openings (%.3f steps per sample)\n", 100 * whole, 100 * windowed,
              static_cast<double>(windowed_steps) / static_cast<double>(samples));
  EXPECT_EQ(whole_steps, samples);
  EXPECT_GT(std::abs(whole), 0.05);  // what the window is for (measured +7.7 %)
  EXPECT_LT(std::abs(windowed), 0.03);
  EXPECT_LT(windowed_steps, 11 * samples / 10);  // measured 1.008 steps per sample (In.2 alone)
}

TEST(RealtimeModel, EachSamplesValveAccelerationIsTheValvesMeanAccelerationAroundIt) {
  // A sample's valve acceleration is the valve's mean acceleration over the step either side
  // of it (half a step back, half ahead: what the reference's samples read once low-passed),
  // so over the valve's landing the samples add up to its change of velocity, seat impacts
  // included. Point samples of the landing base's acceleration did not: its seat pulses last
  // 30-50 us, and a 20 kHz sample caught or missed their crests (the first impact's low-passed
  // peak 5.3-18 kN-equivalent against the reference's 17 from one revolution to the next).
  const auto e = engine();
  const double omega = 700 * M_PI / 30, rate = 20000, h = 1 / rate, period = 2 * M_PI / omega;
  for (const double landing_hz : {0.0, 20000.0}) {
    RealtimeModelOptions o;
    o.landing_cutoff_hz = landing_hz;
    auto sim = runtime::make_simulation(runtime::ModelKind::Realtime, e, {"In.2"}, SpeedProfile::constant(omega, 0.0),
                                        solver::Settings(), o);
    std::vector<Sample> out;
    Sample s;
    const int n = static_cast<int>(std::lround(1.75 * period * rate));
    for (int k = 1; k <= n; ++k) {
      sim->sample_at(k / rate, s);
      out.push_back(s);
    }
    // The closing in the second revolution: from 1 ms before the valve reaches its seat to 4
    // ms after (its bounces over, the valve at rest on its seat).
    const auto first = static_cast<std::size_t>(std::lround(period * rate));
    std::size_t top = first;
    for (std::size_t k = first; k < out.size(); ++k)
      if (out[k].elements[0].valve_disp_m > out[top].elements[0].valve_disp_m) top = k;
    std::size_t seat = top;
    while (seat < out.size() && out[seat].elements[0].valve_disp_m > 2e-6) ++seat;
    ASSERT_LT(seat + 80, out.size()) << "the valve did not reach its seat";
    const std::size_t a = seat - 20, b = seat + 80;
    const ElementSample &ea = out[a].elements[0], &eb = out[b].elements[0];
    double sum = 0.0, largest = 0.0;
    for (std::size_t k = a + 1; k <= b; ++k) {
      sum += out[k].elements[0].valve_accel_mps2 * h;
      largest = std::max(largest, std::abs(out[k].elements[0].valve_accel_mps2));
    }
    // The windows reach half a step beyond the ends, where the valve's acceleration is smooth.
    const double change = eb.valve_vel_m_s - ea.valve_vel_m_s + 0.5 * h * (eb.valve_accel_mps2 - ea.valve_accel_mps2);
    std::printf("In.2 at 700 r/min%s: the valve's velocity %.4f -> %.4f m/s over its landing, its accelerations "
                "(largest %.0f m/s^2) sum to %.4f m/s (%+.2f %%)\n", landing_hz > 0 ? " on the landing base" : "",
                ea.valve_vel_m_s, eb.valve_vel_m_s, largest, sum, 100 * (sum / change - 1));
    EXPECT_LT(ea.valve_vel_m_s, -0.3);  // closing (measured -0.6 m/s)
    EXPECT_LT(std::abs(eb.valve_vel_m_s), 0.02);
    EXPECT_GT(largest, 5000.0);  // the seat's impact is in the samples
    EXPECT_NEAR(sum, change, 0.02 * std::abs(change));
  }
}

TEST(RealtimeModel, OnTheLandingBaseTheTappetLeavesThePushrodAsTheReferencesDoes) {
  // After a hard landing the valve's bounce throws the rocker and the pushrod back off the
  // tappet: in the reference the tappet-pushrod contact opens and the tappet stays near its
  // cam. The real-time model's bases hold the pushrod's end contacts closed (their modes have
  // the springs); on the landing base they act as the reference's laws
  // (RealtimeModelOptions::landing_pushrod_contacts). Measured on the hardest landing, In.2's
  // with every element at 1100 r/min (it closes at 2.3 m/s): the tappet's flight above its cam
  // after the landing (its displacement minus the lift, the largest from 0.2 to 0.9 ms after
  // the valve reaches its seat). A single landing there is sensitive: rounding-level changes
  // of the landing's sub-step flows moved the flight between 13.2 and 21.6 um (held closed
  // 72.2-77.2), hence the wide tolerance. Elsewhere the landings are gentler and the laws
  // change little (the other elements' flights 2-26 um with them, 1-23 held, reference -7-17).
  const auto e = engine();
  const std::vector<std::string> all = e.active_elements;
  const auto in2 = static_cast<std::size_t>(std::find(all.begin(), all.end(), "In.2") - all.begin());
  ASSERT_LT(in2, all.size()) << "no element In.2 in the default engine";
  const auto flight = [&](const std::vector<Sample>& run, std::size_t seat) {
    double most = -1.0;
    for (std::size_t k = seat + 4; k <= seat + 18 && k < run.size(); ++k)  // 0.2-0.9 ms at 20 kHz
      most = std::max(most, run[k].elements[in2].tappet_disp_m - run[k].elements[in2].lift_kin_m);
    return most;
  };
  const double rpm = 1100;
  const auto ref = last_revolution(runtime::ModelKind::Reference, e, all, rpm, 2);
  std::size_t top = 0;
  for (std::size_t k = 0; k < ref.size(); ++k)
    if (ref[k].elements[in2].valve_disp_m > ref[top].elements[in2].valve_disp_m) top = k;
  std::size_t seat = top;
  while (seat < ref.size() && ref[seat].elements[in2].valve_disp_m > 2e-6) ++seat;
  ASSERT_LT(seat + 18, ref.size()) << "the reference's valve did not land";
  RealtimeModelOptions unilateral, held;
  unilateral.landing_cutoff_hz = held.landing_cutoff_hz = 20000.0;
  held.landing_pushrod_contacts = false;
  const double f_ref = flight(ref, seat);
  const double f_uni = flight(last_revolution(runtime::ModelKind::Realtime, e, all, rpm, 2, unilateral), seat);
  const double f_held = flight(last_revolution(runtime::ModelKind::Realtime, e, all, rpm, 2, held), seat);
  std::printf("In.2 with every element at %.0f r/min, the tappet's flight after its valve lands: reference %.1f um, "
              "landing base %.1f um (the pushrod's contacts held closed: %.1f um)\n", rpm, 1e6 * f_ref, 1e6 * f_uni,
              1e6 * f_held);
  EXPECT_NEAR(f_uni, f_ref, 15e-6);  // measured 15.0 against 13.2 um
  EXPECT_GT(f_held - f_ref, 40e-6);  // measured 77.2: what the laws are for
}

TEST(RealtimeModel, AStepAllocatesNothing) {
  if (!VT_COUNTS_MALLOC) GTEST_SKIP() << "AddressSanitizer owns malloc: nothing to count";
  RealtimeModel m(engine(), engine().active_elements, SpeedProfile::constant(1100 * M_PI / 30));
  Sample s;
  m.step(m.step_s());
  m.output(s);  // sizes the sample
  // The hook sees allocations (else this test could not fail).
  g_allocations = 0;
  g_counting = true;
  void* probe = ::operator new(64);  // a call, not a new-expression: it cannot be elided
  g_counting = false;
  ::operator delete(probe);
  ASSERT_GT(g_allocations, 0);
  g_allocations = 0;
  g_counting = true;
  bool ok = true;
  for (int k = 0; k < 2000; ++k) {
    ok = ok && m.step(m.step_s());
    if (k % 2 == 0) m.output(s);
  }
  g_counting = false;
  EXPECT_TRUE(ok) << m.failure_reason();
  EXPECT_EQ(g_allocations, 0) << "allocations in 2000 steps and 1000 outputs";
  // With half steps after each opening (the default): the step's start kept and taken again
  // (advance_to), at one step per 20 kHz sample.
  RealtimeModel w(engine(), engine().active_elements, SpeedProfile::constant(1100 * M_PI / 30));
  w.advance_to(5e-5);
  w.output(s);
  g_allocations = 0;
  g_counting = true;
  for (int k = 2; k <= 1000; ++k) {
    ok = ok && w.advance_to(k * 5e-5);
    w.output(s);
  }
  g_counting = false;
  EXPECT_TRUE(ok) << w.failure_reason();
  EXPECT_GT(w.steps_taken(), 1000);  // some were taken again in halves
  EXPECT_EQ(g_allocations, 0) << "allocations in 1000 samples with half steps after openings";
  // With each valve's landing on the whole chain, sub-stepped (landing_cutoff_hz): over a cam
  // revolution at 1100 r/min every element lands.
  RealtimeModelOptions landing;
  landing.landing_cutoff_hz = 20000.0;
  RealtimeModel l(engine(), engine().active_elements, SpeedProfile::constant(1100 * M_PI / 30), landing);
  l.advance_to(5e-5);
  l.output(s);
  g_allocations = 0;
  g_counting = true;
  for (int k = 2; k <= 1100; ++k) {  // 55 ms, a cam revolution
    ok = ok && l.advance_to(k * 5e-5);
    l.output(s);
  }
  g_counting = false;
  EXPECT_TRUE(ok) << l.failure_reason();
  EXPECT_GE(l.landings(), 8);
  EXPECT_EQ(g_allocations, 0) << "allocations in 1100 samples with " << l.landings() << " landings";
}

TEST(RealtimeModel, SamplesWithoutElementDetailsChangeNothingElse) {
  // As the node reads them: the elements' details (probes, the shaft at the cams) at its 1 kHz
  // state rate only, one element's at every sample. The run must be the one with every detail, to the bit: the contact's
  // fields and the valve's acceleration at every sample, the details wherever they are wanted.
  const auto e = engine();
  RealtimeModel full(e, e.active_elements, SpeedProfile::constant(1100 * M_PI / 30));
  RealtimeModel sparse(e, e.active_elements, SpeedProfile::constant(1100 * M_PI / 30));
  Sample a, b;
  b.want_element_details = false;
  b.element_details_always.assign(e.active_elements.size(), 0);
  b.element_details_always[2] = 1;  // as for a sensor on one element's pushrod: its details at every sample
  sparse.advance_to(5e-5);
  sparse.output(b);  // sizes the sample: fields left as they were are the first sample's zeros
  int compared = 0;
  for (int k = 1; k <= 1200; ++k) {  // past two valve openings at 1100 r/min (In.1, Ex.2)
    ASSERT_TRUE(full.advance_to(k * 5e-5)) << full.failure_reason();
    ASSERT_TRUE(sparse.advance_to(k * 5e-5)) << sparse.failure_reason();
    b.want_element_details = k % 20 == 0;
    full.output(a);
    sparse.output(b);
    for (std::size_t i = 0; i < a.elements.size(); ++i) {
      const ElementSample &x = a.elements[i], &y = b.elements[i];
      ASSERT_EQ(x.normal_force_N, y.normal_force_N) << "sample " << k << " element " << i;
      ASSERT_EQ(x.friction_force_N, y.friction_force_N);
      ASSERT_EQ(x.cam_torque_Nm, y.cam_torque_Nm);
      ASSERT_TRUE(x.film_thickness_m == y.film_thickness_m || (std::isnan(x.film_thickness_m) && std::isnan(y.film_thickness_m)));
      ASSERT_EQ(x.seat_force_N, y.seat_force_N);
      ASSERT_EQ(x.valve_accel_mps2, y.valve_accel_mps2) << "sample " << k << " element " << i;
      if (!b.want_element_details && i != 2) continue;
      ++compared;
      ASSERT_EQ(x.tappet_disp_m, y.tappet_disp_m) << "sample " << k << " element " << i;
      ASSERT_EQ(x.pushrod_force_N, y.pushrod_force_N);
      ASSERT_EQ(x.spring_force_N, y.spring_force_N);
      ASSERT_EQ(x.valve_disp_m, y.valve_disp_m);
      ASSERT_EQ(x.valve_vel_m_s, y.valve_vel_m_s);
      ASSERT_EQ(x.deflection_normal_m, y.deflection_normal_m);
      ASSERT_EQ(x.angular_deviation_rad, y.angular_deviation_rad);
      ASSERT_EQ(x.bending_slope_rad, y.bending_slope_rad);
    }
    ASSERT_EQ(a.drive_torque_Nm, b.drive_torque_Nm);
  }
  EXPECT_EQ(compared, 60 * 8 + (1200 - 60));
  EXPECT_GT(full.steps_taken(), 1200);  // the openings' half steps were in it
  // Without details the outputs are left as they were (not zeroed, not recomputed).
  b.want_element_details = false;
  const double kept = b.elements[0].pushrod_force_N;
  ASSERT_TRUE(sparse.advance_to(1201 * 5e-5));
  sparse.output(b);
  EXPECT_EQ(b.elements[0].pushrod_force_N, kept);
}

TEST(RealtimeModel, NonFiniteStateIsReportedWithElementAndTime) {
  auto e = engine();
  e.valve_trains[2].spring.preload_N = NAN;  // bypasses validation on purpose
  EXPECT_ANY_THROW({
    RealtimeModel m(e, {"In.2"}, SpeedProfile::constant(700 * M_PI / 30));
    for (int k = 0; k < 10; ++k)
      if (!m.step(m.step_s())) throw std::runtime_error(m.failure_reason());
  });
}

TEST(RealtimeModel, AStepBeyondHalfTheHighestRetainedPeriodIsRefused) {
  RealtimeModelOptions o;
  o.step_s = 1.5e-4;  // w h = 3.7 > pi at the highest retained 3.9 kHz
  try {
    RealtimeModel m(engine(), {"In.2"}, SpeedProfile::constant(700 * M_PI / 30), o);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stability limit"), std::string::npos) << e.what();
  }
}

TEST(RealtimeModel, OilTemperatureMovesTheFilmAsTheViscosityLawSays) {
  // Dowson-Higginson: h ~ (eta u)^0.70 at a given load; the load barely depends on the film,
  // so the film at the cam nose (the largest load, steady entrainment) scales as
  // (eta2 / eta1)^0.70. Stated tolerance 3 % (the load and the squeeze history move a little).
  const auto e = engine();
  const double w = 700 * M_PI / 30, period = 2 * M_PI / w;
  auto film_at_peak_load = [&](double temperature_K) {
    RealtimeModel m(e, {"In.2"}, SpeedProfile::constant(w));
    m.set_oil_temperature(temperature_K);
    m.reset(0.0);
    Sample s, at_peak;
    double peak = 0.0;
    for (int k = 1; k <= static_cast<int>(2 * period * 20000); ++k) {
      EXPECT_TRUE(m.advance_to(k / 20000.0));
      m.output(s);
      if (k > period * 20000 && s.elements[0].normal_force_N > peak) {
        peak = s.elements[0].normal_force_N;
        at_peak = s;
      }
    }
    return at_peak.elements[0].film_thickness_m;
  };
  const double t1 = e.lubricant.temperature_K, t2 = t1 + 30.0;
  const double ratio = film_at_peak_load(t2) / film_at_peak_load(t1);
  const double expected = std::pow(viscosity_at(e.lubricant, t2) / viscosity_at(e.lubricant, t1), 0.70);
  std::printf("oil %.0f K -> %.0f K: film at peak load x %.3f, viscosity law (eta2/eta1)^0.7 x %.3f\n", t1, t2,
              ratio, expected);
  EXPECT_LT(expected, 0.9);  // the change is large enough to see
  EXPECT_NEAR(ratio / expected, 1.0, 0.03);
}

TEST(RealtimeModel, AnElementAloneOnItsFlankStartsInEquilibriumAndStaysBounded) {
  // Ex.2 is lifting at t = 0: the quasi-static start must balance (drive torque = the cam's
  // torque, as in the reference), and the run must stay near the reference's torsion (it blew
  // up within two steps while a cam's own torsional residual was lagged).
  const auto e = engine();
  const double w = 700 * M_PI / 30;
  auto run = [&](runtime::ModelKind kind, double& torque0, double& peak_phi) {
    auto sim = runtime::make_simulation(kind, e, {"Ex.2"}, SpeedProfile::constant(w, 0.0), solver::Settings());
    Sample s;
    peak_phi = 0.0;
    for (int k = 0; k <= 400; ++k) {
      sim->sample_at(k / 20000.0, s);
      if (k == 0) torque0 = s.drive_torque_Nm;
      peak_phi = std::max(peak_phi, std::abs(s.elements[0].angular_deviation_rad));
    }
  };
  double tq_rt, phi_rt, tq_ref, phi_ref;
  run(runtime::ModelKind::Realtime, tq_rt, phi_rt);
  run(runtime::ModelKind::Reference, tq_ref, phi_ref);
  std::printf("Ex.2 at t = 0: drive torque %.3f N m (reference %.3f); peak angular deviation over 20 ms %.3e rad "
              "(reference %.3e)\n", tq_rt, tq_ref, phi_rt, phi_ref);
  EXPECT_NEAR(tq_rt / tq_ref, 1.0, 0.02);
  EXPECT_NEAR(phi_rt / phi_ref, 1.0, 0.05);
}

TEST(RealtimeModel, TheTappetLeavesTheCamNearTheReferencesSpeed) {
  // The lowest camshaft speed at which the tappet leaves the cam (normal force below 1 N while
  // the cam lift exceeds 1 mm, over a settled revolution), found by bisection to 5 r/min for
  // each model: the issue asks for 5 %.
  const auto e = engine();
  auto separates = [&](runtime::ModelKind kind, double rpm) {
    const double w = rpm * M_PI / 30, period = 2 * M_PI / w, rate = 20000;
    auto sim = runtime::make_simulation(kind, e, {"In.2"}, SpeedProfile::constant(w), solver::Settings());
    Sample s;
    const int n = static_cast<int>(2 * period * rate);
    for (int k = 1; k <= n; ++k) {
      sim->sample_at(k / rate, s);
      if (k > n / 2 && s.elements[0].lift_kin_m > 1e-3 && s.elements[0].normal_force_N < 1.0) return true;
    }
    return false;
  };
  auto lift_off_rpm = [&](runtime::ModelKind kind) {
    double lo = 500, hi = 4000;
    EXPECT_FALSE(separates(kind, lo));
    EXPECT_TRUE(separates(kind, hi));
    while (hi - lo > 5) {
      const double mid = 0.5 * (lo + hi);
      (separates(kind, mid) ? hi : lo) = mid;
    }
    return 0.5 * (lo + hi);
  };
  const double rt = lift_off_rpm(runtime::ModelKind::Realtime), ref = lift_off_rpm(runtime::ModelKind::Reference);
  std::printf("In.2 lift-off speed: real-time %.0f r/min, reference %.0f r/min (%+.1f %%)\n", rt, ref, 100 * (rt / ref - 1));
  EXPECT_NEAR(rt / ref, 1.0, 0.05);  // measured -4.7 % (-0.6 % before the shaft's acceleration entered the input)
}

TEST(RealtimeModel, ARestartSettlesAtEveryCamAngleAndMatchesTheReferencesStart) {
  // A reset or a reloaded model restarts wherever the cam stands. The quasi-static start was
  // refused at 84.5-88 deg (In.2's lash taking up: the seated base's statics cycled between
  // contact states, ReducedElement's test), 1 % of all angles. Every quarter degree must start;
  // through the take-up the start's forces must be the reference model's quasi-static ones.
  const auto e = engine();
  const double w = 700 * M_PI / 30;
  RealtimeModel m(e, {"In.2"}, SpeedProfile::constant(w));
  Sample s;
  int refused = 0;
  for (int k = 0; k < 1440; ++k) {
    try {
      m.restart(0.0, DriveState{k * 0.25 * M_PI / 180, w});
    } catch (const std::runtime_error& ex) {
      if (++refused <= 3) ADD_FAILURE() << "restart at " << k * 0.25 << " deg: " << ex.what();
    }
  }
  EXPECT_EQ(refused, 0);
  // The statics at a crawl (10 r/min: the cam's inertial load 1/4900 of 700 r/min's).
  const double crawl = 10 * M_PI / 30;
  double worst = 0.0;
  for (double deg = 83.0; deg <= 90.0; deg += 0.5) {
    m.restart(0.0, DriveState{deg * M_PI / 180, crawl});
    m.output(s);
    const Sample r = reference_start(e, {"In.2"}, crawl, deg * M_PI / 180);
    const double f = s.elements[0].normal_force_N, fr = r.elements[0].normal_force_N;
    worst = std::max(worst, std::abs(f - fr));
    EXPECT_NEAR(f, fr, 0.005 * std::max(fr, 100.0)) << deg << " deg";
  }
  std::printf("restarts at 1440 cam angles: %d refused; through the take-up the start's normal force within %.2f N "
              "of the reference's\n", refused, worst);
}

TEST(RealtimeModel, AtAnEightKilohertzCutOffTheStartSettlesOnTheReferencesStatics) {
  // With eight elements at 8 kHz the shaft/element alternation settled into a two-cycle (the
  // shaft moving 7e-8 back and forth) and the start was refused; half corrections settle it.
  // Its forces: the reference model's quasi-static ones, at a crawl (10 r/min, no inertia).
  const auto e = engine();
  const double crawl = 10 * M_PI / 30;
  RealtimeModelOptions o;
  o.cutoff_hz = 8000.0;
  RealtimeModel m(e, e.active_elements, SpeedProfile::constant(crawl), o);
  ASSERT_NO_THROW(m.reset(0.0));
  Sample s, r;
  m.output(s);
  r = reference_start(e, e.active_elements, crawl, 0.0);
  double worst = 0.0;
  for (std::size_t i = 0; i < s.elements.size(); ++i) {
    const double f = s.elements[i].normal_force_N, fr = r.elements[i].normal_force_N;
    worst = std::max(worst, std::abs(f - fr));
    EXPECT_NEAR(f, fr, 0.005 * std::max(fr, 100.0)) << m.layout().element_names[i];
  }
  std::printf("8 kHz, eight elements: the start's normal forces within %.2f N of the reference's\n", worst);
}
