#include "valvetrain_hil/model/valve_train_element.h"

#include "valvetrain_hil/model/camshaft_fe.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::model {

namespace {
/// Stiffness-proportional damping of the discretised spring: zeta at its first surge mode.
double spring_segment_damping(const SpringParameters& s) {
  const int n = s.elements;
  const double k_seg = n * s.rate_N_m;
  const double m_node = s.active_mass_kg() / n;
  const double w1 = 2.0 * std::sqrt(k_seg / m_node) * std::sin(M_PI / (2.0 * n));
  return 2.0 * s.damping_ratio * k_seg / w1;
}
}  // namespace

ValveTrainElement::ValveTrainElement(const ValveTrainParameters& p) : p_(p) {
  const int n_seg = p.spring.elements;
  if (n_seg < 2) throw std::invalid_argument("valve spring needs at least 2 elements");
  const int n = kSpringFirst + n_seg - 1;
  mass_ = Eigen::VectorXd::Zero(n);
  const double m_node = p.spring.active_mass_kg() / n_seg;
  mass_[kTappet] = p.tappet.mass_kg;
  mass_[kPushrodLower] = 0.5 * p.pushrod.mass_kg;
  mass_[kPushrodUpper] = 0.5 * p.pushrod.mass_kg;
  mass_[kRockerAngle] = p.rocker.inertia_kg_m2;
  mass_[kRockerPivot] = p.rocker.mass_kg;
  // The retainer carries the spring's end half-node and its inactive coils there.
  mass_[kValveUpper] = p.valve.upper_mass_kg + 0.5 * m_node + p.spring.retainer_dead_mass_kg();
  mass_[kValveLower] = p.valve.lower_mass_kg;
  for (int i = kSpringFirst; i < n; ++i) mass_[i] = m_node;

  const double lp = p.rocker.pushrod_arm_m, lv = p.rocker.ratio * lp;
  const auto& c = p.contacts;
  add({"cam_tappet", true, c.cam_tappet_stiffness_N_m, 0, 0, {{kTappet, -1.0}}, 1.0}, c.damping_ratio);
  add({"tappet_pushrod", true, c.tappet_pushrod_stiffness_N_m, 0, 0,
       {{kTappet, 1.0}, {kPushrodLower, -1.0}}, 0.0}, c.damping_ratio);
  add({"pushrod", false, p.pushrod.stiffness_N_m, 0, 0,
       {{kPushrodLower, 1.0}, {kPushrodUpper, -1.0}}, 0.0}, p.pushrod.damping_ratio);
  add({"pushrod_rocker", true, c.pushrod_rocker_stiffness_N_m, 0, 0,
       {{kPushrodUpper, 1.0}, {kRockerAngle, -lp}, {kRockerPivot, -1.0}}, 0.0}, c.damping_ratio);
  add({"pedestal", false, p.rocker.pedestal_stiffness_N_m, 0, 0, {{kRockerPivot, 1.0}}, 0.0},
      p.rocker.damping_ratio);
  add({"rocker_valve", true, c.rocker_valve_stiffness_N_m, 0, p.lash_m,
       {{kRockerAngle, lv}, {kRockerPivot, -1.0}, {kValveUpper, -1.0}}, 0.0}, c.damping_ratio);
  add({"valve_stem", false, p.valve.stem_stiffness_N_m, 0, 0,
       {{kValveUpper, 1.0}, {kValveLower, -1.0}}, 0.0}, p.valve.damping_ratio);
  add({"valve_seat", true, c.valve_seat_stiffness_N_m, 0, 0, {{kValveLower, -1.0}}, 0.0},
      c.damping_ratio);
  // Spring segments from the head end (node 0, fixed) to the retainer (node N = the valve upper
  // mass): the retainer moving in the opening direction compresses the spring, so segment i
  // is compressed by s_{i+1} - s_i. The preload is a constant force applied elsewhere.
  const double k_seg = n_seg * p.spring.rate_N_m;
  const double c_seg = spring_segment_damping(p.spring);
  for (int i = 0; i < n_seg; ++i) {
    Connection s{"spring_" + std::to_string(i), false, k_seg, c_seg, 0, {}, 0.0};
    const int lower = i == 0 ? -1 : kSpringFirst + i - 1;
    const int upper = i == n_seg - 1 ? kValveUpper : kSpringFirst + i;
    if (lower >= 0) s.a.push_back({lower, -1.0});
    s.a.push_back({upper, 1.0});
    connections_.push_back(s);
  }
}

void ValveTrainElement::add(Connection c, double zeta) {
  double inv = 0.0;
  for (const auto& [j, aj] : c.a) inv += aj * aj / mass_[j];
  c.damping = 2.0 * zeta * std::sqrt(c.stiffness / inv);
  connections_.push_back(std::move(c));
}

double ValveTrainElement::compression(int i, const Eigen::VectorXd& q, double u) const {
  const auto& c = connections_[static_cast<std::size_t>(i)];
  double d = c.a_input * u - c.gap;
  for (const auto& [j, aj] : c.a) d += aj * q[j];
  return d;
}

namespace {
Eigen::MatrixXd assemble(const std::vector<ValveTrainElement::Connection>& cs,
                         const std::vector<bool>& closed, int n, bool stiffness) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t i = 0; i < cs.size(); ++i) {
    if (!closed[i]) continue;
    const double k = stiffness ? cs[i].stiffness : cs[i].damping;
    for (const auto& [r, ar] : cs[i].a)
      for (const auto& [c, ac] : cs[i].a) m(r, c) += k * ar * ac;
  }
  return m;
}
}  // namespace

Eigen::MatrixXd ValveTrainElement::stiffness(const std::vector<bool>& closed) const {
  return assemble(connections_, closed, dof_count(), true);
}

Eigen::MatrixXd ValveTrainElement::damping(const std::vector<bool>& closed) const {
  return assemble(connections_, closed, dof_count(), false);
}

std::vector<bool> ValveTrainElement::valve_open_set() const {
  std::vector<bool> s(connections_.size(), true);
  s[kValveSeat] = false;
  return s;
}

std::vector<double> ValveTrainElement::spring_surge_hz() const {
  const int n_seg = p_.spring.elements;
  const int inner = n_seg - 1;
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(inner, inner);
  const double k_seg = n_seg * p_.spring.rate_N_m;
  for (int i = 0; i < inner; ++i) {
    k(i, i) = 2 * k_seg;
    if (i > 0) k(i, i - 1) = k(i - 1, i) = -k_seg;
  }
  const Eigen::MatrixXd m =
      Eigen::MatrixXd::Identity(inner, inner) * (p_.spring.active_mass_kg() / n_seg);
  return natural_frequencies_hz(m, k);
}

Eigen::Vector4d ValveTrainElement::chain_points(const Eigen::VectorXd& v) const {
  const double lv = p_.rocker.ratio * p_.rocker.pushrod_arm_m;
  return {v[kTappet], 0.5 * (v[kPushrodLower] + v[kPushrodUpper]),
          lv * v[kRockerAngle] - v[kRockerPivot], 0.5 * (v[kValveUpper] + v[kValveLower])};
}

ElementModes element_modes(const ValveTrainElement& e) {
  const Eigen::MatrixXd k = e.stiffness(e.valve_open_set());
  const Eigen::MatrixXd m = e.mass().asDiagonal();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(k, m);
  if (es.info() != Eigen::Success) throw std::runtime_error("element modes: eigensolver failed");
  ElementModes out;
  double best_share = -1.0;
  const Eigen::VectorXd& mass = e.mass();
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
    const double lam = es.eigenvalues()[i];
    const double hz = lam > 0 ? std::sqrt(lam) / (2 * M_PI) : 0.0;
    out.frequencies_hz.push_back(hz);
    const Eigen::VectorXd v = es.eigenvectors().col(i);
    const Eigen::Vector4d pts = e.chain_points(v);
    const bool in_phase = (pts.array() > 0).all() || (pts.array() < 0).all();
    if (!in_phase) continue;
    // Share of the modal kinetic energy in the valve's two masses.
    const double total = (v.array().square() * mass.array()).sum();
    const double valve = v[ValveTrainElement::kValveUpper] * v[ValveTrainElement::kValveUpper] *
                             mass[ValveTrainElement::kValveUpper] +
                         v[ValveTrainElement::kValveLower] * v[ValveTrainElement::kValveLower] *
                             mass[ValveTrainElement::kValveLower];
    const double share = valve / total;
    if (share > best_share) {
      best_share = share;
      out.overall_mode_hz = hz;
      out.overall_mode_index = static_cast<int>(i);
    }
  }
  out.spring_surge_hz = e.spring_surge_hz();
  return out;
}

}  // namespace valvetrain_hil::model
