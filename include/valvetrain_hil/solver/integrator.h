// Time integration of a model::OdeSystem with SUNDIALS: CVODE (BDF or Adams, Newton with the
// system's sparse Jacobian and KLU) or ARKODE's explicit Runge-Kutta at a fixed step. Nothing
// is printed from inside the solver: SUNDIALS' messages go to our handler and come back as a
// SolverError carrying the time and the offending state.
#pragma once

#include "valvetrain_hil/model/ode_system.h"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace valvetrain_hil::solver {

/// CvodeBdfDenseDq: BDF with a dense matrix and CVODE's difference-quotient Jacobian, the
/// set-up a first user would write (make bench compares it with ours: sparse analytic
/// Jacobian, KLU).
enum class Method { CvodeBdf, CvodeAdams, ErkFixed, CvodeBdfDenseDq };

/// "cvode-bdf", "cvode-adams", "erk-fixed", "cvode-bdf-dense-dq"; throws std::invalid_argument
/// naming the choices.
Method method_from_name(const std::string& name);
const char* method_name(Method m);

struct Settings {
  Method method = Method::CvodeBdf;
  double relative_tolerance = 1e-6;
  long max_steps_per_output = 200000;
  double fixed_step_s = 1e-6;  ///< ErkFixed only
  int erk_order = 4;           ///< ErkFixed only
};

struct Statistics {
  long steps = 0, rhs_evaluations = 0, jacobian_evaluations = 0, linear_setups = 0,
       nonlinear_iterations = 0, nonlinear_failures = 0, error_test_failures = 0;
  double last_step_s = 0.0;
  int last_order = 0;
  long located_events = 0;  ///< roots found (event-located runs)
};

class SolverError : public std::runtime_error {
 public:
  SolverError(const std::string& what, double time_s, int flag)
      : std::runtime_error(what), time_s_(time_s), flag_(flag) {}
  double time_s() const { return time_s_; }
  int flag() const { return flag_; }

 private:
  double time_s_;
  int flag_;
};

class Integrator {
 public:
  Integrator(model::OdeSystem& system, double t0, const std::vector<double>& y0, Settings s);
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  /// Advances to t_out and returns y(t_out) and y'(t_out) (interpolated from the solver's own
  /// steps, which are not limited by the output grid).
  /// @throws SolverError with the time reached and the worst state component.
  void advance(double t_out, double* y, double* ydot);
  /// Integration will not step past t (a speed-profile breakpoint, the end of a tick).
  void set_stop_time(double t);
  Statistics statistics() const;
  const Settings& settings() const { return settings_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Settings settings_;
};

}  // namespace valvetrain_hil::solver
