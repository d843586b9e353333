// Modal reduction of the camshaft below a cut-off: retained frequencies are the full model's;
// with the residual flexibility the static deflection at the cams is exact; below the cut-off
// the harmonic response at a cam converges to the full FE response.
#include "valvetrain_hil/model/modal_reduction.h"

#include "valvetrain_hil/config/engine_loader.h"
#include "valvetrain_hil/model/camshaft_fe.h"
#include "valvetrain_hil/model/valve_train_element.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace valvetrain_hil;
using namespace valvetrain_hil::model;

namespace {
struct Shaft {
  Eigen::MatrixXd m, k;
  std::vector<int> cams;  // bending-y DOFs of the cam nodes
};
Shaft shipped_shaft() {
  const auto e = config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
  const CamshaftFe fe(e.camshaft, e.cams, MassMatrix::Lumped);
  Shaft s{fe.bending_mass(), fe.bending_stiffness(CamshaftFe::Plane::Y), {}};
  for (const int n : fe.cam_nodes()) s.cams.push_back(2 * n);
  return s;
}
}  // namespace

TEST(ModalReduction, RetainedFrequenciesAreTheFullModels) {
  const Shaft s = shipped_shaft();
  const ModalBasis b = modal_reduction(s.m, s.k, 4000.0, s.cams);
  const auto full = natural_frequencies_hz(s.m, s.k);
  ASSERT_GE(b.omega_rad_s.size(), 2);
  for (Eigen::Index i = 0; i < b.omega_rad_s.size(); ++i) {
    EXPECT_NEAR(b.omega_rad_s[i] / (2 * M_PI), full[static_cast<std::size_t>(i)], 1e-6 * full[static_cast<std::size_t>(i)]);
    EXPECT_LE(b.omega_rad_s[i] / (2 * M_PI), 4000.0);
  }
  EXPECT_GT(b.highest_dropped_hz, 4000.0);
  // Mass-normalised shapes.
  const Eigen::MatrixXd pmp = b.shapes.transpose() * s.m * b.shapes;
  EXPECT_LT((pmp - Eigen::MatrixXd::Identity(pmp.rows(), pmp.cols())).norm(), 1e-9);
}

TEST(ModalReduction, StaticDeflectionAtTheCamsIsExactWithTheResidualFlexibility) {
  const Shaft s = shipped_shaft();
  const ModalBasis b = modal_reduction(s.m, s.k, 4000.0, s.cams);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(s.cams.size()));
  f[2] = 1500.0;  // In.2
  f[3] = 900.0;   // Ex.2
  Eigen::VectorXd fq = Eigen::VectorXd::Zero(s.k.rows());
  for (std::size_t i = 0; i < s.cams.size(); ++i) fq[s.cams[i]] = f[static_cast<Eigen::Index>(i)];
  const Eigen::VectorXd exact = s.k.ldlt().solve(fq);
  const Eigen::VectorXd reduced = b.static_response(f);
  double truncation_error = 0, largest = 0;
  for (const int d : s.cams) largest = std::max(largest, std::abs(exact[d]));
  for (std::size_t i = 0; i < s.cams.size(); ++i) {
    EXPECT_NEAR(reduced[static_cast<Eigen::Index>(i)], exact[s.cams[i]], 1e-9 * largest);
    const double modal_only = reduced[static_cast<Eigen::Index>(i)] -
                              (b.residual_flexibility * f)[static_cast<Eigen::Index>(i)];
    truncation_error = std::max(truncation_error, std::abs(modal_only - exact[s.cams[i]]));
  }
  // Plain truncation would miss a visible part of the static deflection (measured: 1.3 um of
  // 35 um, 3.7 %, with the 4 kHz cut-off; more than the 5 % fidelity budget leaves).
  EXPECT_GT(truncation_error, 0.02 * largest);
  EXPECT_GT(largest, 1e-6);
}

TEST(ModalReduction, HarmonicResponseBelowTheCutOffMatchesTheFullModel) {
  // Undamped response to a force at In.2 at 300 Hz (a cam-harmonic band): full
  // (K - w^2 M)^-1 f against the reduced sum_i phi_i phi_i^T / (w_i^2 - w^2) f plus the residual
  // flexibility: within 1 %.
  const Shaft s = shipped_shaft();
  const ModalBasis b = modal_reduction(s.m, s.k, 4000.0, s.cams);
  const double w = 2 * M_PI * 300.0;
  Eigen::VectorXd fq = Eigen::VectorXd::Zero(s.k.rows());
  fq[s.cams[2]] = 1.0;
  const Eigen::VectorXd full = (s.k - w * w * s.m).lu().solve(fq);
  const Eigen::VectorXd phi_f = b.shapes.transpose() * fq;
  const Eigen::VectorXd eta = phi_f.cwiseQuotient((b.omega_rad_s.cwiseAbs2().array() - w * w).matrix());
  Eigen::VectorXd f_att = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(s.cams.size()));
  f_att[2] = 1.0;
  for (std::size_t i = 0; i < s.cams.size(); ++i) {
    const double reduced = b.shapes.row(s.cams[i]).dot(eta) + (b.residual_flexibility * f_att)[static_cast<Eigen::Index>(i)];
    EXPECT_NEAR(reduced, full[s.cams[i]], 0.01 * std::abs(full[s.cams[2]])) << "cam " << i;
  }
}

TEST(ModalReduction, RejectsAFreeStructure) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(2, 2), k(2, 2);
  k << 1, -1, -1, 1;
  EXPECT_THROW(modal_reduction(m, k, 100.0, {0}), std::invalid_argument);
}

TEST(ModalReduction, ValveTrainElementAtItsUnilateralContacts) {
  // The element with the lash taken up and the valve off its seat, reduced at 4 kHz with
  // residual flexibility along the three contacts that can open (cam-tappet, rocker-valve,
  // valve seat): its 12 modes below the cut-off are the full chain's, and the quasi-static
  // compression of each contact under forces at all three is exact.
  const auto e = config::load_engine_file(std::string(VT_CONFIG_DIR) + "/engine_4cyl_diesel.yaml").engine;
  const ValveTrainElement el(e.valve_trains[0]);
  const Eigen::MatrixXd m = el.mass().asDiagonal();
  const Eigen::MatrixXd k = el.stiffness(el.valve_open_set());
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(el.dof_count(), 3);
  const int contacts[] = {ValveTrainElement::kCamTappet, ValveTrainElement::kRockerValve,
                          ValveTrainElement::kValveSeat};
  for (int j = 0; j < 3; ++j)
    for (const auto& [dof, a] : el.connections()[static_cast<std::size_t>(contacts[j])].a) b(dof, j) = a;
  const ModalBasis basis = modal_reduction(m, k, 4000.0, b);
  EXPECT_EQ(basis.omega_rad_s.size(), 12);
  const auto full = element_modes(el).frequencies_hz;
  for (Eigen::Index i = 0; i < basis.omega_rad_s.size(); ++i)
    EXPECT_NEAR(basis.omega_rad_s[i] / (2 * M_PI), full[static_cast<std::size_t>(i)], 1e-6 * full[static_cast<std::size_t>(i)]);
  // Forces along the contacts (a spring pushes its DOFs along -a): f_q = -B g.
  const Eigen::Vector3d g(800.0, 450.0, 120.0);
  const Eigen::VectorXd exact = b.transpose() * k.ldlt().solve(-b * g);
  const Eigen::VectorXd reduced = basis.static_response(-g);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(reduced[j], exact[j], 1e-9 * exact.cwiseAbs().maxCoeff()) << j;
  // Without the residual part a contact's compression is mostly missing (measured: 77.5 % for
  // the worst of the three; the contacts' own stiffness sits in modes far above the cut-off).
  const Eigen::VectorXd modal_only = reduced - basis.residual_flexibility * -g;
  double worst = 0;
  for (int j = 0; j < 3; ++j) worst = std::max(worst, std::abs(modal_only[j] - exact[j]) / std::abs(exact[j]));
  std::printf("element at 4 kHz: plain truncation misses up to %.1f %% of a contact's compression\n", 100 * worst);
  EXPECT_GT(worst, 0.3);
  // G_res is a flexibility: symmetric, positive semi-definite.
  EXPECT_LT((basis.residual_flexibility - basis.residual_flexibility.transpose()).norm(),
            1e-9 * basis.residual_flexibility.norm());
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(basis.residual_flexibility).eigenvalues().minCoeff(),
            -1e-12 * basis.residual_flexibility.norm());
}
