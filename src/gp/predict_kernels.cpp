// The O(n N) passes of a batch prediction (predict_kernels.hpp): AVX-512
// (8 points per vector, the sums of all the points' vectors carried in
// registers over the samples), AVX2 (4 per vector, the same way) and
// generic loops, the same operations per element. Compiled with -ffp-contract=off (src/gp/CMakeLists.txt): a
// product and a sum written apart must stay apart for the two to agree.
#include "predict_kernels.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>

#include "linalg.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define FLOE_GP_HAVE_AVX512_PASSES 1
#endif

namespace floe::gp::detail {

namespace {

// ---- generic ----------------------------------------------------------------

void kernel_exponents_generic(const PointBlock& p, const double* xs, std::size_t m, const double* inv_l2,
                              double* out) {
  const double ninf = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m; ++i) {
    const double x0 = xs[3 * i], x1 = xs[3 * i + 1], x2 = xs[3 * i + 2];
    double* oi = out + i * p.ldk;
    for (std::size_t j = 0; j < p.count; ++j) {
      const double d0 = p.x[j] - x0, d1 = p.y[j] - x1, d2 = p.z[j] - x2;
      oi[j] = -0.5 * (d0 * d0 * inv_l2[0] + d1 * d1 * inv_l2[1] + d2 * d2 * inv_l2[2]);
    }
    for (std::size_t j = p.count; j < p.ldk; ++j) oi[j] = ninf;
  }
}

template <int Level>
void point_sums_generic(const PointBlock& p, const double* xs, std::size_t m, const double* k,
                        const double* row_weight, const double* weights, std::size_t ldw, PointSums& S) {
  const std::size_t ldk = p.ldk;
  for (int c = 0; c < 10; ++c) std::fill(S.s[c], S.s[c] + ldk, 0.0);
  for (std::size_t i = 0; i < m; ++i) {
    const double* ki = k + i * ldk;
    const double* x = xs + 3 * i;
    for (std::size_t j = 0; j < ldk; ++j) {
      const double w = (row_weight ? row_weight[i] : weights[i * ldw + j]) * ki[j];
      S.s[0][j] += w;
      if constexpr (Level >= 1) {
        const double d0 = p.x[j] - x[0], d1 = p.y[j] - x[1], d2 = p.z[j] - x[2];
        S.s[1][j] += w * d0;
        S.s[2][j] += w * d1;
        S.s[3][j] += w * d2;
        if constexpr (Level >= 2) {
          S.s[4][j] += w * d0 * d0;
          S.s[5][j] += w * d0 * d1;
          S.s[6][j] += w * d0 * d2;
          S.s[7][j] += w * d1 * d1;
          S.s[8][j] += w * d1 * d2;
          S.s[9][j] += w * d2 * d2;
        }
      }
    }
  }
}

void hessian_rhs_generic(const PointBlock& p, const double* xs, std::size_t m, const double* k, const double* inv_l2,
                         double* u, std::size_t ldr, std::size_t width, bool with_k) {
  const std::size_t ldk = p.ldk, nc = p.count;
  for (std::size_t i = 0; i < m; ++i) {
    const double* ki = k + i * ldk;
    const double* x = xs + 3 * i;
    double* ri = u + i * ldr;
    for (std::size_t j = 0; j < nc; ++j) {
      ri[j] = -ki[j] * inv_l2[0] * (p.x[j] - x[0]);
      ri[nc + j] = -ki[j] * inv_l2[1] * (p.y[j] - x[1]);
      ri[2 * nc + j] = -ki[j] * inv_l2[2] * (p.z[j] - x[2]);
      if (with_k) ri[3 * nc + j] = ki[j];
    }
    for (std::size_t c = (with_k ? 4 : 3) * nc; c < width; ++c) ri[c] = 0.0;
  }
}

void square_sums_generic(const PointBlock& p, std::size_t m, const double* v, std::size_t ldv, const double* u,
                         std::size_t ldu, double* q, double (*uu)[kMaxPoints]) {
  const std::size_t nc = p.count;
  std::fill(q, q + nc, 0.0);
  if (u)
    for (int c = 0; c < 6; ++c) std::fill(uu[c], uu[c] + nc, 0.0);
  for (std::size_t i = 0; i < m; ++i) {
    const double* vi = v + i * ldv;
    for (std::size_t j = 0; j < nc; ++j) q[j] += vi[j] * vi[j];
    if (!u) continue;
    const double* ui = u + i * ldu;
    for (std::size_t j = 0; j < nc; ++j) {
      const double u0 = ui[j], u1 = ui[nc + j], u2 = ui[2 * nc + j];
      uu[0][j] += u0 * u0;
      uu[1][j] += u0 * u1;
      uu[2][j] += u0 * u2;
      uu[3][j] += u1 * u1;
      uu[4][j] += u1 * u2;
      uu[5][j] += u2 * u2;
    }
  }
}

#ifdef FLOE_GP_HAVE_AVX512_PASSES
// ---- AVX-512 ------------------------------------------------------------------

#define FLOE_AVX512 __attribute__((target("avx512f,avx2,fma")))

// The first `count - g` of 8 lanes from lane g (all 8 when count >= g + 8).
inline __mmask8 lanes(std::size_t count, std::size_t g) {
  return count >= g + 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << (count - g)) - 1u);
}

FLOE_AVX512 inline __m512d negate(__m512d v) {
  return _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(v), _mm512_set1_epi64(INT64_MIN)));
}

FLOE_AVX512 void kernel_exponents_avx512(const PointBlock& p, const double* xs, std::size_t m, const double* inv_l2,
                                         double* out) {
  const std::size_t ldk = p.ldk;
  const std::size_t ng = (ldk + 7) / 8;
  __m512d px[4], py[4], pz[4];
  __mmask8 real[4], cols[4];
  for (std::size_t g = 0; g < ng; ++g) {
    px[g] = _mm512_load_pd(p.x + 8 * g);
    py[g] = _mm512_load_pd(p.y + 8 * g);
    pz[g] = _mm512_load_pd(p.z + 8 * g);
    real[g] = p.count > 8 * g ? lanes(p.count, 8 * g) : static_cast<__mmask8>(0);
    cols[g] = lanes(ldk, 8 * g);
  }
  const __m512d l0 = _mm512_set1_pd(inv_l2[0]), l1 = _mm512_set1_pd(inv_l2[1]), l2 = _mm512_set1_pd(inv_l2[2]);
  const __m512d mhalf = _mm512_set1_pd(-0.5), ninf = _mm512_set1_pd(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < m; ++i) {
    const __m512d x0 = _mm512_set1_pd(xs[3 * i]), x1 = _mm512_set1_pd(xs[3 * i + 1]),
                  x2 = _mm512_set1_pd(xs[3 * i + 2]);
    double* oi = out + i * ldk;
    for (std::size_t g = 0; g < ng; ++g) {
      const __m512d d0 = _mm512_sub_pd(px[g], x0), d1 = _mm512_sub_pd(py[g], x1), d2 = _mm512_sub_pd(pz[g], x2);
      const __m512d s = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(_mm512_mul_pd(d0, d0), l0), _mm512_mul_pd(_mm512_mul_pd(d1, d1), l1)),
          _mm512_mul_pd(_mm512_mul_pd(d2, d2), l2));
      const __m512d e = _mm512_mask_blend_pd(real[g], ninf, _mm512_mul_pd(mhalf, s));
      _mm512_mask_storeu_pd(oi + 8 * g, cols[g], e);
    }
  }
}

// G groups of 8 points from group g0, the Level's sums in registers.
template <int Level, int G, bool RowWeight>
FLOE_AVX512 void point_sums_groups(const PointBlock& p, const double* xs, std::size_t m, const double* k,
                                   const double* row_weight, const double* weights, std::size_t ldw, std::size_t g0,
                                   PointSums& S) {
  constexpr int C = Level == 0 ? 1 : (Level == 1 ? 4 : 10);
  const std::size_t ldk = p.ldk;
  __m512d acc[G][C];
  __m512d px[G], py[G], pz[G];
  __mmask8 mask[G];
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    const std::size_t c0 = 8 * (g0 + g);
    mask[g] = lanes(ldk, c0);
    px[g] = _mm512_load_pd(p.x + c0);
    py[g] = _mm512_load_pd(p.y + c0);
    pz[g] = _mm512_load_pd(p.z + c0);
#pragma GCC unroll 10
    for (int c = 0; c < C; ++c) acc[g][c] = _mm512_setzero_pd();
  }
  for (std::size_t i = 0; i < m; ++i) {
    const double* ki = k + i * ldk + 8 * g0;
    const __m512d x0 = _mm512_set1_pd(xs[3 * i]), x1 = _mm512_set1_pd(xs[3 * i + 1]),
                  x2 = _mm512_set1_pd(xs[3 * i + 2]);
    const __m512d rw = RowWeight ? _mm512_set1_pd(row_weight[i]) : _mm512_setzero_pd();
#pragma GCC unroll 4
    for (int g = 0; g < G; ++g) {
      const __m512d kv = _mm512_maskz_loadu_pd(mask[g], ki + 8 * g);
      const __m512d wt = RowWeight ? rw : _mm512_maskz_loadu_pd(mask[g], weights + i * ldw + 8 * (g0 + g));
      const __m512d w = _mm512_mul_pd(wt, kv);
      acc[g][0] = _mm512_add_pd(acc[g][0], w);
      if constexpr (Level >= 1) {
        const __m512d d0 = _mm512_sub_pd(px[g], x0), d1 = _mm512_sub_pd(py[g], x1), d2 = _mm512_sub_pd(pz[g], x2);
        const __m512d w0 = _mm512_mul_pd(w, d0), w1 = _mm512_mul_pd(w, d1), w2 = _mm512_mul_pd(w, d2);
        acc[g][1] = _mm512_add_pd(acc[g][1], w0);
        acc[g][2] = _mm512_add_pd(acc[g][2], w1);
        acc[g][3] = _mm512_add_pd(acc[g][3], w2);
        if constexpr (Level >= 2) {
          acc[g][4] = _mm512_add_pd(acc[g][4], _mm512_mul_pd(w0, d0));
          acc[g][5] = _mm512_add_pd(acc[g][5], _mm512_mul_pd(w0, d1));
          acc[g][6] = _mm512_add_pd(acc[g][6], _mm512_mul_pd(w0, d2));
          acc[g][7] = _mm512_add_pd(acc[g][7], _mm512_mul_pd(w1, d1));
          acc[g][8] = _mm512_add_pd(acc[g][8], _mm512_mul_pd(w1, d2));
          acc[g][9] = _mm512_add_pd(acc[g][9], _mm512_mul_pd(w2, d2));
        }
      }
    }
  }
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g)
#pragma GCC unroll 10
    for (int c = 0; c < C; ++c) _mm512_mask_storeu_pd(S.s[c] + 8 * (g0 + g), mask[g], acc[g][c]);
}

template <int Level, bool RowWeight>
FLOE_AVX512 void point_sums_avx512(const PointBlock& p, const double* xs, std::size_t m, const double* k,
                                   const double* row_weight, const double* weights, std::size_t ldw, PointSums& S) {
  // Groups per pass: the sums of a pass fit in 20 registers.
  constexpr std::size_t per_pass = Level == 2 ? 2 : 4;
  const std::size_t ng = (p.ldk + 7) / 8;
  for (std::size_t g0 = 0; g0 < ng; g0 += per_pass) {
    switch (std::min(per_pass, ng - g0)) {
      case 1: point_sums_groups<Level, 1, RowWeight>(p, xs, m, k, row_weight, weights, ldw, g0, S); break;
      case 2: point_sums_groups<Level, 2, RowWeight>(p, xs, m, k, row_weight, weights, ldw, g0, S); break;
      case 3:
        if constexpr (per_pass >= 3) point_sums_groups<Level, 3, RowWeight>(p, xs, m, k, row_weight, weights, ldw, g0, S);
        break;
      default:
        if constexpr (per_pass >= 4) point_sums_groups<Level, 4, RowWeight>(p, xs, m, k, row_weight, weights, ldw, g0, S);
        break;
    }
  }
}

FLOE_AVX512 void hessian_rhs_avx512(const PointBlock& p, const double* xs, std::size_t m, const double* k,
                                    const double* inv_l2, double* u, std::size_t ldr, std::size_t width, bool with_k) {
  const std::size_t ldk = p.ldk, nc = p.count;
  const std::size_t ng = (nc + 7) / 8;
  const __m512d l0 = _mm512_set1_pd(inv_l2[0]), l1 = _mm512_set1_pd(inv_l2[1]), l2 = _mm512_set1_pd(inv_l2[2]);
  for (std::size_t i = 0; i < m; ++i) {
    const double* ki = k + i * ldk;
    const __m512d x0 = _mm512_set1_pd(xs[3 * i]), x1 = _mm512_set1_pd(xs[3 * i + 1]),
                  x2 = _mm512_set1_pd(xs[3 * i + 2]);
    double* ri = u + i * ldr;
    for (std::size_t g = 0; g < ng; ++g) {
      const std::size_t c0 = 8 * g;
      const __mmask8 mask = lanes(nc, c0);
      const __m512d nk = negate(_mm512_maskz_loadu_pd(mask, ki + c0));
      const __m512d px = _mm512_load_pd(p.x + c0), py = _mm512_load_pd(p.y + c0), pz = _mm512_load_pd(p.z + c0);
      _mm512_mask_storeu_pd(ri + c0, mask, _mm512_mul_pd(_mm512_mul_pd(nk, l0), _mm512_sub_pd(px, x0)));
      _mm512_mask_storeu_pd(ri + nc + c0, mask, _mm512_mul_pd(_mm512_mul_pd(nk, l1), _mm512_sub_pd(py, x1)));
      _mm512_mask_storeu_pd(ri + 2 * nc + c0, mask, _mm512_mul_pd(_mm512_mul_pd(nk, l2), _mm512_sub_pd(pz, x2)));
      if (with_k) _mm512_mask_storeu_pd(ri + 3 * nc + c0, mask, _mm512_maskz_loadu_pd(mask, ki + c0));
    }
    for (std::size_t c = (with_k ? 4 : 3) * nc; c < width; ++c) ri[c] = 0.0;
  }
}

template <int G>
FLOE_AVX512 void q_groups(std::size_t count, std::size_t m, const double* v, std::size_t ldv, std::size_t g0, double* q) {
  __m512d acc[G];
  __mmask8 mask[G];
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    mask[g] = lanes(count, 8 * (g0 + g));
    acc[g] = _mm512_setzero_pd();
  }
  for (std::size_t i = 0; i < m; ++i) {
    const double* vi = v + i * ldv + 8 * g0;
#pragma GCC unroll 4
    for (int g = 0; g < G; ++g) {
      const __m512d x = _mm512_maskz_loadu_pd(mask[g], vi + 8 * g);
      acc[g] = _mm512_add_pd(acc[g], _mm512_mul_pd(x, x));
    }
  }
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) _mm512_mask_storeu_pd(q + 8 * (g0 + g), mask[g], acc[g]);
}

template <int G>
FLOE_AVX512 void uu_groups(std::size_t nc, std::size_t m, const double* u, std::size_t ldu, std::size_t g0,
                           double (*uu)[kMaxPoints]) {
  __m512d acc[G][6];
  __mmask8 mask[G];
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g) {
    mask[g] = lanes(nc, 8 * (g0 + g));
#pragma GCC unroll 6
    for (int c = 0; c < 6; ++c) acc[g][c] = _mm512_setzero_pd();
  }
  for (std::size_t i = 0; i < m; ++i) {
    const double* ui = u + i * ldu + 8 * g0;
#pragma GCC unroll 4
    for (int g = 0; g < G; ++g) {
      const __m512d u0 = _mm512_maskz_loadu_pd(mask[g], ui + 8 * g);
      const __m512d u1 = _mm512_maskz_loadu_pd(mask[g], ui + nc + 8 * g);
      const __m512d u2 = _mm512_maskz_loadu_pd(mask[g], ui + 2 * nc + 8 * g);
      acc[g][0] = _mm512_add_pd(acc[g][0], _mm512_mul_pd(u0, u0));
      acc[g][1] = _mm512_add_pd(acc[g][1], _mm512_mul_pd(u0, u1));
      acc[g][2] = _mm512_add_pd(acc[g][2], _mm512_mul_pd(u0, u2));
      acc[g][3] = _mm512_add_pd(acc[g][3], _mm512_mul_pd(u1, u1));
      acc[g][4] = _mm512_add_pd(acc[g][4], _mm512_mul_pd(u1, u2));
      acc[g][5] = _mm512_add_pd(acc[g][5], _mm512_mul_pd(u2, u2));
    }
  }
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g)
#pragma GCC unroll 6
    for (int c = 0; c < 6; ++c) _mm512_mask_storeu_pd(uu[c] + 8 * (g0 + g), mask[g], acc[g][c]);
}

FLOE_AVX512 void square_sums_avx512(const PointBlock& p, std::size_t m, const double* v, std::size_t ldv,
                                    const double* u, std::size_t ldu, double* q, double (*uu)[kMaxPoints]) {
  const std::size_t nq = (p.count + 7) / 8;
  switch (nq) {
    case 1: q_groups<1>(p.count, m, v, ldv, 0, q); break;
    case 2: q_groups<2>(p.count, m, v, ldv, 0, q); break;
    case 3: q_groups<3>(p.count, m, v, ldv, 0, q); break;
    default: q_groups<4>(p.count, m, v, ldv, 0, q); break;
  }
  if (!u) return;
  const std::size_t nu = (p.count + 7) / 8;
  for (std::size_t g0 = 0; g0 < nu; g0 += 3) {
    switch (std::min<std::size_t>(3, nu - g0)) {
      case 1: uu_groups<1>(p.count, m, u, ldu, g0, uu); break;
      case 2: uu_groups<2>(p.count, m, u, ldu, g0, uu); break;
      default: uu_groups<3>(p.count, m, u, ldu, g0, uu); break;
    }
  }
}

// ---- AVX2 (4 points per vector; the sums carried in registers) -------------

#define FLOE_AVX2_PASSES __attribute__((target("avx2")))

// G groups of 4 columns from group g0 (ldk is a multiple of 4: the padding
// columns are computed as the generic loop computes them), the Level's sums
// in registers over the samples; the same operations per element as
// point_sums_generic (no FMA: -ffp-contract=off and no fma target).
template <int Level, int G, bool RowWeight>
FLOE_AVX2_PASSES void point_sums_groups_avx2(const PointBlock& p, const double* xs, std::size_t m, const double* k,
                                             const double* row_weight, const double* weights, std::size_t ldw,
                                             std::size_t g0, PointSums& S) {
  constexpr int C = Level == 0 ? 1 : (Level == 1 ? 4 : 10);
  const std::size_t ldk = p.ldk;
  __m256d acc[G][C];
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g)
#pragma GCC unroll 10
    for (int c = 0; c < C; ++c) acc[g][c] = _mm256_setzero_pd();
  for (std::size_t i = 0; i < m; ++i) {
    const double* ki = k + i * ldk + 4 * g0;
    const __m256d x0 = _mm256_set1_pd(xs[3 * i]), x1 = _mm256_set1_pd(xs[3 * i + 1]), x2 = _mm256_set1_pd(xs[3 * i + 2]);
    const __m256d rw = RowWeight ? _mm256_set1_pd(row_weight[i]) : _mm256_setzero_pd();
#pragma GCC unroll 4
    for (int g = 0; g < G; ++g) {
      const std::size_t c0 = 4 * (g0 + g);
      const __m256d kv = _mm256_loadu_pd(ki + 4 * g);
      const __m256d wt = RowWeight ? rw : _mm256_loadu_pd(weights + i * ldw + c0);
      const __m256d w = _mm256_mul_pd(wt, kv);
      acc[g][0] = _mm256_add_pd(acc[g][0], w);
      if constexpr (Level >= 1) {
        const __m256d d0 = _mm256_sub_pd(_mm256_load_pd(p.x + c0), x0);
        const __m256d d1 = _mm256_sub_pd(_mm256_load_pd(p.y + c0), x1);
        const __m256d d2 = _mm256_sub_pd(_mm256_load_pd(p.z + c0), x2);
        const __m256d w0 = _mm256_mul_pd(w, d0), w1 = _mm256_mul_pd(w, d1), w2 = _mm256_mul_pd(w, d2);
        acc[g][1] = _mm256_add_pd(acc[g][1], w0);
        acc[g][2] = _mm256_add_pd(acc[g][2], w1);
        acc[g][3] = _mm256_add_pd(acc[g][3], w2);
        if constexpr (Level >= 2) {
          acc[g][4] = _mm256_add_pd(acc[g][4], _mm256_mul_pd(w0, d0));
          acc[g][5] = _mm256_add_pd(acc[g][5], _mm256_mul_pd(w0, d1));
          acc[g][6] = _mm256_add_pd(acc[g][6], _mm256_mul_pd(w0, d2));
          acc[g][7] = _mm256_add_pd(acc[g][7], _mm256_mul_pd(w1, d1));
          acc[g][8] = _mm256_add_pd(acc[g][8], _mm256_mul_pd(w1, d2));
          acc[g][9] = _mm256_add_pd(acc[g][9], _mm256_mul_pd(w2, d2));
        }
      }
    }
  }
#pragma GCC unroll 4
  for (int g = 0; g < G; ++g)
#pragma GCC unroll 10
    for (int c = 0; c < C; ++c) _mm256_storeu_pd(S.s[c] + 4 * (g0 + g), acc[g][c]);
}

// Lanes j < count of the 4 from column c0, as an AVX2 mask (all-ones lanes).
FLOE_AVX2_PASSES inline __m256i lanes_avx2(std::size_t count, std::size_t c0) {
  const long long n = static_cast<long long>(count) - static_cast<long long>(c0);
  return _mm256_cmpgt_epi64(_mm256_set1_epi64x(n), _mm256_set_epi64x(3, 2, 1, 0));
}

FLOE_AVX2_PASSES void kernel_exponents_avx2(const PointBlock& p, const double* xs, std::size_t m, const double* inv_l2,
                                            double* out) {
  const std::size_t ng = p.ldk / 4;
  const __m256d l0 = _mm256_set1_pd(inv_l2[0]), l1 = _mm256_set1_pd(inv_l2[1]), l2 = _mm256_set1_pd(inv_l2[2]);
  const __m256d mhalf = _mm256_set1_pd(-0.5), ninf = _mm256_set1_pd(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < m; ++i) {
    const __m256d x0 = _mm256_set1_pd(xs[3 * i]), x1 = _mm256_set1_pd(xs[3 * i + 1]), x2 = _mm256_set1_pd(xs[3 * i + 2]);
    double* oi = out + i * p.ldk;
    for (std::size_t g = 0; g < ng; ++g) {
      const std::size_t c0 = 4 * g;
      const __m256d d0 = _mm256_sub_pd(_mm256_load_pd(p.x + c0), x0);
      const __m256d d1 = _mm256_sub_pd(_mm256_load_pd(p.y + c0), x1);
      const __m256d d2 = _mm256_sub_pd(_mm256_load_pd(p.z + c0), x2);
      const __m256d sum = _mm256_add_pd(
          _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(d0, d0), l0), _mm256_mul_pd(_mm256_mul_pd(d1, d1), l1)),
          _mm256_mul_pd(_mm256_mul_pd(d2, d2), l2));
      const __m256d real = _mm256_castsi256_pd(lanes_avx2(p.count, c0));
      _mm256_storeu_pd(oi + c0, _mm256_blendv_pd(ninf, _mm256_mul_pd(mhalf, sum), real));
    }
  }
}

FLOE_AVX2_PASSES void hessian_rhs_avx2(const PointBlock& p, const double* xs, std::size_t m, const double* k,
                                       const double* inv_l2, double* u, std::size_t ldr, std::size_t width, bool with_k) {
  const std::size_t ldk = p.ldk, nc = p.count;
  const std::size_t ng = (nc + 3) / 4;
  const __m256d l0 = _mm256_set1_pd(inv_l2[0]), l1 = _mm256_set1_pd(inv_l2[1]), l2 = _mm256_set1_pd(inv_l2[2]);
  const __m256d sign = _mm256_set1_pd(-0.0);
  for (std::size_t i = 0; i < m; ++i) {
    const double* ki = k + i * ldk;
    const __m256d x0 = _mm256_set1_pd(xs[3 * i]), x1 = _mm256_set1_pd(xs[3 * i + 1]), x2 = _mm256_set1_pd(xs[3 * i + 2]);
    double* ri = u + i * ldr;
    for (std::size_t g = 0; g < ng; ++g) {
      const std::size_t c0 = 4 * g;
      const __m256i mask = lanes_avx2(nc, c0);
      const __m256d kv = _mm256_loadu_pd(ki + c0);  // columns < ldk: in the block
      const __m256d nk = _mm256_xor_pd(kv, sign);
      const __m256d px = _mm256_load_pd(p.x + c0), py = _mm256_load_pd(p.y + c0), pz = _mm256_load_pd(p.z + c0);
      _mm256_maskstore_pd(ri + c0, mask, _mm256_mul_pd(_mm256_mul_pd(nk, l0), _mm256_sub_pd(px, x0)));
      _mm256_maskstore_pd(ri + nc + c0, mask, _mm256_mul_pd(_mm256_mul_pd(nk, l1), _mm256_sub_pd(py, x1)));
      _mm256_maskstore_pd(ri + 2 * nc + c0, mask, _mm256_mul_pd(_mm256_mul_pd(nk, l2), _mm256_sub_pd(pz, x2)));
      if (with_k) _mm256_maskstore_pd(ri + 3 * nc + c0, mask, kv);
    }
    for (std::size_t c = (with_k ? 4 : 3) * nc; c < width; ++c) ri[c] = 0.0;
  }
}

FLOE_AVX2_PASSES void square_sums_avx2(const PointBlock& p, std::size_t m, const double* v, std::size_t ldv,
                                       const double* u, std::size_t ldu, double* q, double (*uu)[kMaxPoints]) {
  const std::size_t nc = p.count;
  // One group of 4 points at a time: 1 + 6 accumulators.
  for (std::size_t c0 = 0; c0 < nc; c0 += 4) {
    const __m256i mask = lanes_avx2(nc, c0);
    __m256d aq = _mm256_setzero_pd();
    __m256d a[6];
    for (auto& x : a) x = _mm256_setzero_pd();
    for (std::size_t i = 0; i < m; ++i) {
      const __m256d x = _mm256_maskload_pd(v + i * ldv + c0, mask);
      aq = _mm256_add_pd(aq, _mm256_mul_pd(x, x));
      if (!u) continue;
      const double* ui = u + i * ldu;
      const __m256d u0 = _mm256_maskload_pd(ui + c0, mask), u1 = _mm256_maskload_pd(ui + nc + c0, mask),
                    u2 = _mm256_maskload_pd(ui + 2 * nc + c0, mask);
      a[0] = _mm256_add_pd(a[0], _mm256_mul_pd(u0, u0));
      a[1] = _mm256_add_pd(a[1], _mm256_mul_pd(u0, u1));
      a[2] = _mm256_add_pd(a[2], _mm256_mul_pd(u0, u2));
      a[3] = _mm256_add_pd(a[3], _mm256_mul_pd(u1, u1));
      a[4] = _mm256_add_pd(a[4], _mm256_mul_pd(u1, u2));
      a[5] = _mm256_add_pd(a[5], _mm256_mul_pd(u2, u2));
    }
    _mm256_maskstore_pd(q + c0, mask, aq);
    if (u)
      for (int c = 0; c < 6; ++c) _mm256_maskstore_pd(uu[c] + c0, mask, a[c]);
  }
}

template <int Level, bool RowWeight>
FLOE_AVX2_PASSES void point_sums_avx2(const PointBlock& p, const double* xs, std::size_t m, const double* k,
                                      const double* row_weight, const double* weights, std::size_t ldw, PointSums& S) {
  // Groups per pass: the sums of a pass fit in the 16 ymm registers with
  // the broadcasts and temporaries.
  constexpr std::size_t per_pass = Level == 2 ? 1 : (Level == 1 ? 2 : 4);
  const std::size_t ng = p.ldk / 4;
  for (std::size_t g0 = 0; g0 < ng; g0 += per_pass) {
    switch (std::min(per_pass, ng - g0)) {
      case 1: point_sums_groups_avx2<Level, 1, RowWeight>(p, xs, m, k, row_weight, weights, ldw, g0, S); break;
      case 2:
        if constexpr (per_pass >= 2) point_sums_groups_avx2<Level, 2, RowWeight>(p, xs, m, k, row_weight, weights, ldw, g0, S);
        break;
      case 3:
        if constexpr (per_pass >= 3) point_sums_groups_avx2<Level, 3, RowWeight>(p, xs, m, k, row_weight, weights, ldw, g0, S);
        break;
      default:
        if constexpr (per_pass >= 4) point_sums_groups_avx2<Level, 4, RowWeight>(p, xs, m, k, row_weight, weights, ldw, g0, S);
        break;
    }
  }
}
#endif

bool use_avx512() {
#ifdef FLOE_GP_HAVE_AVX512_PASSES
  return std::strcmp(kernel_name(), "avx512") == 0;
#else
  return false;
#endif
}

// The AVX2 passes need ldk a multiple of 4 (PointBlock's contract).
bool use_avx2_passes(const PointBlock& p) {
#ifdef FLOE_GP_HAVE_AVX512_PASSES
  return p.ldk % 4 == 0 && std::strcmp(kernel_name(), "avx2-fma") == 0;
#else
  (void)p;
  return false;
#endif
}

}  // namespace

void kernel_exponents(const PointBlock& p, const double* xs, std::size_t m, const double* inv_l2, double* out) {
#ifdef FLOE_GP_HAVE_AVX512_PASSES
  if (use_avx512()) return kernel_exponents_avx512(p, xs, m, inv_l2, out);
  if (use_avx2_passes(p)) return kernel_exponents_avx2(p, xs, m, inv_l2, out);
#endif
  kernel_exponents_generic(p, xs, m, inv_l2, out);
}

void point_sums(int level, const PointBlock& p, const double* xs, std::size_t m, const double* k,
                const double* row_weight, const double* weights, std::size_t ldw, PointSums& out) {
#ifdef FLOE_GP_HAVE_AVX512_PASSES
  if (use_avx512()) {
    if (row_weight) {
      if (level == 0) return point_sums_avx512<0, true>(p, xs, m, k, row_weight, weights, ldw, out);
      if (level == 1) return point_sums_avx512<1, true>(p, xs, m, k, row_weight, weights, ldw, out);
      return point_sums_avx512<2, true>(p, xs, m, k, row_weight, weights, ldw, out);
    }
    if (level == 0) return point_sums_avx512<0, false>(p, xs, m, k, row_weight, weights, ldw, out);
    if (level == 1) return point_sums_avx512<1, false>(p, xs, m, k, row_weight, weights, ldw, out);
    return point_sums_avx512<2, false>(p, xs, m, k, row_weight, weights, ldw, out);
  }
  if (use_avx2_passes(p)) {
    // As the AVX-512 path, only the level's rows of `out` are written.
    if (row_weight) {
      if (level == 0) return point_sums_avx2<0, true>(p, xs, m, k, row_weight, weights, ldw, out);
      if (level == 1) return point_sums_avx2<1, true>(p, xs, m, k, row_weight, weights, ldw, out);
      return point_sums_avx2<2, true>(p, xs, m, k, row_weight, weights, ldw, out);
    }
    if (level == 0) return point_sums_avx2<0, false>(p, xs, m, k, row_weight, weights, ldw, out);
    if (level == 1) return point_sums_avx2<1, false>(p, xs, m, k, row_weight, weights, ldw, out);
    return point_sums_avx2<2, false>(p, xs, m, k, row_weight, weights, ldw, out);
  }
#endif
  if (level == 0) return point_sums_generic<0>(p, xs, m, k, row_weight, weights, ldw, out);
  if (level == 1) return point_sums_generic<1>(p, xs, m, k, row_weight, weights, ldw, out);
  point_sums_generic<2>(p, xs, m, k, row_weight, weights, ldw, out);
}

void hessian_rhs(const PointBlock& p, const double* xs, std::size_t m, const double* k, const double* inv_l2,
                 double* u, std::size_t ldr, std::size_t width, bool with_k) {
#ifdef FLOE_GP_HAVE_AVX512_PASSES
  if (use_avx512()) return hessian_rhs_avx512(p, xs, m, k, inv_l2, u, ldr, width, with_k);
  if (use_avx2_passes(p)) return hessian_rhs_avx2(p, xs, m, k, inv_l2, u, ldr, width, with_k);
#endif
  hessian_rhs_generic(p, xs, m, k, inv_l2, u, ldr, width, with_k);
}

void square_sums(const PointBlock& p, std::size_t m, const double* v, std::size_t ldv, const double* u,
                 std::size_t ldu, double* q, double (*uu)[kMaxPoints]) {
#ifdef FLOE_GP_HAVE_AVX512_PASSES
  if (use_avx512()) return square_sums_avx512(p, m, v, ldv, u, ldu, q, uu);
  if (use_avx2_passes(p)) return square_sums_avx2(p, m, v, ldv, u, ldu, q, uu);
#endif
  square_sums_generic(p, m, v, ldv, u, ldu, q, uu);
}

}  // namespace floe::gp::detail
