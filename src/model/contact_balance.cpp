#include "valvetrain_hil/model/contact_balance.h"

#include "function_clones.h"

#include <initializer_list>


namespace valvetrain_hil::model {

namespace {
constexpr int kL = ContactBalanceLanes::kLanes, kC = ContactBalanceLanes::kContacts;
}

ContactBalanceLanes::ContactBalanceLanes() {
  for (int l = 0; l < kL; ++l) clear_lane(l);
}

void ContactBalanceLanes::clear_lane(int lane) {
  for (int i = 0; i < kC; ++i) {
    for (int j = 0; j < kC; ++j) r[i][j][lane] = 0.0;
    for (auto* a : {k, c, w, inv_2w, gap, in_base, has_law, d_const, d_f, d_u, d_u_dot, d_u_ddot, d_shaft, rate_u_dot})
      a[i][lane] = 0.0;
    held[i][lane] = 1.0;
  }
  k_in[lane] = c_in[lane] = 0.0;
}

// The helpers below are always inlined into the cloned kernel: the ABI of a vector argument
// (which GCC warns changes with AVX) never applies.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace {
// Four lanes in one value (GCC's vector extension: one AVX2 register in the x86-64-v3 clone, two
// SSE2 ones in the baseline); comparisons give lane masks, `mask ? a : b` selects by lane.
using Lanes = double __attribute__((vector_size(sizeof(double) * kL)));
using Mask = long long __attribute__((vector_size(sizeof(double) * kL)));
static_assert(sizeof(Lanes) == sizeof(double[kL]));

VT_INLINE Lanes load(const double (&a)[kL]) {
  Lanes v;
  __builtin_memcpy(&v, a, sizeof v);
  return v;
}
VT_INLINE void store(double (&a)[kL], const Lanes& v) { __builtin_memcpy(a, &v, sizeof v); }
VT_INLINE Lanes splat(double x) { return Lanes{} + x; }
}  // namespace

// Every branch of the scalar balance as a select by lane: the contact law of contact_law.h
// (zero at d <= -w, the smoothed band, the linear range; clipped at zero force), a held
// contact's base spring, the closed-form 3x3 solve.
VT_CLONES void solve_contact_balance(const ContactBalanceLanes& p, ContactBalanceState& s, double tolerance_N,
                                     int max_iterations) {
  const Lanes zero = splat(0.0), one = splat(1.0);
  const Lanes u = load(s.u), u_dot = load(s.u_dot), u_ddot = load(s.u_ddot), u_ddot_shaft = load(s.u_ddot_shaft);
  const Lanes f_in = load(p.k_in) * u + load(p.c_in) * u_dot;
  // Only g stays in registers across iterations; the rest is read and written where it is
  // used (kept in registers, with the forces and compressions, it spilled: sixteen registers).
  Lanes g[kC];
  for (int j = 0; j < kC; ++j) {
    store(s.d_lin[j], load(s.projection[j]) + load(p.d_const[j]) + load(p.d_f[j]) * f_in +
                          load(p.d_u_ddot[j]) * u_ddot + load(p.d_shaft[j]) * u_ddot_shaft + load(p.d_u[j]) * u +
                          load(p.d_u_dot[j]) * u_dot);
    store(s.rate[j], load(s.projection_rate[j]) + load(p.rate_u_dot[j]) * u_dot);
    g[j] = load(s.g[j]);
  }
  Mask going = zero == zero;  // lanes still iterating
  const Lanes tolerance = splat(tolerance_N);
  for (int it = 0; it < max_iterations; ++it) {
    Lanes res[kC], slope[kC], worst = zero;
    for (int j = 0; j < kC; ++j) {
      const Lanes k = load(p.k[j]), c = load(p.c[j]), w = load(p.w[j]), inv_2w = load(p.inv_2w[j]);
      const Mask in_base = load(p.in_base[j]) != zero, held = load(p.held[j]) != zero;
      const Lanes d = load(s.d_lin[j]) - (load(p.r[j][0]) * g[0] + load(p.r[j][1]) * g[1] + load(p.r[j][2]) * g[2]);
      const Lanes rate = load(s.rate[j]);
      const Lanes lin = in_base ? k * (d + load(p.gap[j])) + c * rate : zero;
      const Mask linear_range = d >= w;
      const Lanes x = (d + w) * inv_2w;  // (d + w) / (2 w) in the band
      const Lanes elastic = linear_range ? k * d : 0.5 * k * (d + w) * x;
      const Lanes d_elastic = linear_range ? k : k * x;
      const Lanes fade = linear_range ? one : x;
      const Lanes d_fade = linear_range ? zero : inv_2w;
      const Lanes f = elastic + c * rate * fade;
      // (as contact_law.h's evaluate(): zero at d <= -w or f <= 0, so a NaN carries through)
      const Mask carries = (load(p.has_law[j]) != zero) & !(d <= -w) & !(f <= zero);
      const Lanes law_force = carries ? f : zero;
      const Lanes law_slope = carries ? d_elastic + c * rate * d_fade : zero;
      res[j] = held ? g[j] : g[j] - (law_force - lin);
      slope[j] = held ? zero : law_slope - (in_base ? k : zero);
      const Lanes size = res[j] < zero ? -res[j] : res[j];
      worst = (size > worst) | (size != size) ? size : worst;  // a NaN residual keeps its lane going
      // the evaluation's forces and compressions, for the lanes still going (it == 0: all)
      store(s.force[j], going ? (held ? (lin < zero ? zero : lin) : law_force) : load(s.force[j]));
      store(s.compression[j], going ? d : load(s.compression[j]));
    }
    going &= !(worst < tolerance);
    long long flags[kL];
    __builtin_memcpy(flags, &going, sizeof flags);
    if (!(flags[0] | flags[1] | flags[2] | flags[3])) break;
    // J = I + diag(slope) R; g -= J^-1 res by cofactors. An open base contact's diagonal is
    // 1 - k R_jj, 0 for a held contact (which keeps slope 0); base contacts open together,
    // det(I - K R) over them (measured >= 6.8e-7 at 1.05-8 kHz on the default engine; a
    // non-finite step is reported, RealtimeModel::step).
    const Lanes a00 = one + slope[0] * load(p.r[0][0]), a01 = slope[0] * load(p.r[0][1]), a02 = slope[0] * load(p.r[0][2]);
    const Lanes a10 = slope[1] * load(p.r[1][0]), a11 = one + slope[1] * load(p.r[1][1]), a12 = slope[1] * load(p.r[1][2]);
    const Lanes a20 = slope[2] * load(p.r[2][0]), a21 = slope[2] * load(p.r[2][1]), a22 = one + slope[2] * load(p.r[2][2]);
    const Lanes c00 = a11 * a22 - a12 * a21, c01 = a12 * a20 - a10 * a22, c02 = a10 * a21 - a11 * a20;
    const Lanes inv_det = one / (a00 * c00 + a01 * c01 + a02 * c02);
    const Lanes step0 = (c00 * res[0] + (a02 * a21 - a01 * a22) * res[1] + (a01 * a12 - a02 * a11) * res[2]) * inv_det;
    const Lanes step1 = (c01 * res[0] + (a00 * a22 - a02 * a20) * res[1] + (a02 * a10 - a00 * a12) * res[2]) * inv_det;
    const Lanes step2 = (c02 * res[0] + (a01 * a20 - a00 * a21) * res[1] + (a00 * a11 - a01 * a10) * res[2]) * inv_det;
    g[0] = going ? g[0] - step0 : g[0];
    g[1] = going ? g[1] - step1 : g[1];
    g[2] = going ? g[2] - step2 : g[2];
  }
  for (int j = 0; j < kC; ++j) store(s.g[j], g[j]);
}

}  // namespace valvetrain_hil::model
