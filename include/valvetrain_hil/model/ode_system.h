// A first-order ODE system y' = f(t, y) with a sparse Jacobian: what the physics layer hands
// to an integrator (src/solver) without knowing which one.
#pragma once

#include <string>
#include <vector>

namespace valvetrain_hil::model {

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual int size() const = 0;
  /// f(t, y) into ydot. Returns false where f is undefined (NaN met), with a reason.
  virtual bool rhs(double t, const double* y, double* ydot) = 0;
  /// Sparsity of df/dy in compressed-column form (fixed for the run).
  virtual const std::vector<int>& jacobian_column_starts() const = 0;
  virtual const std::vector<int>& jacobian_row_indices() const = 0;
  /// Values of df/dy in the order of the pattern.
  virtual bool jacobian(double t, const double* y, double* values) = 0;
  /// Absolute tolerance per component, scaled to the component's natural size.
  virtual std::vector<double> absolute_tolerances(double relative_tolerance) const = 0;
  /// Longest step that cannot jump over a change of the forcing (0: no limit). An adaptive
  /// solver resting on a quiet stretch would otherwise step clean over the next cam event.
  virtual double max_step_s() const { return 0.0; }
  /// People's name of state component i ("In.2 tappet velocity"), for failure reports.
  virtual std::string describe_state(int i) const { return "state " + std::to_string(i); }
  /// Event functions whose zero crossings the integrator locates and restarts at (contacts
  /// that open or close, for an event-located run). None by default.
  virtual int root_count() const { return 0; }
  virtual void roots(double /*t*/, const double* /*y*/, double* /*g*/) const {}
  /// Why the last rhs() or jacobian() returned false ("" if it did not).
  virtual std::string failure_reason() const { return ""; }
};

}  // namespace valvetrain_hil::model
