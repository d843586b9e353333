#include "modal_kernels.h"

#include <utility>

// Each entry point is compiled twice, for AVX2 + FMA and for the baseline, and the loader picks
// by CPU; inside, the mode count is a compile-time constant for the common sizes, so the
// loops unroll into registers (at a dozen modes a runtime-length loop spends more on its
// bounds and remainders than on arithmetic: measured with callgrind).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define VT_CLONES __attribute__((target_clones("arch=haswell", "default")))
#else
#define VT_CLONES
#endif
#define VT_INLINE __attribute__((always_inline)) inline

namespace valvetrain_hil::model::kernels {

namespace {
constexpr int kFixedUpTo = 24;

template <int M>
VT_INLINE void projections(const double* b, int m_dyn, const double* x, const double* v, double* dx, double* dv) {
  const int m = M > 0 ? M : m_dyn;
  for (int j = 0; j < 3; ++j) {
    const double* bj = b + j * m;
    double d = 0.0, r = 0.0;
#pragma omp simd reduction(+ : d, r)
    for (int i = 0; i < m; ++i) {
      d += bj[i] * x[i];
      r += bj[i] * v[i];
    }
    dx[j] = d;
    dv[j] = r;
  }
}

template <int M>
VT_INLINE void accelerations(int m_dyn, const double* base, const double* input, double f, const double* rate,
                             double u_dot, const double* b, const double* g, const double* c, const double* v,
                             const double* w2, const double* x, double* a) {
  const int m = M > 0 ? M : m_dyn;
  double acc[M > 0 ? M : 1];
  double* out = M > 0 ? acc : a;
#pragma omp simd
  for (int i = 0; i < m; ++i)
    out[i] = base[i] + input[i] * f + rate[i] * u_dot - b[i] * g[0] - b[i + m] * g[1] - b[i + 2 * m] * g[2];
  if (w2) {
#pragma omp simd
    for (int i = 0; i < m; ++i) out[i] -= w2[i] * x[i];
  }
  // a -= C v column by column: no reductions, the accumulator stays in registers.
  for (int j = 0; j < m; ++j) {
    const double vj = v[j];
    const double* cj = c + j * m;
#pragma omp simd
    for (int i = 0; i < m; ++i) out[i] -= cj[i] * vj;
  }
  if constexpr (M > 0)
    for (int i = 0; i < m; ++i) a[i] = acc[i];
}

template <int M>
VT_INLINE double dot_pair_fixed(int m_dyn, const double* a, const double* x, const double* b, const double* y) {
  const int m = M > 0 ? M : m_dyn;
  double s = 0.0;
#pragma omp simd reduction(+ : s)
  for (int i = 0; i < m; ++i) s += a[i] * x[i] + b[i] * y[i];
  return s;
}

template <int M>
VT_INLINE double weighted_dot_pair_fixed(int m_dyn, const double* a, const double* x, const double* b, const double* y,
                                         const double* w) {
  const int m = M > 0 ? M : m_dyn;
  double s = 0.0;
#pragma omp simd reduction(+ : s)
  for (int i = 0; i < m; ++i) s += (a[i] * x[i] + b[i] * y[i]) * w[i];
  return s;
}

template <int M>
VT_INLINE void dot_pairs_fixed(int m_dyn, int k, const double* a, const double* x, const double* b, const double* y,
                               double* out) {
  const int m = M > 0 ? M : m_dyn;
  for (int j = 0; j < k; ++j) out[j] = dot_pair_fixed<M>(m, a + j * m, x, b + j * m, y);
}

// y (+)= alpha A x and its pair by columns, the rows a compile-time constant where small (the
// shaft's products at the cams: 8 or 16 rows), accumulated in registers.
template <int R>
VT_INLINE void matvec_fixed(int rows_dyn, int cols, const double* a, const double* x, double alpha, bool accumulate,
                            double* y) {
  const int rows = R > 0 ? R : rows_dyn;
  double acc[R > 0 ? R : 1];
  double* out = R > 0 ? acc : y;
  for (int i = 0; i < rows; ++i) out[i] = accumulate ? y[i] : 0.0;
  for (int j = 0; j < cols; ++j) {
    const double s = alpha * x[j];
    const double* aj = a + static_cast<long>(j) * rows;
#pragma omp simd
    for (int i = 0; i < rows; ++i) out[i] += aj[i] * s;
  }
  if constexpr (R > 0)
    for (int i = 0; i < rows; ++i) y[i] = acc[i];
}

template <int R>
VT_INLINE void matvec_pair_fixed(int rows_dyn, int cols, const double* a, const double* x, const double* v, double* y,
                                 double* z) {
  const int rows = R > 0 ? R : rows_dyn;
  double accy[R > 0 ? R : 1], accz[R > 0 ? R : 1];
  double* oy = R > 0 ? accy : y;
  double* oz = R > 0 ? accz : z;
  for (int i = 0; i < rows; ++i) oy[i] = oz[i] = 0.0;
  for (int j = 0; j < cols; ++j) {
    const double sx = x[j], sv = v[j];
    const double* aj = a + static_cast<long>(j) * rows;
#pragma omp simd
    for (int i = 0; i < rows; ++i) {
      oy[i] += aj[i] * sx;
      oz[i] += aj[i] * sv;
    }
  }
  if constexpr (R > 0)
    for (int i = 0; i < rows; ++i) {
      y[i] = accy[i];
      z[i] = accz[i];
    }
}

template <template <int> class F, int... Ms, typename... Args>
VT_INLINE void dispatch(int m, std::integer_sequence<int, Ms...>, Args&&... args) {
  bool done = false;
  ((m == Ms + 1 ? (F<Ms + 1>::run(std::forward<Args>(args)...), done = true) : false) || ...);
  if (!done) F<0>::run(std::forward<Args>(args)...);
}

template <int M>
struct Projections {
  template <typename... A>
  static VT_INLINE void run(A... a) { projections<M>(a...); }
};
template <int M>
struct Accelerations {
  template <typename... A>
  static VT_INLINE void run(A... a) { accelerations<M>(a...); }
};
template <int M>
struct DotPair {
  template <typename... A>
  static VT_INLINE void run(double& out, A... a) { out = dot_pair_fixed<M>(a...); }
};
template <int M>
struct WeightedDotPair {
  template <typename... A>
  static VT_INLINE void run(double& out, A... a) { out = weighted_dot_pair_fixed<M>(a...); }
};
template <int M>
struct Matvec {
  template <typename... A>
  static VT_INLINE void run(A... a) { matvec_fixed<M>(a...); }
};
template <int M>
struct MatvecPair {
  template <typename... A>
  static VT_INLINE void run(A... a) { matvec_pair_fixed<M>(a...); }
};
template <int M>
struct DotPairs {
  template <typename... A>
  static VT_INLINE void run(A... a) { dot_pairs_fixed<M>(a...); }
};
}  // namespace

VT_CLONES void dot_pairs(int m, int k, const double* a, const double* x, const double* b, const double* y,
                         double* out) {
  dispatch<DotPairs>(m, std::make_integer_sequence<int, kFixedUpTo>(), m, k, a, x, b, y, out);
}

VT_CLONES double dot_pair(int m, const double* a, const double* x, const double* b, const double* y) {
  double out = 0.0;
  dispatch<DotPair>(m, std::make_integer_sequence<int, kFixedUpTo>(), out, m, a, x, b, y);
  return out;
}

VT_CLONES double weighted_dot_pair(int m, const double* a, const double* x, const double* b, const double* y,
                                   const double* w) {
  double out = 0.0;
  dispatch<WeightedDotPair>(m, std::make_integer_sequence<int, kFixedUpTo>(), out, m, a, x, b, y, w);
  return out;
}

VT_CLONES void contact_projections(const double* b, int m, const double* x, const double* v, double* dx,
                                   double* dv) {
  dispatch<Projections>(m, std::make_integer_sequence<int, kFixedUpTo>(), b, m, x, v, dx, dv);
}

VT_CLONES void modal_accelerations(int m, const double* base, const double* input, double f, const double* rate,
                                   double u_dot, const double* b, const double* g, const double* c,
                                   const double* v, const double* w2, const double* x, double* a) {
  dispatch<Accelerations>(m, std::make_integer_sequence<int, kFixedUpTo>(), m, base, input, f, rate, u_dot, b, g, c,
                          v, w2, x, a);
}

VT_CLONES void matvec(int rows, int cols, const double* a, const double* x, double alpha, bool accumulate,
                      double* y) {
  dispatch<Matvec>(rows, std::make_integer_sequence<int, kFixedUpTo>(), rows, cols, a, x, alpha, accumulate, y);
}

VT_CLONES void matvec_pair(int rows, int cols, const double* a, const double* x, const double* v, double* y,
                           double* z) {
  dispatch<MatvecPair>(rows, std::make_integer_sequence<int, kFixedUpTo>(), rows, cols, a, x, v, y, z);
}

VT_CLONES void kick_and_flow(int n, const double* xx, const double* xv, const double* vx, const double* vv,
                             const double* half_kick, const double* a, double* x, double* v, double* v_pred) {
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const double vk = v[i] + half_kick[i] * a[i];
    const double x0 = x[i];
    x[i] = xx[i] * x0 + xv[i] * vk;
    v[i] = vx[i] * x0 + vv[i] * vk;
    v_pred[i] = v[i] + half_kick[i] * a[i];
  }
}

VT_CLONES double closing_kick(int n, const double* half_kick, const double* a, double* v) {
  double sum = 0.0;
#pragma omp simd reduction(+ : sum)
  for (int i = 0; i < n; ++i) {
    v[i] += half_kick[i] * a[i];
    sum += a[i];
  }
  return sum;
}

}  // namespace valvetrain_hil::model::kernels
