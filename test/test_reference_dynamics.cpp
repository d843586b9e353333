// Reference model runs against independent expectations: convergence with the tolerance,
// energy conservation in free vibration, the overlap of In.2 and Ex.2 raising the bending
// deflection at In.2, and tappet lift-off bracketed by the rigid-train separation speed.
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/cam_profile.h"
#include "valvetrain_hil/model/reference_model.h"
#include "valvetrain_hil/model/rigid_valve_train.h"
#include "valvetrain_hil/solver/integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace valvetrain_hil;
using namespace valvetrain_hil::model;

namespace {
EngineParameters shipped() {
  return config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
}

double rpm(double r) { return r * M_PI / 30.0; }

/// Runs the reference model and calls `visit` at every sample.
void run(const EngineParameters& e, const std::vector<std::string>& active, const SpeedProfile& sp,
         double duration, double rate, double rtol, const std::function<void(const Sample&, const std::vector<double>&)>& visit) {
  ReferenceModel m(e, active, sp);
  solver::Settings s;
  s.relative_tolerance = rtol;
  auto y = m.initial_state(0.0);
  std::vector<double> ydot(y.size());
  solver::Integrator integ(m, 0.0, y, s);
  Sample out;
  const int n = static_cast<int>(std::lround(duration * rate));
  for (int k = 1; k <= n; ++k) {
    integ.advance(k / rate, y.data(), ydot.data());
    m.output(k / rate, y.data(), ydot.data(), out);
    visit(out, y);
  }
}
}  // namespace

TEST(ReferenceDynamics, DefaultToleranceIsConverged) {
  // Peak normal force and RMS valve acceleration of In.2 over its event at 1100 r/min, default
  // rtol 1e-6 against 100 times tighter: within 1 %.
  const auto e = shipped();
  auto measure = [&](double rtol) {
    double peak = 0, sum_sq = 0;
    int n = 0;
    run(e, {"In.2"}, SpeedProfile::constant(rpm(1100), 1.35), 0.02, 20000, rtol,
        [&](const Sample& s, const std::vector<double>&) {
          peak = std::max(peak, s.elements[0].normal_force_N);
          sum_sq += s.elements[0].valve_accel_mps2 * s.elements[0].valve_accel_mps2;
          ++n;
        });
    return std::pair{peak, std::sqrt(sum_sq / n)};
  };
  const auto [peak, rms] = measure(1e-6);
  const auto [peak_ref, rms_ref] = measure(1e-8);
  EXPECT_NEAR(peak / peak_ref, 1.0, 0.01);
  EXPECT_NEAR(rms / rms_ref, 1.0, 0.01);
  EXPECT_GT(peak_ref, 500.0);
}

TEST(ReferenceDynamics, FreeVibrationConservesEnergyWithoutDampingAndFriction) {
  // Shaft not turning (cam on the In.2 flank, valve open), all damping and friction off, the
  // train released from a state displaced from equilibrium: E(t) - E(0) stays within 0.1 % of
  // the vibration energy put in over 4 periods of the overall mode (and hundreds of the
  // contact modes); with 1 % damping it falls by far more than that. (Undamped, every mode up
  // to the stiffest contact rings for ever, which makes this the slowest test: kept short.)
  auto undamped = shipped();
  undamped.camshaft.rayleigh_mass_1_s = 0.0;
  undamped.camshaft.rayleigh_stiffness_s = 0.0;
  for (auto& j : undamped.camshaft.journals) j.damping_y_Ns_m = j.damping_z_Ns_m = 0.0;
  for (auto& v : undamped.valve_trains) {
    v.pushrod.damping_ratio = v.rocker.damping_ratio = v.valve.damping_ratio = 0.0;
    v.spring.damping_ratio = v.contacts.damping_ratio = 0.0;
  }
  undamped.surfaces.boundary_friction_coefficient = 0.0;
  undamped.lubricant.limiting_shear_stress_Pa = 1e-9;
  auto damped = undamped;
  for (auto& v : damped.valve_trains) v.contacts.damping_ratio = v.pushrod.damping_ratio = 0.01;

  auto drift = [&](const EngineParameters& e) {
    ReferenceModel m(e, {"In.2"}, SpeedProfile::constant(0.0, 2.2));
    // Released from the equilibrium under a 20 % higher spring preload: mostly the low modes
    // are excited (a static shape), which keeps the check quick.
    auto heavier = e;
    for (auto& v : heavier.valve_trains) v.spring.preload_N *= 1.2;
    auto y = ReferenceModel(heavier, {"In.2"}, SpeedProfile::constant(0.0, 2.2)).initial_state(0.0);
    const double e0 = m.energy(0.0, y.data());
    const double e_static = m.energy(0.0, m.initial_state(0.0).data());
    solver::Settings s;
    s.relative_tolerance = 1e-7;
    solver::Integrator integ(m, 0.0, y, s);
    std::vector<double> ydot(y.size());
    double worst = 0;
    for (int k = 1; k <= 24; ++k) {
      const double t = k * 0.25e-3;  // 6 ms: 4.4 periods of the 735 Hz mode, many of the rest
      integ.advance(t, y.data(), ydot.data());
      worst = std::max(worst, std::abs(m.energy(t, y.data()) - e0));
    }
    return worst / (e0 - e_static);  // relative to the vibration energy put in
  };
  const double conserved = drift(undamped);
  EXPECT_LT(conserved, 1e-3);
  EXPECT_GT(drift(damped), 1e-3) << "the same check must see 1 % damping";
}

TEST(ReferenceDynamics, OverlapOfIn2AndEx2RaisesTheBendingAtIn2) {
  // The seed's Figures 12-13: during the valve overlap of cylinder 2 (both valves open,
  // their positive acceleration phases together) Ex.2's load adds to In.2's at In.2's node:
  // the peak deflection there with both exceeds In.2 alone by at least half of what Ex.2
  // alone puts there in the same window (they push the shaft the same way).
  const auto e = shipped();
  const CamshaftFe mesh(e.camshaft, e.cams);
  const auto node = static_cast<std::size_t>(mesh.cam_nodes()[2]);  // In.2, tappet axis = y
  std::vector<bool> overlap;
  auto peak_in_overlap = [&](const std::vector<std::string>& active) {
    double peak = 0;
    std::size_t k = 0;
    // Cam angles 40-160 deg: Ex.2 closing and In.2 opening around cylinder 2's gas-exchange
    // TDC at 90 deg.
    run(e, active, SpeedProfile::constant(rpm(1100), 40.0 * M_PI / 180.0), 0.018, 20000, 1e-6,
        [&](const Sample& s, const std::vector<double>&) {
          if (active.size() == 2)
            overlap.push_back(s.elements[0].lift_kin_m > 0.25e-3 && s.elements[1].lift_kin_m > 0.25e-3);
          if (overlap.at(k++)) peak = std::max(peak, std::abs(s.node_deflection_y_m.at(node)));
        });
    return peak;
  };
  const double both = peak_in_overlap({"In.2", "Ex.2"});
  const double in2 = peak_in_overlap({"In.2"}), ex2 = peak_in_overlap({"Ex.2"});
  std::printf("peak deflection at In.2 during the overlap: In.2 alone %.2f um, Ex.2 alone %.2f um, "
              "both %.2f um\n", in2 * 1e6, ex2 * 1e6, both * 1e6);
  ASSERT_GT(std::count(overlap.begin(), overlap.end(), true), 10);
  EXPECT_GT(ex2, 0.1e-6);
  EXPECT_GT(both, in2 + 0.5 * ex2);
  EXPECT_GT(both, ex2);
}

TEST(ReferenceDynamics, TappetLiftOffBracketsTheRigidTrainSeparationSpeed) {
  // The rigid train needs a negative cam force over the nose above the speed w_sep where
  // inertia outgrows the spring: F = A(theta) + B(theta) w^2 < 0. The elastic model must keep
  // contact over the lift event at 0.8 w_sep and lose it at 1.2 w_sep.
  const auto e = shipped();
  const auto& p = e.valve_trains[2];
  const CamProfile profile(e.profiles.at("inlet"));
  double w_sep = INFINITY;
  for (int k = -3000; k <= 3000; ++k) {
    const CamLift l = profile.at(k * 1e-3 * 1.2);
    const RigidTrainState st0 = rigid_train(p, l, 0.0), st1 = rigid_train(p, l, 1.0);
    const double a = st0.required_normal_force_N, b = st1.required_normal_force_N - a;
    if (st0.valve_lift_m > 1e-3 && b < 0) w_sep = std::min(w_sep, std::sqrt(-a / b));
  }
  ASSERT_TRUE(std::isfinite(w_sep));
  auto min_force_over_lift = [&](double w) {
    double lowest = INFINITY;
    // From 20 deg before the lobe centre (In.2 at 140 deg) to 20 deg after it.
    const double start = (140.0 - 30.0) * M_PI / 180.0;
    run(e, {"In.2"}, SpeedProfile::constant(w, start), (60.0 * M_PI / 180.0) / w, 200000 * w / 1000.0, 1e-6,
        [&](const Sample& s, const std::vector<double>&) {
          if (s.elements[0].lift_kin_m > 4e-3) lowest = std::min(lowest, s.elements[0].normal_force_N);
        });
    return lowest;
  };
  EXPECT_GT(min_force_over_lift(0.8 * w_sep), 0.0) << "w_sep = " << w_sep << " rad/s";
  EXPECT_EQ(min_force_over_lift(1.2 * w_sep), 0.0) << "w_sep = " << w_sep << " rad/s";
}

TEST(ReferenceDynamics, LossOfContactDurationMatchesAnEventLocatedRun) {
  // Above the separation speed the tappet leaves the cam over the nose. The default model
  // (smooth contact law, no events) against the exact law with every opening and closing of
  // the cam contact located by CVODE's root finding and the integration restarted there:
  // the time without contact agrees within 2 %.
  const auto e = shipped();
  const double w = 370.0;  // rad/s, 10 % above the rigid-train separation speed (~340 rad/s)
  const double start = (140.0 - 30.0) * M_PI / 180.0, span = (110.0 * M_PI / 180.0) / w;
  auto separated_time = [&](ReferenceModel::Options opt, double rtol, long* events) {
    ReferenceModel m(e, {"In.2"}, SpeedProfile::constant(w, start), opt);
    solver::Settings s;
    s.relative_tolerance = rtol;
    // The exact law has no stiffness at zero compression, so the quasi-static start comes
    // from the smooth model (the same state layout; they differ by nanometres).
    auto y = ReferenceModel(e, {"In.2"}, SpeedProfile::constant(w, start)).initial_state(0.0);
    std::vector<double> ydot(y.size());
    solver::Integrator integ(m, 0.0, y, s);
    Sample out;
    const int n = 4000;
    double off = 0.0;
    for (int k = 1; k <= n; ++k) {
      const double t = span * k / n;
      integ.advance(t, y.data(), ydot.data());
      m.output(t, y.data(), ydot.data(), out);
      if (out.elements[0].lift_kin_m > 1e-3 && out.elements[0].normal_force_N == 0.0) off += span / n;
    }
    if (events) *events = integ.statistics().located_events;
    return off;
  };
  ReferenceModel::Options exact;
  exact.contact_width_fraction = 0.0;
  exact.locate_cam_contact_events = true;
  long events = 0;
  const double smooth = separated_time({}, 1e-6, nullptr);
  const double located = separated_time(exact, 1e-8, &events);
  EXPECT_GT(located, 0.0);
  EXPECT_GE(events, 2);  // at least one opening and one closing
  EXPECT_NEAR(smooth / located, 1.0, 0.02) << "smooth " << smooth << " s, event-located " << located << " s";
  std::printf("loss of contact: smooth law %.6f s, event-located %.6f s (%ld events)\n", smooth, located, events);
}

TEST(ReferenceDynamics, MeanDriveTorqueEqualsMeanCamTorque) {
  // Over a cam revolution at constant speed the drive supplies what the cams take: the mean
  // drive torque equals the mean of the cam torques (the torsional energy stored comes back),
  // for the prescribed input and for a compliant drive (gear or belt stiffness and inertia).
  auto e = shipped();
  auto mean_torques = [&](const EngineParameters& eng) {
    double drive = 0, cams = 0;
    int n = 0;
    run(eng, {"In.2", "Ex.2"}, SpeedProfile::constant(rpm(700), 0.0), 60.0 / 700.0, 10000, 1e-6,
        [&](const Sample& s, const std::vector<double>&) {
          drive += s.drive_torque_Nm;
          for (const auto& el : s.elements) cams += el.cam_torque_Nm;
          ++n;
        });
    return std::pair{drive / n, cams / n};
  };
  const auto [drive, cams] = mean_torques(e);
  EXPECT_GT(std::abs(cams), 0.05);  // friction makes the mean positive
  EXPECT_NEAR(drive, cams, 0.03 * std::abs(cams) + 0.01);
  auto compliant = e;
  compliant.camshaft.drive = {DriveType::Compliant, 5e4, 2.0, 0.01};
  const auto [drive_c, cams_c] = mean_torques(compliant);
  EXPECT_NEAR(drive_c, cams_c, 0.03 * std::abs(cams_c) + 0.01);
  EXPECT_NEAR(cams_c, cams, 0.05 * std::abs(cams) + 0.01);
  std::printf("mean torque over a revolution: prescribed drive %.4f N m (cams %.4f), compliant %.4f N m (cams %.4f)\n",
              drive, cams, drive_c, cams_c);
}
