#include "valvetrain_hil/model/valve_landing.h"

#include "modal_kernels.h"

#include "valvetrain_hil/model/modal_flow.h"

#include <algorithm>
#include <cmath>

namespace valvetrain_hil::model {

ValveLanding::ValveLanding(const ValveTrainParameters& p, double cutoff_hz, double steps_per_period,
                           double output_below_hz)
    : model_(p, cutoff_hz), valve_velocity_(ReducedElement::probe_set({model_.velocity(ValveTrainElement::kValveLower)})) {
  const auto& omega = model_.basis().omega_rad_s;
  while (output_modes_ < omega.size() && omega[output_modes_] < 2 * M_PI * output_below_hz) ++output_modes_;
  const double c = model_.coupling_damping_bound();
  max_substep_ = 1.0 / (steps_per_period * model_.highest_retained_hz());
  if (c > 0.0) max_substep_ = std::min(max_substep_, 1.0 / c);
  const int m = model_.modes();
  for (Flows& f : flows_)
    for (ModalVector* v : {&f.xx, &f.xv, &f.vx, &f.vv, &f.half_kick, &f.inverse_mass}) v->setZero(m);
}

int ValveLanding::substeps(double h) const {
  return std::max(1, static_cast<int>(std::ceil(h / max_substep_ - 1e-9)));
}

const ValveLanding::Flows& ValveLanding::flows_for(double h) {
  for (int k : {last_flows_, 1 - last_flows_})
    if (std::abs(h - flows_[k].h) <= 1e-9 * h) return flows_[last_flows_ = k];
  Flows& f = flows_[last_flows_ = 1 - last_flows_];
  f.h = h;
  const auto& omega2 = model_.modal_stiffness();
  const ModalVector damping = model_.modal_damping_diagonal();
  for (int i = 0; i < model_.modes(); ++i) {  // the matched scheme, the stiffness in the kicks
    const auto k = ModalFlow::kicked(omega2[i], damping[i], h, true, true);
    f.xx[i] = k.flow.xx;
    f.xv[i] = k.flow.xv;
    f.vx[i] = k.flow.vx;
    f.vv[i] = k.flow.vv;
    f.half_kick[i] = k.half_kick;
    f.inverse_mass[i] = k.inverse_mass;
  }
  return f;
}

void ValveLanding::start(State& s, const ReducedElementProjection& from_base, int from_modes, const double* eta,
                         const double* eta_dot, const Forces& from_forces, const Input& in) const {
  const int m = model_.modes();
  s.eta.resize(m);
  s.eta_dot.resize(m);
  s.accel.resize(m);
  ReducedElement::project(from_base, from_modes, eta, eta_dot, in.u, in.u_dot, in.u_ddot, from_forces, s.eta.data(),
                          s.eta_dot.data());
  s.forces = model_.coupling(s.eta.data(), s.eta_dot.data(), in.u, in.u_dot, in.u_ddot, s.accel.data(), true,
                             Forces(), in.u_ddot_shaft);
}

void ValveLanding::substep(State& s, double h, const Input& in) {
  const Flows& f = flows_for(h);
  const int m = model_.modes();
  // The damping between modes is taken at the predicted velocity (as the real-time model's step).
  double v_pred[ReducedElement::kMaxModes];
  kernels::kick_and_flow(m, f.xx.data(), f.xv.data(), f.vx.data(), f.vv.data(), f.half_kick.data(), s.accel.data(),
                         s.eta.data(), s.eta_dot.data(), v_pred);
  s.forces = model_.coupling(s.eta.data(), v_pred, in.u, in.u_dot, in.u_ddot, s.accel.data(), true, s.forces,
                             in.u_ddot_shaft);
  kernels::closing_kick(m, f.half_kick.data(), s.accel.data(), s.eta_dot.data());
}

double ValveLanding::valve_velocity(const State& s, const Input& in) const {
  double v = 0.0;
  model_.measure(valve_velocity_, s.eta.data(), s.eta_dot.data(), in.u, in.u_dot, in.u_ddot, s.forces, &v);
  return v;
}

double ValveLanding::valve_acceleration(const State& s, const Input& in) const {
  const double* inverse_mass = flows_[last_flows_].h > 0.0 ? flows_[last_flows_].inverse_mass.data() : nullptr;
  return model_.valve_accel_from_coupling(s.eta.data(), s.eta_dot.data(), s.accel.data(), true, in.u_ddot,
                                          inverse_mass, output_modes_);
}

double ValveLanding::valve_velocity_ahead(const State& s, double ahead, const Input& in, State& scratch) {
  scratch = s;
  const int n = substeps(ahead);
  const double hs = ahead / n;
  Input at = in;
  for (int k = 1; k <= n; ++k) {
    // Over half a step the lift and the shaft's motion at the cam are smooth: their parabola.
    const double tau = k * hs;
    at.u = in.u + tau * (in.u_dot + 0.5 * tau * in.u_ddot);
    at.u_dot = in.u_dot + tau * in.u_ddot;
    substep(scratch, hs, at);
  }
  return valve_velocity(scratch, at);
}

}  // namespace valvetrain_hil::model
