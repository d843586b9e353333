#include "valvetrain_hil/solver/integrator.h"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace valvetrain_hil::solver {

namespace {
/// Adds the counters of b to a (not the last step and order, which are a's).
void accumulate(Statistics& a, const Statistics& b) {
  a.steps += b.steps;
  a.rhs_evaluations += b.rhs_evaluations;
  a.jacobian_evaluations += b.jacobian_evaluations;
  a.linear_setups += b.linear_setups;
  a.nonlinear_iterations += b.nonlinear_iterations;
  a.nonlinear_failures += b.nonlinear_failures;
  a.error_test_failures += b.error_test_failures;
}
}  // namespace

Method method_from_name(const std::string& n) {
  if (n == "cvode-bdf") return Method::CvodeBdf;
  if (n == "cvode-adams") return Method::CvodeAdams;
  if (n == "erk-fixed") return Method::ErkFixed;
  if (n == "cvode-bdf-dense-dq") return Method::CvodeBdfDenseDq;
  throw std::invalid_argument("integrator '" + n + "' is not one of: cvode-bdf, cvode-adams, erk-fixed, cvode-bdf-dense-dq");
}

const char* method_name(Method m) {
  switch (m) {
    case Method::CvodeBdf: return "cvode-bdf";
    case Method::CvodeAdams: return "cvode-adams";
    case Method::ErkFixed: return "erk-fixed";
    case Method::CvodeBdfDenseDq: return "cvode-bdf-dense-dq";
  }
  return "?";
}

struct Integrator::Impl {
  model::OdeSystem* system = nullptr;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, dky = nullptr, abstol = nullptr;
  SUNMatrix jac = nullptr;
  SUNLinearSolver ls = nullptr;
  void* cvode = nullptr;
  void* erk = nullptr;
  int n = 0;
  std::string last_message;  // from SUNDIALS' error handler
  bool rhs_failed = false;
  bool restart_at_roots = false;
  long events = 0;
  Statistics before_restarts;  // CVodeReInit zeroes CVODE's counters: what came before

  ~Impl() {
    if (cvode) CVodeFree(&cvode);
    if (erk) ERKStepFree(&erk);
    if (ls) SUNLinSolFree(ls);
    if (jac) SUNMatDestroy(jac);
    if (abstol) N_VDestroy(abstol);
    if (dky) N_VDestroy(dky);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  Statistics counters() const;
  double rhs_failed_t = 0.0;

  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    if (self->system->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot))) return 0;
    self->rhs_failed = true;
    self->rhs_failed_t = t;
    return 1;  // recoverable: CVODE retries with a smaller step
  }

  static int jacobian(realtype t, N_Vector y, N_Vector, SUNMatrix j, void* user, N_Vector,
                      N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(user);
    const auto& cols = self->system->jacobian_column_starts();
    const auto& rows = self->system->jacobian_row_indices();
    sunindextype* colptr = SUNSparseMatrix_IndexPointers(j);
    sunindextype* rowval = SUNSparseMatrix_IndexValues(j);
    for (std::size_t i = 0; i < cols.size(); ++i) colptr[i] = cols[i];
    for (std::size_t i = 0; i < rows.size(); ++i) rowval[i] = rows[i];
    return self->system->jacobian(t, N_VGetArrayPointer(y), SUNSparseMatrix_Data(j)) ? 0 : 1;
  }

  static int root(realtype t, N_Vector y, realtype* g, void* user) {
    static_cast<Impl*>(user)->system->roots(t, N_VGetArrayPointer(y), g);
    return 0;
  }

  static void error_handler(int code, const char* module, const char* function, char* msg,
                            void* user) {
    auto* self = static_cast<Impl*>(user);
    char buf[512];
    std::snprintf(buf, sizeof buf, "%s %s (%d): %s", module, function, code, msg);
    self->last_message = buf;
  }

  /// The state component with the largest weighted local error, for failure reports.
  std::string worst_component() const {
    if (!cvode) return "";
    N_Vector ele = N_VClone(y), ewt = N_VClone(y);
    std::string out;
    if (CVodeGetEstLocalErrors(cvode, ele) == CV_SUCCESS && CVodeGetErrWeights(cvode, ewt) == CV_SUCCESS) {
      const double* e = N_VGetArrayPointer(ele);
      const double* w = N_VGetArrayPointer(ewt);
      int worst = 0;
      for (int i = 1; i < n; ++i)
        if (std::abs(e[i] * w[i]) > std::abs(e[worst] * w[worst])) worst = i;
      out = " (largest local error: " + system->describe_state(worst) + ")";
    }
    N_VDestroy(ele);
    N_VDestroy(ewt);
    return out;
  }
};

Integrator::Integrator(model::OdeSystem& system, double t0, const std::vector<double>& y0, Settings s)
    : impl_(std::make_unique<Impl>()), settings_(s) {
  Impl& m = *impl_;
  m.system = &system;
  m.n = system.size();
  if (static_cast<int>(y0.size()) != m.n) throw std::invalid_argument("integrator: y0 size mismatch");
  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(m.n, m.ctx);
  m.dky = N_VNew_Serial(m.n, m.ctx);
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(m.y));
  auto check = [&](int flag, const char* what) {
    if (flag < 0) throw SolverError(std::string(what) + " failed: " + m.last_message, t0, flag);
  };
  if (s.method == Method::ErkFixed) {
    m.erk = ERKStepCreate(&Impl::rhs, t0, m.y, m.ctx);
    if (!m.erk) throw std::runtime_error("ERKStepCreate failed");
    check(ERKStepSetErrHandlerFn(m.erk, &Impl::error_handler, &m), "ERKStepSetErrHandlerFn");
    check(ERKStepSetUserData(m.erk, &m), "ERKStepSetUserData");
    check(ERKStepSetOrder(m.erk, s.erk_order), "ERKStepSetOrder");
    check(ERKStepSetFixedStep(m.erk, s.fixed_step_s), "ERKStepSetFixedStep");
    check(ERKStepSetMaxNumSteps(m.erk, s.max_steps_per_output), "ERKStepSetMaxNumSteps");
    return;
  }
  m.cvode = CVodeCreate(s.method == Method::CvodeAdams ? CV_ADAMS : CV_BDF, m.ctx);
  if (!m.cvode) throw std::runtime_error("CVodeCreate failed");
  check(CVodeSetErrHandlerFn(m.cvode, &Impl::error_handler, &m), "CVodeSetErrHandlerFn");
  check(CVodeInit(m.cvode, &Impl::rhs, t0, m.y), "CVodeInit");
  check(CVodeSetUserData(m.cvode, &m), "CVodeSetUserData");
  const auto atol = system.absolute_tolerances(s.relative_tolerance);
  m.abstol = N_VNew_Serial(m.n, m.ctx);
  std::copy(atol.begin(), atol.end(), N_VGetArrayPointer(m.abstol));
  check(CVodeSVtolerances(m.cvode, s.relative_tolerance, m.abstol), "CVodeSVtolerances");
  check(CVodeSetMaxNumSteps(m.cvode, s.max_steps_per_output), "CVodeSetMaxNumSteps");
  if (system.max_step_s() > 0.0) check(CVodeSetMaxStep(m.cvode, system.max_step_s()), "CVodeSetMaxStep");
  if (s.method == Method::CvodeBdfDenseDq) {
    m.jac = SUNDenseMatrix(m.n, m.n, m.ctx);
    m.ls = SUNLinSol_Dense(m.y, m.jac, m.ctx);
    if (!m.jac || !m.ls) throw std::runtime_error("dense linear solver set-up failed");
    check(CVodeSetLinearSolver(m.cvode, m.ls, m.jac), "CVodeSetLinearSolver");  // no Jacobian: difference quotients
  } else {
    const auto nnz = static_cast<sunindextype>(system.jacobian_row_indices().size());
    m.jac = SUNSparseMatrix(m.n, m.n, nnz, CSC_MAT, m.ctx);
    m.ls = SUNLinSol_KLU(m.y, m.jac, m.ctx);
    if (!m.jac || !m.ls) throw std::runtime_error("KLU linear solver set-up failed");
    check(CVodeSetLinearSolver(m.cvode, m.ls, m.jac), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(m.cvode, &Impl::jacobian), "CVodeSetJacFn");
  }
  if (system.root_count() > 0) {
    check(CVodeRootInit(m.cvode, system.root_count(), &Impl::root), "CVodeRootInit");
    // A located event is a kink of the right-hand side: restart there at order 1.
    m.restart_at_roots = true;
  }
}

Integrator::~Integrator() = default;  // Impl frees SUNDIALS' objects (also when set-up throws)

void Integrator::set_stop_time(double t) {
  if (impl_->cvode) CVodeSetStopTime(impl_->cvode, t);
  if (impl_->erk) ERKStepSetStopTime(impl_->erk, t);
}

void Integrator::advance(double t_out, double* y, double* ydot) {
  Impl& m = *impl_;
  realtype t_reached = 0.0;
  m.rhs_failed = false;
  int flag = m.cvode ? CVode(m.cvode, t_out, m.y, &t_reached, CV_NORMAL)
                     : ERKStepEvolve(m.erk, t_out, m.y, &t_reached, ARK_NORMAL);
  while (flag == CV_ROOT_RETURN && m.cvode) {
    ++m.events;
    if (m.restart_at_roots) {
      accumulate(m.before_restarts, m.counters());
      const int rf = CVodeReInit(m.cvode, t_reached, m.y);
      if (rf < 0) throw SolverError("CVodeReInit failed at an event: " + m.last_message, t_reached, rf);
    }
    flag = CVode(m.cvode, t_out, m.y, &t_reached, CV_NORMAL);
  }
  if (flag < 0) {
    std::string what = "integration failed at t = " + std::to_string(t_reached) + " s: ";
    if (m.rhs_failed) what += "the right-hand side failed: " + m.system->failure_reason() + "; ";
    what += m.last_message + m.worst_component();
    throw SolverError(what, t_reached, flag);
  }
  std::copy(N_VGetArrayPointer(m.y), N_VGetArrayPointer(m.y) + m.n, y);
  // y' from the right-hand side at the interpolated y: the interpolant's own derivative is an
  // order less accurate (and first order right after a restart); measured 0.35 % RMS (6 % of
  // the RMS at peaks) on the valve acceleration at 1100 r/min.
  if (!m.system->rhs(t_reached, y, ydot))
    throw SolverError("the right-hand side failed at an output: " + m.system->failure_reason(),
                      t_reached, -1);
}

Statistics Integrator::statistics() const {
  Statistics s = impl_->counters();
  accumulate(s, impl_->before_restarts);
  s.located_events = impl_->events;
  return s;
}

Statistics Integrator::Impl::counters() const {
  const Impl& m = *this;
  Statistics s;
  if (m.cvode) {
    CVodeGetNumSteps(m.cvode, &s.steps);
    CVodeGetNumRhsEvals(m.cvode, &s.rhs_evaluations);
    CVodeGetNumJacEvals(m.cvode, &s.jacobian_evaluations);
    CVodeGetNumLinSolvSetups(m.cvode, &s.linear_setups);
    CVodeGetNumNonlinSolvIters(m.cvode, &s.nonlinear_iterations);
    CVodeGetNumNonlinSolvConvFails(m.cvode, &s.nonlinear_failures);
    CVodeGetNumErrTestFails(m.cvode, &s.error_test_failures);
    CVodeGetLastStep(m.cvode, &s.last_step_s);
    CVodeGetLastOrder(m.cvode, &s.last_order);
  } else {
    ERKStepGetNumSteps(m.erk, &s.steps);
    long fe = 0;
    ERKStepGetNumRhsEvals(m.erk, &fe);
    s.rhs_evaluations = fe;
    ERKStepGetLastStep(m.erk, &s.last_step_s);
    s.last_order = m.erk ? 4 : 0;
  }
  return s;
}

}  // namespace valvetrain_hil::solver
