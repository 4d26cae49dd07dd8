// AVX2 + FMA cache-blocked triangular solves with many right-hand sides,
// included by linalg.cpp (FLOE_AVX2 defined). The same right-looking
// blocking as the AVX-512 solves of linalg_blocked.inc, for 16 ymm registers
// and m a multiple of 4 (no half-width vectors):
//   - a block of kb solved rows X[J, :] (<= 16 KB) stays in L1 while every
//     row below (forward) or above (backward) is updated by it, 4 rows at a
//     time with up to 12 accumulators (3 vectors of 4 columns);
//   - the next register block's rows of L are prefetched during the current
//     one, so each element of L comes from L3 about once per solve.
// Why: the row-block kernels this replaced re-read every solved row above a
// 4-row block, so with 60-100 right-hand sides (the planner's
// variance Hessians: B up to 800 KB at n = 1000) B streamed from L3 for
// every 4 rows and the solves ran at ~11 GFMA/s on a Zen core.
//
// Same arithmetic, element by element, as the AVX-512 solves: forward x_i = (b_i - sum_j L_ij x_j) / L_ii with correctly rounded
// FMAs in increasing j; backward x_i = (b_i - sum_s L_si x_s) / L_ii in
// decreasing s. A partial sum stored to B between blocks is exact, so the
// blocking changes no bit (tested against a scalar std::fma reference).
namespace blocked_avx2 {

// Forward, rows [i0, i0 + R), columns [c0, c0 + 4 V):
//   B_i -= sum_{j0 <= j < j1} L_ij X_j;
// with Tri (j1 == i0) then the block's triangle and the division. pf_rows
// (<= 8) rows of L from i0 + R get columns [j0, j1) prefetched, one line per
// step.
template <int R, int V, bool Tri>
FLOE_AVX2 __attribute__((always_inline)) inline void fwd(const double* L, std::size_t ldl, std::size_t i0,
                                                         std::size_t j0, std::size_t j1, double* B, std::size_t ldb,
                                                         std::size_t c0, std::size_t pf_rows) {
  __m256d acc[R][V];
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) acc[r][v] = _mm256_loadu_pd(B + (i0 + r) * ldb + c0 + 4 * v);
  const double* lrow[R];
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r) lrow[r] = L + (i0 + r) * ldl;
  const double* x = B + j0 * ldb + c0;
  const double* pf = L + (i0 + R) * ldl;
  for (std::size_t j = j0; j < j1; ++j, x += ldb) {
    const std::size_t pr = (j - j0) & 7;
    if (pr < pf_rows) _mm_prefetch(reinterpret_cast<const char*>(pf + pr * ldl + j), _MM_HINT_T0);
    __m256d xv[V];
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) xv[v] = _mm256_loadu_pd(x + 4 * v);
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      const __m256d l = _mm256_broadcast_sd(lrow[r] + j);
#pragma GCC unroll 8
      for (int v = 0; v < V; ++v) acc[r][v] = _mm256_fnmadd_pd(l, xv[v], acc[r][v]);
    }
  }
  if constexpr (Tri) {
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
#pragma GCC unroll 8
      for (int q = 0; q < r; ++q) {
        const __m256d l = _mm256_broadcast_sd(lrow[r] + i0 + q);
#pragma GCC unroll 8
        for (int v = 0; v < V; ++v) acc[r][v] = _mm256_fnmadd_pd(l, acc[q][v], acc[r][v]);
      }
      const __m256d d = _mm256_broadcast_sd(lrow[r] + i0 + r);
#pragma GCC unroll 8
      for (int v = 0; v < V; ++v) acc[r][v] = _mm256_div_pd(acc[r][v], d);
    }
  }
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) _mm256_storeu_pd(B + (i0 + r) * ldb + c0 + 4 * v, acc[r][v]);
}

// Backward, rows [i0, i0 + R):
//   B_i -= sum_{s1 > s >= s0} L_si X_s (s decreasing; the R entries L_si are
//   contiguous in row s of L);
// with Tri (s0 == i0 + R) then the block's triangle, bottom up, and the
// division. With pf, the next register block's entries of each row s.
template <int R, int V, bool Tri>
FLOE_AVX2 __attribute__((always_inline)) inline void bwd(const double* L, std::size_t ldl, std::size_t i0,
                                                         std::size_t s0, std::size_t s1, double* B, std::size_t ldb,
                                                         std::size_t c0, bool pf) {
  __m256d acc[R][V];
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) acc[r][v] = _mm256_loadu_pd(B + (i0 + r) * ldb + c0 + 4 * v);
  const double* ls = L + s1 * ldl + i0;
  const double* x = B + s1 * ldb + c0;
  for (std::size_t s = s1; s > s0; --s) {
    ls -= ldl;
    x -= ldb;
    if (pf) _mm_prefetch(reinterpret_cast<const char*>(ls + R), _MM_HINT_T0);
    __m256d xv[V];
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) xv[v] = _mm256_loadu_pd(x + 4 * v);
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      const __m256d l = _mm256_broadcast_sd(ls + r);
#pragma GCC unroll 8
      for (int v = 0; v < V; ++v) acc[r][v] = _mm256_fnmadd_pd(l, xv[v], acc[r][v]);
    }
  }
  if constexpr (Tri) {
#pragma GCC unroll 8
    for (int r = R - 1; r >= 0; --r) {
#pragma GCC unroll 8
      for (int q = R - 1; q > r; --q) {
        const __m256d l = _mm256_broadcast_sd(L + (i0 + q) * ldl + i0 + r);
#pragma GCC unroll 8
        for (int v = 0; v < V; ++v) acc[r][v] = _mm256_fnmadd_pd(l, acc[q][v], acc[r][v]);
      }
      const __m256d d = _mm256_broadcast_sd(L + (i0 + r) * ldl + i0 + r);
#pragma GCC unroll 8
      for (int v = 0; v < V; ++v) acc[r][v] = _mm256_div_pd(acc[r][v], d);
    }
  }
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) _mm256_storeu_pd(B + (i0 + r) * ldb + c0 + 4 * v, acc[r][v]);
}

template <int R, bool Fwd, bool Tri, int V>
FLOE_AVX2 __attribute__((always_inline)) inline void panel(const double* L, std::size_t ldl, std::size_t i0,
                                                           std::size_t k0, std::size_t k1, double* B, std::size_t ldb,
                                                           std::size_t c0, std::size_t pf) {
  if constexpr (Fwd)
    fwd<R, V, Tri>(L, ldl, i0, k0, k1, B, ldb, c0, pf);
  else
    bwd<R, V, Tri>(L, ldl, i0, k0, k1, B, ldb, c0, pf != 0);
}

// All column panels of rows [i0, i0 + R): R x V accumulators plus V loads
// and a broadcast within the 16 ymm registers; the R rows of L stay in L1
// across the panels; pf goes with the first panel only.
template <int R, bool Fwd, bool Tri>
FLOE_AVX2 __attribute__((always_inline)) inline void panels(const double* L, std::size_t ldl, std::size_t i0,
                                                            std::size_t k0, std::size_t k1, double* B,
                                                            std::size_t ldb, std::size_t m, std::size_t pf = 0) {
  constexpr std::size_t vmax = R >= 4 ? 3 : (R == 2 ? 4 : 6);
  std::size_t c = 0;
  for (; c + 4 * vmax <= m; c += 4 * vmax, pf = 0) panel<R, Fwd, Tri, static_cast<int>(vmax)>(L, ldl, i0, k0, k1, B, ldb, c, pf);
  switch ((m - c) / 4) {
    case 0: break;
    case 1: panel<R, Fwd, Tri, 1>(L, ldl, i0, k0, k1, B, ldb, c, pf); break;
    case 2: panel<R, Fwd, Tri, 2>(L, ldl, i0, k0, k1, B, ldb, c, pf); break;
    case 3: if constexpr (vmax > 3) panel<R, Fwd, Tri, 3>(L, ldl, i0, k0, k1, B, ldb, c, pf); break;
    case 4: if constexpr (vmax > 4) panel<R, Fwd, Tri, 4>(L, ldl, i0, k0, k1, B, ldb, c, pf); break;
    default: if constexpr (vmax > 5) panel<R, Fwd, Tri, 5>(L, ldl, i0, k0, k1, B, ldb, c, pf); break;
  }
}

// Rows of a block of solved rows: X[J, :] <= 16 KB (half of a Zen L1d), a
// multiple of 4, 16 .. 128 (backward at most 48, as in linalg_blocked.inc).
inline std::size_t block_rows(std::size_t m, bool fwd) {
  const std::size_t kb = (2048 / std::max<std::size_t>(m, 1)) / 4 * 4;
  return std::min<std::size_t>(fwd ? 128 : 48, std::max<std::size_t>(16, kb));
}

// Rows [i_begin, i_end) of B minus the contribution of the solved rows [k0, k1).
template <bool Fwd>
FLOE_AVX2 inline void update(const double* L, std::size_t ldl, std::size_t i_begin, std::size_t i_end, std::size_t k0,
                             std::size_t k1, double* B, std::size_t ldb, std::size_t m) {
  std::size_t i = i_begin;
  for (; i + 4 <= i_end; i += 4) {
    const std::size_t pf = Fwd ? std::min<std::size_t>(4, i_end - (i + 4)) : (i + 4 < i_end ? 1 : 0);
    panels<4, Fwd, false>(L, ldl, i, k0, k1, B, ldb, m, pf);
  }
  if (i + 2 <= i_end) panels<2, Fwd, false>(L, ldl, i, k0, k1, B, ldb, m), i += 2;
  if (i < i_end) panels<1, Fwd, false>(L, ldl, i, k0, k1, B, ldb, m);
}

// L X = B for the first m columns (m a multiple of 4, > 0).
FLOE_AVX2 void forward(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m) {
  const std::size_t kb = block_rows(m, true);
  for (std::size_t j0 = 0; j0 < n; j0 += kb) {
    const std::size_t j1 = std::min(n, j0 + kb);
    std::size_t i = j0;
    for (; i + 4 <= j1; i += 4) panels<4, true, true>(L, ldl, i, j0, i, B, ldb, m);
    if (i + 2 <= j1) panels<2, true, true>(L, ldl, i, j0, i, B, ldb, m), i += 2;
    if (i < j1) panels<1, true, true>(L, ldl, i, j0, i, B, ldb, m);
    update<true>(L, ldl, j1, n, j0, j1, B, ldb, m);
  }
}

// L^T X = B for rows [row_min, n) of the first m columns (m a multiple of 4,
// > 0), blocks from the bottom.
FLOE_AVX2 void backward(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m,
                        std::size_t row_min) {
  const std::size_t kb = block_rows(m, false);
  for (std::size_t s1 = n; s1 > row_min;) {
    const std::size_t s0 = s1 - row_min > kb ? s1 - kb : row_min;
    std::size_t i = s1;
    for (; i >= s0 + 4; i -= 4) panels<4, false, true>(L, ldl, i - 4, i, s1, B, ldb, m);
    if (i >= s0 + 2) panels<2, false, true>(L, ldl, i - 2, i, s1, B, ldb, m), i -= 2;
    if (i > s0) panels<1, false, true>(L, ldl, i - 1, i, s1, B, ldb, m);
    update<false>(L, ldl, row_min, s0, s0, s1, B, ldb, m);
    s1 = s0;
  }
}

}  // namespace blocked_avx2
