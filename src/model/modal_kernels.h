// The reduced element's loops over its modes, the largest part of a real-time step: built for
// AVX2 + FMA beside the baseline, the variant chosen by the CPU at load time (GCC function
// multiversioning). Internal to the physics layer.
#pragma once

namespace valvetrain_hil::model::kernels {

/// The variant of the clones this CPU runs: "x86-64-v3" (AVX2, FMA) or "baseline".
const char* variant();

/// For the three columns b_j (m each, contiguous): dx[j] = b_j . x, dv[j] = b_j . v.
void contact_projections(const double* b, int m, const double* x, const double* v, double* dx, double* dv);

/// a = base + input * f + rate * u' - B g - C v (- w2 .* x when w2 is given): the modal
/// accelerations, with C symmetric (m x m) and B the three contact columns.
void modal_accelerations(int m, const double* base, const double* input, double f, const double* rate,
                         double u_dot, const double* b, const double* g, const double* c, const double* v,
                         const double* w2, const double* x, double* a);

/// a . x + b . y over m entries.
double dot_pair(int m, const double* a, const double* x, const double* b, const double* y);
/// sum of (a_i x_i + b_i y_i) w_i over m entries.
double weighted_dot_pair(int m, const double* a, const double* x, const double* b, const double* y, const double* w);
/// out[j] = a_j . x + b_j . y for the k columns a_j, b_j (m each, contiguous) of A and B: k
/// probes of one state in one call (the mode count dispatched once, not once per probe).
void dot_pairs(int m, int k, const double* a, const double* x, const double* b, const double* y, double* out);

/// y = alpha A x (+ y when accumulate), A column-major rows x cols.
void matvec(int rows, int cols, const double* a, const double* x, double alpha, bool accumulate, double* y);
/// y = A x and z = A v in one pass over A (each as matvec with alpha 1 would give).
void matvec_pair(int rows, int cols, const double* a, const double* x, const double* v, double* y, double* z);

/// The opening half of a step for n coordinates: v += k a; (x, v) <- flow (x, v); v_pred = v + k a,
/// with each coordinate's flow (xx xv; vx vv) and half kick k.
void kick_and_flow(int n, const double* xx, const double* xv, const double* vx, const double* vv,
                   const double* half_kick, const double* a, double* x, double* v, double* v_pred);
/// The closing half kick v += k a; returns the sum of a (not finite if any a is not).
double closing_kick(int n, const double* half_kick, const double* a, double* v);

}  // namespace valvetrain_hil::model::kernels
