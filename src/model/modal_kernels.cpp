#include "modal_kernels.h"

#include "function_clones.h"

#include <utility>

// Each entry point is compiled twice, for AVX2 + FMA and for the baseline (function_clones.h);
// inside, the mode count is a compile-time constant for the common sizes, so the loops unroll
// into registers (at a dozen modes a runtime-length loop spends more on its bounds and
// remainders than on arithmetic: measured with callgrind).

namespace valvetrain_hil::model::kernels {

namespace {
constexpr int kFixedUpTo = 26;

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

// Four doubles in one value (GCC's vector extension: an AVX2 register in the x86-64-v3 clone,
// two SSE2 ones in the baseline).
using V4 = double __attribute__((vector_size(4 * sizeof(double))));

/// R values held in registers while columns are added to them: R / 4 vectors and the rest as
/// scalars. (As a plain array of R doubles, the accumulator of these loops was kept on the stack
/// and stored and reloaded at every column: perf, the modal accelerations and the shaft's
/// products latency-bound on the round trips.)
template <int R>
struct Registers {
  static constexpr int kVectors = R / 4, kTail = R % 4;
  V4 v[kVectors > 0 ? kVectors : 1];
  double t[kTail > 0 ? kTail : 1];
  VT_INLINE void set(const double* p) {
    for (int k = 0; k < kVectors; ++k) __builtin_memcpy(&v[k], p + 4 * k, sizeof(V4));
    for (int i = 0; i < kTail; ++i) t[i] = p[4 * kVectors + i];
  }
  VT_INLINE void zero() {
    for (int k = 0; k < kVectors; ++k) v[k] = V4{};
    for (int i = 0; i < kTail; ++i) t[i] = 0.0;
  }
  /// += s * col
  VT_INLINE void add(const double* col, double s) {
    for (int k = 0; k < kVectors; ++k) {
      V4 c;
      __builtin_memcpy(&c, col + 4 * k, sizeof c);
      v[k] += c * s;
    }
    for (int i = 0; i < kTail; ++i) t[i] += col[4 * kVectors + i] * s;
  }
  /// -= p .* q
  VT_INLINE void subtract_products(const double* p, const double* q) {
    for (int k = 0; k < kVectors; ++k) {
      V4 a, b;
      __builtin_memcpy(&a, p + 4 * k, sizeof a);
      __builtin_memcpy(&b, q + 4 * k, sizeof b);
      v[k] -= a * b;
    }
    for (int i = 0; i < kTail; ++i) t[i] -= p[4 * kVectors + i] * q[4 * kVectors + i];
  }
  VT_INLINE void store(double* p) const {
    for (int k = 0; k < kVectors; ++k) __builtin_memcpy(p + 4 * k, &v[k], sizeof(V4));
    for (int i = 0; i < kTail; ++i) p[4 * kVectors + i] = t[i];
  }
};

template <int M>
VT_INLINE void accelerations(int m_dyn, const double* base, const double* input, double f, const double* rate,
                             double u_dot, const double* b, const double* g, const double* c, const double* v,
                             const double* w2, const double* x, double* a) {
  if constexpr (M > 0) {
    Registers<M> out;
    out.set(base);
    out.add(input, f);
    out.add(rate, u_dot);
    for (int j = 0; j < 3; ++j) out.add(b + j * M, -g[j]);
    if (w2) out.subtract_products(w2, x);
    // a -= C v column by column: no reductions.
    for (int j = 0; j < M; ++j) out.add(c + j * M, -v[j]);
    out.store(a);
  } else {
    const int m = m_dyn;
#pragma omp simd
    for (int i = 0; i < m; ++i)
      a[i] = base[i] + input[i] * f + rate[i] * u_dot - b[i] * g[0] - b[i + m] * g[1] - b[i + 2 * m] * g[2];
    if (w2) {
#pragma omp simd
      for (int i = 0; i < m; ++i) a[i] -= w2[i] * x[i];
    }
    for (int j = 0; j < m; ++j) {
      const double vj = v[j];
      const double* cj = c + j * m;
#pragma omp simd
      for (int i = 0; i < m; ++i) a[i] -= cj[i] * vj;
    }
  }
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
  if constexpr (R > 0) {
    Registers<R> out;
    if (accumulate)
      out.set(y);
    else
      out.zero();
    for (int j = 0; j < cols; ++j) out.add(a + static_cast<long>(j) * R, alpha * x[j]);
    out.store(y);
  } else {
    const int rows = rows_dyn;
    if (!accumulate)
      for (int i = 0; i < rows; ++i) y[i] = 0.0;
    for (int j = 0; j < cols; ++j) {
      const double s = alpha * x[j];
      const double* aj = a + static_cast<long>(j) * rows;
#pragma omp simd
      for (int i = 0; i < rows; ++i) y[i] += aj[i] * s;
    }
  }
}

template <int R>
VT_INLINE void matvec_pair_fixed(int rows_dyn, int cols, const double* a, const double* x, const double* v, double* y,
                                 double* z) {
  if constexpr (R > 0) {
    Registers<R> oy, oz;
    oy.zero();
    oz.zero();
    for (int j = 0; j < cols; ++j) {
      const double* aj = a + static_cast<long>(j) * R;
      oy.add(aj, x[j]);
      oz.add(aj, v[j]);
    }
    oy.store(y);
    oz.store(z);
  } else {
    const int rows = rows_dyn;
    for (int i = 0; i < rows; ++i) y[i] = z[i] = 0.0;
    for (int j = 0; j < cols; ++j) {
      const double sx = x[j], sv = v[j];
      const double* aj = a + static_cast<long>(j) * rows;
#pragma omp simd
      for (int i = 0; i < rows; ++i) {
        y[i] += aj[i] * sx;
        z[i] += aj[i] * sv;
      }
    }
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

#ifdef VT_CLONE_LEVEL
// Function multiversions chosen by the same test as the clones (VT_CLONE_LEVEL).
__attribute__((target("default"))) static const char* variant_chosen() { return "baseline"; }
__attribute__((target(VT_CLONE_LEVEL))) static const char* variant_chosen() { return VT_CLONE_LEVEL + 5; }  // past "arch="
const char* variant() { return variant_chosen(); }
#else
const char* variant() { return "baseline"; }
#endif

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
