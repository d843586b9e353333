// Finite-element model of the camshaft: Euler-Bernoulli beam elements in the two bending
// planes (y, z) and torsion elements at the same nodes.
//
// Nodes sit at the shaft ends, every segment boundary, every cam and journal centre, and are
// refined so that no element exceeds the configured maximum length. Per node the bending DOFs
// are (v, dv/dx) in each plane, the same element matrices serving both planes because slopes
// (not rotations) are the DOFs; the torsion DOF is the angle phi.
// Element matrices (Przemieniecki, Theory of Matrix Structural Analysis, 1968, ch. 5 and 11):
//   bending  K = EI/L^3 [[12, 6L, -12, 6L], [6L, 4L^2, -6L, 2L^2], [-12, -6L, 12, -6L],
//                        [6L, 2L^2, -6L, 4L^2]]
//            M = rho A L / 420 [[156, 22L, 54, -13L], [22L, 4L^2, 13L, -3L^2],
//                               [54, 13L, 156, -22L], [-13L, -3L^2, -22L, 4L^2]]   (consistent)
//   torsion  K = G J / L [[1, -1], [-1, 1]],  M = rho J L / 6 [[2, 1], [1, 2]]
// with A = pi (Do^2 - Di^2) / 4, I = pi (Do^4 - Di^4) / 64, J = 2 I (hollow circular sections).
// A lumped (diagonal) mass alternative (HRZ lumping) puts half of each element's mass and polar
// inertia on its nodes and m L^2 / 78 on the slopes; it keeps the dynamic model's mass matrix
// diagonal.
#pragma once

#include "valvetrain_hil/model/engine_parameters.h"

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace valvetrain_hil::model {

enum class MassMatrix { Consistent, Lumped };

struct ShaftSection {
  double area_m2 = 0.0;
  double second_moment_m4 = 0.0;  ///< I about a diameter
  double polar_moment_m4 = 0.0;   ///< J = 2 I
};

ShaftSection circular_section(double outer_diameter_m, double inner_diameter_m);

class CamshaftFe {
 public:
  /// Builds the mesh and the element matrices; cams' and journals' nodes are located.
  /// @throws std::invalid_argument for an empty or inconsistent shaft.
  CamshaftFe(const CamshaftParameters& shaft, const std::vector<CamParameters>& cams,
             MassMatrix mass = MassMatrix::Consistent);

  int node_count() const { return static_cast<int>(x_.size()); }
  const std::vector<double>& node_positions_m() const { return x_; }
  /// Node index of each cam (same order as the cams given) and journal.
  const std::vector<int>& cam_nodes() const { return cam_nodes_; }
  const std::vector<int>& journal_nodes() const { return journal_nodes_; }

  /// One bending plane: 2 DOFs per node (v_i at 2i, slope at 2i + 1). Journals included in K
  /// and C (their stiffness and damping in that plane); Rayleigh damping C = a M + b K_shaft
  /// plus the journal dampers.
  enum class Plane { Y, Z };
  const Eigen::MatrixXd& bending_mass() const { return m_bend_; }
  Eigen::MatrixXd bending_stiffness(Plane plane) const;
  Eigen::MatrixXd bending_damping(Plane plane) const;

  /// Torsion: 1 DOF per node. Free-free (the drive's constraint is applied by the user).
  const Eigen::MatrixXd& torsion_mass() const { return m_tors_; }
  const Eigen::MatrixXd& torsion_stiffness() const { return k_tors_; }
  Eigen::MatrixXd torsion_damping() const;

  /// Total mass of the shaft [kg] (a check of the assembly).
  double total_mass_kg() const { return mass_kg_; }

 private:
  CamshaftParameters shaft_;
  std::vector<double> x_;
  std::vector<int> cam_nodes_, journal_nodes_;
  Eigen::MatrixXd m_bend_, k_bend_, m_tors_, k_tors_;
  double mass_kg_ = 0.0;
};

/// Natural frequencies [Hz] of M q'' + K q = 0, ascending, rigid-body modes (below
/// `floor_hz`) removed.
std::vector<double> natural_frequencies_hz(const Eigen::MatrixXd& m, const Eigen::MatrixXd& k,
                                           double floor_hz = 1e-3);

/// Removes the DOFs in `fixed` (rows and columns), for constraints such as a prescribed
/// input angle.
Eigen::MatrixXd remove_dofs(const Eigen::MatrixXd& a, const std::vector<int>& fixed);

}  // namespace valvetrain_hil::model
