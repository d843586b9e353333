#include "valvetrain_hil/model/engine_structure.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::model {

EngineStructure::EngineStructure(const EngineParameters& engine, const std::vector<std::string>& active,
                                 MassMatrix mass)
    : shaft_(engine.camshaft, engine.cams, mass) {
  const int ns = shaft_dof_count();
  n_dof_ = ns;
  for (const auto& name : active) {
    const auto it = std::find_if(engine.cams.begin(), engine.cams.end(),
                                 [&](const CamParameters& c) { return c.name == name; });
    if (it == engine.cams.end()) throw std::invalid_argument("no cam named '" + name + "'");
    const int ci = static_cast<int>(it - engine.cams.begin());
    Element e{name, ci, shaft_.cam_nodes()[ci], it->tappet_axis_angle_rad, n_dof_,
              ValveTrainElement(engine.valve_trains.at(ci))};
    n_dof_ += e.model.dof_count();
    elements_.push_back(std::move(e));
  }
  m_ = Eigen::MatrixXd::Zero(n_dof_, n_dof_);
  k_shaft_ = Eigen::MatrixXd::Zero(n_dof_, n_dof_);
  c_shaft_ = Eigen::MatrixXd::Zero(n_dof_, n_dof_);
  const int half = ns / 2;
  m_.block(0, 0, half, half) = shaft_.bending_mass();
  m_.block(half, half, half, half) = shaft_.bending_mass();
  k_shaft_.block(0, 0, half, half) = shaft_.bending_stiffness(CamshaftFe::Plane::Y);
  k_shaft_.block(half, half, half, half) = shaft_.bending_stiffness(CamshaftFe::Plane::Z);
  c_shaft_.block(0, 0, half, half) = shaft_.bending_damping(CamshaftFe::Plane::Y);
  c_shaft_.block(half, half, half, half) = shaft_.bending_damping(CamshaftFe::Plane::Z);
  for (const auto& e : elements_)
    for (int i = 0; i < e.model.dof_count(); ++i) m_(e.offset + i, e.offset + i) = e.model.mass()[i];
}

std::vector<std::pair<int, double>> EngineStructure::global_coefficients(int ei, int c) const {
  const Element& e = elements_.at(static_cast<std::size_t>(ei));
  const auto& conn = e.model.connections().at(static_cast<std::size_t>(c));
  std::vector<std::pair<int, double>> a;
  for (const auto& [j, aj] : conn.a) a.push_back({e.offset + j, aj});
  if (conn.a_input != 0.0) {
    // The input is the cam lift plus the shaft's deflection along the tappet axis.
    a.push_back({y_dof(e.shaft_node), conn.a_input * std::cos(e.tappet_axis_angle_rad)});
    a.push_back({z_dof(e.shaft_node), conn.a_input * std::sin(e.tappet_axis_angle_rad)});
  }
  return a;
}

std::vector<int> EngineStructure::modal_contacts() {
  return {ValveTrainElement::kCamTappet, ValveTrainElement::kTappetPushrod,
          ValveTrainElement::kPushrodRocker, ValveTrainElement::kRockerValve};
}

Eigen::MatrixXd EngineStructure::assemble(const std::vector<int>& closed, bool stiffness) const {
  Eigen::MatrixXd out = stiffness ? k_shaft_ : c_shaft_;
  for (std::size_t ei = 0; ei < elements_.size(); ++ei) {
    const auto& conns = elements_[ei].model.connections();
    for (std::size_t c = 0; c < conns.size(); ++c) {
      const bool on = !conns[c].unilateral ||
                      std::find(closed.begin(), closed.end(), static_cast<int>(c)) != closed.end();
      if (!on) continue;
      const double k = stiffness ? conns[c].stiffness : conns[c].damping;
      const auto a = global_coefficients(static_cast<int>(ei), static_cast<int>(c));
      for (const auto& [r, ar] : a)
        for (const auto& [col, ac] : a) out(r, col) += k * ar * ac;
    }
  }
  return out;
}

Eigen::MatrixXd EngineStructure::stiffness(const std::vector<int>& closed) const {
  return assemble(closed, true);
}

Eigen::MatrixXd EngineStructure::damping(const std::vector<int>& closed) const {
  return assemble(closed, false);
}

std::vector<StructureMode> structure_modes(const EngineStructure& s, const Eigen::MatrixXd& k,
                                           double axis) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(k, s.mass());
  if (es.info() != Eigen::Success) throw std::runtime_error("structure modes: eigensolver failed");
  const int nodes = s.shaft().node_count();
  const double ca = std::cos(axis), sa = std::sin(axis);
  std::vector<StructureMode> out;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
    const double lam = es.eigenvalues()[i];
    StructureMode m;
    m.frequency_hz = lam > 0 ? std::sqrt(lam) / (2 * M_PI) : 0.0;
    const Eigen::VectorXd v = es.eigenvectors().col(i);
    const Eigen::VectorXd mv = s.mass() * v;
    const double total = v.dot(mv);
    // Kinetic energy split: rotate the shaft's (y, z) DOFs into (normal, tangential).
    double normal = 0, tangential = 0;
    for (int n = 0; n < nodes; ++n)
      for (int kk = 0; kk < 2; ++kk) {
        const int iy = s.y_dof(n, kk), iz = s.z_dof(n, kk);
        const double vy = v[iy], vz = v[iz], my = mv[iy], mz = mv[iz];
        const double vn = ca * vy + sa * vz, vt = -sa * vy + ca * vz;
        const double mn = ca * my + sa * mz, mt = -sa * my + ca * mz;
        normal += vn * mn;
        tangential += vt * mt;
      }
    m.shaft_normal_share = normal / total;
    m.shaft_tangential_share = tangential / total;
    m.elements_share = 1.0 - m.shaft_normal_share - m.shaft_tangential_share;
    out.push_back(m);
  }
  return out;
}

BendingModes camshaft_bending_modes(const EngineStructure& s, const Eigen::MatrixXd& k,
                                    double axis) {
  BendingModes out;
  const int n = s.dof_count(), half = s.shaft_dof_count() / 2;
  std::vector<int> z_dofs, other_dofs;
  for (int i = 0; i < n; ++i) (i >= half && i < 2 * half ? z_dofs : other_dofs).push_back(i);
  double coupling = 0.0;
  for (const int zi : z_dofs)
    for (const int oi : other_dofs) coupling += std::abs(k(zi, oi)) + std::abs(s.mass()(zi, oi));
  if (coupling == 0.0 && std::abs(std::sin(axis)) < 1e-12) {
    // Plane y carries the elements (normal); plane z is the bare shaft (tangential).
    const Eigen::MatrixXd my = remove_dofs(s.mass(), z_dofs), ky = remove_dofs(k, z_dofs);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(ky, my);
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
      const Eigen::VectorXd v = es.eigenvectors().col(i);
      const double total = v.dot(my * v);
      const double shaft = v.head(half).dot(my.topLeftCorner(half, half) * v.head(half));
      if (es.eigenvalues()[i] > 0 && shaft > 0.5 * total)
        out.normal_hz.push_back(std::sqrt(es.eigenvalues()[i]) / (2 * M_PI));
    }
    out.tangential_hz = natural_frequencies_hz(remove_dofs(s.mass(), other_dofs),
                                               remove_dofs(k, other_dofs));
    return out;
  }
  for (const auto& m : structure_modes(s, k, axis)) {
    if (m.frequency_hz <= 1e-3 || m.shaft_normal_share + m.shaft_tangential_share < 0.5) continue;
    (m.shaft_normal_share >= m.shaft_tangential_share ? out.normal_hz : out.tangential_hz)
        .push_back(m.frequency_hz);
  }
  return out;
}

}  // namespace valvetrain_hil::model
