// Reduced valve-train element (the real-time model's building block): with every mode kept it
// must reproduce the reference model's element on a rigid shaft (the formulation - modal
// coordinates, residual flexibility, contact corrections - is then exact); with the 4 kHz
// cut-off the retained frequencies are the reference's.
#include "valvetrain_hil/model/reduced_element.h"

#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/cam_profile.h"
#include "valvetrain_hil/model/reference_model.h"
#include "valvetrain_hil/solver/integrator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

using namespace valvetrain_hil;
using namespace valvetrain_hil::model;

namespace {
EngineParameters rigid_shaft() {
  auto e = config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
  e.camshaft.material.youngs_modulus_Pa *= 1e4;
  e.camshaft.material.shear_modulus_Pa *= 1e4;
  for (auto& j : e.camshaft.journals) j.stiffness_y_N_m = j.stiffness_z_N_m = 2e12;
  return e;
}

/// In.2's cam lift at a constant omega as a reduced element's input (rigid shaft).
ReducedElement::Input in2_cam(const EngineParameters& e, double omega) {
  const auto prof = std::make_shared<CamProfile>(e.profiles.at("inlet"));
  const double centre = e.cams[2].lobe_centre_cam_angle_rad;
  return [prof, centre, omega](double t, double& u, double& ud, double& udd) {
    const CamLift l = prof->at(omega * t - centre);
    u = l.lift_m;
    ud = l.velocity_m_rad * omega;
    udd = l.pseudo_accel_m_rad2 * omega * omega;
  };
}

/// RK4 at step h on the reduced element driven by In.2's cam at omega; normal force per sample.
std::vector<double> reduced_run(const EngineParameters& e, double cutoff, double h, double omega,
                                double duration, double rate) {
  const ReducedElement el(e.valve_trains[2], cutoff);
  const ReducedElement::Input input = in2_cam(e, omega);
  const int m = el.modes();
  double u, ud, udd;
  input(0.0, u, ud, udd);
  Eigen::VectorXd x = el.equilibrium(u), v = Eigen::VectorXd::Zero(m);
  std::vector<double> out;
  const int per_sample = static_cast<int>(std::lround(1.0 / (rate * h)));
  const int steps = static_cast<int>(std::lround(duration / h));
  for (int s = 0; s <= steps; ++s) {
    const auto f = el.rk4_step(s * h, h, input, x, v);
    if (s % per_sample == 0 && s > 0) out.push_back(f.contact_N[0]);
  }
  return out;
}
}  // namespace

TEST(ReducedElement, RetainsTheReferenceModesBelowTheCutOff) {
  const auto e = rigid_shaft();
  const ReducedElement el(e.valve_trains[2], 4000.0);
  const auto full = element_modes(ValveTrainElement(e.valve_trains[2])).frequencies_hz;
  ASSERT_EQ(el.modes(), 12);
  for (int i = 0; i < el.modes(); ++i)
    EXPECT_NEAR(el.basis().omega_rad_s[i] / (2 * M_PI), full[static_cast<std::size_t>(i)], 1e-6 * full[static_cast<std::size_t>(i)]);
  EXPECT_LT(el.highest_retained_hz(), 4000.0);
}

TEST(ReducedElement, WithEveryModeItReproducesTheReferenceElement) {
  // In.2 at 700 r/min on a rigid shaft over its lift event: the reduced element with all 26
  // modes (RK4, 2 us) against the reference model (CVODE, rtol 1e-8).
  const auto e = rigid_shaft();
  const double omega = 700 * M_PI / 30, duration = 0.055, rate = 20000;
  const auto reduced = reduced_run(e, 1e6, 2e-6, omega, duration, rate);
  ReferenceModel ref(e, {"In.2"}, SpeedProfile::constant(omega, 0.0));
  solver::Settings s;
  s.relative_tolerance = 1e-8;
  auto y = ref.initial_state(0.0);
  std::vector<double> ydot(y.size());
  solver::Integrator integ(ref, 0.0, y, s);
  Sample out;
  double sum_sq = 0, diff_sq = 0, peak_ref = 0, peak_red = 0;
  for (std::size_t k = 0; k < reduced.size(); ++k) {
    const double t = (k + 1) / rate;
    integ.advance(t, y.data(), ydot.data());
    ref.output(t, y.data(), ydot.data(), out);
    // Over the lift event (lash taken up); after the valve seats, the tappet's rattle on the
    // rocker preload is sensitive to any perturbation (README), as it is between tolerances.
    if (out.elements[0].lift_kin_m < 0.2e-3) continue;
    const double fr = out.elements[0].normal_force_N;
    sum_sq += fr * fr;
    diff_sq += (fr - reduced[k]) * (fr - reduced[k]);
    peak_ref = std::max(peak_ref, fr);
    peak_red = std::max(peak_red, reduced[k]);
  }
  const double rms_diff = std::sqrt(diff_sq / sum_sq);
  std::printf("reduced element with every mode: normal force RMS difference %.4f %%, peak %.1f vs %.1f N\n",
              100 * rms_diff, peak_red, peak_ref);
  EXPECT_LT(rms_diff, 0.01);
  EXPECT_NEAR(peak_red / peak_ref, 1.0, 0.005);
}

TEST(ReducedElement, AContactTheRetainedModesDoNotShareIsHeldClosedAndStaysFinite) {
  // Below 2 kHz the seated base keeps no mode of the tappet side on the cam: the cam contact's
  // flexibility is all in the dropped modes (k R = 1 to six digits), so no force balances it
  // open and the Newton's Jacobian is singular (the real-time model went non-finite at 1.3 to
  // 1.7 kHz). Such a contact is held closed; at the default cut-off none is.
  const auto e = rigid_shaft();
  for (const bool seated : {false, true})
    for (int j = 0; j < ReducedElement::kContacts; ++j)
      EXPECT_FALSE(ReducedElement(e.valve_trains[2], 4000.0, seated, true).held_closed(j)) << seated << " " << j;
  const ReducedElement low(e.valve_trains[2], 1500.0, /*seated_base=*/true, /*seat_by_impact=*/true);
  ASSERT_TRUE(low.held_closed(0));
  EXPECT_FALSE(low.held_closed(2));
  const Eigen::VectorXd eta = low.equilibrium(0.0), zero = Eigen::VectorXd::Zero(low.modes());
  Eigen::VectorXd acc(low.modes());
  // The tappet side, massless in the retained coordinates but for the dropped modes' inertia
  // on the input, follows the cam under the rocker return spring's preload (in line from
  // pushrod to cam), wherever the cam is.
  const double preload = e.valve_trains[2].rocker.return_preload_N;
  for (const double u : {-20e-6, 20e-6}) {
    const auto f = low.evaluate(eta.data(), zero.data(), u, 0.0, 0.0, acc.data());
    EXPECT_NEAR(f.contact_N[0], preload, 1e-6 * preload) << u;
  }
  // The cam accelerating away faster than the preload can make that inertia follow: the linear
  // prediction opens the contact. It stays finite, carries no pull, and no correction.
  for (const double u_ddot : {-2e3, 2e3}) {
    const auto f = low.evaluate(eta.data(), zero.data(), 0.0, 0.0, u_ddot, acc.data());
    EXPECT_TRUE(acc.allFinite()) << u_ddot;
    EXPECT_TRUE(f.correction_N.allFinite()) << u_ddot;
    EXPECT_EQ(f.correction_N[0], 0.0) << u_ddot;
    EXPECT_GE(f.contact_N[0], 0.0) << u_ddot;
    if (u_ddot < 0.0) EXPECT_EQ(f.contact_N[0], 0.0) << "the cam accelerating away opens it";
  }
}

TEST(ReducedElement, StaticEquilibriumHoldsTheValveOnItsSeatThroughTheLashTakeUp) {
  // The real-time model's quasi-static start solves each element's statics in the base of its
  // seat's state. With the valve seated and the lash closing, the balance switches contact
  // states between Newton iterates; full steps cycled there without settling (restarts at
  // 84.5-88 deg refused, 1 % of the cycle). Here: across the take-up, in the seated base, a
  // settled balance (modal residual) and the valve's own statics (rocker push plus seat
  // force equal the spring's preload) until the rocker lifts it; in the open base, the valve
  // through its seat exactly where the seated base still carries a seat force.
  const auto e = config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
  const auto& p = e.valve_trains[2];
  const ReducedElement seated(p, 4000.0, true, true), open(p, 4000.0, false, true);
  const double preload = p.spring.preload_N;
  int checked = 0, disagree = 0;
  for (double u = 0.0; u <= 0.6e-3; u += 1e-6) {
    std::vector<double> acc(static_cast<std::size_t>(seated.modes()));
    const std::vector<double> zero(acc.size(), 0.0);
    const Eigen::VectorXd eta = seated.equilibrium(u);
    const auto f = seated.evaluate(eta.data(), zero.data(), u, 0.0, 0.0, acc.data(), ReducedElement::Forces(), 1e-10);
    const double residual = Eigen::Map<Eigen::VectorXd>(acc.data(), seated.modes()).lpNorm<Eigen::Infinity>();
    ASSERT_LT(residual, 1e-2) << "seated base at lift " << u * 1e3 << " mm";
    const bool on_seat = f.contact_N[2] > 0.0;
    if (on_seat) {
      ASSERT_NEAR(f.contact_N[1] + f.contact_N[2], preload, 1.0) << "lift " << u * 1e3 << " mm";
      ++checked;
    }
    std::vector<double> acc_open(static_cast<std::size_t>(open.modes()));
    const std::vector<double> zero_open(acc_open.size(), 0.0);
    const Eigen::VectorXd eta_open = open.equilibrium(u);
    const auto fo = open.evaluate(eta_open.data(), zero_open.data(), u, 0.0, 0.0, acc_open.data(),
                                  ReducedElement::Forces(), 1e-10);
    if (on_seat != (fo.compression_m[2] > 0.0)) ++disagree;
  }
  std::printf("seated through the take-up: %d lifts checked; the bases disagree on the seat at %d of 601\n",
              checked, disagree);
  EXPECT_GT(checked, 100);
  EXPECT_LE(disagree, 2);  // at the crack-open lift only (the two bases' statics differ there by rounding)
}

TEST(ReducedElement, AProbeSetGivesEachOfItsProbes) {
  // measure() takes all of a set's probes in one product; each probe on its own is its
  // definition: weights on the modal state, the input and the contact corrections.
  const auto e = config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
  for (const bool seated : {false, true}) {
    const ReducedElement el(e.valve_trains[2], 4000.0, seated, true);
    const std::vector<ReducedElement::Probe> probes = {
        el.displacement(ValveTrainElement::kTappet), el.displacement(ValveTrainElement::kValveLower),
        el.velocity(ValveTrainElement::kValveLower), el.connection_force(ValveTrainElement::kPushrodSpring),
        el.connection_force(ValveTrainElement::kTappetPushrod)};
    const auto set = ReducedElement::probe_set(probes);
    const int m = el.modes();
    Eigen::VectorXd eta(m), eta_dot(m);
    for (int i = 0; i < m; ++i) {
      eta[i] = 1e-5 * std::sin(1.0 + i);
      eta_dot[i] = 3e-3 * std::cos(2.0 + 0.5 * i);
    }
    const double u = 2.1e-3, u_dot = 0.31, u_ddot = -850.0;
    ReducedElement::Forces f;
    f.correction_N = Eigen::Vector3d(120.0, -35.0, 7.5);
    double out[8];
    el.measure(set, eta.data(), eta_dot.data(), u, u_dot, u_ddot, f, out);
    const auto& ct = el.full().connections()[ValveTrainElement::kCamTappet];
    const double input_force = ct.stiffness * u + ct.damping * u_dot;
    for (std::size_t j = 0; j < probes.size(); ++j) {
      const auto& p = probes[j];
      const double expected = p.on_eta.dot(eta) + p.on_eta_dot.dot(eta_dot) + p.constant + p.on_u * u +
                              p.on_u_dot * u_dot + p.on_u_ddot * u_ddot + p.on_input_force * input_force +
                              p.on_correction.dot(f.correction_N);
      const double scale = p.on_eta.cwiseAbs().dot(eta.cwiseAbs()) + p.on_eta_dot.cwiseAbs().dot(eta_dot.cwiseAbs()) +
                           std::abs(p.constant) + std::abs(p.on_u * u) + std::abs(p.on_u_dot * u_dot) +
                           std::abs(p.on_u_ddot * u_ddot) + std::abs(p.on_input_force * input_force) +
                           p.on_correction.cwiseAbs().dot(f.correction_N.cwiseAbs());
      EXPECT_NEAR(out[j], expected, 1e-13 * scale) << "probe " << j << (seated ? ", seated base" : ", open base");
      EXPECT_GT(std::abs(expected), 1e-6 * scale) << "probe " << j << " carries no signal in this test";
    }
  }
}

TEST(ReducedElement, ATappetOffItsCamDeceleratesAtTheReturnPreloadOverTheTappetSidesMass) {
  // The tappet-free base (the valve seated, the tappet side off its cam) retains the tappet
  // side's rigid motion: flying, it decelerates at the rocker's return preload over the mass of
  // tappet, pushrod and rocker (its inertia at the pushrod cup). Taken from the full element's
  // mass matrix along that motion, not from tappet_side_mass_kg(). (The seated base retains
  // 59 % of that mass: flying there, In.2's tappet decelerated at 64 m/s^2 in the real-time
  // model against the reference's 39, measured.)
  const auto e = config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
  const ValveTrainParameters& p = e.valve_trains[2];
  const ReducedElement free(p, 4000.0, /*seated_base=*/true, /*seat_by_impact=*/true, /*tappet_free=*/true);
  ASSERT_TRUE(free.tappet_free());
  Eigen::VectorXd rigid = Eigen::VectorXd::Zero(free.full().dof_count());
  for (const int dof : {ValveTrainElement::kTappet, ValveTrainElement::kPushrodLower, ValveTrainElement::kPushrodUpper})
    rigid[dof] = 1.0;
  rigid[ValveTrainElement::kRockerAngle] = 1.0 / p.rocker.pushrod_arm_m;
  const double mass = rigid.dot(free.full().mass().cwiseProduct(rigid));
  EXPECT_NEAR(free.tappet_side_mass_kg(), mass, 1e-12 * mass);
  // The elastic modes at rest under the preload (their static share), the rigid one moving
  // up at 0.1 m/s, the cam far below the tappet: only the preload and the 10 N/m support act.
  const Eigen::MatrixXd& phi = free.basis().shapes;
  const Eigen::VectorXd& w = free.basis().omega_rad_s;
  ASSERT_LT(w[0], 2 * M_PI * 5.0) << "the tappet side's rigid motion is the lowest mode";
  Eigen::VectorXd f = Eigen::VectorXd::Zero(free.full().dof_count());
  f[ValveTrainElement::kRockerAngle] = -p.rocker.return_preload_N * p.rocker.pushrod_arm_m;
  f[ValveTrainElement::kValveUpper] = -p.spring.preload_N;
  const int m = free.modes();
  Eigen::VectorXd eta = Eigen::VectorXd::Zero(m), eta_dot = Eigen::VectorXd::Zero(m), acc(m);
  for (int i = 1; i < m; ++i) eta[i] = phi.col(i).dot(f) / (w[i] * w[i]);
  eta_dot[0] = 0.1 / phi(ValveTrainElement::kTappet, 0);
  const auto forces = free.evaluate(eta.data(), eta_dot.data(), -5e-3, 0.0, 0.0, acc.data());
  EXPECT_EQ(forces.contact_N[0], 0.0);
  // The cam through the tappet instead: still no force in this base (the real-time model
  // switches back to the seated one), and the compression reported for that switch.
  Eigen::VectorXd acc_through(m);
  const auto through = free.evaluate(eta.data(), eta_dot.data(), 5e-3, 0.0, 0.0, acc_through.data());
  EXPECT_EQ(through.contact_N[0], 0.0);
  EXPECT_NEAR(through.compression_m[0] - forces.compression_m[0], 1e-2, 1e-9) << "the cam's 10 mm rise";
  EXPECT_TRUE(acc_through.isApprox(acc, 1e-12)) << "the cam reaches the modes only through the contact";
  const double tappet_accel = phi.row(ValveTrainElement::kTappet).dot(acc);
  const double expected = -p.rocker.return_preload_N / mass;
  EXPECT_NEAR(tappet_accel, expected, 0.005 * std::abs(expected));
}

namespace {
/// The height [m] of the valve's first bounce after its closing: the largest lift between the
/// first two touch-downs after the lift's peak, from samples of its displacement.
double first_bounce_m(const std::vector<double>& valve_disp) {
  const auto top = std::max_element(valve_disp.begin(), valve_disp.end());
  auto touch = std::find_if(top, valve_disp.end(), [](double x) { return x <= 0.0; });
  auto off = std::find_if(touch, valve_disp.end(), [](double x) { return x > 2e-6; });
  auto again = std::find_if(off, valve_disp.end(), [](double x) { return x <= 0.0; });
  if (again == valve_disp.end()) return NAN;
  return *std::max_element(off, again);
}
}  // namespace

TEST(ReducedElement, TheValvesBounceOffItsSeatNeedsItsStemAndSeatModes) {
  // In.2 at 700 r/min on a rigid shaft, the seat acting through the residual (the element
  // alone): the first bounce after the closing against the reference model's (CVODE, rtol
  // 1e-8, 100 kHz samples). Below the real-time model's 4 kHz the valve's stem and seat modes
  // (6-11 kHz) are dropped and their part of the landing is quasi-static: the bounce comes out
  // twice too high, which is why the real-time model takes the landing as an impact. Kept to
  // 16 kHz the bounce is the reference's (README, "What does reproduce the landing").
  const auto e = rigid_shaft();
  const double omega = 700 * M_PI / 30, duration = 0.05, rate = 100000, h = 1e-6;
  ReferenceModel ref(e, {"In.2"}, SpeedProfile::constant(omega, 0.0));
  solver::Settings s;
  s.relative_tolerance = 1e-8;
  auto y = ref.initial_state(0.0);
  std::vector<double> ydot(y.size()), reference;
  solver::Integrator integ(ref, 0.0, y, s);
  Sample out;
  for (int k = 1; k <= static_cast<int>(std::lround(duration * rate)); ++k) {
    integ.advance(k / rate, y.data(), ydot.data());
    ref.output(k / rate, y.data(), ydot.data(), out);
    reference.push_back(out.elements[0].valve_disp_m);
  }
  const double bounce_ref = first_bounce_m(reference);
  ASSERT_TRUE(std::isfinite(bounce_ref)) << "the reference's valve did not bounce";
  const ReducedElement::Input input = in2_cam(e, omega);
  const auto bounce = [&](double cutoff_hz) {
    const ReducedElement el(e.valve_trains[2], cutoff_hz);
    const auto probes = ReducedElement::probe_set({el.displacement(ValveTrainElement::kValveLower)});
    double u, ud, udd;
    input(0.0, u, ud, udd);
    Eigen::VectorXd x = el.equilibrium(u), v = Eigen::VectorXd::Zero(el.modes());
    std::vector<double> disp;
    const int per_sample = static_cast<int>(std::lround(1.0 / (rate * h)));
    for (int k = 0; k < static_cast<int>(std::lround(duration / h)); ++k) {
      el.rk4_step(k * h, h, input, x, v);
      if ((k + 1) % per_sample != 0) continue;
      input((k + 1) * h, u, ud, udd);
      Eigen::VectorXd acc(el.modes());
      const auto f = el.evaluate(x.data(), v.data(), u, ud, udd, acc.data());
      double d = 0.0;
      el.measure(probes, x.data(), v.data(), u, ud, udd, f, &d);
      disp.push_back(d);
    }
    return first_bounce_m(disp);
  };
  const double at_4k = bounce(4000.0), at_12k = bounce(12000.0), at_16k = bounce(16000.0);
  std::printf("the valve's first bounce: reference %.1f um; reduced below 4 kHz %.1f um, 12 kHz %.1f um, 16 kHz %.1f um\n",
              1e6 * bounce_ref, 1e6 * at_4k, 1e6 * at_12k, 1e6 * at_16k);
  // Measured 22.1 um; 45.6, 24.3 and 21.3 um (8 kHz 31.7, 20 kHz and every mode 22.1).
  EXPECT_GT(at_4k / bounce_ref, 1.5);
  EXPECT_NEAR(at_16k / bounce_ref, 1.0, 0.06);
  EXPECT_LT(std::abs(at_12k / bounce_ref - 1.0), std::abs(at_4k / bounce_ref - 1.0) / 4);
}

TEST(ReducedElement, ProjectingOntoTheWholeChainKeepsTheContactForces) {
  // The real-time model's landing (valve_landing.h) starts from the open base's state projected
  // on a base with every mode: the chain's physical displacement and velocity, the dropped
  // modes' quasi-static share included, so the contact forces must not jump. They did by 234 N
  // at 0.6 m/s of cam velocity before the projection carried the dropped modes' displacement
  // under the damping of their quasi-static velocity (-G_res C psi u').
  const auto e = config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
  const auto& p = e.valve_trains[2];
  const ReducedElement open(p, 4000.0, false, true), whole(p, 1e9);
  ASSERT_EQ(whole.modes(), whole.full().dof_count());
  const auto to = open.projection_to(whole);
  for (double u : {0.4e-3, 2e-3}) {
    for (int c = 0; c < 4; ++c) {
      // At rest; the cam moving at 0.6 m/s; the shaft accelerating at the cam; modes moving.
      const double u_dot = c == 1 ? -0.6 : 0.0, u_ddot_shaft = c == 2 ? 300.0 : 0.0;
      std::vector<double> acc(static_cast<std::size_t>(open.modes())), eta_dot(acc.size(), 0.0);
      if (c == 3)
        for (std::size_t i = 0; i < eta_dot.size(); ++i) eta_dot[i] = 0.01 * std::sin(1.0 + static_cast<double>(i));
      const Eigen::VectorXd eta = open.equilibrium(u);
      const auto f = open.evaluate(eta.data(), eta_dot.data(), u, u_dot, 1000.0 + u_ddot_shaft, acc.data(),
                                   ReducedElement::Forces(), 1e-10, u_ddot_shaft);
      std::vector<double> x(static_cast<std::size_t>(whole.modes())), v(x.size()), a(x.size());
      ReducedElement::project(to, open.modes(), eta.data(), eta_dot.data(), u, u_dot, 1000.0 + u_ddot_shaft, f, x.data(),
                              v.data());
      const auto g = whole.evaluate(x.data(), v.data(), u, u_dot, 1000.0 + u_ddot_shaft, a.data(),
                                    ReducedElement::Forces(), 1e-10, u_ddot_shaft);
      // The shaft's share of the input's acceleration is matched at half the cut-off in the
      // open base's contacts alone (ReducedElement::kInertiaMatchFraction), not in the
      // projection: there the forces differ by that match (2 N of 650).
      const double tol = c == 2 ? 0.01 * f.contact_N[0] : 1e-6 * f.contact_N[0];
      EXPECT_NEAR(g.contact_N[0], f.contact_N[0], tol) << "cam force, lift " << u * 1e3 << " mm, case " << c;
      EXPECT_NEAR(g.contact_N[1], f.contact_N[1], c == 2 ? 0.01 * f.contact_N[1] : 1e-6 * f.contact_N[1])
          << "lash force, lift " << u * 1e3 << " mm, case " << c;
    }
  }
}
