// The assembled structure of the engine's camshaft and its active valve trains: one DOF
// vector [shaft plane y (2 per node) | shaft plane z (2 per node) | element 0 | element 1 ...]
// with the mass matrix, the linear structural stiffness and damping (shaft, journals, and the
// elements' bilateral springs), and every connection of every element mapped onto it. The
// cam-tappet contact acts along the tappet axis n = (cos a, sin a) in the y-z section, so the
// shaft's deflection along n adds to the cam's input: this is how elements couple through the
// shaft. Torsion is kept apart (CamshaftFe's torsion matrices): it couples to the valve
// trains only through the contact offset, which vanishes in the linearisation about a closed
// train at rest.
#pragma once

#include "valvetrain_hil/model/camshaft_fe.h"
#include "valvetrain_hil/model/engine_parameters.h"
#include "valvetrain_hil/model/valve_train_element.h"

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace valvetrain_hil::model {

class EngineStructure {
 public:
  /// @param active display names of the elements on the shaft (empty: bare shaft)
  EngineStructure(const EngineParameters& engine, const std::vector<std::string>& active,
                  MassMatrix mass = MassMatrix::Consistent);

  const CamshaftFe& shaft() const { return shaft_; }
  int dof_count() const { return n_dof_; }
  int shaft_dof_count() const { return 4 * shaft_.node_count(); }
  int y_dof(int node, int k = 0) const { return 2 * node + k; }
  int z_dof(int node, int k = 0) const { return 2 * shaft_.node_count() + 2 * node + k; }

  struct Element {
    std::string name;
    int cam_index = 0;  ///< in EngineParameters::cams
    int shaft_node = 0;
    double tappet_axis_angle_rad = 0.0;
    int offset = 0;     ///< first global DOF of this element
    ValveTrainElement model;
  };
  const std::vector<Element>& elements() const { return elements_; }

  const Eigen::MatrixXd& mass() const { return m_; }
  /// Structural stiffness: shaft with journals plus the elements' bilateral springs and, for
  /// each element, the contacts in `closed_contacts` (per element, by connection index).
  Eigen::MatrixXd stiffness(const std::vector<int>& closed_contacts) const;
  Eigen::MatrixXd damping(const std::vector<int>& closed_contacts) const;

  /// Global coefficient vector of connection `c` of element `e` (compression = a . q + ...).
  std::vector<std::pair<int, double>> global_coefficients(int e, int c) const;

  /// Contacts closed for the modal analysis: lash taken up, cam to valve closed, valve off
  /// its seat.
  static std::vector<int> modal_contacts();

 private:
  Eigen::MatrixXd assemble(const std::vector<int>& closed, bool stiffness) const;
  CamshaftFe shaft_;
  std::vector<Element> elements_;
  int n_dof_ = 0;
  Eigen::MatrixXd m_;
  Eigen::MatrixXd k_shaft_, c_shaft_;
};

/// One mode of the coupled structure, with where its kinetic energy sits.
struct StructureMode {
  double frequency_hz = 0.0;
  double shaft_normal_share = 0.0;      ///< along the (first element's or y) tappet axis
  double shaft_tangential_share = 0.0;  ///< across it
  double elements_share = 0.0;
};

/// All modes of M q'' + K q = 0, ascending.
std::vector<StructureMode> structure_modes(const EngineStructure& s, const Eigen::MatrixXd& k,
                                           double reference_axis_angle_rad);

/// Camshaft bending modes [Hz], ascending: those whose kinetic energy lies mostly (> 50 %) in
/// the shaft, split by the tappet axis at `axis_rad` into normal and tangential. Where plane z
/// is exactly decoupled from plane y and the elements (tappet axes along y, the default),
/// the two are solved apart, so degenerate pairs of an isotropic shaft are never mixed.
struct BendingModes {
  std::vector<double> normal_hz, tangential_hz;
};
BendingModes camshaft_bending_modes(const EngineStructure& s, const Eigen::MatrixXd& k,
                                    double axis_rad);

}  // namespace valvetrain_hil::model
