// Camshaft FE against analytic results: uniform-beam bending frequencies (beta-L tables),
// torsion of a uniform shaft, and a static beam on three elastic journals solved here by the
// flexibility method, independently of the FE assembly.
#include "valvetrain_hil/model/camshaft_fe.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace valvetrain_hil::model;

namespace {
constexpr double kE = 2.1e11, kG = 8.1e10, kRho = 7850.0, kL = 0.55;

CamshaftParameters uniform(double d_o, double d_i, double max_len) {
  CamshaftParameters s;
  s.material = {kE, kG, kRho};
  s.segments = {{0.0, kL, d_o, d_i}};
  s.max_element_length_m = max_len;
  return s;
}

Journal journal(double x, double k) {
  Journal j;
  j.name = "J";
  j.position_m = x;
  j.width_m = 0.0;
  j.stiffness_y_N_m = k;
  j.stiffness_z_N_m = k;
  return j;
}

double beam_hz(double beta_l, double d_o, double d_i) {
  const ShaftSection s = circular_section(d_o, d_i);
  return beta_l * beta_l / (2 * M_PI * kL * kL) * std::sqrt(kE * s.second_moment_m4 / (kRho * s.area_m2));
}
}  // namespace

TEST(CamshaftFe, SectionProperties) {
  const ShaftSection s = circular_section(0.04, 0.025);
  EXPECT_NEAR(s.area_m2, M_PI * (0.04 * 0.04 - 0.025 * 0.025) / 4, 1e-15);
  EXPECT_NEAR(s.second_moment_m4, M_PI * (std::pow(0.04, 4) - std::pow(0.025, 4)) / 64, 1e-18);
  EXPECT_DOUBLE_EQ(s.polar_moment_m4, 2 * s.second_moment_m4);
}

// Tolerance: 1 % for the first three modes (the bound); the FE error is far smaller.
TEST(CamshaftFe, FreeFreeBendingSolidAndHollow) {
  const double beta[] = {4.7300, 7.8532, 10.9956};
  for (const auto& [d_o, d_i] : {std::pair{0.032, 0.0}, std::pair{0.040, 0.025}}) {
    const CamshaftFe fe(uniform(d_o, d_i, 0.02), {});
    const auto f = natural_frequencies_hz(fe.bending_mass(), fe.bending_stiffness(CamshaftFe::Plane::Y), 1.0);
    ASSERT_GE(f.size(), 3u);
    for (int n = 0; n < 3; ++n) EXPECT_NEAR(f[n] / beam_hz(beta[n], d_o, d_i), 1.0, 0.01) << n;
  }
}

TEST(CamshaftFe, PinnedPinnedWithStiffEndJournals) {
  auto s = uniform(0.032, 0.0, 0.02);
  s.journals = {journal(0.0, 1e13), journal(kL, 1e13)};
  const CamshaftFe fe(s, {});
  const auto f = natural_frequencies_hz(fe.bending_mass(), fe.bending_stiffness(CamshaftFe::Plane::Z), 1.0);
  for (int n = 1; n <= 3; ++n) EXPECT_NEAR(f[n - 1] / beam_hz(n * M_PI, 0.032, 0.0), 1.0, 0.01) << n;
}

TEST(CamshaftFe, MeshConvergence) {
  // Error of the third free-free mode falls steadily with refinement and is below 1 % once
  // elements are 0.05 m (11 elements) or shorter.
  double previous = INFINITY;
  for (const double h : {0.275, 0.14, 0.07, 0.035, 0.0175}) {
    const CamshaftFe fe(uniform(0.032, 0.0, h), {});
    const auto f = natural_frequencies_hz(fe.bending_mass(), fe.bending_stiffness(CamshaftFe::Plane::Y), 1.0);
    const double err = std::abs(f[2] / beam_hz(10.9956, 0.032, 0.0) - 1.0);
    EXPECT_LT(err, previous);
    previous = err;
    if (h <= 0.07) {
      EXPECT_LT(err, 0.01) << h;
    }
  }
}

TEST(CamshaftFe, LumpedMassConvergesToo) {
  const CamshaftFe fe(uniform(0.032, 0.0, 0.01), {}, MassMatrix::Lumped);
  const auto f = natural_frequencies_hz(fe.bending_mass(), fe.bending_stiffness(CamshaftFe::Plane::Y), 1.0);
  const double beta[] = {4.7300, 7.8532, 10.9956};
  for (int n = 0; n < 3; ++n) EXPECT_NEAR(f[n] / beam_hz(beta[n], 0.032, 0.0), 1.0, 0.01) << n;
}

TEST(CamshaftFe, TorsionFreeFreeAndFixedFree) {
  const CamshaftFe fe(uniform(0.032, 0.0, 0.01), {});
  const double c = std::sqrt(kG / kRho);
  const auto ff = natural_frequencies_hz(fe.torsion_mass(), fe.torsion_stiffness(), 1.0);
  for (int n = 1; n <= 3; ++n) EXPECT_NEAR(ff[n - 1] / (n / (2 * kL) * c), 1.0, 0.01) << n;
  const auto fx = natural_frequencies_hz(remove_dofs(fe.torsion_mass(), {0}),
                                         remove_dofs(fe.torsion_stiffness(), {0}), 1.0);
  for (int n = 1; n <= 3; ++n) EXPECT_NEAR(fx[n - 1] / ((2 * n - 1) / (4 * kL) * c), 1.0, 0.01) << n;
}

TEST(CamshaftFe, NodesAtCamsJournalsAndSegmentBoundaries) {
  auto s = uniform(0.032, 0.0, 0.02);
  s.segments = {{0.0, 0.2, 0.04, 0.0}, {0.2, kL, 0.032, 0.0}};
  s.journals = {journal(0.03, 1e8)};
  CamParameters cam;
  cam.position_m = 0.3333;
  const CamshaftFe fe(s, {cam});
  const auto& x = fe.node_positions_m();
  EXPECT_DOUBLE_EQ(x.front(), 0.0);
  EXPECT_DOUBLE_EQ(x.back(), kL);
  EXPECT_NEAR(x[fe.cam_nodes()[0]], 0.3333, 1e-12);
  EXPECT_NEAR(x[fe.journal_nodes()[0]], 0.03, 1e-12);
  EXPECT_TRUE(std::find(x.begin(), x.end(), 0.2) != x.end());
  for (std::size_t i = 1; i < x.size(); ++i) EXPECT_LE(x[i] - x[i - 1], 0.02 + 1e-12);
  const double mass = kRho * (0.2 * circular_section(0.04, 0).area_m2 + 0.35 * circular_section(0.032, 0).area_m2);
  EXPECT_NEAR(fe.total_mass_kg(), mass, 1e-9 * mass);
}

TEST(CamshaftFe, StaticDeflectionOnThreeElasticJournals) {
  // Independent solution by the flexibility method: a free uniform beam, deflection
  // w(x) = a + b x + sum_i P_i g(x, xi_i) with the cantilever influence function
  // g(x, xi) = x^2 (3 xi - x) / (6 EI) for x <= xi, xi^2 (3 x - xi) / (6 EI) otherwise, loads
  // P = {F at the cam, -k_j w(x_j) at the journals}, and the free-body conditions
  // sum P = 0, sum P xi = 0.
  const double d = 0.032, k = 2e8, force = 1500.0, x_cam = 0.185;
  const double xj[] = {0.02, 0.27, 0.52};
  auto s = uniform(d, 0.0, 0.02);
  for (const double x : xj) s.journals.push_back(journal(x, k));
  CamParameters cam;
  cam.position_m = x_cam;
  const CamshaftFe fe(s, {cam});
  Eigen::VectorXd f = Eigen::VectorXd::Zero(2 * fe.node_count());
  f[2 * fe.cam_nodes()[0]] = force;
  const Eigen::VectorXd q = fe.bending_stiffness(CamshaftFe::Plane::Y).ldlt().solve(f);

  const double ei = kE * circular_section(d, 0.0).second_moment_m4;
  auto g = [&](double x, double xi) {
    return x <= xi ? x * x * (3 * xi - x) / (6 * ei) : xi * xi * (3 * x - xi) / (6 * ei);
  };
  // Unknowns: a, b, R1, R2, R3 (journal forces on the beam).
  Eigen::Matrix<double, 5, 5> a = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> rhs = Eigen::Matrix<double, 5, 1>::Zero();
  for (int j = 0; j < 3; ++j) {  // R_j = -k w(x_j)  ->  R_j / k + a + b x_j + sum g R + g F = 0
    a(j, 0) = 1;
    a(j, 1) = xj[j];
    for (int i = 0; i < 3; ++i) a(j, 2 + i) = g(xj[j], xj[i]);
    a(j, 2 + j) += 1.0 / k;
    rhs[j] = -g(xj[j], x_cam) * force;
  }
  for (int i = 0; i < 3; ++i) {
    a(3, 2 + i) = 1;
    a(4, 2 + i) = xj[i];
  }
  rhs[3] = -force;
  rhs[4] = -force * x_cam;
  const Eigen::Matrix<double, 5, 1> u = a.fullPivLu().solve(rhs);
  double wmax = 0;
  for (int n = 0; n < fe.node_count(); ++n) {
    const double x = fe.node_positions_m()[n];
    double w = u[0] + u[1] * x + g(x, x_cam) * force;
    for (int i = 0; i < 3; ++i) w += g(x, xj[i]) * u[2 + i];
    wmax = std::max(wmax, std::abs(w));
    EXPECT_NEAR(q[2 * n], w, 1e-6 * std::abs(w) + 1e-13) << "node at x = " << x;
  }
  EXPECT_GT(wmax, 1e-6);  // a few micrometres: the seed's order of magnitude
}
