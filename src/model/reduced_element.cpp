#include "valvetrain_hil/model/reduced_element.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace valvetrain_hil::model {

namespace {
constexpr int kConn[ReducedElement::kContacts] = {ValveTrainElement::kCamTappet,
                                                  ValveTrainElement::kRockerValve,
                                                  ValveTrainElement::kValveSeat};
}

ReducedElement::ReducedElement(const ValveTrainParameters& p, double cutoff_hz) : full_(p) {
  const int n = full_.dof_count();
  const Eigen::MatrixXd m = full_.mass().asDiagonal();
  const auto closed = full_.valve_open_set();  // cam, tappet-pushrod, pushrod-rocker, lash closed
  const Eigen::MatrixXd k = full_.stiffness(closed), c = full_.damping(closed);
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
  k_ct_ = full_.connections()[ValveTrainElement::kCamTappet].stiffness;
  c_ct_ = full_.connections()[ValveTrainElement::kCamTappet].damping;
  basis_ = modal_reduction(m, k, cutoff_hz, b);
  if (modes() > kMaxModes)
    throw std::invalid_argument("cut-off " + std::to_string(cutoff_hz) + " Hz keeps " +
                                std::to_string(modes()) + " modes of a valve train, more than the " +
                                std::to_string(kMaxModes) + " the real-time model holds");
  const Eigen::MatrixXd& phi = basis_.shapes;
  shapes_ = phi;
  phi_t_b_ = phi.transpose() * b;
  modal_damping_ = phi.transpose() * c * phi;
  omega2_ = basis_.omega_rad_s.cwiseAbs2();
  Eigen::VectorXd f_const = Eigen::VectorXd::Zero(n), e_t = Eigen::VectorXd::Zero(n);
  f_const[ValveTrainElement::kValveUpper] = -f0;
  f_const[ValveTrainElement::kRockerAngle] = -p.rocker.return_preload_N * p.rocker.pushrod_arm_m;
  e_t[ValveTrainElement::kTappet] = 1.0;  // the closed cam spring pulls the tappet toward u
  modal_const_ = phi.transpose() * f_const;
  modal_input_ = phi.transpose() * e_t;
  // Residual (dropped-mode) static response to the constant, input and contact loads.
  const Eigen::LDLT<Eigen::MatrixXd> k_ldlt(k);
  const Eigen::MatrixXd phi_l = phi * basis_.omega_rad_s.cwiseAbs2().cwiseInverse().asDiagonal();
  g_res_b_ = k_ldlt.solve(b) - phi_l * (phi.transpose() * b);
  g_res_const_ = k_ldlt.solve(f_const) - phi_l * (phi.transpose() * f_const);
  g_res_input_ = k_ldlt.solve(e_t) - phi_l * (phi.transpose() * e_t);
  const Eigen::MatrixXd g_res = k_ldlt.solve(Eigen::MatrixXd::Identity(n, n)) - phi_l * phi.transpose();
  const Eigen::VectorXd psi = g_res_input_ * k_ct_;  // dropped modes' static share per unit u
  g_res_inertia_ = -(g_res * (m * psi));
  // The dropped modes' quasi-static velocity psi u' is damped too (C is not proportional):
  // its force loads the retained modes and, through the residual, the contacts. Without it
  // the force is ~8 % low on the opening flank and high on the closing one (measured).
  modal_input_rate_ = -(phi.transpose() * (c * psi));
  res_damping_ = -(b.transpose() * (g_res * (c * psi)));
  psi_ = psi;
  res_inertia_ = b.transpose() * g_res_inertia_;
  valve_input_accel_ = g_res_input_[ValveTrainElement::kValveLower] * k_ct_;
  residual_ = basis_.residual_flexibility;
  res_const_ = b.transpose() * g_res_const_;
  res_input_ = b.transpose() * g_res_input_;
  valve_row_ = phi.row(ValveTrainElement::kValveLower).transpose();
}

ReducedElement::Forces ReducedElement::evaluate(const double* eta_p, const double* eta_dot_p,
                                                double u, double u_dot, double u_ddot, double* eta_ddot_p,
                                                const Forces& warm, double tolerance_N) const {
  const int m = modes();
  Eigen::Map<const Eigen::VectorXd> eta(eta_p, m), eta_dot(eta_dot_p, m);
  Eigen::Map<Eigen::VectorXd> eta_ddot(eta_ddot_p, m);
  const double f_in = k_ct_ * u + c_ct_ * u_dot;
  // Compressions without the corrections, and their rates (residual part quasi-static).
  Eigen::Vector3d d_lin = res_const_ + res_input_ * f_in + res_inertia_ * u_ddot + input_coeff_ * u - gap_;
  d_lin.noalias() += phi_t_b_.transpose() * eta;
  d_lin += res_damping_ * u_dot;
  Eigen::Vector3d rate = res_input_ * (k_ct_ * u_dot) + input_coeff_ * u_dot;
  rate.noalias() += phi_t_b_.transpose() * eta_dot;
  // Corrections g (actual force minus the base model's linear force) from
  // g = F(d_lin - R g): Newton on three unknowns from the previous evaluation's answer.
  Forces out;
  Eigen::Vector3d& g = out.correction_N;
  g = warm.correction_N;
  for (int it = 0; it < kNewtonIterations; ++it) {
    const Eigen::Vector3d d = d_lin - residual_ * g;
    Eigen::Vector3d res, slope;
    for (int j = 0; j < kContacts; ++j) {
      const ContactForce cf = model::evaluate(laws_[j], d[j], rate[j]);
      // The base model's linear spring acts on a.q (+ the cam input), without the gap.
      const double lin = in_base_[j] ? laws_[j].stiffness_N_m * (d[j] + gap_[j]) + laws_[j].damping_Ns_m * rate[j] : 0.0;
      const double dlin = in_base_[j] ? laws_[j].stiffness_N_m : 0.0;
      out.contact_N[j] = cf.force_N;
      res[j] = g[j] - (cf.force_N - lin);
      slope[j] = cf.d_force_d_compression - dlin;
    }
    if (res.lpNorm<Eigen::Infinity>() < tolerance_N) break;  // the warm start often is the answer
    // J = I + diag(slope) R; a 3x3 inverse in closed form (cheaper than a pivoting LU, and J
    // is far from singular: R is a flexibility, slope a stiffness change, I + S R > 0).
    const Eigen::Matrix3d jac = Eigen::Matrix3d::Identity() + slope.asDiagonal() * residual_;
    g -= jac.inverse() * res;
  }
  eta_ddot = modal_const_ + modal_input_ * f_in + modal_input_rate_ * u_dot - omega2_.cwiseProduct(eta);
  eta_ddot.noalias() -= phi_t_b_ * g;
  eta_ddot.noalias() -= modal_damping_ * eta_dot;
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

double ReducedElement::valve_accel(const double* eta_ddot, double u_ddot) const {
  return valve_row_.dot(Eigen::Map<const Eigen::VectorXd>(eta_ddot, modes())) + valve_input_accel_ * u_ddot;
}

double ReducedElement::dof_velocity(int dof, const double* eta_dot, double u_dot) const {
  return shapes_.row(dof).dot(Eigen::Map<const Eigen::VectorXd>(eta_dot, modes())) + psi_[dof] * u_dot;
}

void ReducedElement::displacements(const double* eta, double u, double u_dot, double u_ddot,
                                   const Forces& f, Eigen::VectorXd& q) const {
  q.noalias() = shapes_ * Eigen::Map<const Eigen::VectorXd>(eta, modes());
  q += g_res_const_ + g_res_input_ * (k_ct_ * u + c_ct_ * u_dot) + g_res_inertia_ * u_ddot;
  q.noalias() -= g_res_b_ * f.correction_N;
}

Eigen::VectorXd ReducedElement::equilibrium(double u) const {
  // Newton on the modal balance with velocities zero; Jacobian by differences (set-up only).
  const int m = modes();
  Eigen::VectorXd eta = (modal_const_ + modal_input_ * k_ct_ * u).cwiseQuotient(omega2_);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd acc(m), acc_h(m);
  for (int it = 0; it < 50; ++it) {
    const Forces f = evaluate(eta.data(), zero.data(), u, 0.0, 0.0, acc.data(), Forces(), 1e-10);
    Eigen::MatrixXd jac(m, m);
    for (int c = 0; c < m; ++c) {
      Eigen::VectorXd e2 = eta;
      const double h = 1e-9 * std::max(1.0, std::abs(eta[c]));
      e2[c] += h;
      evaluate(e2.data(), zero.data(), u, 0.0, 0.0, acc_h.data(), f, 1e-10);
      jac.col(c) = (acc_h - acc) / h;
    }
    const Eigen::VectorXd step = jac.partialPivLu().solve(-acc);
    eta += step;
    if (step.lpNorm<Eigen::Infinity>() < 1e-12 * std::max(1.0, eta.lpNorm<Eigen::Infinity>())) break;
  }
  return eta;
}

}  // namespace valvetrain_hil::model
