// Reference model: the analytic Jacobian entry by entry against central differences at
// several states (contacts open and closed), the quasi-static limit against the spring
// force, and the initial state being an equilibrium.
#include "valvetrain_hil/model/reference_model.h"

#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/solver/integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace valvetrain_hil;
using namespace valvetrain_hil::model;

namespace {
EngineParameters shipped() {
  return config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
}

/// Dense Jacobian from the model's sparse values.
Eigen::MatrixXd dense_jacobian(ReferenceModel& m, double t, const std::vector<double>& y) {
  std::vector<double> v(m.jacobian_row_indices().size());
  EXPECT_TRUE(m.jacobian(t, y.data(), v.data()));
  const int n = m.size();
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(n, n);
  const auto& cols = m.jacobian_column_starts();
  const auto& rows = m.jacobian_row_indices();
  for (int c = 0; c < n; ++c)
    for (int k = cols[c]; k < cols[c + 1]; ++k) j(rows[k], c) = v[k];
  return j;
}

void check_jacobian(ReferenceModel& m, double t, const std::vector<double>& y, const char* label) {
  const Eigen::MatrixXd ja = dense_jacobian(m, t, y);
  const int n = m.size();
  std::vector<double> yp = y, fp(n), fm(n);
  const auto atol = m.absolute_tolerances(1.0);  // natural sizes of the components
  int checked = 0;
  for (int c = 0; c < n; ++c) {
    const double h = 1e-6 * std::max(std::abs(y[c]), atol[c]);
    yp[c] = y[c] + h;
    ASSERT_TRUE(m.rhs(t, yp.data(), fp.data()));
    yp[c] = y[c] - h;
    ASSERT_TRUE(m.rhs(t, yp.data(), fm.data()));
    yp[c] = y[c];
    for (int r = 0; r < n; ++r) {
      const double fd = (fp[r] - fm[r]) / (2 * h);
      const double scale = std::abs(fd) + std::abs(ja(r, c));
      if (scale == 0.0) continue;
      // Central differences are exact to O(h^2) on smooth parts; contacts at a kink of the
      // law (the clip at zero force) are avoided by the states chosen.
      EXPECT_NEAR(ja(r, c), fd, 1e-4 * scale + 1e-6 * ja.row(r).cwiseAbs().maxCoeff())
          << label << ": d(" << m.describe_state(r) << ")/d(" << m.describe_state(c) << ")";
      ++checked;
    }
  }
  EXPECT_GT(checked, 100) << label;
}
}  // namespace

TEST(ReferenceModel, InitialStateIsAnEquilibrium) {
  ReferenceModel m(shipped(), {"In.2", "Ex.2"}, SpeedProfile::constant(0.0, 2.4));
  const auto y = m.initial_state(0.0);
  std::vector<double> ydot(m.size());
  ASSERT_TRUE(m.rhs(0.0, y.data(), ydot.data()));
  // At rest with the cam standing still: every acceleration below 1 mg (Newton stops at
  // 0.1 pm steps; against 1e8 N/m contacts that leaves micronewtons on gram masses).
  for (int i = m.position_count(); i < 2 * m.position_count(); ++i)
    EXPECT_NEAR(ydot[i], 0.0, 0.01) << m.describe_state(i);
}

TEST(ReferenceModel, JacobianMatchesFiniteDifferencesContactsClosed) {
  // In.2 near its nose (all chain contacts closed, valve off its seat), Ex.2 on the base
  // circle (lash open, valve seated), with velocities from a perturbed equilibrium.
  ReferenceModel m(shipped(), {"In.2", "Ex.2"}, SpeedProfile::constant(100.0, 2.3));
  auto y = m.initial_state(0.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto scale = m.absolute_tolerances(1.0);
  for (int i = m.position_count(); i < 2 * m.position_count(); ++i) y[i] += 0.01 * scale[i] * u(rng);
  check_jacobian(m, 0.0, y, "closed");
}

TEST(ReferenceModel, JacobianMatchesFiniteDifferencesTappetOffTheCam) {
  // Lift the tappet of In.2 clear of the cam (contact open): the cam contact contributes
  // nothing, the chain above it still closed.
  ReferenceModel m(shipped(), {"In.2"}, SpeedProfile::constant(100.0, 2.3));
  auto y = m.initial_state(0.0);
  const int nq = m.position_count();
  // Move every element DOF up by 5 um: the cam contact opens, the chain keeps its compression.
  const int element_dofs = 7 + shipped().valve_trains[2].spring.elements - 1;
  for (int i = nq - element_dofs; i < nq; ++i) y[i] += 5e-6;
  check_jacobian(m, 0.0, y, "open");
}

TEST(ReferenceModel, QuasiStaticNormalForceIsTheSpringForceThroughTheRatio) {
  // Very low speed: cam normal force = ratio x (preload + rate x valve lift) within 1 %
  // outside the lash take-up (plus the rocker return preload, 10 N at the pushrod).
  const auto e = shipped();
  const double omega = 0.2;  // rad/s
  ReferenceModel m(e, {"In.2"}, SpeedProfile::constant(omega, 2.05));
  solver::Settings s;
  s.relative_tolerance = 1e-7;
  auto y = m.initial_state(0.0);
  solver::Integrator integ(m, 0.0, y, s);
  std::vector<double> ydot(y.size());
  Sample out;
  const auto& p = e.valve_trains[2];
  int checked = 0;
  for (int k = 1; k <= 40; ++k) {
    const double t = 0.05 * k;  // 0.01 rad of cam per sample, up the opening flank
    integ.advance(t, y.data(), ydot.data());
    m.output(t, y.data(), ydot.data(), out);
    const auto& el = out.elements[0];
    if (el.valve_disp_m < 0.5e-3) continue;
    const double expected = p.rocker.ratio * (p.spring.preload_N + p.spring.rate_N_m * el.valve_disp_m) +
                            p.rocker.return_preload_N;
    EXPECT_NEAR(el.normal_force_N / expected, 1.0, 0.01) << "t = " << t;
    EXPECT_NEAR(el.spring_force_N, p.spring.preload_N + p.spring.rate_N_m * el.valve_disp_m,
                0.01 * el.spring_force_N);
    ++checked;
  }
  EXPECT_GT(checked, 10);
}
