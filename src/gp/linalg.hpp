// Dense triangular kernels on the row-major Cholesky factor of the GP.
//
// L is lower triangular, row-major, row stride `ldl` (doubles); B is n x m,
// row-major, row stride `ldb`. Every routine has a fixed order of floating-
// point operations that depends only on (n, m) and on the CPU's instruction
// set (not on addresses or strides), which is what replica determinism needs.
#pragma once

#include <cstddef>

namespace floe::gp::detail {

// L X = B, X overwrites B.
void forward_solve(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m);
// L^T X = B, X overwrites B.
void backward_solve(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m);
// Single right-hand side b (contiguous).
void forward_solve_vector(const double* L, std::size_t ldl, std::size_t n, double* b);
void backward_solve_vector(const double* L, std::size_t ldl, std::size_t n, double* b);
// Name of the kernel set in use ("avx2-fma" or "generic").
const char* kernel_name();

}  // namespace floe::gp::detail
