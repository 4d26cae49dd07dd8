// AVX-512 cache-blocked triangular solves with many right-hand sides,
// included by linalg.cpp inside its AVX kernels section (FLOE_AVX512 defined).
//
// Why: row-block kernels (as the AVX2 set had before its own blocking) read, for every block of 4
// rows, all the solved rows above from L2 (B is n x m, up to 640 KB) and
// the block's rows of L too: ~37 bytes per cycle, the solves ran at half the
// FMA peak, and a 20-column B (the planner's variance solve) took a zmm pass
// plus a ymm pass per block. Here the solve is right-looking over blocks of
// kb rows: the block's solved rows X[J, :] (kb x m, <= 32 KB) stay in L1
// while every row below is updated, 4 rows (forward) or 8 rows (backward)
// at a time, by register blocks of up to 24 zmm accumulators (forward: 4
// broadcasts of L and 5 loads of X per 20 FMA at m = 80); the rows of L the
// next block needs are prefetched while the current block runs, so each
// element of L comes from L3 once per solve. A row of B holding a multiple
// of 4 but not of 8 columns ends with a half-width (masked) vector, so all
// its columns go through one pass.
//
// Same arithmetic as linalg_blocked_avx2.inc, element by element: forward, x_i =
// (b_i - sum_j L_ij x_j) / L_ii with the correctly rounded FMAs in increasing
// j; backward, x_i = (b_i - sum_j L_ji x_j) / L_ii in decreasing j. An
// accumulator stored to B and loaded back between blocks is exact, so the
// blocking changes no bit: the results equal the AVX2 kernels' bit for bit
// (and those of the row-block kernels these replace).
namespace blocked {

// The register blocks are inlined into the row loops of update / forward /
// backward: a call per block (thousands per solve) cost ~3% in calls,
// vzeroupper and register setup.

constexpr __mmask8 kHalf = 0x0F;  // the 4-wide last vector of a row

// Vector v of V, masked when it is the last one and the row ends half-way.
template <int V, bool Tail>
FLOE_AVX512 inline __m512d load_vec(const double* p, int v) {
  return (Tail && v == V - 1) ? _mm512_maskz_loadu_pd(kHalf, p) : _mm512_loadu_pd(p);
}
template <int V, bool Tail>
FLOE_AVX512 inline void store_vec(double* p, int v, __m512d x) {
  if (Tail && v == V - 1)
    _mm512_mask_storeu_pd(p, kHalf, x);
  else
    _mm512_storeu_pd(p, x);
}

// Forward, rows [i0, i0 + R), columns [c0, c0 + 8 V) (4 fewer when Tail):
//   B_i -= sum_{j0 <= j < j1} L_ij X_j (rows j of B final, j increasing);
// with Tri (j1 == i0) then the triangle of the block and the division.
// pf_rows (<= 8) rows of L from i0 + R on get their columns [j0, j1)
// prefetched, one cache line per step (j0 a multiple of 8): the next
// register block's rows.
template <int R, int V, bool Tail, bool Tri>
FLOE_AVX512 __attribute__((always_inline)) inline void fwd(const double* L, std::size_t ldl, std::size_t i0, std::size_t j0, std::size_t j1,
                            double* B, std::size_t ldb, std::size_t c0, std::size_t pf_rows) {
  __m512d acc[R][V];
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) acc[r][v] = load_vec<V, Tail>(B + (i0 + r) * ldb + c0 + 8 * v, v);
  const double* lrow[R];
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r) lrow[r] = L + (i0 + r) * ldl;
  const double* x = B + j0 * ldb + c0;
  const double* pf = L + (i0 + R) * ldl;
  for (std::size_t j = j0; j < j1; ++j, x += ldb) {
    const std::size_t pr = (j - j0) & 7;
    if (pr < pf_rows) _mm_prefetch(reinterpret_cast<const char*>(pf + pr * ldl + j), _MM_HINT_T0);
    __m512d xv[V];
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) xv[v] = load_vec<V, Tail>(x + 8 * v, v);
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      const __m512d l = _mm512_set1_pd(lrow[r][j]);
#pragma GCC unroll 8
      for (int v = 0; v < V; ++v) acc[r][v] = _mm512_fnmadd_pd(l, xv[v], acc[r][v]);
    }
  }
  if constexpr (Tri) {
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
#pragma GCC unroll 8
      for (int q = 0; q < r; ++q) {
        const __m512d l = _mm512_set1_pd(lrow[r][i0 + q]);
#pragma GCC unroll 8
        for (int v = 0; v < V; ++v) acc[r][v] = _mm512_fnmadd_pd(l, acc[q][v], acc[r][v]);
      }
      const __m512d d = _mm512_set1_pd(lrow[r][i0 + r]);
#pragma GCC unroll 8
      for (int v = 0; v < V; ++v) acc[r][v] = _mm512_div_pd(acc[r][v], d);
    }
  }
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) store_vec<V, Tail>(B + (i0 + r) * ldb + c0 + 8 * v, v, acc[r][v]);
}

// Backward, rows [i0, i0 + R):
//   B_i -= sum_{s1 > s >= s0} L_si X_s (rows s of B final, s decreasing; L_si
//   for the R rows i are contiguous in row s of L);
// with Tri (s0 == i0 + R) then the triangle of the block, bottom up, and the division.
// With pf, the next cache line of each row s of L (the next register
// block's columns, R == 8) is prefetched.
template <int R, int V, bool Tail, bool Tri>
FLOE_AVX512 __attribute__((always_inline)) inline void bwd(const double* L, std::size_t ldl, std::size_t i0, std::size_t s0, std::size_t s1,
                            double* B, std::size_t ldb, std::size_t c0, bool pf) {
  __m512d acc[R][V];
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) acc[r][v] = load_vec<V, Tail>(B + (i0 + r) * ldb + c0 + 8 * v, v);
  const double* ls = L + s1 * ldl + i0;
  const double* x = B + s1 * ldb + c0;
  for (std::size_t s = s1; s > s0; --s) {
    ls -= ldl;
    x -= ldb;
    if (pf) _mm_prefetch(reinterpret_cast<const char*>(ls + 8), _MM_HINT_T0);
    __m512d xv[V];
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) xv[v] = load_vec<V, Tail>(x + 8 * v, v);
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      const __m512d l = _mm512_set1_pd(ls[r]);
#pragma GCC unroll 8
      for (int v = 0; v < V; ++v) acc[r][v] = _mm512_fnmadd_pd(l, xv[v], acc[r][v]);
    }
  }
  if constexpr (Tri) {
#pragma GCC unroll 8
    for (int r = R - 1; r >= 0; --r) {
#pragma GCC unroll 8
      for (int q = R - 1; q > r; --q) {
        const __m512d l = _mm512_set1_pd(L[(i0 + q) * ldl + i0 + r]);
#pragma GCC unroll 8
        for (int v = 0; v < V; ++v) acc[r][v] = _mm512_fnmadd_pd(l, acc[q][v], acc[r][v]);
      }
      const __m512d d = _mm512_set1_pd(L[(i0 + r) * ldl + i0 + r]);
#pragma GCC unroll 8
      for (int v = 0; v < V; ++v) acc[r][v] = _mm512_div_pd(acc[r][v], d);
    }
  }
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r)
#pragma GCC unroll 8
    for (int v = 0; v < V; ++v) store_vec<V, Tail>(B + (i0 + r) * ldb + c0 + 8 * v, v, acc[r][v]);
}

// One panel of V vectors from vector v0 (tail: its last vector is the row's
// half-width one); the prefetch pf goes with the first panel only.
template <int R, bool Fwd, bool Tri, int V>
FLOE_AVX512 __attribute__((always_inline)) inline void panel(const double* L, std::size_t ldl, std::size_t i0, std::size_t k0, std::size_t k1,
                              double* B, std::size_t ldb, std::size_t v0, bool tail, std::size_t pf, bool first) {
  if constexpr (Fwd) {
    if (tail)
      fwd<R, V, true, Tri>(L, ldl, i0, k0, k1, B, ldb, 8 * v0, first ? pf : 0);
    else
      fwd<R, V, false, Tri>(L, ldl, i0, k0, k1, B, ldb, 8 * v0, first ? pf : 0);
  } else {
    if (tail)
      bwd<R, V, true, Tri>(L, ldl, i0, k0, k1, B, ldb, 8 * v0, first && pf != 0);
    else
      bwd<R, V, false, Tri>(L, ldl, i0, k0, k1, B, ldb, 8 * v0, first && pf != 0);
  }
}

// Vectors per panel: R x V accumulators of at most 24 (of the 32 zmm).
template <int R>
constexpr int max_vectors() {
  return R >= 8 ? 3 : 6;
}

// All column panels of rows [i0, i0 + R) (m a multiple of 4): the row's
// vectors split into as few panels of at most max_vectors<R>() as
// possible, of near-equal widths; only the row's last vector can be
// half-width. The R rows of L stay in L1 across the panels. pf: the
// prefetch of the next row block (forward: its number of rows; backward:
// 0 or 1), done by the first panel only.
template <int R, bool Fwd, bool Tri>
FLOE_AVX512 __attribute__((always_inline)) inline void panels(const double* L, std::size_t ldl, std::size_t i0, std::size_t k0, std::size_t k1,
                               double* B, std::size_t ldb, std::size_t m, std::size_t pf = 0) {
  constexpr std::size_t vmax = max_vectors<R>();
  const std::size_t nv = (m + 7) / 8;
  const bool tail = m % 8 != 0;
  const std::size_t np = (nv + vmax - 1) / vmax, base = nv / np, extra = nv % np;
  std::size_t v0 = 0;
  for (std::size_t p = 0; p < np; ++p) {
    const std::size_t w = base + (p < extra ? 1 : 0);
    const bool last_tail = tail && v0 + w == nv;
    const std::size_t f = pf;  // used by the first panel only
    const bool first = p == 0;
    switch (w) {
      case 1: panel<R, Fwd, Tri, 1>(L, ldl, i0, k0, k1, B, ldb, v0, last_tail, f, first); break;
      case 2: panel<R, Fwd, Tri, 2>(L, ldl, i0, k0, k1, B, ldb, v0, last_tail, f, first); break;
      case 3: panel<R, Fwd, Tri, 3>(L, ldl, i0, k0, k1, B, ldb, v0, last_tail, f, first); break;
      case 4: if constexpr (vmax >= 4) panel<R, Fwd, Tri, 4>(L, ldl, i0, k0, k1, B, ldb, v0, last_tail, f, first); break;
      case 5: if constexpr (vmax >= 5) panel<R, Fwd, Tri, 5>(L, ldl, i0, k0, k1, B, ldb, v0, last_tail, f, first); break;
      default: if constexpr (vmax >= 6) panel<R, Fwd, Tri, 6>(L, ldl, i0, k0, k1, B, ldb, v0, last_tail, f, first); break;
    }
    v0 += w;
  }
}

// Rows of a block of kb solved rows: X[J, :] <= 32 KB (of the 48 KB L1), a
// multiple of 8, 16 .. 128. Backward at most 48: a step of its update reads
// one line from each of kb rows of L, a page apart, and more rows made it
// slower (n = 1000, m = 20: ~430 us at kb = 48, 500 - 600 us at kb = 96 ..
// 152; presumably the first-level TLB).
inline std::size_t block_rows(std::size_t m, bool fwd) {
  const std::size_t kb = (4096 / std::max<std::size_t>(m, 1)) / 8 * 8;
  return std::min<std::size_t>(fwd ? 128 : 48, std::max<std::size_t>(16, kb));
}

// Rows [i_begin, i_end) of B minus the contribution of the solved rows
// [k0, k1), register blocks of 4 (forward) or 8 (backward) rows.
template <bool Fwd>
FLOE_AVX512 inline void update(const double* L, std::size_t ldl, std::size_t i_begin, std::size_t i_end,
                               std::size_t k0, std::size_t k1, double* B, std::size_t ldb, std::size_t m) {
  std::size_t i = i_begin;
  if constexpr (Fwd) {
    for (; i + 4 <= i_end; i += 4)
      panels<4, Fwd, false>(L, ldl, i, k0, k1, B, ldb, m, std::min<std::size_t>(4, i_end - (i + 4)));
  } else {
    for (; i + 8 <= i_end; i += 8) panels<8, Fwd, false>(L, ldl, i, k0, k1, B, ldb, m, i + 8 < i_end);
    if (i + 4 <= i_end) panels<4, Fwd, false>(L, ldl, i, k0, k1, B, ldb, m), i += 4;
  }
  if (i + 2 <= i_end) panels<2, Fwd, false>(L, ldl, i, k0, k1, B, ldb, m), i += 2;
  if (i < i_end) panels<1, Fwd, false>(L, ldl, i, k0, k1, B, ldb, m);
}

// L X = B for the first m columns (m a multiple of 4, > 0).
FLOE_AVX512 void forward(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m) {
  const std::size_t kb = block_rows(m, true);
  for (std::size_t j0 = 0; j0 < n; j0 += kb) {
    const std::size_t j1 = std::min(n, j0 + kb);
    // The diagonal block: rows [j0, j1) have every update from the rows above j0.
    std::size_t i = j0;
    for (; i + 4 <= j1; i += 4) panels<4, true, true>(L, ldl, i, j0, i, B, ldb, m);
    if (i + 2 <= j1) panels<2, true, true>(L, ldl, i, j0, i, B, ldb, m), i += 2;
    if (i < j1) panels<1, true, true>(L, ldl, i, j0, i, B, ldb, m);
    update<true>(L, ldl, j1, n, j0, j1, B, ldb, m);
  }
}

// L^T X = B for rows [row_min, n) of the first m columns (m a multiple of 4,
// > 0), blocks from the bottom.
FLOE_AVX512 void backward(const double* L, std::size_t ldl, std::size_t n, double* B, std::size_t ldb, std::size_t m,
                          std::size_t row_min) {
  const std::size_t kb = block_rows(m, false);
  for (std::size_t s1 = n; s1 > row_min;) {
    const std::size_t s0 = s1 - row_min > kb ? s1 - kb : row_min;
    // The diagonal block, bottom up: rows [s0, s1) have every update from the rows below s1.
    std::size_t i = s1;
    for (; i >= s0 + 4; i -= 4) panels<4, false, true>(L, ldl, i - 4, i, s1, B, ldb, m);
    if (i >= s0 + 2) panels<2, false, true>(L, ldl, i - 2, i, s1, B, ldb, m), i -= 2;
    if (i > s0) panels<1, false, true>(L, ldl, i - 1, i, s1, B, ldb, m);
    update<false>(L, ldl, row_min, s0, s0, s1, B, ldb, m);
    s1 = s0;
  }
}

}  // namespace blocked
