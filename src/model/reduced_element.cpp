#include "valvetrain_hil/model/reduced_element.h"

#include <cmath>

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
  const Eigen::MatrixXd& phi = basis_.shapes;
  phi_t_b_ = phi.transpose() * b;
  b_t_phi_ = phi_t_b_.transpose();
  modal_damping_ = phi.transpose() * c * phi;
  Eigen::VectorXd f_const = Eigen::VectorXd::Zero(n), e_t = Eigen::VectorXd::Zero(n);
  f_const[ValveTrainElement::kValveUpper] = -f0;
  f_const[ValveTrainElement::kRockerAngle] = -p.rocker.return_preload_N * p.rocker.pushrod_arm_m;
  e_t[ValveTrainElement::kTappet] = 1.0;  // the closed cam spring pulls the tappet toward u
  modal_const_ = phi.transpose() * f_const;
  modal_input_ = phi.transpose() * e_t;
  // Residual (dropped-mode) static response along the contacts to the constant and input loads.
  const Eigen::MatrixXd g_res_b = k.ldlt().solve(b) - phi * basis_.omega_rad_s.cwiseAbs2().cwiseInverse().asDiagonal() * phi_t_b_;
  res_const_ = g_res_b.transpose() * f_const;
  res_input_ = g_res_b.transpose() * e_t;
  valve_row_ = phi.row(ValveTrainElement::kValveLower);
}

ReducedElement::Forces ReducedElement::evaluate(const Eigen::VectorXd& eta, const Eigen::VectorXd& eta_dot,
                                                double u, double u_dot, Eigen::VectorXd& eta_ddot) const {
  const double f_in = k_ct_ * u + c_ct_ * u_dot;
  // Compressions without the corrections, and their rates (residual part quasi-static).
  Eigen::Vector3d d_lin = b_t_phi_ * eta + res_const_ + res_input_ * f_in + input_coeff_ * u - gap_;
  const Eigen::Vector3d rate = b_t_phi_ * eta_dot + res_input_ * (k_ct_ * u_dot) + input_coeff_ * u_dot;
  // Corrections g (actual force minus the base model's linear force) from
  // g = F(d_lin - R g): Newton on three unknowns, a fixed number of iterations.
  const Eigen::Matrix3d& r = basis_.residual_flexibility;
  Eigen::Vector3d g = Eigen::Vector3d::Zero(), force = Eigen::Vector3d::Zero();
  for (int it = 0; it < 6; ++it) {
    const Eigen::Vector3d d = d_lin - r * g;
    Eigen::Vector3d res, slope;
    for (int j = 0; j < kContacts; ++j) {
      const ContactForce cf = model::evaluate(laws_[j], d[j], rate[j]);
      // The base model's linear spring acts on a.q (+ the cam input), without the gap.
      const double lin = in_base_[j] ? laws_[j].stiffness_N_m * (d[j] + gap_[j]) + laws_[j].damping_Ns_m * rate[j] : 0.0;
      const double dlin = in_base_[j] ? laws_[j].stiffness_N_m : 0.0;
      force[j] = cf.force_N;
      res[j] = g[j] - (cf.force_N - lin);
      slope[j] = cf.d_force_d_compression - dlin;
    }
    // J = I + diag(slope) R
    const Eigen::Matrix3d jac = Eigen::Matrix3d::Identity() + slope.asDiagonal() * r;
    const Eigen::Vector3d step = jac.partialPivLu().solve(res);
    g -= step;
    if (step.lpNorm<Eigen::Infinity>() < 1e-9) break;
  }
  eta_ddot = modal_const_ + modal_input_ * f_in - phi_t_b_ * g - modal_damping_ * eta_dot -
             basis_.omega_rad_s.cwiseAbs2().cwiseProduct(eta);
  Forces out;
  out.contact_N = force;
  return out;
}

ReducedElement::Forces ReducedElement::rk4_step(double t, double h, const Input& input,
                                                Eigen::VectorXd& x, Eigen::VectorXd& v) const {
  const Eigen::Index m = x.size();
  Eigen::VectorXd a(m), k2(m), k3(m), k4(m);
  double u, ud;
  input(t, u, ud);
  const Forces f = evaluate(x, v, u, ud, a);
  input(t + 0.5 * h, u, ud);
  const Eigen::VectorXd x2 = x + 0.5 * h * v, v2 = v + 0.5 * h * a;
  evaluate(x2, v2, u, ud, k2);
  const Eigen::VectorXd x3 = x + 0.5 * h * v2, v3 = v + 0.5 * h * k2;
  evaluate(x3, v3, u, ud, k3);
  input(t + h, u, ud);
  const Eigen::VectorXd x4 = x + h * v3, v4 = v + h * k3;
  evaluate(x4, v4, u, ud, k4);
  x += h / 6 * (v + 2 * v2 + 2 * v3 + v4);
  v += h / 6 * (a + 2 * k2 + 2 * k3 + k4);
  return f;
}

double ReducedElement::valve_accel(const Eigen::VectorXd& eta_ddot) const {
  return valve_row_.dot(eta_ddot);
}

Eigen::VectorXd ReducedElement::equilibrium(double u) const {
  // Newton on the modal balance with velocities zero; Jacobian by differences (set-up only).
  const int m = modes();
  Eigen::VectorXd eta = (modal_const_ + modal_input_ * k_ct_ * u).cwiseQuotient(basis_.omega_rad_s.cwiseAbs2());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd acc(m), acc_h(m);
  for (int it = 0; it < 50; ++it) {
    evaluate(eta, zero, u, 0.0, acc);
    Eigen::MatrixXd jac(m, m);
    for (int c = 0; c < m; ++c) {
      Eigen::VectorXd e2 = eta;
      const double h = 1e-9 * std::max(1.0, std::abs(eta[c]));
      e2[c] += h;
      evaluate(e2, zero, u, 0.0, acc_h);
      jac.col(c) = (acc_h - acc) / h;
    }
    const Eigen::VectorXd step = jac.partialPivLu().solve(-acc);
    eta += step;
    if (step.lpNorm<Eigen::Infinity>() < 1e-12 * std::max(1.0, eta.lpNorm<Eigen::Infinity>())) break;
  }
  return eta;
}

}  // namespace valvetrain_hil::model
