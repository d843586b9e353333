#include "valvetrain_hil/model/modal_reduction.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::model {

Eigen::VectorXd ModalBasis::static_response(const Eigen::VectorXd& f) const {
  const auto n = static_cast<Eigen::Index>(attachment_dofs.size());
  Eigen::MatrixXd phi_a(n, shapes.cols());
  for (Eigen::Index i = 0; i < n; ++i) phi_a.row(i) = shapes.row(attachment_dofs[static_cast<std::size_t>(i)]);
  const Eigen::VectorXd eta = (phi_a.transpose() * f).cwiseQuotient(omega_rad_s.cwiseAbs2());
  return phi_a * eta + residual_flexibility * f;
}

ModalBasis modal_reduction(const Eigen::MatrixXd& m, const Eigen::MatrixXd& k, double cutoff_hz,
                           const std::vector<int>& attachment) {
  if (m.rows() != k.rows() || m.cols() != k.cols() || m.rows() != m.cols())
    throw std::invalid_argument("modal reduction: M and K must be square and of one size");
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(k, m);
  if (es.info() != Eigen::Success) throw std::invalid_argument("modal reduction: eigensolver failed");
  if (!(es.eigenvalues()[0] > 0.0))
    throw std::invalid_argument("modal reduction: K is singular (the structure is not held)");
  const double w_cut = 2.0 * M_PI * cutoff_hz;
  Eigen::Index kept = 0;
  while (kept < es.eigenvalues().size() && std::sqrt(es.eigenvalues()[kept]) <= w_cut) ++kept;
  kept = std::max<Eigen::Index>(kept, 1);
  ModalBasis b;
  b.shapes = es.eigenvectors().leftCols(kept);  // Eigen normalises them to Phi^T M Phi = I
  b.omega_rad_s = es.eigenvalues().head(kept).cwiseSqrt();
  b.highest_dropped_hz = kept < es.eigenvalues().size() ? std::sqrt(es.eigenvalues()[kept]) / (2 * M_PI) : INFINITY;
  b.attachment_dofs = attachment;
  // G_res = K^-1 - Phi Lambda^-1 Phi^T on the attachment DOFs.
  const auto n = static_cast<Eigen::Index>(attachment.size());
  Eigen::MatrixXd unit = Eigen::MatrixXd::Zero(k.rows(), n);
  for (Eigen::Index i = 0; i < n; ++i) unit(attachment[static_cast<std::size_t>(i)], i) = 1.0;
  const Eigen::MatrixXd full = k.ldlt().solve(unit);
  Eigen::MatrixXd phi_a(n, kept);
  for (Eigen::Index i = 0; i < n; ++i) phi_a.row(i) = b.shapes.row(attachment[static_cast<std::size_t>(i)]);
  Eigen::MatrixXd full_a(n, n);
  for (Eigen::Index i = 0; i < n; ++i) full_a.row(i) = full.row(attachment[static_cast<std::size_t>(i)]);
  b.residual_flexibility = full_a - phi_a * b.omega_rad_s.cwiseAbs2().cwiseInverse().asDiagonal() * phi_a.transpose();
  return b;
}

}  // namespace valvetrain_hil::model
