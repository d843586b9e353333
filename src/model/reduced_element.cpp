#include "valvetrain_hil/model/reduced_element.h"

#include "modal_kernels.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace valvetrain_hil::model {

namespace {
constexpr int kConn[ReducedElement::kContacts] = {ValveTrainElement::kCamTappet,
                                                  ValveTrainElement::kRockerValve,
                                                  ValveTrainElement::kValveSeat};
}

ReducedElement::ReducedElement(const ValveTrainParameters& p, double cutoff_hz, bool seated_base, bool seat_by_impact,
                               bool tappet_free)
    : full_(p) {
  if (tappet_free && !seated_base)
    throw std::invalid_argument("ReducedElement: a tappet-free base is a seated one (the valve on its seat)");
  const int n = full_.dof_count();
  const Eigen::MatrixXd m = full_.mass().asDiagonal();
  auto closed = full_.valve_open_set();  // cam, tappet-pushrod, pushrod-rocker, lash closed
  // Seated: the valve on its seat and the rocker off its tip (the lash open), the state of
  // the base circle. (Every contact closed instead makes the lash's removal nearly singular:
  // its static flexibility lies almost all in the dropped modes, 1 - k R ~ 0; measured.)
  closed[ValveTrainElement::kValveSeat] = seated_base;
  closed[ValveTrainElement::kRockerValve] = !seated_base;
  in_base_[1] = !seated_base;
  in_base_[2] = seated_base;
  closed[ValveTrainElement::kCamTappet] = !tappet_free;
  in_base_[0] = !tappet_free;
  has_law_[0] = !tappet_free;
  has_law_[2] = seated_base || !seat_by_impact;  // the open base's seat by impacts only
  Eigen::MatrixXd k = full_.stiffness(closed);
  const Eigen::MatrixXd c = full_.damping(closed);
  if (tappet_free) k(ValveTrainElement::kTappet, ValveTrainElement::kTappet) += kFreeTappetSupport_N_m;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, kContacts);
  const double f0 = p.spring.preload_N, ratio = p.rocker.ratio;
  const double refs[kContacts] = {f0 * ratio, f0, f0};
  for (int j = 0; j < kContacts; ++j) {
    const auto& conn = full_.connections()[static_cast<std::size_t>(kConn[j])];
    for (const auto& [dof, a] : conn.a) b(dof, j) = a;
    laws_[j] = ContactLaw::make(conn.stiffness, conn.damping, refs[j]);
    gap_[j] = conn.gap;
    input_coeff_[j] = conn.a_input;
  }
  // The closed cam spring's force k u + c u' (none in the tappet-free base: the input reaches
  // it only through the cam contact's compression).
  k_ct_ = tappet_free ? 0.0 : full_.connections()[ValveTrainElement::kCamTappet].stiffness;
  c_ct_ = tappet_free ? 0.0 : full_.connections()[ValveTrainElement::kCamTappet].damping;
  basis_ = modal_reduction(m, k, cutoff_hz, b);
  if (modes() > kMaxModes) {
    char msg[200];
    std::snprintf(msg, sizeof msg, "cut-off %g Hz keeps %d modes of a valve train, more than the %d the real-time model holds",
                  cutoff_hz, modes(), kMaxModes);
    throw std::invalid_argument(msg);
  }
  const Eigen::MatrixXd& phi = basis_.shapes;
  shapes_ = phi;
  phi_t_b_ = phi.transpose() * b;
  modal_damping_ = phi.transpose() * c * phi;
  modal_damping_ = 0.5 * (modal_damping_ + modal_damping_.transpose()).eval();  // exactly symmetric
  modal_damping_coupling_ = modal_damping_;
  modal_damping_coupling_.diagonal().setZero();
  omega2_ = basis_.omega_rad_s.cwiseAbs2();
  Eigen::VectorXd f_const = Eigen::VectorXd::Zero(n), e_t = Eigen::VectorXd::Zero(n);
  f_const[ValveTrainElement::kValveUpper] = -f0;
  f_const[ValveTrainElement::kRockerAngle] = -p.rocker.return_preload_N * p.rocker.pushrod_arm_m;
  e_t[ValveTrainElement::kTappet] = 1.0;  // the closed cam spring pulls the tappet toward u
  modal_const_ = phi.transpose() * f_const;
  modal_input_ = phi.transpose() * e_t;
  // Residual (dropped-mode) static response to the constant, input and contact loads.
  const Eigen::MatrixXd g_res = basis_.dropped_flexibility();
  g_res_b_ = g_res * b;
  g_res_const_ = g_res * f_const;
  g_res_input_ = g_res * e_t;
  const Eigen::VectorXd psi = g_res_input_ * k_ct_;  // dropped modes' static share per unit u
  // Their inertia on it, to first order in w^2: -G_res M psi u'' (sum over the dropped modes d
  // of phi_d phi_d^T / w_d^4). The shaft's vibration at the cam lies near the cut-off, where a
  // dropped mode's dynamic share is 1 / (1 - w^2 / w_d^2) times that (the tappet on its cam,
  // 6.6 kHz, at 3.8 kHz: 1.5; the eight-element shaft-element mode there came 1.05 % high).
  // For the shaft's share of u'' each term is taken at w0 instead, phi_d phi_d^T /
  // (w_d^2 (w_d^2 - w0^2)): exact at w0 and at rest, more of that share near the cut-off, the
  // lower modes' overstated the more the higher w0 (kInertiaMatchFraction, chosen by the
  // modes it gives). The cam profile's share, its harmonics far below, keeps the first order
  // (matched too, the eight-element peaks rose: In.1 at 1100 r/min +4.0 -> +6.5 %, measured).
  g_res_inertia_ = -(g_res * (m * psi));
  {
    const double w0 = 2 * M_PI * kInertiaMatchFraction * cutoff_hz;
    Eigen::MatrixXd matched = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index d = 0; d < basis_.dropped_omega2.size(); ++d) {
      const double w2 = basis_.dropped_omega2[d];
      matched += basis_.dropped_shapes.col(d) * basis_.dropped_shapes.col(d).transpose() / (w2 * (w2 - w0 * w0));
    }
    res_inertia_shaft_ = b.transpose() * (-(matched * (e_t * k_ct_)) - g_res_inertia_);
  }
  // The dropped modes' quasi-static velocity psi u' is damped too (C is not proportional):
  // its force loads the retained modes and, through the residual, the contacts. Without it
  // the force is ~8 % low on the opening flank and high on the closing one (measured).
  modal_input_rate_ = -(phi.transpose() * (c * psi));
  g_res_damping_ = -(g_res * (c * psi));
  res_damping_ = b.transpose() * g_res_damping_;
  psi_ = psi;
  res_inertia_ = b.transpose() * g_res_inertia_;
  valve_input_accel_ = g_res_input_[ValveTrainElement::kValveLower] * k_ct_;
  residual_ = basis_.residual_flexibility;
  for (int j = 0; j < kContacts; ++j)
    held_[j] = in_base_[j] && 1.0 - laws_[j].stiffness_N_m * residual_(j, j) < kHeldRetainedShare;
  res_const_ = b.transpose() * g_res_const_;
  res_input_ = b.transpose() * g_res_input_;
  balance_lane(balance_, 0);
  valve_row_ = phi.row(ValveTrainElement::kValveLower).transpose();
  valve_row_damping_ = -valve_row_.cwiseProduct(modal_damping_.diagonal());
  valve_row_stiffness_ = valve_row_.cwiseProduct(omega2_);
}

ReducedElement::Forces ReducedElement::evaluate(const double* eta, const double* eta_dot, double u,
                                                double u_dot, double u_ddot, double* eta_ddot,
                                                const Forces& warm, double tolerance_N, double u_ddot_shaft) const {
  return evaluate_impl(eta, eta_dot, u, u_dot, u_ddot, eta_ddot, warm, tolerance_N, u_ddot_shaft, true, true);
}

ReducedElement::Forces ReducedElement::coupling(const double* eta, const double* eta_dot, double u,
                                                double u_dot, double u_ddot, double* coupling,
                                                bool with_own_stiffness, const Forces& warm, double u_ddot_shaft) const {
  return evaluate_impl(eta, eta_dot, u, u_dot, u_ddot, coupling, warm, kNewtonTolerance_N, u_ddot_shaft,
                       with_own_stiffness, false);
}

void ReducedElement::balance_inputs(const double* eta, const double* eta_dot, double u, double u_dot, double u_ddot,
                                    double u_ddot_shaft, const Forces& warm, ContactBalanceState& s, int lane) const {
  double d[kContacts], r[kContacts];
  kernels::contact_projections(phi_t_b_.data(), modes(), eta, eta_dot, d, r);
  for (int j = 0; j < kContacts; ++j) {
    s.projection[j][lane] = d[j];
    s.projection_rate[j][lane] = r[j];
    s.g[j][lane] = warm.correction_N[j];
  }
  s.u[lane] = u;
  s.u_dot[lane] = u_dot;
  s.u_ddot[lane] = u_ddot;
  s.u_ddot_shaft[lane] = u_ddot_shaft;
}

void ReducedElement::balance_lane(ContactBalanceLanes& p, int lane) const {
  p.k_in[lane] = k_ct_;
  p.c_in[lane] = c_ct_;
  for (int i = 0; i < kContacts; ++i) {
    for (int j = 0; j < kContacts; ++j) p.r[i][j][lane] = residual_(i, j);
    const ContactLaw& law = laws_[i];
    p.k[i][lane] = law.stiffness_N_m;
    p.c[i][lane] = law.damping_Ns_m;
    p.w[i][lane] = law.width_m;
    p.inv_2w[i][lane] = law.width_m > 0.0 ? 1.0 / (2.0 * law.width_m) : 0.0;
    p.gap[i][lane] = gap_[i];
    p.in_base[i][lane] = in_base_[i] ? 1.0 : 0.0;
    p.held[i][lane] = held_[i] ? 1.0 : 0.0;
    p.has_law[i][lane] = has_law_[i] ? 1.0 : 0.0;
    // The residual part quasi-static: the dropped modes' static share of the constant loads and
    // the input, their inertia to first order (the shaft's share matched), their damping.
    p.d_const[i][lane] = res_const_[i] - gap_[i];
    p.d_f[i][lane] = res_input_[i];
    p.d_u[i][lane] = input_coeff_[i];
    p.d_u_dot[i][lane] = res_damping_[i];
    p.d_u_ddot[i][lane] = res_inertia_[i];
    p.d_shaft[i][lane] = res_inertia_shaft_[i];
    p.rate_u_dot[i][lane] = res_input_[i] * k_ct_ + input_coeff_[i];
  }
}

void ReducedElement::accelerations(const double* eta, const double* eta_dot, double u, double u_dot, const double* g,
                                   double* eta_ddot, bool own_stiffness, bool own_damping) const {
  const double f_in = k_ct_ * u + c_ct_ * u_dot;
  kernels::modal_accelerations(modes(), modal_const_.data(), modal_input_.data(), f_in, modal_input_rate_.data(), u_dot,
                               phi_t_b_.data(), g, own_damping ? modal_damping_.data() : modal_damping_coupling_.data(),
                               eta_dot, own_stiffness ? omega2_.data() : nullptr, eta, eta_ddot);
}

ReducedElement::Forces ReducedElement::evaluate_impl(const double* eta, const double* eta_dot,
                                                     double u, double u_dot, double u_ddot,
                                                     double* eta_ddot, const Forces& warm,
                                                     double tolerance_N, double u_ddot_shaft,
                                                     bool own_stiffness, bool own_damping) const {
  // Corrections g (actual force minus the base model's linear force) from g = F(d_lin - R g):
  // Newton on three unknowns from the previous evaluation's answer, in lane 0 of the balance
  // the real-time model solves four elements at a time.
  ContactBalanceState s;
  balance_inputs(eta, eta_dot, u, u_dot, u_ddot, u_ddot_shaft, warm, s, 0);
  solve_contact_balance(balance_, s, tolerance_N, kNewtonIterations);
  const Forces out = forces_of(s, 0);
  accelerations(eta, eta_dot, u, u_dot, out.correction_N.data(), eta_ddot, own_stiffness, own_damping);
  return out;
}

ReducedElement::Forces ReducedElement::rk4_step(double t, double h, const Input& input,
                                                Eigen::VectorXd& x, Eigen::VectorXd& v) const {
  const Eigen::Index m = x.size();
  Eigen::VectorXd a(m), k2(m), k3(m), k4(m);
  double u, ud, udd;
  input(t, u, ud, udd);
  const Forces f = evaluate(x.data(), v.data(), u, ud, udd, a.data(), Forces());
  input(t + 0.5 * h, u, ud, udd);
  const Eigen::VectorXd x2 = x + 0.5 * h * v, v2 = v + 0.5 * h * a;
  const Forces f2 = evaluate(x2.data(), v2.data(), u, ud, udd, k2.data(), f);
  const Eigen::VectorXd x3 = x + 0.5 * h * v2, v3 = v + 0.5 * h * k2;
  const Forces f3 = evaluate(x3.data(), v3.data(), u, ud, udd, k3.data(), f2);
  input(t + h, u, ud, udd);
  const Eigen::VectorXd x4 = x + h * v3, v4 = v + h * k3;
  evaluate(x4.data(), v4.data(), u, ud, udd, k4.data(), f3);
  x += h / 6 * (v + 2 * v2 + 2 * v3 + v4);
  v += h / 6 * (a + 2 * k2 + 2 * k3 + k4);
  return f;
}

double ReducedElement::valve_accel_from_coupling(const double* eta, const double* eta_dot,
                                                 const double* coupling, bool with_own_stiffness,
                                                 double u_ddot, const double* inverse_mass, int first_modes) const {
  const int m = first_modes >= 0 ? std::min(first_modes, modes()) : modes();
  double a = valve_input_accel_ * u_ddot;
  if (inverse_mass)  // a mass-scaled Verlet: each mode's stiffness is in its kicks
    return a + kernels::weighted_dot_pair(m, valve_row_.data(), coupling, valve_row_damping_.data(), eta_dot, inverse_mass);
  a += kernels::dot_pair(m, valve_row_.data(), coupling, valve_row_damping_.data(), eta_dot);
  if (!with_own_stiffness) a -= valve_row_stiffness_.dot(Eigen::Map<const Eigen::VectorXd>(eta, m));
  return a;
}

void ReducedElement::add_valve_impulse(double* eta_dot, double delta_v_m_s) const {
  const double j = delta_v_m_s / valve_row_.squaredNorm();
  for (int i = 0; i < modes(); ++i) eta_dot[i] += valve_row_[i] * j;
}

double ReducedElement::tappet_side_mass_kg() const {
  const ValveTrainParameters& p = full_.parameters();
  return p.tappet.mass_kg + p.pushrod.mass_kg + p.rocker.inertia_kg_m2 / (p.rocker.pushrod_arm_m * p.rocker.pushrod_arm_m);
}

ReducedElement::Projection ReducedElement::projection_to(const ReducedElement& to) const {
  const Eigen::MatrixXd phi_m = to.shapes_.transpose() * full_.mass().asDiagonal();  // Phi'^T M
  Projection p;
  p.on_eta = phi_m * shapes_;
  p.on_correction = -(phi_m * g_res_b_);
  p.constant = phi_m * g_res_const_;
  p.on_input_force = phi_m * g_res_input_;
  p.on_u_ddot = phi_m * g_res_inertia_;
  p.on_u_dot = phi_m * psi_;
  p.on_u_dot_displacement = phi_m * g_res_damping_;
  p.k_input = k_ct_;
  p.c_input = c_ct_;
  return p;
}

void ReducedElement::project(const Projection& p, int from_modes, const double* eta, const double* eta_dot, double u,
                             double u_dot, double u_ddot, const Forces& f, double* eta_to, double* eta_dot_to) {
  const double f_in = p.k_input * u + p.c_input * u_dot;
  const Eigen::Index to_modes = p.on_eta.rows();
  for (Eigen::Index i = 0; i < to_modes; ++i) {
    double x = p.constant[i] + p.on_input_force[i] * f_in + p.on_u_ddot[i] * u_ddot +
               p.on_u_dot_displacement[i] * u_dot,
           v = p.on_u_dot[i] * u_dot;
    for (int j = 0; j < kContacts; ++j) x += p.on_correction(i, j) * f.correction_N[j];
    for (int j = 0; j < from_modes; ++j) {
      x += p.on_eta(i, j) * eta[j];
      v += p.on_eta(i, j) * eta_dot[j];
    }
    eta_to[i] = x;
    eta_dot_to[i] = v;
  }
}

ReducedElement::Probe ReducedElement::displacement(int dof) const {
  Probe p;
  p.on_eta = shapes_.row(dof).transpose();
  p.on_eta_dot = ModalVector::Zero(modes());
  p.constant = g_res_const_[dof];
  p.on_input_force = g_res_input_[dof];
  p.on_u_ddot = g_res_inertia_[dof];
  p.on_u_dot = g_res_damping_[dof];
  p.on_correction = -g_res_b_.row(dof).transpose();
  return p;
}

ReducedElement::Probe ReducedElement::velocity(int dof) const {
  Probe p;
  p.on_eta = ModalVector::Zero(modes());
  p.on_eta_dot = shapes_.row(dof).transpose();
  p.on_u_dot = psi_[dof];
  return p;
}

ReducedElement::Probe ReducedElement::connection_force(int connection) const {
  const auto& c = full_.connections().at(static_cast<std::size_t>(connection));
  return connection_combination(connection, c.stiffness, c.damping);
}

ReducedElement::Probe ReducedElement::connection_combination(int connection, double on_compression,
                                                             double on_rate) const {
  const auto& c = full_.connections().at(static_cast<std::size_t>(connection));
  Probe p;
  p.on_eta = p.on_eta_dot = ModalVector::Zero(modes());
  for (const auto& [dof, a] : c.a) {
    const Probe d = displacement(dof), v = velocity(dof);
    p.on_eta += on_compression * a * d.on_eta;
    p.on_eta_dot += on_rate * a * v.on_eta_dot;
    p.constant += on_compression * a * d.constant;
    p.on_input_force += on_compression * a * d.on_input_force;
    p.on_u_ddot += on_compression * a * d.on_u_ddot;
    p.on_correction += on_compression * a * d.on_correction;
    p.on_u_dot += on_compression * a * d.on_u_dot + on_rate * a * v.on_u_dot;
  }
  p.on_u += on_compression * c.a_input;
  p.on_u_dot += on_rate * c.a_input;
  return p;
}

ReducedElement::ProbeSet ReducedElement::probe_set(const std::vector<Probe>& probes) {
  ProbeSet s;
  const auto k = static_cast<Eigen::Index>(probes.size());
  const Eigen::Index m = probes.empty() ? 0 : probes[0].on_eta.size();
  s.on_eta.resize(m, k);
  s.on_eta_dot.resize(m, k);
  s.scalars = Eigen::MatrixXd::Zero(k, 5);
  s.on_correction.resize(k, 3);
  for (Eigen::Index j = 0; j < k; ++j) {
    const Probe& p = probes[static_cast<std::size_t>(j)];
    s.on_eta.col(j) = p.on_eta;
    s.on_eta_dot.col(j) = p.on_eta_dot;
    s.scalars.row(j) << p.constant, p.on_u, p.on_u_dot, p.on_u_ddot, p.on_input_force;
    s.on_correction.row(j) = p.on_correction.transpose();
  }
  return s;
}

void ReducedElement::measure(const ProbeSet& set, const double* eta, const double* eta_dot, double u,
                             double u_dot, double u_ddot, const Forces& f, double* out) const {
  const int m = modes(), k = set.size();
  const double f_in = k_ct_ * u + c_ct_ * u_dot;
  kernels::dot_pairs(m, k, set.on_eta.data(), eta, set.on_eta_dot.data(), eta_dot, out);
  const double* s = set.scalars.data();  // k x 5, column-major
  const double* c = set.on_correction.data();  // k x 3
  // In locals: out might alias them for all the compiler knows (it versioned the loop on it,
  // half of this function's instructions at five probes).
  const double g0 = f.correction_N[0], g1 = f.correction_N[1], g2 = f.correction_N[2];
  for (int j = 0; j < k; ++j) {
    const double sum = s[j] + s[j + k] * u + s[j + 2 * k] * u_dot + s[j + 3 * k] * u_ddot + s[j + 4 * k] * f_in +
                       (c[j] * g0 + c[j + k] * g1 + c[j + 2 * k] * g2);
    out[j] += sum;
  }
}

Eigen::VectorXd ReducedElement::equilibrium(double u) const {
  // Newton on the modal balance with velocities zero; Jacobian by differences (set-up only).
  // The balance is smooth only piecewise (each contact opens or closes): full steps can cycle
  // between two contact states without settling (measured: the seated base just before its
  // valve lifts, residual 2.4e3 after 50 iterations). Then again from the start, each step
  // shortened until the residual falls (backtracking), which settles there.
  const int m = modes();
  const Eigen::VectorXd start = (modal_const_ + modal_input_ * k_ct_ * u).cwiseQuotient(omega2_);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd acc(m), acc_h(m), trial_acc(m);
  Eigen::MatrixXd jac(m, m);
  const auto newton = [&](bool backtrack, Eigen::VectorXd& eta) {
    for (int it = 0; it < (backtrack ? 200 : 50); ++it) {
      const Forces f = evaluate(eta.data(), zero.data(), u, 0.0, 0.0, acc.data(), Forces(), 1e-10);
      for (int c = 0; c < m; ++c) {
        Eigen::VectorXd e2 = eta;
        const double h = 1e-9 * std::max(1.0, std::abs(eta[c]));
        e2[c] += h;
        evaluate(e2.data(), zero.data(), u, 0.0, 0.0, acc_h.data(), f, 1e-10);
        jac.col(c) = (acc_h - acc) / h;
      }
      Eigen::VectorXd step = jac.partialPivLu().solve(-acc);
      if (backtrack) {
        const double r0 = acc.norm();
        for (int halvings = 0; halvings < 40; ++halvings, step *= 0.5) {
          const Eigen::VectorXd trial = eta + step;
          evaluate(trial.data(), zero.data(), u, 0.0, 0.0, trial_acc.data(), Forces(), 1e-10);
          if (trial_acc.norm() < r0) break;
        }
      }
      eta += step;
      if (step.lpNorm<Eigen::Infinity>() < 1e-12 * std::max(1.0, eta.lpNorm<Eigen::Infinity>())) return true;
    }
    return false;
  };
  Eigen::VectorXd eta = start;
  if (newton(false, eta)) return eta;
  eta = start;
  newton(true, eta);
  return eta;
}

}  // namespace valvetrain_hil::model
