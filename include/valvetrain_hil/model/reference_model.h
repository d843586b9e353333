// The reference model: the seed's model at full fidelity as a first-order ODE system.
//
// Flexible camshaft (camshaft_fe.h, HRZ-lumped mass so that the mass matrix is diagonal) in
// bending (planes y, z) and torsion, the torsion DOFs being deviations from the rigid input
// angle; every active valve-train element (valve_train_element.h) on its cam node; the
// cam-tappet EHL contact (cam_tappet_contact.h) couples them through the shaft's deflection
// along the tappet axis and its angular deviation at the cam; chain contacts follow the smooth
// unilateral law (contact_law.h). State y = [q | q' | film per element], with
// q = [bending y (2 per node) | bending z | torsion | elements]. The Jacobian is exact: the
// linear structure's K and C, the contact laws' slopes, and the cam contact differentiated by
// forward-mode automatic differentiation.
//
// Constant forces: the spring preload on the valve's upper mass (closing) and the rocker's
// return preload at the pushrod cup (holds tappet, pushrod and rocker together while the
// lash is open). Gravity is neglected.
#pragma once

#include "valvetrain_hil/model/cam_profile.h"
#include "valvetrain_hil/model/cam_tappet_contact.h"
#include "valvetrain_hil/model/engine_parameters.h"
#include "valvetrain_hil/model/engine_structure.h"
#include "valvetrain_hil/model/ode_system.h"
#include "valvetrain_hil/model/simulation_output.h"
#include "valvetrain_hil/model/speed_profile.h"

#include <Eigen/Sparse>

#include <memory>
#include <string>
#include <vector>

namespace valvetrain_hil::model {

struct ReferenceModelOptions {
  /// Smoothing half-width of the unilateral contacts as a fraction of their static
  /// deflection (contact_law.h); 0 gives the exact law, for event-located runs.
  double contact_width_fraction = ContactLaw::kWidthFraction;
  /// Report the cam-tappet compressions as event functions (root_count() = elements).
  bool locate_cam_contact_events = false;
};

class ReferenceModel : public OdeSystem {
 public:

  using Options = ReferenceModelOptions;

  ReferenceModel(const EngineParameters& engine, const std::vector<std::string>& active,
                 SpeedProfile speed, Options options = Options());
  ~ReferenceModel() override;
  ReferenceModel(const ReferenceModel&) = delete;
  ReferenceModel& operator=(const ReferenceModel&) = delete;

  int size() const override { return 2 * nq_ + ne_; }
  bool rhs(double t, const double* y, double* ydot) override;
  const std::vector<int>& jacobian_column_starts() const override { return col_starts_; }
  const std::vector<int>& jacobian_row_indices() const override { return row_indices_; }
  bool jacobian(double t, const double* y, double* values) override;
  std::vector<double> absolute_tolerances(double relative_tolerance) const override;
  /// One lift-table step of cam angle at the highest speed of the profile.
  double max_step_s() const override;

  /// Quasi-static state at t0: static equilibrium under preloads and cam lifts (Newton on the
  /// force balance), velocities from the equilibrium's rate of change, films at steady state.
  /// @throws std::runtime_error if the equilibrium does not converge
  std::vector<double> initial_state(double t0) const;

  /// Outputs at t from the state and its derivative.
  void output(double t, const double* y, const double* ydot, Sample& out) const;
  const OutputLayout& layout() const { return layout_; }
  const SpeedProfile& speed() const { return speed_; }

  /// "In.2 tappet velocity", "shaft node 7 bending y": for error messages.
  std::string describe_state(int index) const override;
  std::string failure_reason() const override { return failure_; }
  int root_count() const override { return options_.locate_cam_contact_events ? ne_ : 0; }
  void roots(double t, const double* y, double* g) const override;
  int position_count() const { return nq_; }

  /// Total mechanical energy at t (kinetic + elastic + potential of the constant preloads),
  /// for checks: conserved when the shaft stands still and damping and friction are off.
  double energy(double t, const double* y) const;

 private:
  struct Element;
  struct JacobianSink;
  /// Where an element's cam contact is: the lift at the locally twisted cam angle and the
  /// shaft's motion along and across the tappet axis at the cam.
  struct CamContactState {
    int yq = 0, zq = 0, xt = 0;  ///< q indices: bending y and z at the cam node, the tappet
    double phi = 0, phi_rate = 0, wn = 0, wn_rate = 0, wt = 0;
    CamLift lift;
  };
  CamContactState cam_state(const Element& el, double angle_rad, const double* y) const;
  CamTappetResult<double> cam_contact(const Element& el, const CamContactState& st,
                                      const double* y, double film, double omega) const;
  void forces(double t, const double* y, double* f, double* film_rate, JacobianSink* jac) const;
  int torsion_index(int node) const;  ///< q index of a node's torsion DOF, -1 if prescribed
  std::vector<double> steady_films(double t, const double* y) const;
  int q_of_structure_dof(int d) const { return d < 4 * nodes_ ? d : d + nt_; }

  EngineStructure structure_;
  SpeedProfile speed_;
  std::vector<Element> elements_;
  std::vector<CamProfile> profiles_;
  int nodes_ = 0, nt_ = 0, nq_ = 0, ne_ = 0;
  bool prescribed_drive_ = true;
  DriveEnd drive_;
  Eigen::VectorXd mass_;                 // diagonal, per q
  Eigen::SparseMatrix<double> k_, c_;    // linear structure in q space
  Eigen::VectorXd constant_force_;
  Eigen::VectorXd torsion_mass_;         // per torsion node (all nodes)
  Eigen::MatrixXd torsion_k_row0_, torsion_c_row0_;  // reaction at the input node
  std::vector<int> col_starts_, row_indices_;
  Eigen::SparseMatrix<double> jac_pattern_;
  Eigen::SparseMatrix<double> jac_work_;           // jacobian()'s values, reused
  std::vector<double> force_work_, film_work_;     // jacobian()'s scratch, reused
  OutputLayout layout_;
  mutable double lift_scale_ = 1.0;  ///< < 1 only during the initial-state continuation
  mutable bool quasi_static_ = false;  ///< true only while the initial state is solved
  std::string failure_;
  Options options_;
};

}  // namespace valvetrain_hil::model
