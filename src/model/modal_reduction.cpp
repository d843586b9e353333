#include "valvetrain_hil/model/modal_reduction.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <stdexcept>

namespace valvetrain_hil::model {

Eigen::MatrixXd ModalBasis::dropped_flexibility() const {
  return dropped_shapes * dropped_omega2.cwiseInverse().asDiagonal() * dropped_shapes.transpose();
}

Eigen::VectorXd ModalBasis::static_response(const Eigen::VectorXd& f) const {
  const Eigen::MatrixXd phi_b = attachments.transpose() * shapes;  // r x m
  const Eigen::VectorXd eta = (phi_b.transpose() * f).cwiseQuotient(omega_rad_s.cwiseAbs2());
  return phi_b * eta + residual_flexibility * f;
}

ModalBasis modal_reduction(const Eigen::MatrixXd& m, const Eigen::MatrixXd& k, double cutoff_hz,
                           const Eigen::MatrixXd& b_att) {
  if (m.rows() != k.rows() || m.cols() != k.cols() || m.rows() != m.cols() || b_att.rows() != k.rows())
    throw std::invalid_argument("modal reduction: M, K and the attachments must agree in size");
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
  b.dropped_shapes = es.eigenvectors().rightCols(es.eigenvalues().size() - kept);
  b.dropped_omega2 = es.eigenvalues().tail(es.eigenvalues().size() - kept);
  b.attachments = b_att;
  // B^T G_res B (dropped_flexibility()), summed in the attachments' space: r x r, not n x n.
  const Eigen::MatrixXd dropped_b = b_att.transpose() * b.dropped_shapes;
  b.residual_flexibility = dropped_b * b.dropped_omega2.cwiseInverse().asDiagonal() * dropped_b.transpose();
  return b;
}

ModalBasis modal_reduction(const Eigen::MatrixXd& m, const Eigen::MatrixXd& k, double cutoff_hz,
                           const std::vector<int>& attachment) {
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(k.rows(), static_cast<Eigen::Index>(attachment.size()));
  for (std::size_t i = 0; i < attachment.size(); ++i) b(attachment[i], static_cast<Eigen::Index>(i)) = 1.0;
  return modal_reduction(m, k, cutoff_hz, b);
}

}  // namespace valvetrain_hil::model
