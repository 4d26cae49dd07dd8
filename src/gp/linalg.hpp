// Dense triangular kernels on the row-major Cholesky factor of the GP.
//
// L is lower triangular, row-major, row stride `ldl` (doubles); B is n x m,
// row-major, row stride `ldb`. Every routine has a fixed order of floating-
// point operations that depends only on (n, m) and on the CPU's instruction
// set (not on addresses or strides), which is what replica determinism needs.
#pragma once

#include <cstddef>
#include <vector>

namespace floe::gp::detail {

// L X = B, X overwrites B.
void forward_solve(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m);
// L^T X = B, X overwrites B; only rows [row_min, n) of X are computed (they
// do not depend on the rows above), the others are left as they were.
void backward_solve(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m,
                    std::size_t row_min = 0);
// x[i] = scale * exp(x[i]) (AVX2: Cephes' rational form, within ~2 ulp of
// std::exp; arguments above 708 clamped; NaN stays NaN). Arguments below -300
// give exactly 0: a kernel value under 5e-131 sigma^2 is nothing next to the
// diagonal, and flushing it keeps denormal numbers (100x slower arithmetic)
// out of the solves that multiply such values together.
void exp_scaled(double* x, std::size_t count, double scale);
// Single right-hand side b (contiguous).
void forward_solve_vector(const double* L, std::size_t ldl, std::size_t n, double* b);
void backward_solve_vector(const double* L, std::size_t ldl, std::size_t n, double* b);
// In-place Cholesky factorisation of the symmetric matrix whose lower
// triangle is in A (row-major, stride lda): A = L L^T, L overwrites the lower
// triangle (the upper one is not touched). Blocked, left-looking: each block
// of 32 rows is one forward_solve with 32 right-hand sides, so it runs at the
// kernels' speed. min_pivot: smallest d^2 = L_ii^2 seen. false (A partly
// overwritten) when a pivot is not > 0. `work` is scratch.
bool cholesky(double* A, std::size_t lda, std::size_t n, std::vector<double>& work, double& min_pivot);

// From the factor L of K: diag(K^-1) (column sums of squares of L^-1, ~n^3/3
// flops) or the lower triangle of K^-1 (row-major, stride ldk, ~2n^3/3 flops;
// the upper triangle is not written).
void inverse_diagonal(const double* L, std::size_t ldl, std::size_t n, double* diag);
void spd_inverse(const double* L, std::size_t ldl, std::size_t n, double* Kinv, std::size_t ldk);

// Name of the kernel set in use: "avx512" when the CPU has AVX-512F (and
// AVX2, FMA), else "avx2-fma" when it has AVX2 and FMA, else "generic". The
// environment FLOE_GP_KERNELS=generic|avx2-fma caps the choice. avx512 and
// avx2-fma give bit-identical results; generic (no FMA) does not.
// Multi-right-hand-side solves want m a multiple of 4 (callers pad).
const char* kernel_name();
// Selects a kernel set for this process (tests); false if unavailable.
bool use_kernels(const char* name);

}  // namespace floe::gp::detail
