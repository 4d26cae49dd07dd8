#include "linalg.hpp"

namespace floe::gp::detail {

// Generic kernels: plain loops in a fixed order.
namespace {

void forward_solve_generic(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb,
                           std::size_t m) {
  for (std::size_t i = 0; i < n; ++i) {
    const double* li = L + i * ldl;
    double* bi = B + i * ldb;
    for (std::size_t j = 0; j < i; ++j) {
      const double lij = li[j];
      const double* bj = B + j * ldb;
      for (std::size_t c = 0; c < m; ++c) bi[c] -= lij * bj[c];
    }
    const double d = li[i];
    for (std::size_t c = 0; c < m; ++c) bi[c] /= d;
  }
}

void backward_solve_generic(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb,
                            std::size_t m) {
  // Column-oriented: once row i of X is known, remove its contribution from
  // rows j < i through row i of L (contiguous).
  for (std::size_t i = n; i-- > 0;) {
    const double* li = L + i * ldl;
    double* bi = B + i * ldb;
    const double d = li[i];
    for (std::size_t c = 0; c < m; ++c) bi[c] /= d;
    for (std::size_t j = 0; j < i; ++j) {
      const double lij = li[j];
      double* bj = B + j * ldb;
      for (std::size_t c = 0; c < m; ++c) bj[c] -= lij * bi[c];
    }
  }
}

}  // namespace

void forward_solve(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m) {
  forward_solve_generic(L, ldl, n, B, ldb, m);
}

void backward_solve(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m) {
  backward_solve_generic(L, ldl, n, B, ldb, m);
}

void forward_solve_vector(const double* L, std::size_t ldl, std::size_t n, double* b) {
  for (std::size_t i = 0; i < n; ++i) {
    const double* li = L + i * ldl;
    // Four partial sums: vectorisable, and a fixed order.
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    std::size_t j = 0;
    for (; j + 4 <= i; j += 4) {
      s0 += li[j] * b[j];
      s1 += li[j + 1] * b[j + 1];
      s2 += li[j + 2] * b[j + 2];
      s3 += li[j + 3] * b[j + 3];
    }
    for (; j < i; ++j) s0 += li[j] * b[j];
    b[i] = (b[i] - ((s0 + s1) + (s2 + s3))) / li[i];
  }
}

void backward_solve_vector(const double* L, std::size_t ldl, std::size_t n, double* b) {
  for (std::size_t i = n; i-- > 0;) {
    const double* li = L + i * ldl;
    const double x = b[i] / li[i];
    b[i] = x;
    for (std::size_t j = 0; j < i; ++j) b[j] -= li[j] * x;
  }
}

const char* kernel_name() { return "generic"; }

}  // namespace floe::gp::detail
