#include "linalg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define FLOE_GP_HAVE_AVX2_KERNELS 1
#endif

namespace floe::gp::detail {

namespace {

constexpr double kExpFlush = -300.0;  // exp(x) := 0 below (linalg.hpp)

// ---- generic kernels: plain loops in a fixed order --------------------------

void forward_generic(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m) {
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

void backward_generic(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m,
                      std::size_t row_min) {
  // Row i needs rows > i only: x_i = (b_i - sum_{j>i} L_ji x_j) / L_ii, j increasing.
  for (std::size_t i = n; i-- > row_min;) {
    double* bi = B + i * ldb;
    for (std::size_t j = i + 1; j < n; ++j) {
      const double lji = L[j * ldl + i];
      const double* bj = B + j * ldb;
      for (std::size_t c = 0; c < m; ++c) bi[c] -= lji * bj[c];
    }
    const double d = L[i * ldl + i];
    for (std::size_t c = 0; c < m; ++c) bi[c] /= d;
  }
}

#ifdef FLOE_GP_HAVE_AVX2_KERNELS
// ---- AVX2 + FMA and AVX-512 kernels -------------------------------------------
// (cache-blocked solves: AVX2 in linalg_blocked_avx2.inc, AVX-512 in
// linalg_blocked.inc. Both give the same bits.)

#define FLOE_AVX2 __attribute__((target("avx2,fma")))
#define FLOE_AVX512 __attribute__((target("avx512f,avx2,fma")))

#include "linalg_blocked_avx2.inc"

// Columns beyond the last multiple of 4 fall back to the generic loops (no
// FMA): callers pad m to a multiple of 4 so that every column gets the same
// operation sequence.
FLOE_AVX2 void forward_avx2(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb,
                            std::size_t m) {
  const std::size_t m4 = m / 4 * 4;
  if (m4 > 0 && n > 0) blocked_avx2::forward(L, ldl, n, B, ldb, m4);
  if (m4 < m) forward_generic(L, ldl, n, B + m4, ldb, m - m4);
}

FLOE_AVX2 void backward_avx2(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb,
                             std::size_t m, std::size_t row_min) {
  const std::size_t m4 = m / 4 * 4;
  if (m4 > 0 && n > row_min) blocked_avx2::backward(L, ldl, n, B, ldb, m4, row_min);
  if (m4 < m) backward_generic(L, ldl, n, B + m4, ldb, m - m4, row_min);
}

#include "linalg_blocked.inc"

// Columns beyond the last multiple of 4: the generic loops, as in the AVX2 set.
FLOE_AVX512 void forward_avx512(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb,
                                std::size_t m) {
  const std::size_t m4 = m / 4 * 4;
  if (m4 > 0 && n > 0) blocked::forward(L, ldl, n, B, ldb, m4);
  if (m4 < m) forward_generic(L, ldl, n, B + m4, ldb, m - m4);
}

FLOE_AVX512 void backward_avx512(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb,
                                 std::size_t m, std::size_t row_min) {
  const std::size_t m4 = m / 4 * 4;
  if (m4 > 0 && n > row_min) blocked::backward(L, ldl, n, B, ldb, m4, row_min);
  if (m4 < m) backward_generic(L, ldl, n, B + m4, ldb, m - m4, row_min);
}

// out = scale * exp(x), Cephes' rational approximation (~1 ulp), 4 at a time.
FLOE_AVX2 void exp_scaled_avx2(double* x, std::size_t count, double scale) {
  const __m256d hi = _mm256_set1_pd(708.0), lo = _mm256_set1_pd(-708.0);
  const __m256d log2e = _mm256_set1_pd(1.4426950408889634073599), half = _mm256_set1_pd(0.5);
  const __m256d c1 = _mm256_set1_pd(6.93145751953125E-1), c2 = _mm256_set1_pd(1.42860682030941723212E-6);
  const __m256d p0 = _mm256_set1_pd(1.26177193074810590878E-4), p1 = _mm256_set1_pd(3.02994407707441961300E-2),
                p2 = _mm256_set1_pd(9.99999999999999999910E-1);
  const __m256d q0 = _mm256_set1_pd(3.00198505138664455042E-6), q1 = _mm256_set1_pd(2.52448340349684104192E-3),
                q2 = _mm256_set1_pd(2.27265548208155028766E-1), q3 = _mm256_set1_pd(2.00000000000000000009E0);
  const __m256d one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0), s = _mm256_set1_pd(scale);
  std::size_t i = 0;
  for (; i + 4 <= count; i += 4) {
    const __m256d in = _mm256_loadu_pd(x + i);
    __m256d v = _mm256_min_pd(_mm256_max_pd(in, lo), hi);
    const __m256d k = _mm256_floor_pd(_mm256_fmadd_pd(v, log2e, half));
    v = _mm256_fnmadd_pd(k, c1, v);
    v = _mm256_fnmadd_pd(k, c2, v);
    const __m256d xx = _mm256_mul_pd(v, v);
    const __m256d px = _mm256_mul_pd(v, _mm256_fmadd_pd(_mm256_fmadd_pd(p0, xx, p1), xx, p2));
    const __m256d qx = _mm256_fmadd_pd(_mm256_fmadd_pd(_mm256_fmadd_pd(q0, xx, q1), xx, q2), xx, q3);
    __m256d r = _mm256_fmadd_pd(two, _mm256_div_pd(px, _mm256_sub_pd(qx, px)), one);
    // 2^k through the exponent field.
    const __m128i k32 = _mm256_cvtpd_epi32(k);
    const __m256i k64 = _mm256_cvtepi32_epi64(k32);
    const __m256i bits = _mm256_slli_epi64(_mm256_add_epi64(k64, _mm256_set1_epi64x(1023)), 52);
    r = _mm256_mul_pd(r, _mm256_castsi256_pd(bits));
    r = _mm256_mul_pd(r, s);
    // Flush (see linalg.hpp), then let NaN through.
    r = _mm256_andnot_pd(_mm256_cmp_pd(in, _mm256_set1_pd(kExpFlush), _CMP_LT_OQ), r);
    const __m256d nan = _mm256_cmp_pd(in, in, _CMP_UNORD_Q);
    _mm256_storeu_pd(x + i, _mm256_blendv_pd(r, in, nan));
  }
  for (; i < count; ++i) x[i] = x[i] < kExpFlush ? 0.0 : scale * std::exp(x[i]);
}

// GCC 12 warns inside its own AVX-512 headers (_mm512_undefined_pd, GCC bug 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// exp_scaled_avx2's arithmetic 8 at a time (the same operations per lane,
// so the same bits); the last < 8 values through exp_scaled_avx2.
FLOE_AVX512 void exp_scaled_avx512(double* x, std::size_t count, double scale) {
  const __m512d hi = _mm512_set1_pd(708.0), lo = _mm512_set1_pd(-708.0);
  const __m512d log2e = _mm512_set1_pd(1.4426950408889634073599), half = _mm512_set1_pd(0.5);
  const __m512d c1 = _mm512_set1_pd(6.93145751953125E-1), c2 = _mm512_set1_pd(1.42860682030941723212E-6);
  const __m512d p0 = _mm512_set1_pd(1.26177193074810590878E-4), p1 = _mm512_set1_pd(3.02994407707441961300E-2),
                p2 = _mm512_set1_pd(9.99999999999999999910E-1);
  const __m512d q0 = _mm512_set1_pd(3.00198505138664455042E-6), q1 = _mm512_set1_pd(2.52448340349684104192E-3),
                q2 = _mm512_set1_pd(2.27265548208155028766E-1), q3 = _mm512_set1_pd(2.00000000000000000009E0);
  const __m512d one = _mm512_set1_pd(1.0), two = _mm512_set1_pd(2.0), s = _mm512_set1_pd(scale);
  const __m512d flush = _mm512_set1_pd(kExpFlush);
  std::size_t i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m512d in = _mm512_loadu_pd(x + i);
    __m512d v = _mm512_min_pd(_mm512_max_pd(in, lo), hi);
    const __m512d k = _mm512_roundscale_pd(_mm512_fmadd_pd(v, log2e, half), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    v = _mm512_fnmadd_pd(k, c1, v);
    v = _mm512_fnmadd_pd(k, c2, v);
    const __m512d xx = _mm512_mul_pd(v, v);
    const __m512d px = _mm512_mul_pd(v, _mm512_fmadd_pd(_mm512_fmadd_pd(p0, xx, p1), xx, p2));
    const __m512d qx = _mm512_fmadd_pd(_mm512_fmadd_pd(_mm512_fmadd_pd(q0, xx, q1), xx, q2), xx, q3);
    __m512d r = _mm512_fmadd_pd(two, _mm512_div_pd(px, _mm512_sub_pd(qx, px)), one);
    const __m256i k32 = _mm512_cvtpd_epi32(k);
    const __m512i k64 = _mm512_cvtepi32_epi64(k32);
    const __m512i bits = _mm512_slli_epi64(_mm512_add_epi64(k64, _mm512_set1_epi64(1023)), 52);
    r = _mm512_mul_pd(r, _mm512_castsi512_pd(bits));
    r = _mm512_mul_pd(r, s);
    r = _mm512_maskz_mov_pd(static_cast<__mmask8>(~_mm512_cmp_pd_mask(in, flush, _CMP_LT_OQ)), r);
    _mm512_storeu_pd(x + i, _mm512_mask_blend_pd(_mm512_cmp_pd_mask(in, in, _CMP_UNORD_Q), r, in));
  }
  if (i < count) exp_scaled_avx2(x + i, count - i, scale);
}
#pragma GCC diagnostic pop
#endif

void exp_scaled_generic(double* x, std::size_t count, double scale) {
  for (std::size_t i = 0; i < count; ++i) x[i] = x[i] < kExpFlush ? 0.0 : scale * std::exp(x[i]);
}

struct Kernels {
  void (*forward)(const double*, std::size_t, std::size_t, double*, std::size_t, std::size_t);
  void (*backward)(const double*, std::size_t, std::size_t, double*, std::size_t, std::size_t, std::size_t);
  void (*exp_scaled)(double*, std::size_t, double);
  const char* name;
};

Kernels choose() {
  const char* force = std::getenv("FLOE_GP_KERNELS");
  const bool generic = force && std::strcmp(force, "generic") == 0;
#ifdef FLOE_GP_HAVE_AVX2_KERNELS
  const bool avx2_only = force && std::strcmp(force, "avx2-fma") == 0;
  if (!generic && !avx2_only && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2") &&
      __builtin_cpu_supports("fma"))
    return {forward_avx512, backward_avx512, exp_scaled_avx512, "avx512"};
  if (!generic && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    return {forward_avx2, backward_avx2, exp_scaled_avx2, "avx2-fma"};
#endif
  (void)generic;
  return {forward_generic, backward_generic, exp_scaled_generic, "generic"};
}

Kernels& kernels() {
  static Kernels k = choose();
  return k;
}

}  // namespace

void forward_solve(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m) {
  kernels().forward(L, ldl, n, B, ldb, m);
}

void backward_solve(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m,
                    std::size_t row_min) {
  kernels().backward(L, ldl, n, B, ldb, m, row_min);
}

void exp_scaled(double* x, std::size_t count, double scale) { kernels().exp_scaled(x, count, scale); }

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

namespace {
double dot(const double* a, const double* b, std::size_t len) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  std::size_t j = 0;
  for (; j + 4 <= len; j += 4) {
    s0 += a[j] * b[j];
    s1 += a[j + 1] * b[j + 1];
    s2 += a[j + 2] * b[j + 2];
    s3 += a[j + 3] * b[j + 3];
  }
  for (; j < len; ++j) s0 += a[j] * b[j];
  return (s0 + s1) + (s2 + s3);
}
}  // namespace

bool cholesky(double* A, std::size_t lda, std::size_t n, std::vector<double>& work, double& min_pivot) {
  constexpr std::size_t bs = 32;  // the diagonal blocks (scalar dot products) cost ~n^2 bs / 4
  min_pivot = std::numeric_limits<double>::infinity();
  for (std::size_t r0 = 0; r0 < n; r0 += bs) {
    const std::size_t b = std::min(bs, n - r0);
    if (r0 > 0) {
      // Off-diagonal block: L[R, 0:r0]^T = L11^-1 A[R, 0:r0]^T (one solve, b right-hand sides).
      const std::size_t ldx = (b + 3) / 4 * 4;
      work.assign(r0 * ldx, 0.0);
      for (std::size_t c = 0; c < b; ++c) {
        const double* a = A + (r0 + c) * lda;
        for (std::size_t j = 0; j < r0; ++j) work[j * ldx + c] = a[j];
      }
      forward_solve(A, lda, r0, work.data(), ldx, ldx);
      for (std::size_t c = 0; c < b; ++c) {
        double* a = A + (r0 + c) * lda;
        for (std::size_t j = 0; j < r0; ++j) a[j] = work[j * ldx + c];
      }
    }
    // Diagonal block, left-looking over all previous columns.
    for (std::size_t c = r0; c < r0 + b; ++c) {
      double* ac = A + c * lda;
      for (std::size_t d = r0; d < c; ++d) {
        const double* ad = A + d * lda;
        ac[d] = (ac[d] - dot(ac, ad, d)) / ad[d];
      }
      const double pivot = ac[c] - dot(ac, ac, c);
      min_pivot = std::min(min_pivot, pivot);
      if (!(pivot > 0)) return false;
      ac[c] = std::sqrt(pivot);
    }
  }
  return true;
}

namespace {
// Column block [j0, j0 + b) of L^-1 in X (n x ldx, rows >= j0 meaningful).
void inverse_block(const double* L, std::size_t ldl, std::size_t n, std::size_t j0, std::size_t b,
                   std::vector<double>& X, std::size_t ldx) {
  // Only rows >= j0 are read or written by the solves below.
  X.resize(n * ldx);
  std::fill(X.begin() + static_cast<std::ptrdiff_t>(j0 * ldx), X.end(), 0.0);
  for (std::size_t c = 0; c < b; ++c) X[(j0 + c) * ldx + c] = 1.0;
  forward_solve(L + j0 * ldl + j0, ldl, n - j0, X.data() + j0 * ldx, ldx, ldx);
}
}  // namespace

void inverse_diagonal(const double* L, std::size_t ldl, std::size_t n, double* diag) {
  constexpr std::size_t bs = 64;
  std::vector<double> X;
  for (std::size_t j0 = 0; j0 < n; j0 += bs) {
    const std::size_t b = std::min(bs, n - j0), ldx = (b + 3) / 4 * 4;
    inverse_block(L, ldl, n, j0, b, X, ldx);
    for (std::size_t c = 0; c < b; ++c) {
      double s = 0.0;
      for (std::size_t i = j0 + c; i < n; ++i) s += X[i * ldx + c] * X[i * ldx + c];
      diag[j0 + c] = s;
    }
  }
}

void spd_inverse(const double* L, std::size_t ldl, std::size_t n, double* Kinv, std::size_t ldk) {
  constexpr std::size_t bs = 64;
  std::vector<double> X;
  for (std::size_t j0 = 0; j0 < n; j0 += bs) {
    const std::size_t b = std::min(bs, n - j0), ldx = (b + 3) / 4 * 4;
    inverse_block(L, ldl, n, j0, b, X, ldx);
    backward_solve(L, ldl, n, X.data(), ldx, ldx, j0);
    for (std::size_t i = j0; i < n; ++i) {
      const std::size_t width = std::min(b, i - j0 + 1);
      std::copy(X.begin() + static_cast<std::ptrdiff_t>(i * ldx),
                X.begin() + static_cast<std::ptrdiff_t>(i * ldx + width), Kinv + i * ldk + j0);
    }
  }
}

const char* kernel_name() { return kernels().name; }

bool use_kernels(const char* name) {
  if (std::strcmp(name, "generic") == 0) {
    kernels() = {forward_generic, backward_generic, exp_scaled_generic, "generic"};
    return true;
  }
#ifdef FLOE_GP_HAVE_AVX2_KERNELS
  if (std::strcmp(name, "avx2-fma") == 0 && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    kernels() = {forward_avx2, backward_avx2, exp_scaled_avx2, "avx2-fma"};
    return true;
  }
  if (std::strcmp(name, "avx512") == 0 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2") &&
      __builtin_cpu_supports("fma")) {
    kernels() = {forward_avx512, backward_avx512, exp_scaled_avx512, "avx512"};
    return true;
  }
#endif
  return false;
}

}  // namespace floe::gp::detail
