#include "valvetrain_hil/model/camshaft_fe.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::model {

ShaftSection circular_section(double d_o, double d_i) {
  ShaftSection s;
  s.area_m2 = M_PI * (d_o * d_o - d_i * d_i) / 4.0;
  s.second_moment_m4 = M_PI * (std::pow(d_o, 4) - std::pow(d_i, 4)) / 64.0;
  s.polar_moment_m4 = 2.0 * s.second_moment_m4;
  return s;
}

namespace {

/// Mesh stations: ends, segment boundaries, cam and journal centres, then refinement.
std::vector<double> mesh(const CamshaftParameters& s, const std::vector<CamParameters>& cams) {
  std::vector<double> key;
  for (const auto& seg : s.segments) {
    key.push_back(seg.from_m);
    key.push_back(seg.to_m);
  }
  for (const auto& c : cams) key.push_back(c.position_m);
  for (const auto& j : s.journals) key.push_back(j.position_m);
  std::sort(key.begin(), key.end());
  const double tol = 1e-9 * std::max(1.0, s.length_m());
  key.erase(std::unique(key.begin(), key.end(), [&](double a, double b) { return b - a < tol; }),
            key.end());
  std::vector<double> x;
  for (std::size_t i = 0; i + 1 < key.size(); ++i) {
    const double len = key[i + 1] - key[i];
    const int n = std::max(1, static_cast<int>(std::ceil(len / s.max_element_length_m - 1e-9)));
    for (int k = 0; k < n; ++k) x.push_back(key[i] + len * k / n);
  }
  x.push_back(key.back());
  return x;
}

int nearest_node(const std::vector<double>& x, double pos) {
  const auto it = std::min_element(x.begin(), x.end(), [&](double a, double b) {
    return std::abs(a - pos) < std::abs(b - pos);
  });
  return static_cast<int>(it - x.begin());
}

const ShaftSegment& segment_at(const CamshaftParameters& s, double x_mid) {
  for (const auto& seg : s.segments)
    if (x_mid >= seg.from_m && x_mid <= seg.to_m) return seg;
  throw std::invalid_argument("camshaft FE: no segment covers x = " + std::to_string(x_mid));
}

}  // namespace

CamshaftFe::CamshaftFe(const CamshaftParameters& shaft, const std::vector<CamParameters>& cams,
                       MassMatrix mass)
    : shaft_(shaft) {
  if (shaft.segments.empty() || !(shaft.max_element_length_m > 0.0))
    throw std::invalid_argument("camshaft FE: no segments or no element length");
  x_ = mesh(shaft, cams);
  for (const auto& c : cams) cam_nodes_.push_back(nearest_node(x_, c.position_m));
  for (const auto& j : shaft.journals) journal_nodes_.push_back(nearest_node(x_, j.position_m));

  const int n = node_count();
  m_bend_ = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  k_bend_ = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  m_tors_ = Eigen::MatrixXd::Zero(n, n);
  k_tors_ = Eigen::MatrixXd::Zero(n, n);
  const double e = shaft.material.youngs_modulus_Pa, g = shaft.material.shear_modulus_Pa;
  const double rho = shaft.material.density_kg_m3;
  for (int i = 0; i + 1 < n; ++i) {
    const double l = x_[i + 1] - x_[i];
    const ShaftSegment& seg = segment_at(shaft, 0.5 * (x_[i] + x_[i + 1]));
    const ShaftSection sec = circular_section(seg.outer_diameter_m, seg.inner_diameter_m);
    const double mel = rho * sec.area_m2 * l;
    mass_kg_ += mel;
    Eigen::Matrix4d kb;
    kb << 12, 6 * l, -12, 6 * l, 6 * l, 4 * l * l, -6 * l, 2 * l * l, -12, -6 * l, 12, -6 * l,
        6 * l, 2 * l * l, -6 * l, 4 * l * l;
    kb *= e * sec.second_moment_m4 / (l * l * l);
    Eigen::Matrix4d mb;
    if (mass == MassMatrix::Consistent) {
      mb << 156, 22 * l, 54, -13 * l, 22 * l, 4 * l * l, 13 * l, -3 * l * l, 54, 13 * l, 156,
          -22 * l, -13 * l, -3 * l * l, -22 * l, 4 * l * l;
      mb *= mel / 420.0;
    } else {
      // HRZ lumping (Hinton, Rock & Zienkiewicz 1976): the consistent diagonal scaled so that
      // the translational terms carry the element mass: m/2 and m L^2 / 78.
      const double rot = mel * l * l / 78.0;
      mb = Eigen::Vector4d(mel / 2, rot, mel / 2, rot).asDiagonal();
    }
    m_bend_.block<4, 4>(2 * i, 2 * i) += mb;
    k_bend_.block<4, 4>(2 * i, 2 * i) += kb;
    Eigen::Matrix2d kt, mt;
    kt << 1, -1, -1, 1;
    kt *= g * sec.polar_moment_m4 / l;
    const double jel = rho * sec.polar_moment_m4 * l;
    if (mass == MassMatrix::Consistent)
      mt << 2 * jel / 6, jel / 6, jel / 6, 2 * jel / 6;
    else
      mt << jel / 2, 0, 0, jel / 2;
    m_tors_.block<2, 2>(i, i) += mt;
    k_tors_.block<2, 2>(i, i) += kt;
  }
}

Eigen::MatrixXd CamshaftFe::bending_stiffness(Plane plane) const {
  Eigen::MatrixXd k = k_bend_;
  for (std::size_t j = 0; j < journal_nodes_.size(); ++j) {
    const auto& jr = shaft_.journals[j];
    k(2 * journal_nodes_[j], 2 * journal_nodes_[j]) +=
        plane == Plane::Y ? jr.stiffness_y_N_m : jr.stiffness_z_N_m;
  }
  return k;
}

Eigen::MatrixXd CamshaftFe::bending_damping(Plane plane) const {
  Eigen::MatrixXd c = shaft_.rayleigh_mass_1_s * m_bend_ + shaft_.rayleigh_stiffness_s * k_bend_;
  for (std::size_t j = 0; j < journal_nodes_.size(); ++j) {
    const auto& jr = shaft_.journals[j];
    c(2 * journal_nodes_[j], 2 * journal_nodes_[j]) +=
        plane == Plane::Y ? jr.damping_y_Ns_m : jr.damping_z_Ns_m;
  }
  return c;
}

Eigen::MatrixXd CamshaftFe::torsion_damping() const {
  return shaft_.rayleigh_mass_1_s * m_tors_ + shaft_.rayleigh_stiffness_s * k_tors_;
}

std::vector<double> natural_frequencies_hz(const Eigen::MatrixXd& m, const Eigen::MatrixXd& k,
                                           double floor_hz) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(k, m, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) throw std::runtime_error("modal analysis: eigensolver failed");
  std::vector<double> f;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
    const double lam = es.eigenvalues()[i];
    const double hz = lam > 0 ? std::sqrt(lam) / (2.0 * M_PI) : 0.0;
    if (hz > floor_hz) f.push_back(hz);
  }
  std::sort(f.begin(), f.end());
  return f;
}

Eigen::MatrixXd remove_dofs(const Eigen::MatrixXd& a, const std::vector<int>& fixed) {
  std::vector<int> keep;
  for (int i = 0; i < a.rows(); ++i)
    if (std::find(fixed.begin(), fixed.end(), i) == fixed.end()) keep.push_back(i);
  Eigen::MatrixXd out(keep.size(), keep.size());
  for (std::size_t r = 0; r < keep.size(); ++r)
    for (std::size_t c = 0; c < keep.size(); ++c) out(r, c) = a(keep[r], keep[c]);
  return out;
}

}  // namespace valvetrain_hil::model
