// A valve-train element reduced below a cut-off frequency for the real-time model: modal
// coordinates of the linear chain in one contact state (the base: the cam contact closed, and
// the lash taken up with the valve off its seat or, for the seated base, the valve on its seat
// with the lash open; the tappet-free base, the seated one with the cam contact open too) plus
// the residual flexibility of the dropped modes along the three contacts that can open
// (cam-tappet, rocker-valve lash, valve seat). The stiff local modes of the contacts are gone;
// each contact's force follows from a 3x3 algebraic balance (its law in series with the
// residual flexibility), so the contacts stay unilateral. Work per evaluation is bounded (at
// most kNewtonIterations of the balance) and nothing is allocated after construction: the
// matrices have a fixed maximum size.
#pragma once

#include "valvetrain_hil/model/contact_balance.h"
#include "valvetrain_hil/model/contact_law.h"
#include "valvetrain_hil/model/engine_parameters.h"
#include "valvetrain_hil/model/modal_reduction.h"
#include "valvetrain_hil/model/valve_train_element.h"

#include <Eigen/Dense>

#include <functional>
#include <vector>
#include <type_traits>

namespace valvetrain_hil::model {

/// The contact forces of one evaluation (at namespace level: a nested struct's default member
/// initialisers cannot serve a default argument of its enclosing class).
struct ReducedElementForces {
  Eigen::Vector3d contact_N = Eigen::Vector3d::Zero();  ///< cam-tappet, rocker-valve, valve seat
  /// Contact corrections (force minus the base model's linear force): the next evaluation's
  /// Newton start.
  Eigen::Vector3d correction_N = Eigen::Vector3d::Zero();
  /// Each contact's compression [m] and its rate [m/s] (the residual part quasi-static).
  Eigen::Vector3d compression_m = Eigen::Vector3d::Zero(), compression_rate_m_s = Eigen::Vector3d::Zero();
};

/// A linear output of a reduced chain (a displacement, a velocity, a bilateral spring's force):
/// weights on the modal state and on the dropped modes' quasi-static terms, built once so that
/// an output costs two dot products of the retained modes' length.
struct ReducedElementProbe {
  using ModalVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 48, 1>;
  ModalVector on_eta, on_eta_dot;
  double constant = 0.0, on_u = 0.0, on_u_dot = 0.0, on_u_ddot = 0.0;
  double on_input_force = 0.0;  ///< times the closed cam spring's force k u + c u'
  Eigen::Vector3d on_correction = Eigen::Vector3d::Zero();
};

/// How the state of one base becomes that of another when the valve leaves or reaches its
/// seat: the chain's physical displacement and velocity (retained modes plus the dropped
/// modes' quasi-static share) projected on the new base's modes, eta' = Phi'^T M q. What the
/// old state held in the new base's dropped modes is lost (it is above the cut-off there).
struct ReducedElementProjection {
  Eigen::MatrixXd on_eta;         ///< new modes x old modes: Phi'^T M Phi
  Eigen::MatrixXd on_correction;  ///< new modes x 3: -Phi'^T M G_res B
  Eigen::VectorXd constant, on_input_force, on_u_ddot, on_u_dot;  ///< new modes
  /// The dropped modes' displacement under the damping of their quasi-static velocity,
  /// -G_res C psi u' (what the old base's contacts carry as res_damping_): without it a
  /// projection at 0.6 m/s of cam velocity changed the cam force by 234 N (measured).
  Eigen::VectorXd on_u_dot_displacement;
  double k_input = 0.0, c_input = 0.0;  ///< the closed cam spring's force k u + c u'
};

/// Several probes evaluated together: their modal weights as the columns of two matrices, so
/// an output of all of them is two small matrix products (one kernel call: a padded 8-row
/// product over [eta; eta'; scalars] instead, tried, took 10 % more instructions).
struct ReducedElementProbeSet {
  Eigen::MatrixXd on_eta, on_eta_dot;  ///< modes x probes
  Eigen::MatrixXd scalars;             ///< probes x 5: constant, u, u', u'', input force
  Eigen::MatrixXd on_correction;       ///< probes x 3
  int size() const { return static_cast<int>(on_eta.cols()); }
};

class ReducedElement {
 public:
  static constexpr int kContacts = 3;  // cam-tappet, rocker-valve, valve seat
  static constexpr int kMaxModes = 48;
  static constexpr int kNewtonIterations = 6;
  /// The balance stops when a Newton correction is below this (far below what any output
  /// resolves).
  static constexpr double kNewtonTolerance_N = 1e-3;
  using ModalVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxModes, 1>;
  static_assert(std::is_same_v<ModalVector, ReducedElementProbe::ModalVector>);
  using ModalMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxModes, kMaxModes>;
  using ModalByContact = Eigen::Matrix<double, Eigen::Dynamic, kContacts, 0, kMaxModes, kContacts>;

  /// @param seated_base the base with the valve on its seat and the lash open instead of the
  ///        valve off its seat and the lash taken up: the modes of a seated valve, where the
  ///        open base would carry the valve's stiff bounce on its seat (~6 kHz through the
  ///        residual, at any cut-off) in its retained coordinates
  /// @param seat_by_impact in the open base, no seat spring: the caller handles the valve's
  ///        arrival on its seat as an impact (RealtimeModel::contact_switches); else the seat acts
  ///        through the residual like the other contacts (the element alone, as in its tests)
  /// @param tappet_free with seated_base: the tappet side (tappet, pushrod, rocker) off its cam,
  ///        held by the rocker's return preload alone. The seated base holds it on its stiff
  ///        cam contact, whose mode (7.9 kHz on the default engine) is dropped with 40 % of the
  ///        tappet side's mass: flying off the base circle on the seated base, the tappet side
  ///        decelerated at 64 m/s^2 where the reference's does at 39 (measured). Here its
  ///        motion off the cam is a retained mode; the cam contact carries no force in this
  ///        base (the caller switches back to the seated base when the tappet reaches its cam,
  ///        RealtimeModel::contact_switches), and a soft spring (kFreeTappetSupport_N_m)
  ///        holds the tappet side's rigid motion in K.
  /// @throws std::invalid_argument if more than kMaxModes modes lie below the cut-off
  ReducedElement(const ValveTrainParameters& p, double cutoff_hz, bool seated_base = false,
                 bool seat_by_impact = false, bool tappet_free = false);
  bool seated_base() const { return in_base_[2]; }
  bool tappet_free() const { return !in_base_[0]; }
  /// The tappet-free base's spring from the tappet to ground [N/m]: its force over a
  /// millimetre of travel, 0.01 N, is 0.1 % of the default engine's 10 N return preload.
  static constexpr double kFreeTappetSupport_N_m = 10.0;
  /// The tappet side's mass as its rocker's return preload moves it [kg]: tappet, pushrod,
  /// the rocker's inertia at the pushrod cup.
  double tappet_side_mass_kg() const;

  /// A base contact whose flexibility the retained modes do not share (1 - k R_jj below
  /// kHeldRetainedShare: at cut-offs below 2 kHz, the cam contact of the seated base, where
  /// the tappet side's only mode on it is dropped). Its opening would leave the parts on
  /// either side with no inertia in the retained coordinates: no force satisfies the balance
  /// (its Jacobian is singular, the run went non-finite), so the contact is held closed, its
  /// correction 0: the modes feel the base's spring as it is, a pull included where the
  /// dropped modes' inertia exceeds the preload, while the force reported (and passed to the
  /// shaft and the lubrication) is clipped at zero. The tappet then does not leave the cam
  /// there: what such a cut-off gives up.
  bool held_closed(int contact) const { return held_[contact]; }
  static constexpr double kHeldRetainedShare = 1e-4;
  /// The dropped modes' inertia on the shaft's share of the cam input's acceleration is
  /// matched at this fraction of the cut-off (and at rest), a compromise chosen by measurement
  /// on the default engine, eight elements, 4 kHz (largest mode difference below the cut-off;
  /// in brackets the 3825 Hz shaft-element mode): 0 (first order) 1.05 %, 0.375 0.90 %,
  /// 0.5 0.81 % (0.78 %), 0.625 0.81 % (0.62 %; the 1.1 kHz mode then -0.56 %), 0.875 1.36 %
  /// (the lower modes' share overstated).
  static constexpr double kInertiaMatchFraction = 0.5;

  // With seat_by_impact the open base has no seat spring (RealtimeModel::contact_switches): through
  // the residual it would be a stiff mode (~6 kHz at any cut-off) in the retained coordinates,
  // which sets the step and rings on after seating.

  using Projection = ReducedElementProjection;
  /// The projection of this base's state onto `to`'s.
  Projection projection_to(const ReducedElement& to) const;
  /// `to`'s modal state from this base's state (eta, eta_dot) under the last evaluation's
  /// input and forces (allocation-free).
  static void project(const Projection& p, int from_modes, const double* eta, const double* eta_dot, double u,
                      double u_dot, double u_ddot, const ReducedElementForces& f, double* eta_to, double* eta_dot_to);

  int modes() const { return static_cast<int>(basis_.omega_rad_s.size()); }
  const ModalBasis& basis() const { return basis_; }
  double highest_retained_hz() const { return basis_.omega_rad_s.maxCoeff() / (2 * M_PI); }

  using Forces = ReducedElementForces;
  /// Modal accelerations for modal state (eta, eta_dot) and cam input u, u_dot, u_ddot (lift
  /// plus the shaft's deflection along the tappet axis); returns the contact forces. `warm` is
  /// the previous evaluation's result (its corrections start the balance). Pointers to
  /// modes() values each.
  ///
  /// The dropped modes follow the input quasi-statically (q_res = G_res e_t k u) and their
  /// inertia is kept to first order (the next term of (K - w^2 M)^-1 over the dropped modes:
  /// -G_res M G_res e_t k u''); without it the tappet's and pushrod's mass, which the retained
  /// modes carry only in part, is lost: measured, 15 % too little force drop at the nose.
  ///
  /// `u_ddot_shaft`: the share of u_ddot that is the shaft's acceleration at the cam, whose
  /// dropped-mode inertia at the contacts is matched at kInertiaMatchFraction of the cut-off.
  /// (The probes, measure(), and the projection between bases, project(), keep the first
  /// order for all of u_ddot: the matched term is held at the contacts only.)
  Forces evaluate(const double* eta, const double* eta_dot, double u, double u_dot,
                  double u_ddot, double* eta_ddot, const Forces& warm = Forces(),
                  double tolerance_N = kNewtonTolerance_N, double u_ddot_shaft = 0.0) const;

  /// evaluate() in its three parts, for a caller that solves several elements' balances side
  /// by side (RealtimeModel: solve_contact_balance over ContactBalanceLanes):
  ///  - the balance's inputs (the modal state's share of each contact's compression and its
  ///    rate, the input, the warm start) into lane `lane` of `s`;
  void balance_inputs(const double* eta, const double* eta_dot, double u, double u_dot, double u_ddot,
                      double u_ddot_shaft, const Forces& warm, ContactBalanceState& s, int lane) const;
  ///  - this element's balance as lane `lane` of `lanes` (its base's: set again after a switch);
  void balance_lane(ContactBalanceLanes& lanes, int lane) const;
  ///  - the modal accelerations for the balance's corrections g (3), as coupling() with
  ///    own_damping false, evaluate() with both true.
  void accelerations(const double* eta, const double* eta_dot, double u, double u_dot, const double* g,
                     double* eta_ddot, bool own_stiffness, bool own_damping) const;
  /// Lane `lane` of a solved balance as an evaluation's forces.
  static Forces forces_of(const ContactBalanceState& s, int lane) {
    Forces f;
    for (int j = 0; j < kContacts; ++j) {
      f.contact_N[j] = s.force[j][lane];
      f.correction_N[j] = s.g[j][lane];
      f.compression_m[j] = s.compression[j][lane];
      f.compression_rate_m_s[j] = s.rate[j][lane];
    }
    return f;
  }

  /// As evaluate(), without each mode's own damping (-c_ii eta_i') and, unless
  /// with_own_stiffness, its own stiffness (-w_i^2 eta_i): the accelerations for a scheme that
  /// integrates those exactly (modal_flow.h).
  Forces coupling(const double* eta, const double* eta_dot, double u, double u_dot, double u_ddot,
                  double* coupling, bool with_own_stiffness, const Forces& warm = Forces(),
                  double u_ddot_shaft = 0.0) const;
  /// Each mode's own stiffness w_i^2 and damping c_ii.
  const ModalVector& modal_stiffness() const { return omega2_; }
  ModalVector modal_damping_diagonal() const { return modal_damping_.diagonal(); }
  /// Largest absolute row sum of the damping between modes (what coupling() leaves explicit).
  double coupling_damping_bound() const { return modal_damping_coupling_.cwiseAbs().rowwise().sum().maxCoeff(); }

  /// The cam input u(t) and its rates (lift plus shaft deflection along the tappet axis).
  using Input = std::function<void(double t, double& u, double& u_dot, double& u_ddot)>;
  /// One classical Runge-Kutta step of (eta, eta_dot) from t to t + h; returns the contact
  /// forces at t. (A reference scheme for tests; the real-time model steps with Verlet.)
  Forces rk4_step(double t, double h, const Input& input, Eigen::VectorXd& eta,
                  Eigen::VectorXd& eta_dot) const;

  /// Valve acceleration from coupling() accelerations and the modal state: the modal part plus
  /// the dropped modes' quasi-static share of the input. `inverse_mass` (modes() values, or
  /// null for 1): a mass-scaled Verlet's scaling of each mode's mass (its stiffness in the
  /// kicks, so with_own_stiffness), whose accelerations are then the modal forces times it.
  /// `first_modes` (>= 0): the lowest modes only, the others' share left out (a modal low-pass:
  /// below their frequencies a mode's acceleration at the valve, its force less its stiffness'
  /// pull, nearly cancels).
  double valve_accel_from_coupling(const double* eta, const double* eta_dot, const double* coupling,
                                   bool with_own_stiffness, double u_ddot,
                                   const double* inverse_mass = nullptr, int first_modes = -1) const;
  /// The retained modes' share of an impulse on the valve (its lower mass, where the seat acts)
  /// that changes the valve's velocity by delta_v: eta_dot += phi_v delta_v / |phi_v|^2.
  void add_valve_impulse(double* eta_dot, double delta_v_m_s) const;
  using Probe = ReducedElementProbe;
  /// Displacement of one of the chain's DOFs (ValveTrainElement's order): the modal part plus
  /// the dropped modes' quasi-static response to the loads of the evaluation.
  Probe displacement(int dof) const;
  /// Velocity of one of the chain's DOFs: modal part plus the dropped modes' quasi-static
  /// following of the input.
  Probe velocity(int dof) const;
  /// Force of one of the chain's bilateral connections (ValveTrainElement::connections()).
  Probe connection_force(int connection) const;
  /// on_compression times a connection's compression plus on_rate times its rate (its force
  /// with its stiffness and damping; 1, 0 and 0, 1 the compression and its rate alone).
  Probe connection_combination(int connection, double on_compression, double on_rate) const;
  using ProbeSet = ReducedElementProbeSet;
  static ProbeSet probe_set(const std::vector<Probe>& probes);
  /// Every probe of the set into out[0 .. size) (allocation-free).
  void measure(const ProbeSet& set, const double* eta, const double* eta_dot, double u, double u_dot,
               double u_ddot, const Forces& f, double* out) const;
  /// Modal state of the static equilibrium at lift u (valve closed or open).
  Eigen::VectorXd equilibrium(double u) const;

  const ValveTrainElement& full() const { return full_; }

 private:
  ValveTrainElement full_;
  ModalBasis basis_;
  ModalByContact phi_t_b_;        // Phi^T B (m x 3)
  Forces evaluate_impl(const double* eta, const double* eta_dot, double u, double u_dot, double u_ddot,
                       double* eta_ddot, const Forces& warm, double tolerance_N, double u_ddot_shaft,
                       bool own_stiffness, bool own_damping) const;

  ModalMatrix modal_damping_;     // Phi^T C Phi (symmetric)
  ModalMatrix modal_damping_coupling_;  // the same without its diagonal
  ModalVector omega2_;            // retained w_i^2
  ModalVector modal_const_;       // Phi^T f_const
  ModalVector modal_input_;       // Phi^T e_t
  ModalVector modal_input_rate_;  // -Phi^T C psi: damping of the dropped modes' motion
  Eigen::Matrix3d residual_;      // B^T G_res B
  Eigen::Vector3d res_const_, res_input_, res_inertia_, res_damping_, gap_, input_coeff_;
  Eigen::VectorXd psi_;  // G_res e_t k: the dropped modes' static response per unit u
  // For building probes (outputs) only:
  Eigen::MatrixXd shapes_;         // Phi (n x m)
  Eigen::MatrixXd g_res_b_;        // G_res B (n x 3)
  Eigen::VectorXd g_res_const_, g_res_input_;  // G_res f_const, G_res e_t (n)
  Eigen::VectorXd g_res_inertia_;  // -G_res M G_res e_t k (n)
  Eigen::VectorXd g_res_damping_;  // -G_res C psi (n): the dropped modes' displacement per unit u'
  Eigen::Vector3d res_inertia_shaft_;  // at the contacts, per unit of the shaft's u'': matched minus first order
  double valve_input_accel_ = 0.0;  // valve's quasi-static acceleration per unit u
  double k_ct_ = 0, c_ct_ = 0;
  ContactLaw laws_[kContacts];
  bool in_base_[kContacts] = {true, true, false};
  bool has_law_[kContacts] = {true, true, true};  // false: the contact acts by base switches only
  bool held_[kContacts] = {false, false, false};  // held_closed()
  ContactBalanceLanes balance_;  // lane 0 this element's, for evaluate() alone
  ModalVector valve_row_;
  ModalVector valve_row_damping_, valve_row_stiffness_;  // -row .* c_ii, row .* w_i^2
};

}  // namespace valvetrain_hil::model
