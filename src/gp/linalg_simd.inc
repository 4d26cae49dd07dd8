// SIMD triangular-solve blocks, included by linalg.cpp once per instruction
// set (now the AVX2 set only; AVX-512 uses linalg_blocked.inc, same bits)
// with these macros defined:
//   KNS (namespace), KATTR (target attribute), KVEC (vector type), KW (lanes),
//   KLOAD(p), KSTORE(p, v), KBCAST(p), KFNMADD(a, b, c) = c - a b, KDIV(a, b);
// it undefines them at its end.
// Register blocks of R rows x (KW V) columns. Each element of X sees the same
// operation sequence (correctly rounded FMA and division, in the same order)
// whatever the number of columns and the vector width, so a point's
// prediction does not depend on the other points of its batch.
namespace KNS {

// Forward: rows [i0, i0 + R) of X from rows [0, i0) (already solved), columns [c0, c0 + KW V).
template <int R, int V>
KATTR inline void forward_block(const double* L, std::size_t ldl, std::size_t i0, double* B, std::size_t ldb,
                                    std::size_t c0) {
  KVEC acc[R][V];
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < V; ++v) acc[r][v] = KLOAD(B + (i0 + r) * ldb + c0 + KW * v);
  const double* lrow[R];
  for (int r = 0; r < R; ++r) lrow[r] = L + (i0 + r) * ldl;
  for (std::size_t j = 0; j < i0; ++j) {
    KVEC x[V];
    for (int v = 0; v < V; ++v) x[v] = KLOAD(B + j * ldb + c0 + KW * v);
    for (int r = 0; r < R; ++r) {
      const KVEC l = KBCAST(lrow[r] + j);
      for (int v = 0; v < V; ++v) acc[r][v] = KFNMADD(l, x[v], acc[r][v]);
    }
  }
  // The triangle inside the block.
  for (int r = 0; r < R; ++r) {
    for (int q = 0; q < r; ++q) {
      const KVEC l = KBCAST(lrow[r] + i0 + q);
      for (int v = 0; v < V; ++v) acc[r][v] = KFNMADD(l, acc[q][v], acc[r][v]);
    }
    const KVEC d = KBCAST(lrow[r] + i0 + r);
    for (int v = 0; v < V; ++v) {
      acc[r][v] = KDIV(acc[r][v], d);
      KSTORE(B + (i0 + r) * ldb + c0 + KW * v, acc[r][v]);
    }
  }
}

// Backward, right-looking: rows [i0, i0 + R) of X are final once every row
// below has been subtracted; solve them, then subtract them from the rows
// above through rows i0 .. i0+R-1 of L (contiguous).
template <int R, int V>
KATTR inline void backward_block(const double* L, std::size_t ldl, std::size_t i0, double* B, std::size_t ldb,
                                     std::size_t c0, std::size_t row_min) {
  KVEC x[R][V];
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < V; ++v) x[r][v] = KLOAD(B + (i0 + r) * ldb + c0 + KW * v);
  for (int r = R - 1; r >= 0; --r) {
    for (int q = R - 1; q > r; --q) {
      const KVEC l = KBCAST(L + (i0 + q) * ldl + i0 + r);
      for (int v = 0; v < V; ++v) x[r][v] = KFNMADD(l, x[q][v], x[r][v]);
    }
    const KVEC d = KBCAST(L + (i0 + r) * ldl + i0 + r);
    for (int v = 0; v < V; ++v) {
      x[r][v] = KDIV(x[r][v], d);
      KSTORE(B + (i0 + r) * ldb + c0 + KW * v, x[r][v]);
    }
  }
  const double* lrow[R];
  for (int r = 0; r < R; ++r) lrow[r] = L + (i0 + r) * ldl;
  for (std::size_t j = row_min; j < i0; ++j) {
    double* bj = B + j * ldb + c0;
    KVEC acc[V];
    for (int v = 0; v < V; ++v) acc[v] = KLOAD(bj + KW * v);
    for (int r = R - 1; r >= 0; --r) {
      const KVEC l = KBCAST(lrow[r] + j);
      for (int v = 0; v < V; ++v) acc[v] = KFNMADD(l, x[r][v], acc[v]);
    }
    for (int v = 0; v < V; ++v) KSTORE(bj + KW * v, acc[v]);
  }
}

// All column panels of one row block, so the block's rows of L are read from
// memory once and then served from L1 for every panel.
template <int R>
KATTR inline void forward_rows(const double* L, std::size_t ldl, std::size_t i0, double* B, std::size_t ldb,
                                   std::size_t m) {
  std::size_t c = 0;
  for (; c + 3 * KW <= m; c += 3 * KW) forward_block<R, 3>(L, ldl, i0, B, ldb, c);
  if (m - c == 2 * KW) forward_block<R, 2>(L, ldl, i0, B, ldb, c), c += 2 * KW;
  if (m - c >= KW) forward_block<R, 1>(L, ldl, i0, B, ldb, c);
}

template <int R>
KATTR inline void backward_rows(const double* L, std::size_t ldl, std::size_t i0, double* B, std::size_t ldb,
                                    std::size_t m, std::size_t row_min) {
  std::size_t c = 0;
  for (; c + 3 * KW <= m; c += 3 * KW) backward_block<R, 3>(L, ldl, i0, B, ldb, c, row_min);
  if (m - c == 2 * KW) backward_block<R, 2>(L, ldl, i0, B, ldb, c, row_min), c += 2 * KW;
  if (m - c >= KW) backward_block<R, 1>(L, ldl, i0, B, ldb, c, row_min);
}

}  // namespace KNS

#undef KNS
#undef KATTR
#undef KVEC
#undef KW
#undef KLOAD
#undef KSTORE
#undef KBCAST
#undef KFNMADD
#undef KDIV
