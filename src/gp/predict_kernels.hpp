// The O(n N) passes of a batch prediction (src/gp/gaussian_process.cpp):
// kernel exponents, the weighted sums behind the mean and the variance
// derivatives, the Hessian's right-hand sides and the sums of squares of
// the solved right-hand sides. N <= kMaxPoints points, n samples; row i of
// a block holds sample i, column j point j.
//
// Every output element is the same sequence of IEEE operations (no FMA,
// sums over the samples in increasing i) in the AVX-512 and in the generic
// implementation: the results are bit-identical, so the kernel set in use
// changes no bit here. The file is compiled with -ffp-contract=off for that.
#pragma once

#include <cstddef>

namespace floe::gp::detail {

constexpr std::size_t kMaxPoints = 32;

// The query points, structure of arrays, columns [0, ldk) (ldk <= kMaxPoints;
// columns >= count are padding, coordinates 0).
struct PointBlock {
  alignas(64) double x[kMaxPoints];
  alignas(64) double y[kMaxPoints];
  alignas(64) double z[kMaxPoints];
  std::size_t count = 0;  // real points
  std::size_t ldk = 0;    // row stride of the n x ldk blocks: count rounded up to a multiple of 4 (or 8)
};

// Per-point sums over the samples, w_ij = weight_ij k_ij, d_ij = p_j - x_i:
//   [0] S0 = sum w, [1..3] S1_a = sum w d_a, [4..9] S2_ab = sum (w d_a) d_b
//   (ab = xx xy xz yy yz zz).
struct PointSums {
  alignas(64) double s[10][kMaxPoints];
};

// e_ij = -0.5 (d0^2 l0 + d1^2 l1 + d2^2 l2) into out (stride ldk), padding
// columns -infinity (exp_scaled makes them exactly 0).
void kernel_exponents(const PointBlock& p, const double* xs, std::size_t m, const double* inv_l2, double* out);

// level 0: S0 only, 1: S0 and S1, 2: all (the AVX-512 and AVX2 paths write only the
// level's rows of `out`). Weights: weight_ij = row_weight[i]
// when row_weight is given, else weights[i * ldw + j]. Columns [0, ldk).
void point_sums(int level, const PointBlock& p, const double* xs, std::size_t m, const double* k,
                const double* row_weight, const double* weights, std::size_t ldw, PointSums& out);

// Rows i of the Hessian's right-hand sides (stride ldr) from k (stride
// ldk): columns [a count, (a + 1) count) of u = dk/dp_a = (-k_ij l_a)(p_aj - x_ia),
// with_k: columns [3 count, 4 count) = k; the rest of [0, width) zero.
void hessian_rhs(const PointBlock& p, const double* xs, std::size_t m, const double* k, const double* inv_l2,
                 double* u, std::size_t ldr, std::size_t width, bool with_k);

// q_j = sum_i v_ij^2 of v (stride ldv) and, when u is given (the solved
// dk/dp columns as hessian_rhs lays them out, stride ldu), uu[c]_j = sum_i
// u_a u_b (c = xx xy xz yy yz zz); columns [0, count).
void square_sums(const PointBlock& p, std::size_t m, const double* v, std::size_t ldv, const double* u,
                 std::size_t ldu, double* q, double (*uu)[kMaxPoints]);

// Reuse of v = L^-1 k between the predictions of one thread
// (gaussian_process.cpp; for the tests): on by default; hits counts the
// calls of this thread that found v of their points in its workspace.
void set_prediction_reuse(bool enabled);
unsigned long long prediction_reuse_hits();

}  // namespace floe::gp::detail
