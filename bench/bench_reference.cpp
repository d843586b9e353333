// make bench, reference model: the default engine, all eight elements, 1100 r/min, default
// tolerances, each integrator side by side in one run (this machine is shared and noisy:
// compare ratios, not absolute times). Writes the "reference" object of bench/results.json.
#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/reference_model.h"
#include "valvetrain_hil/solver/integrator.h"

#include <Eigen/Eigenvalues>
#include "results_file.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

using namespace valvetrain_hil;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  const std::string config = argc > 1 ? argv[1] : "config/engine_4cyl_diesel.yaml";
  const std::string results = argc > 2 ? argv[2] : "bench/results.json";
  const double duration = argc > 3 ? std::atof(argv[3]) : 0.01;
  const auto engine = config::load_engine_file(config).engine;
  const double omega = 1100.0 * M_PI / 30.0;
  const auto speed = model::SpeedProfile::constant(omega, 0.0);

  nlohmann::json out;
  double erk_step = 1e-9;
  out["scenario"] = {{"config", config}, {"elements", engine.active_elements}, {"cam_rpm", 1100},
                     {"simulated_s", duration}, {"relative_tolerance", 1e-6}};
  {
    // Cost of one right-hand side and one Jacobian at the initial state.
    model::ReferenceModel m(engine, engine.active_elements, speed);
    const auto y = m.initial_state(0.0);
    std::vector<double> ydot(y.size()), jv(m.jacobian_row_indices().size());
    const int n = 2000;
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) m.rhs(1e-6 * i, y.data(), ydot.data());
    const double rhs_s = seconds_since(t0) / n;
    t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n / 10; ++i) m.jacobian(1e-6 * i, y.data(), jv.data());
    const double jac_s = seconds_since(t0) / (n / 10);
    // Stability limit of an explicit step: the Jacobian's largest eigenvalue magnitude
    // (4th-order ERK is stable to |h lambda| ~ 2.7 near the negative real axis).
    Eigen::MatrixXd jd = Eigen::MatrixXd::Zero(m.size(), m.size());
    m.jacobian(0.0, y.data(), jv.data());
    const auto& cols = m.jacobian_column_starts();
    const auto& rows = m.jacobian_row_indices();
    for (int c = 0; c < m.size(); ++c)
      for (int k = cols[c]; k < cols[c + 1]; ++k) jd(rows[k], c) = jv[k];
    const double lambda_max = Eigen::EigenSolver<Eigen::MatrixXd>(jd, false).eigenvalues().cwiseAbs().maxCoeff();
    erk_step = 0.9 * 2.7 / lambda_max;
    out["jacobian_spectral_radius_1_s"] = lambda_max;
    std::printf("largest |eigenvalue| of the Jacobian %.3g 1/s: explicit stable step %.3g s\n", lambda_max, erk_step);
    out["states"] = m.size();
    out["jacobian_nonzeros"] = jv.size();
    out["rhs_cost_us"] = rhs_s * 1e6;
    out["jacobian_cost_us"] = jac_s * 1e6;
    std::printf("reference model: %d states, %zu Jacobian nonzeros; one RHS %.1f us, one Jacobian %.1f us\n",
                m.size(), jv.size(), rhs_s * 1e6, jac_s * 1e6);
  }
  std::printf("%-12s %12s %10s %12s %14s %12s\n", "integrator", "wall [s]", "RTF", "steps/s", "RHS evals/s", "Jac evals/s");
  for (const auto method : {solver::Method::CvodeBdf, solver::Method::CvodeAdams, solver::Method::ErkFixed}) {
    model::ReferenceModel m(engine, engine.active_elements, speed);
    solver::Settings s;
    s.method = method;
    s.relative_tolerance = 1e-6;
    s.fixed_step_s = erk_step;
    s.max_steps_per_output = 10000000;
    // The explicit scheme runs a hundredth of the time span: its step is set by the stiffest
    // (overdamped) FE modes, not by accuracy.
    const double span = method == solver::Method::ErkFixed ? duration / 100 : duration;
    auto y = m.initial_state(0.0);
    std::vector<double> ydot(y.size());
    nlohmann::json r;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      solver::Integrator integ(m, 0.0, y, s);
      const int samples = static_cast<int>(std::lround(span * 20000));
      for (int k = 1; k <= samples; ++k) integ.advance(k / 20000.0, y.data(), ydot.data());
      const double wall = seconds_since(t0);
      const auto st = integ.statistics();
      r = {{"wall_s", wall}, {"simulated_s", span}, {"real_time_factor", span / wall},
           {"steps_per_simulated_s", st.steps / span},
           {"rhs_evaluations_per_simulated_s", st.rhs_evaluations / span},
           {"jacobian_evaluations_per_simulated_s", st.jacobian_evaluations / span},
           {"linear_setups_per_simulated_s", st.linear_setups / span}};
      if (method == solver::Method::ErkFixed) r["fixed_step_s"] = s.fixed_step_s;
      std::printf("%-12s %12.2f %10.3g %12.3g %14.3g %12.3g\n", solver::method_name(method), wall,
                  span / wall, st.steps / span, st.rhs_evaluations / span,
                  st.jacobian_evaluations / span);
    } catch (const std::exception& e) {
      r = {{"failed", e.what()}};
      std::printf("%-12s failed: %s\n", solver::method_name(method), e.what());
    }
    out["integrators"][solver::method_name(method)] = r;
    out[solver::method_name(method)] = r;  // reference.<integrator>.real_time_factor
  }
  write_bench_object(results, "reference", out);
  return 0;
}
