// One valve-train element as a chain of lumped masses joined by springs and contacts:
// rigid tappet; pushrod, rocker arm (rotation and pivot translation on its pedestal) and valve
// (upper and lower mass) as 2-DOF subsystems; the valve spring as a distributed body, the wave
// equation discretised into `spring.elements` segments over its active coils (Pisano &
// Freudenstein 1983: a lumped spring shows no surge), the inactive coils under the retainer
// moving with the valve; contacts that carry load only in compression.
//
// Coordinates, all positive in the valve-opening direction: tappet and pushrod move up, the
// valve moves down into the cylinder, the rocker turns so that its pushrod end rises; the
// pivot translation is positive away from the pedestal. DOFs:
//   0 tappet, 1 pushrod lower end, 2 pushrod upper end, 3 rocker angle [rad],
//   4 rocker pivot, 5 valve upper mass (tip, retainer), 6 valve lower mass (stem, head),
//   7 .. 7 + N - 2 the spring's inner nodes from the head end (N = spring.elements).
// The cam acts through the cam-tappet contact on an input displacement u (cam lift plus the
// shaft's deflection along the tappet axis).
//
// Every connection has a compression delta = a . q + a_u u - gap; it pushes its DOFs with
// F = k delta + c delta' along -a (a spring between two masses pushes them apart). Damping
// c = 2 zeta sqrt(k m_eff), m_eff = 1 / sum(a_j^2 / m_j) the mass the connection sees; the
// spring's segments instead carry stiffness-proportional damping that gives the configured
// ratio at the first surge mode.
#pragma once

#include "valvetrain_hil/model/engine_parameters.h"

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace valvetrain_hil::model {

class ValveTrainElement {
 public:
  enum Dof { kTappet = 0, kPushrodLower, kPushrodUpper, kRockerAngle, kRockerPivot, kValveUpper,
             kValveLower, kSpringFirst };

  struct Connection {
    std::string name;
    bool unilateral = false;     ///< contact: no force while delta <= 0
    double stiffness = 0.0;      ///< [N/m]
    double damping = 0.0;        ///< [N s/m]
    double gap = 0.0;            ///< [m] (the lash for the rocker-valve contact)
    std::vector<std::pair<int, double>> a;  ///< sparse coefficients of delta on the DOFs
    double a_input = 0.0;        ///< coefficient of the cam input u
  };

  /// Connection indices of the named contacts and structural springs.
  enum ConnectionIndex { kCamTappet = 0, kTappetPushrod, kPushrodSpring, kPushrodRocker,
                         kPedestal, kRockerValve, kValveStem, kValveSeat, kSpringSegments };

  explicit ValveTrainElement(const ValveTrainParameters& p);

  int dof_count() const { return static_cast<int>(mass_.size()); }
  const Eigen::VectorXd& mass() const { return mass_; }  ///< diagonal [kg] or [kg m^2]
  const std::vector<Connection>& connections() const { return connections_; }
  const ValveTrainParameters& parameters() const { return p_; }
  int spring_segments() const { return p_.spring.elements; }

  /// Compression of connection i at state q and input u.
  double compression(int i, const Eigen::VectorXd& q, double u) const;

  /// Linear K and C with the given connections closed (others left out), e.g. for modes
  /// with the valve off its seat and the lash taken up.
  Eigen::MatrixXd stiffness(const std::vector<bool>& closed) const;
  Eigen::MatrixXd damping(const std::vector<bool>& closed) const;
  /// The "valve open" set: every connection closed except the valve seat.
  std::vector<bool> valve_open_set() const;

  /// Surge frequencies [Hz] of the discretised spring alone, fixed at both ends.
  std::vector<double> spring_surge_hz() const;

  /// Displacement of the chain's points in the opening direction for a DOF vector: tappet,
  /// pushrod (mean of its ends), rocker at the valve (l_v theta - pivot), valve (mean),
  /// used to tell the overall mode by its shape.
  Eigen::Vector4d chain_points(const Eigen::VectorXd& mode) const;

 private:
  void add(Connection c, double zeta);
  ValveTrainParameters p_;
  Eigen::VectorXd mass_;
  std::vector<Connection> connections_;
};

/// Modes of one element with the valve off its seat and all other contacts closed, the cam
/// held still (rigid shaft).
struct ElementModes {
  std::vector<double> frequencies_hz;  ///< ascending
  double overall_mode_hz = 0.0;        ///< tappet, pushrod, rocker, valve in phase, largest valve share
  int overall_mode_index = -1;
  std::vector<double> spring_surge_hz;  ///< spring alone, fixed-fixed
};

ElementModes element_modes(const ValveTrainElement& element);

}  // namespace valvetrain_hil::model
