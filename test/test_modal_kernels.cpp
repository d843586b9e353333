// The real-time step's kernels (src/model/modal_kernels.*) against Eigen's products, for every
// size the kernels specialise (1-24) and beyond (their runtime-length path), on random data.
#include "../src/model/modal_kernels.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace kernels = valvetrain_hil::model::kernels;

namespace {
double tolerance(const Eigen::VectorXd& expected) { return 1e-13 * (1.0 + expected.cwiseAbs().maxCoeff()) * 30; }
}  // namespace

TEST(ModalKernels, MatrixVectorProductsMatchEigenAtEverySize) {
  std::srand(7);
  for (int rows = 1; rows <= 30; ++rows)
    for (int cols : {1, 3, 8, 12, 17, 30}) {
      const Eigen::MatrixXd a = Eigen::MatrixXd::Random(rows, cols);
      const Eigen::VectorXd x = Eigen::VectorXd::Random(cols), v = Eigen::VectorXd::Random(cols);
      const Eigen::VectorXd y0 = Eigen::VectorXd::Random(rows);
      const double alpha = -1.7;

      Eigen::VectorXd y = y0;
      kernels::matvec(rows, cols, a.data(), x.data(), alpha, false, y.data());
      const Eigen::VectorXd plain = alpha * a * x;
      EXPECT_LT((y - plain).cwiseAbs().maxCoeff(), tolerance(plain)) << rows << " x " << cols;
      y = y0;
      kernels::matvec(rows, cols, a.data(), x.data(), alpha, true, y.data());
      const Eigen::VectorXd accumulated = y0 + alpha * a * x;
      EXPECT_LT((y - accumulated).cwiseAbs().maxCoeff(), tolerance(accumulated)) << rows << " x " << cols;

      Eigen::VectorXd p(rows), q(rows);
      kernels::matvec_pair(rows, cols, a.data(), x.data(), v.data(), p.data(), q.data());
      const Eigen::VectorXd ax = a * x, av = a * v;
      EXPECT_LT((p - ax).cwiseAbs().maxCoeff(), tolerance(ax)) << rows << " x " << cols;
      EXPECT_LT((q - av).cwiseAbs().maxCoeff(), tolerance(av)) << rows << " x " << cols;
    }
}

TEST(ModalKernels, DotProductsMatchEigenAtEverySize) {
  std::srand(11);
  for (int m = 1; m <= 30; ++m) {
    const Eigen::VectorXd a = Eigen::VectorXd::Random(m), x = Eigen::VectorXd::Random(m);
    const Eigen::VectorXd b = Eigen::VectorXd::Random(m), y = Eigen::VectorXd::Random(m);
    const Eigen::VectorXd w = Eigen::VectorXd::Random(m);
    const double pair = a.dot(x) + b.dot(y);
    EXPECT_NEAR(kernels::dot_pair(m, a.data(), x.data(), b.data(), y.data()), pair, 1e-13 * m) << m;
    const double weighted = (a.cwiseProduct(x) + b.cwiseProduct(y)).dot(w);
    EXPECT_NEAR(kernels::weighted_dot_pair(m, a.data(), x.data(), b.data(), y.data(), w.data()), weighted, 1e-13 * m)
        << m;
    const int k = 5;
    const Eigen::MatrixXd as = Eigen::MatrixXd::Random(m, k), bs = Eigen::MatrixXd::Random(m, k);
    double out[k];
    kernels::dot_pairs(m, k, as.data(), x.data(), bs.data(), y.data(), out);
    for (int j = 0; j < k; ++j) EXPECT_NEAR(out[j], as.col(j).dot(x) + bs.col(j).dot(y), 1e-13 * m) << m << " " << j;
  }
}

TEST(ModalKernels, ModalAccelerationsAndContactProjectionsMatchEigenAtEverySize) {
  std::srand(13);
  for (int m = 1; m <= 30; ++m) {
    const Eigen::VectorXd base = Eigen::VectorXd::Random(m), input = Eigen::VectorXd::Random(m);
    const Eigen::VectorXd rate = Eigen::VectorXd::Random(m), w2 = Eigen::VectorXd::Random(m);
    const Eigen::VectorXd x = Eigen::VectorXd::Random(m), v = Eigen::VectorXd::Random(m);
    // C not symmetric, so that a kernel reading C^T where it means C would fail
    const Eigen::MatrixXd b = Eigen::MatrixXd::Random(m, 3), c = Eigen::MatrixXd::Random(m, m);
    const Eigen::Vector3d g = Eigen::Vector3d::Random();
    const double f = 0.7, u_dot = -1.3;
    const Eigen::VectorXd without_stiffness = base + input * f + rate * u_dot - b * g - c * v;
    const Eigen::VectorXd with_stiffness = without_stiffness - w2.cwiseProduct(x);
    Eigen::VectorXd a(m);
    kernels::modal_accelerations(m, base.data(), input.data(), f, rate.data(), u_dot, b.data(), g.data(), c.data(),
                                 v.data(), nullptr, x.data(), a.data());
    EXPECT_LT((a - without_stiffness).cwiseAbs().maxCoeff(), tolerance(without_stiffness)) << m;
    kernels::modal_accelerations(m, base.data(), input.data(), f, rate.data(), u_dot, b.data(), g.data(), c.data(),
                                 v.data(), w2.data(), x.data(), a.data());
    EXPECT_LT((a - with_stiffness).cwiseAbs().maxCoeff(), tolerance(with_stiffness)) << m;

    double dx[3], dv[3];
    kernels::contact_projections(b.data(), m, x.data(), v.data(), dx, dv);
    const Eigen::Vector3d bx = b.transpose() * x, bv = b.transpose() * v;
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(dx[j], bx[j], tolerance(bx)) << m << " " << j;
      EXPECT_NEAR(dv[j], bv[j], tolerance(bv)) << m << " " << j;
    }
  }
}

TEST(ModalKernels, ACpuWithX8664V3RunsThatVariant) {
  // The loader picks the clones by the CPU (function_clones.h). Named "arch=haswell" they were
  // picked by __builtin_cpu_is("haswell"), so every AMD CPU ran the baseline variants (this
  // machine's AMD EPYC included, while callgrind counted the AVX2 ones). The report is chosen by
  // the same level's test as the clones and names the level.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
  EXPECT_STREQ(kernels::variant(), __builtin_cpu_supports("x86-64-v3") ? "x86-64-v3" : "baseline");
#else
  GTEST_SKIP() << "the clones are GCC's on x86-64";
#endif
}
