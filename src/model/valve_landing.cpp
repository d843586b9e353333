#include "valvetrain_hil/model/valve_landing.h"

#include "modal_kernels.h"

#include "valvetrain_hil/model/modal_flow.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace valvetrain_hil::model {

ValveLanding::ValveLanding(const ValveTrainParameters& p, double cutoff_hz, double steps_per_period,
                           double output_below_hz, bool pushrod_contacts)
    : model_(p, cutoff_hz),
      valve_velocity_(ReducedElement::probe_set({model_.velocity(ValveTrainElement::kValveLower)})),
      // Exact only where the base keeps every mode: a law's force changes nothing in the dropped
      // modes' static share, which the other contacts' balance and the compression would need.
      unilateral_pushrod_(pushrod_contacts && model_.modes() == model_.full().dof_count()) {
  {
    const int connections[kPushrodContacts] = {ValveTrainElement::kTappetPushrod, ValveTrainElement::kPushrodRocker};
    std::vector<ReducedElement::Probe> probes;
    for (int j = 0; j < kPushrodContacts; ++j) {
      const auto& c = model_.full().connections().at(static_cast<std::size_t>(connections[j]));
      const ReducedElement::Probe d = model_.connection_combination(connections[j], 1.0, 0.0);
      const ReducedElement::Probe r = model_.connection_combination(connections[j], 0.0, 1.0);
      pushrod_rows_[j] = d.on_eta;
      probes.push_back(d);
      probes.push_back(r);
      pushrod_laws_[j] = ContactLaw::make(c.stiffness, c.damping, p.spring.preload_N * p.rocker.ratio);
    }
    pushrod_contacts_ = ReducedElement::probe_set(probes);
  }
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
  for (int k = 0; k < kCachedFlows; ++k)
    if (std::abs(h - flows_[k].h) <= 1e-9 * h) {
      flows_[k].used = ++flows_used_;
      return flows_[last_flows_ = k];
    }
  last_flows_ = 0;  // the one used longest ago
  for (int k = 1; k < kCachedFlows; ++k)
    if (flows_[k].used < flows_[last_flows_].used) last_flows_ = k;
  Flows& f = flows_[last_flows_];
  f.used = ++flows_used_;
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
  open_pushrod_contacts(s, s.eta_dot.data(), in);
}

bool ValveLanding::pushrod_contacts_closed(const State& s, const Input& in) const {
  if (!unilateral_pushrod_) return true;
  double d[2 * kPushrodContacts];
  model_.measure(pushrod_contacts_, s.eta.data(), s.eta_dot.data(), in.u, in.u_dot, in.u_ddot, s.forces, d);
  for (int j = 0; j < kPushrodContacts; ++j)
    if (!(evaluate(pushrod_laws_[j], d[2 * j], d[2 * j + 1]).force_N > 0.0)) return false;
  return true;
}

void ValveLanding::open_pushrod_contacts(State& s, const double* eta_dot, const Input& in) const {
  if (!unilateral_pushrod_) return;
  double d[2 * kPushrodContacts];
  model_.measure(pushrod_contacts_, s.eta.data(), eta_dot, in.u, in.u_dot, in.u_ddot, s.forces, d);
  const int m = model_.modes();
  for (int j = 0; j < kPushrodContacts; ++j) {
    const ContactLaw& law = pushrod_laws_[j];
    const double compression = d[2 * j], rate = d[2 * j + 1];
    const double held = law.stiffness_N_m * compression + law.damping_Ns_m * rate;  // what the modes carry
    const double excess = evaluate(law, compression, rate).force_N - held;
    if (excess == 0.0) continue;
    // The connection's force pushes its ends apart, on the modes -row^T F.
    for (int i = 0; i < m; ++i) s.accel[i] -= pushrod_rows_[j][i] * excess;
  }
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
  open_pushrod_contacts(s, v_pred, in);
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
