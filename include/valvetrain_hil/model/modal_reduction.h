// Modal reduction of a linear structure M q'' + K q = f below a cut-off frequency, with the
// static correction of the truncated modes at the DOFs where forces act (residual flexibility,
// the "mode acceleration" idea: Craig & Kurdila, Fundamentals of Structural Dynamics, 2006,
// sec. 14.4). With it, the reduced model's static response at those DOFs is exact and its
// response below the cut-off converges much faster than plain truncation: this is the
// camshaft's reduction for the real-time model.
//
//   q ~ Phi eta + G_res f,   eta_i'' + w_i^2 eta_i = phi_i . f,
//   G_res = K^-1 - Phi Lambda^-1 Phi^T   (restricted to the attachment DOFs).
#pragma once

#include <Eigen/Dense>

#include <vector>

namespace valvetrain_hil::model {

struct ModalBasis {
  Eigen::MatrixXd shapes;           ///< n x m, mass-normalised (Phi^T M Phi = I)
  Eigen::VectorXd omega_rad_s;      ///< m retained natural frequencies, ascending
  /// Where forces act: column j is the direction b_j of generalised force j (a unit vector on
  /// a cam node's DOF, or a contact's coefficient vector a spanning several DOFs); the
  /// displacement "at" attachment j is b_j . q.
  Eigen::MatrixXd attachments;
  Eigen::MatrixXd residual_flexibility;  ///< B^T G_res B [m/N]
  double highest_dropped_hz = 0.0;  ///< first natural frequency not retained
  /// The modes not retained, as the retained ones (for corrections beyond the static residual).
  Eigen::MatrixXd dropped_shapes;
  Eigen::VectorXd dropped_omega2;  ///< their w^2 [rad^2/s^2], ascending

  /// The dropped modes' static flexibility over every DOF, G_res = K^-1 - Phi Lambda^-1 Phi^T,
  /// as their sum (n x n): the difference loses the digits a soft retained mode holds (a
  /// support of 10 N/m, 1 Hz, left 3.5 % of a 3e-9 m/N residual, measured).
  Eigen::MatrixXd dropped_flexibility() const;

  /// Static (or quasi-static) displacement at the attachments under generalised forces f
  /// there: the modal part plus the residual flexibility.
  Eigen::VectorXd static_response(const Eigen::VectorXd& f_attachment) const;
};

/// Keeps the modes below cutoff_hz (at least one); K must be positive definite (the
/// structure held: journals, a prescribed input).
/// @throws std::invalid_argument if K is singular or the sizes disagree
ModalBasis modal_reduction(const Eigen::MatrixXd& m, const Eigen::MatrixXd& k, double cutoff_hz,
                           const Eigen::MatrixXd& attachments);
/// The same with attachments at single DOFs.
ModalBasis modal_reduction(const Eigen::MatrixXd& m, const Eigen::MatrixXd& k, double cutoff_hz,
                           const std::vector<int>& attachment_dofs);

}  // namespace valvetrain_hil::model
