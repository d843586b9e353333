// The contact balance solved four elements at a time (contact_balance.h) against a plain
// scalar Newton written here the way the balance reads on paper: Eigen's 3x3 inverse and
// contact_law.h's evaluate(), one lane at a time, on random balances that put every contact
// in each of its states (open, in the smoothing band, in its linear range, held, lawless).
#include "valvetrain_hil/model/contact_balance.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

using valvetrain_hil::model::ContactBalanceLanes;
using valvetrain_hil::model::ContactBalanceState;
using valvetrain_hil::model::ContactForce;
using valvetrain_hil::model::ContactLaw;

namespace {
constexpr int kL = ContactBalanceLanes::kLanes, kC = ContactBalanceLanes::kContacts;
constexpr double kTolerance_N = 1e-3;
constexpr int kIterations = 6;

struct Scalar {
  Eigen::Vector3d g, force, compression;
  int evaluations = 0;
};

/// One lane by the book: d = d_lin - R g, each contact's law (or its base spring where held),
/// stop at a residual below the tolerance, else g -= J^-1 res with J = I + diag(slope) R.
Scalar solve_one(const ContactBalanceLanes& p, const ContactBalanceState& s, int l) {
  Eigen::Matrix3d r;
  for (int i = 0; i < kC; ++i)
    for (int j = 0; j < kC; ++j) r(i, j) = p.r[i][j][l];
  const double f_in = p.k_in[l] * s.u[l] + p.c_in[l] * s.u_dot[l];
  Eigen::Vector3d d_lin, rate;
  Scalar out;
  for (int j = 0; j < kC; ++j) {
    d_lin[j] = s.projection[j][l] + p.d_const[j][l] + p.d_f[j][l] * f_in + p.d_u[j][l] * s.u[l] +
               p.d_u_dot[j][l] * s.u_dot[l] + p.d_u_ddot[j][l] * s.u_ddot[l] + p.d_shaft[j][l] * s.u_ddot_shaft[l];
    rate[j] = s.projection_rate[j][l] + p.rate_u_dot[j][l] * s.u_dot[l];
    out.g[j] = s.g[j][l];
  }
  for (int it = 0; it < kIterations; ++it) {
    ++out.evaluations;
    const Eigen::Vector3d d = d_lin - r * out.g;
    Eigen::Vector3d res, slope;
    for (int j = 0; j < kC; ++j) {
      const bool in_base = p.in_base[j][l] != 0.0;
      const double lin = in_base ? p.k[j][l] * (d[j] + p.gap[j][l]) + p.c[j][l] * rate[j] : 0.0;
      if (p.held[j][l] != 0.0) {
        out.force[j] = std::max(lin, 0.0);
        res[j] = out.g[j];
        slope[j] = 0.0;
        continue;
      }
      const ContactLaw law{p.k[j][l], p.c[j][l], p.w[j][l]};
      const ContactForce cf = p.has_law[j][l] != 0.0 ? evaluate(law, d[j], rate[j]) : ContactForce();
      out.force[j] = cf.force_N;
      res[j] = out.g[j] - (cf.force_N - lin);
      slope[j] = cf.d_force_d_compression - (in_base ? p.k[j][l] : 0.0);
    }
    out.compression = d;
    if (res.lpNorm<Eigen::Infinity>() < kTolerance_N) break;
    const Eigen::Matrix3d jac = Eigen::Matrix3d::Identity() + slope.asDiagonal() * r;
    out.g -= jac.inverse() * res;
  }
  return out;
}

/// A random balance in lane l, contacts of a steel valve train's scale (1e8 N/m, microns).
void random_lane(std::mt19937& rng, ContactBalanceLanes& p, ContactBalanceState& s, int l) {
  std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
  // R: symmetric positive definite (the dropped modes' flexibility between the contacts)
  Eigen::Matrix3d a = Eigen::Matrix3d::Random();
  Eigen::Matrix3d r = a * a.transpose() + 0.5 * Eigen::Matrix3d::Identity();
  r *= 4e-9 / r.diagonal().maxCoeff();  // k R_jj <= 0.6 at k <= 1.5e8 N/m
  for (int i = 0; i < kC; ++i) {
    p.k[i][l] = 1e8 * (0.5 + unit(rng));
    p.c[i][l] = 500.0 * unit(rng);
    p.w[i][l] = unit(rng) < 0.2 ? 0.0 : 2e-7 * (0.5 + unit(rng));  // some exact (unsmoothed) laws
    p.inv_2w[i][l] = p.w[i][l] > 0.0 ? 1.0 / (2.0 * p.w[i][l]) : 0.0;
    p.gap[i][l] = 1e-6 * sym(rng);
    p.in_base[i][l] = unit(rng) < 0.6 ? 1.0 : 0.0;
    p.held[i][l] = unit(rng) < 0.1 ? 1.0 : 0.0;
    p.has_law[i][l] = unit(rng) < 0.9 ? 1.0 : 0.0;
    p.d_const[i][l] = 2e-6 * sym(rng);
    p.d_f[i][l] = 1e-9 * sym(rng);
    p.d_u[i][l] = sym(rng) * 0.1;
    p.d_u_dot[i][l] = 1e-5 * sym(rng);
    p.d_u_ddot[i][l] = 1e-8 * sym(rng);
    p.d_shaft[i][l] = 1e-8 * sym(rng);
    p.rate_u_dot[i][l] = sym(rng);
    for (int j = 0; j < kC; ++j) p.r[i][j][l] = r(i, j);
    // compressions from 5 um open to 10 um closed, so that each state occurs
    s.projection[i][l] = 1e-5 * sym(rng) + 2.5e-6;
    s.projection_rate[i][l] = 0.05 * sym(rng);
    s.g[i][l] = 100.0 * sym(rng);  // a warm start some way off
  }
  p.k_in[l] = 1e8 * unit(rng);
  p.c_in[l] = 300.0 * unit(rng);
  s.u[l] = 1e-6 * sym(rng);
  s.u_dot[l] = 0.1 * sym(rng);
  s.u_ddot[l] = 100.0 * sym(rng);
  s.u_ddot_shaft[l] = 10.0 * sym(rng);
}

/// Four random lanes solved together; `in` the state they started from.
void solve_random_lanes(std::mt19937& rng, ContactBalanceLanes& p, ContactBalanceState& s, ContactBalanceState& in) {
  for (int l = 0; l < kL; ++l) random_lane(rng, p, s, l);
  in = s;
  valvetrain_hil::model::solve_contact_balance(p, s, kTolerance_N, kIterations);
}

double relative(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }
}  // namespace

TEST(ContactBalance, FourLanesMatchAScalarNewtonLaneByLane) {
  std::mt19937 rng(11);
  int cases = 0, newton_steps = 0, carrying = 0, open = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    ContactBalanceLanes p;
    ContactBalanceState s, in;
    solve_random_lanes(rng, p, s, in);
    for (int l = 0; l < kL; ++l) {
      const Scalar expected = solve_one(p, in, l);
      ++cases;
      newton_steps += expected.evaluations - 1;
      for (int j = 0; j < kC; ++j) {
        // g is of order the forces (N); compressions in metres against their own scale
        EXPECT_LT(relative(s.g[j][l], expected.g[j]), 1e-7) << "trial " << trial << " lane " << l << " contact " << j;
        EXPECT_LT(relative(s.force[j][l], expected.force[j]), 1e-7) << "trial " << trial << " lane " << l;
        EXPECT_LT(std::abs(s.compression[j][l] - expected.compression[j]), 1e-15) << "trial " << trial << " lane " << l;
        (expected.force[j] > 0.0 ? carrying : open) += 1;
      }
    }
  }
  // The random balances did exercise the Newton and both sides of the contacts.
  EXPECT_GT(newton_steps, cases / 2);
  EXPECT_GT(carrying, cases / 3);
  EXPECT_GT(open, cases / 3);
}

TEST(ContactBalance, ANonFiniteCompressionGivesANonFiniteForceAsTheScalarLawDoes) {
  // RealtimeModel::step names the contact where a run went non-finite from its force: the
  // selects must carry a NaN through as contact_law.h's evaluate() does, in a law's contact and
  // in a held one, and leave the other lanes alone.
  std::mt19937 rng(3);
  ContactBalanceLanes p;
  ContactBalanceState s, in;
  for (int l = 0; l < kL; ++l) random_lane(rng, p, s, l);
  for (int j = 0; j < kC; ++j) {
    p.has_law[j][1] = 1.0;
    p.held[j][1] = 0.0;
    p.in_base[j][2] = 1.0;
    p.held[j][2] = 1.0;
  }
  s.projection[0][1] = s.projection[0][2] = std::nan("");
  in = s;
  valvetrain_hil::model::solve_contact_balance(p, s, kTolerance_N, kIterations);
  EXPECT_TRUE(std::isnan(s.force[0][1])) << "a law's contact";
  EXPECT_TRUE(std::isnan(s.force[0][2])) << "a held contact";
  for (int l : {0, 3}) {
    const Scalar expected = solve_one(p, in, l);
    for (int j = 0; j < kC; ++j) EXPECT_LT(relative(s.force[j][l], expected.force[j]), 1e-7) << "lane " << l;
  }
}

TEST(ContactBalance, ALaneSolvedWithOthersIsTheLaneSolvedAlone) {
  // Lanes that stop early are not moved by the others' further iterations: each lane alone
  // (the others idle) gives the same bits as all four together.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 500; ++trial) {
    ContactBalanceLanes p;
    ContactBalanceState s, in;
    solve_random_lanes(rng, p, s, in);
    for (int l = 0; l < kL; ++l) {
      ContactBalanceLanes alone;
      ContactBalanceState one;
      for (int i = 0; i < kC; ++i) {
        for (int j = 0; j < kC; ++j) alone.r[i][j][0] = p.r[i][j][l];
        for (auto [to, from] : {std::pair{alone.k, p.k}, {alone.c, p.c}, {alone.w, p.w}, {alone.inv_2w, p.inv_2w},
                                {alone.gap, p.gap}, {alone.in_base, p.in_base}, {alone.held, p.held},
                                {alone.has_law, p.has_law}, {alone.d_const, p.d_const}, {alone.d_f, p.d_f},
                                {alone.d_u, p.d_u}, {alone.d_u_dot, p.d_u_dot}, {alone.d_u_ddot, p.d_u_ddot},
                                {alone.d_shaft, p.d_shaft}, {alone.rate_u_dot, p.rate_u_dot}})
          to[i][0] = from[i][l];
        one.projection[i][0] = in.projection[i][l];
        one.projection_rate[i][0] = in.projection_rate[i][l];
        one.g[i][0] = in.g[i][l];
      }
      alone.k_in[0] = p.k_in[l];
      alone.c_in[0] = p.c_in[l];
      one.u[0] = in.u[l];
      one.u_dot[0] = in.u_dot[l];
      one.u_ddot[0] = in.u_ddot[l];
      one.u_ddot_shaft[0] = in.u_ddot_shaft[l];
      valvetrain_hil::model::solve_contact_balance(alone, one, kTolerance_N, kIterations);
      for (int j = 0; j < kC; ++j) {
        EXPECT_EQ(one.g[j][0], s.g[j][l]) << "trial " << trial << " lane " << l;
        EXPECT_EQ(one.force[j][0], s.force[j][l]) << "trial " << trial << " lane " << l;
        EXPECT_EQ(one.compression[j][0], s.compression[j][l]) << "trial " << trial << " lane " << l;
        // the idle lanes: held, no stiffness, zero forces
        for (int idle = 1; idle < kL; ++idle) EXPECT_EQ(one.force[j][idle], 0.0);
      }
    }
  }
}
