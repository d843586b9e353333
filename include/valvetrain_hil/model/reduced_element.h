// A valve-train element reduced below a cut-off frequency for the real-time model: modal
// coordinates of the linear chain (lash taken up, valve off its seat, cam contact closed) plus
// the residual flexibility of the dropped modes along the three contacts that can open
// (cam-tappet, rocker-valve lash, valve seat). The stiff local modes of the contacts are gone;
// each contact's force follows from a 3x3 algebraic balance (its law in series with the
// residual flexibility), so the contacts stay unilateral. Work per evaluation is fixed and
// nothing is allocated after construction.
#pragma once

#include "valvetrain_hil/model/contact_law.h"
#include "valvetrain_hil/model/engine_parameters.h"
#include "valvetrain_hil/model/modal_reduction.h"
#include "valvetrain_hil/model/valve_train_element.h"

#include <Eigen/Dense>

#include <functional>

namespace valvetrain_hil::model {

class ReducedElement {
 public:
  static constexpr int kContacts = 3;  // cam-tappet, rocker-valve, valve seat
  ReducedElement(const ValveTrainParameters& p, double cutoff_hz);

  int modes() const { return static_cast<int>(basis_.omega_rad_s.size()); }
  const ModalBasis& basis() const { return basis_; }
  double highest_retained_hz() const { return basis_.omega_rad_s.maxCoeff() / (2 * M_PI); }

  struct Forces {
    Eigen::Vector3d contact_N;  ///< actual force in each of the three contacts
  };
  /// Modal accelerations for modal state (eta, eta_dot) and cam input u, u_dot (lift plus the
  /// shaft's deflection along the tappet axis); returns the contact forces.
  Forces evaluate(const Eigen::VectorXd& eta, const Eigen::VectorXd& eta_dot, double u,
                  double u_dot, Eigen::VectorXd& eta_ddot) const;

  /// The cam input u(t) and its rate (lift plus shaft deflection along the tappet axis).
  using Input = std::function<void(double t, double& u, double& u_dot)>;
  /// One classical Runge-Kutta step of (eta, eta_dot) from t to t + h; returns the contact
  /// forces at t.
  Forces rk4_step(double t, double h, const Input& input, Eigen::VectorXd& eta,
                  Eigen::VectorXd& eta_dot) const;

  /// Valve acceleration (modal part) from the modal accelerations, for outputs.
  double valve_accel(const Eigen::VectorXd& eta_ddot) const;
  /// Modal state of the static equilibrium at lift u (valve closed or open).
  Eigen::VectorXd equilibrium(double u) const;

 private:
  ValveTrainElement full_;
  ModalBasis basis_;
  Eigen::MatrixXd phi_t_b_;      // Phi^T B (m x 3)
  Eigen::MatrixXd b_t_phi_;      // B^T Phi (3 x m)
  Eigen::MatrixXd modal_damping_;  // Phi^T C Phi
  Eigen::VectorXd modal_const_;  // Phi^T f_const
  Eigen::VectorXd modal_input_;  // Phi^T e_t
  Eigen::Vector3d res_const_, res_input_, gap_, input_coeff_;
  double k_ct_ = 0, c_ct_ = 0;
  ContactLaw laws_[kContacts];
  bool in_base_[kContacts] = {true, true, false};
  Eigen::RowVectorXd valve_row_;
};

}  // namespace valvetrain_hil::model
