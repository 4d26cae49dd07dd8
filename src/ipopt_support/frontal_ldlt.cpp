#include "floe/ipopt_support/frontal_ldlt.hpp"

#include <HSLLoader.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <mutex>
#include <queue>

namespace floe::ipopt_support {

namespace {

// Symmetric adjacency (no diagonal) of a triplet pattern.
void adjacency(int n, int nnz, const int* rows, const int* cols, std::vector<int>& start, std::vector<int>& adj) {
  std::vector<int> degree(static_cast<std::size_t>(n) + 1, 0);
  for (int k = 0; k < nnz; ++k)
    if (rows[k] != cols[k]) ++degree[static_cast<std::size_t>(rows[k])], ++degree[static_cast<std::size_t>(cols[k])];
  start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i) start[static_cast<std::size_t>(i) + 1] = start[static_cast<std::size_t>(i)] + degree[static_cast<std::size_t>(i)];
  adj.assign(static_cast<std::size_t>(start[static_cast<std::size_t>(n)]), 0);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int k = 0; k < nnz; ++k)
    if (rows[k] != cols[k]) {
      adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(rows[k])]++)] = cols[k];
      adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(cols[k])]++)] = rows[k];
    }
  // Sort and drop duplicates in place, keeping `start` consistent.
  std::vector<int> compact;
  compact.reserve(adj.size());
  std::vector<int> new_start(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i) {
    auto b = adj.begin() + start[static_cast<std::size_t>(i)], e = adj.begin() + start[static_cast<std::size_t>(i) + 1];
    std::sort(b, e);
    e = std::unique(b, e);
    compact.insert(compact.end(), b, e);
    new_start[static_cast<std::size_t>(i) + 1] = static_cast<int>(compact.size());
  }
  adj.swap(compact);
  start.swap(new_start);
}

// Breadth-first levels from `root` over unvisited-in-`mask` nodes; returns the last level's nodes.
std::vector<int> bfs_last_level(int root, const std::vector<int>& start, const std::vector<int>& adj,
                                const std::vector<char>& done, std::vector<int>& mark, int stamp, int& depth) {
  std::vector<int> level{root}, next;
  mark[static_cast<std::size_t>(root)] = stamp;
  depth = 0;
  while (true) {
    next.clear();
    for (const int v : level)
      for (int k = start[static_cast<std::size_t>(v)]; k < start[static_cast<std::size_t>(v) + 1]; ++k) {
        const int w = adj[static_cast<std::size_t>(k)];
        if (!done[static_cast<std::size_t>(w)] && mark[static_cast<std::size_t>(w)] != stamp) {
          mark[static_cast<std::size_t>(w)] = stamp;
          next.push_back(w);
        }
      }
    if (next.empty()) return level;
    level.swap(next);
    ++depth;
  }
}

// ---- Small dense kernels -----------------------------------------------
// On GCC's generic vectors of four or two doubles (SSE2 does fours as pairs,
// comparisons only well on pairs); the hot routines are also compiled for
// AVX (target_clones, picked at load time by the CPU). Only the IEEE
// mul/sub/div/max are used, never a fused multiply-add, so every path gives
// the same bits as the scalar code. "Padded" lengths are rounded up to even;
// the extra row is a dead (zero) one.

typedef double v4d __attribute__((vector_size(32), aligned(8)));
typedef double v2d __attribute__((vector_size(16), aligned(8)));
typedef long long v2l __attribute__((vector_size(16), aligned(8)));

#define FLOE_INLINE inline __attribute__((always_inline))
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define FLOE_CLONES __attribute__((target_clones("avx", "default")))
#else
#define FLOE_CLONES
#endif

// Unaligned 4- and 2-double views (macros: GCC warns about vector-valued functions without AVX).
#define FLOE_V4(p) (*reinterpret_cast<v4d*>(p))
#define FLOE_V2(p) (*reinterpret_cast<v2d*>(p))
#define FLOE_CV4(p) (*reinterpret_cast<const v4d*>(p))
#define FLOE_CV2(p) (*reinterpret_cast<const v2d*>(p))

// An empty asm on a value: GCC can no longer see a plain copy (or fill) loop
// in it, which it would turn into a memmove / memset call (slower for ~10
// entries).
#if defined(__x86_64__) || defined(__i386__)
#define FLOE_OPAQUE_VECTOR(v) asm("" : "+x"(v))
#else
#define FLOE_OPAQUE_VECTOR(v) asm("" : "+m"(v))
#endif
#define FLOE_OPAQUE_INT(v) asm("" : "+r"(v))

inline int round_even(int k) { return (k + 1) & ~1; }

// *x == 0.0 (either sign), by its bits.
FLOE_INLINE bool is_zero(const double* x) {
  std::uint64_t bits;
  std::memcpy(&bits, x, sizeof bits);
  return (bits << 1) == 0;
}

// max |x[0..pad)| (0 if empty), pad even; NaNs are ignored, as by std::max(m, |x|).
FLOE_INLINE double abs_max(const double* x, int pad) {
  const v2l mask = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL};
  v2d m0 = {0.0, 0.0}, m1 = {0.0, 0.0};
  int t = 0;
  for (; t + 4 <= pad; t += 4) {
    const v2d r0 = FLOE_CV2(x + t), r1 = FLOE_CV2(x + t + 2);
    const v2d a0 = reinterpret_cast<v2d>(reinterpret_cast<v2l>(r0) & mask);
    const v2d a1 = reinterpret_cast<v2d>(reinterpret_cast<v2l>(r1) & mask);
    m0 = a0 > m0 ? a0 : m0;  // NaN lane: keeps m0 (maxpd)
    m1 = a1 > m1 ? a1 : m1;
  }
  if (t < pad) {
    const v2d r0 = FLOE_CV2(x + t);
    const v2d a0 = reinterpret_cast<v2d>(reinterpret_cast<v2l>(r0) & mask);
    m0 = a0 > m0 ? a0 : m0;
  }
  m0 = m1 > m0 ? m1 : m0;
  return std::max(m0[0], m0[1]);
}

// y[0..len) -= l[0..len) f.
FLOE_INLINE void sub_scaled(double* __restrict y, const double* __restrict l, double f, int len) {
  int t = 0;
  for (; t + 4 <= len; t += 4) FLOE_V4(y + t) = FLOE_CV4(y + t) - FLOE_CV4(l + t) * f;
  if (t + 2 <= len) FLOE_V2(y + t) = FLOE_CV2(y + t) - FLOE_CV2(l + t) * f, t += 2;
  if (t < len) y[t] -= l[t] * f;
}

// y[0..len) -= l1[0..len) f1 + l2[0..len) f2.
FLOE_INLINE void sub_scaled2(double* __restrict y, const double* __restrict l1, const double* __restrict l2, double f1,
                             double f2, int len) {
  int t = 0;
  for (; t + 4 <= len; t += 4) FLOE_V4(y + t) = FLOE_CV4(y + t) - (FLOE_CV4(l1 + t) * f1 + FLOE_CV4(l2 + t) * f2);
  if (t + 2 <= len) FLOE_V2(y + t) = FLOE_CV2(y + t) - (FLOE_CV2(l1 + t) * f1 + FLOE_CV2(l2 + t) * f2), t += 2;
  if (t < len) y[t] -= l1[t] * f1 + l2[t] * f2;
}

// l[0..pad) = x[0..pad) / d, pad even.
FLOE_INLINE void divide(const double* __restrict x, double d, double* __restrict l, int pad) {
  int t = 0;
  for (; t + 4 <= pad; t += 4) FLOE_V4(l + t) = FLOE_CV4(x + t) / d;
  if (t < pad) FLOE_V2(l + t) = FLOE_CV2(x + t) / d;
}

// y[0..pad) = x[0..pad), pad even.
FLOE_INLINE void copy_padded(const double* __restrict x, double* __restrict y, int pad) {
  for (int t = 0; t < pad; t += 2) {
    v2d v = FLOE_CV2(x + t);
    FLOE_OPAQUE_VECTOR(v);
    FLOE_V2(y + t) = v;
  }
}

FLOE_INLINE void zero_padded(double* y, int pad) {
  int t = 0;
  for (; t + 4 <= pad; t += 4) FLOE_V4(y + t) = v4d{0.0, 0.0, 0.0, 0.0};
  if (t < pad) FLOE_V2(y + t) = v2d{0.0, 0.0};
}

inline void copy_ints(const int* __restrict x, int* __restrict y, int len) {
  for (int t = 0; t < len; ++t) {
    int v = x[t];
    FLOE_OPAQUE_INT(v);
    y[t] = v;
  }
}

// max |x[k]| over [0, nnz); false if some x[k] is not finite.
FLOE_CLONES __attribute__((noinline)) bool finite_abs_max(const double* x, int nnz, double& out) {
  const v2l mask = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL};
  v2d m0 = {0.0, 0.0}, m1 = {0.0, 0.0};
  v2d z0 = {0.0, 0.0}, z1 = {0.0, 0.0};  // sums of x * 0: zero, or NaN after an inf or NaN
  int k = 0;
  for (; k + 4 <= nnz; k += 4) {
    const v2d r0 = FLOE_CV2(x + k), r1 = FLOE_CV2(x + k + 2);
    const v2d a0 = reinterpret_cast<v2d>(reinterpret_cast<v2l>(r0) & mask);
    const v2d a1 = reinterpret_cast<v2d>(reinterpret_cast<v2l>(r1) & mask);
    m0 = a0 > m0 ? a0 : m0;
    m1 = a1 > m1 ? a1 : m1;
    z0 += r0 * 0.0;
    z1 += r1 * 0.0;
  }
  z0 += z1;
  bool finite = z0[0] == 0.0 && z0[1] == 0.0;
  m0 = m1 > m0 ? m1 : m0;
  double m = std::max(m0[0], m0[1]);
  for (; k < nnz; ++k) {
    finite = finite && std::isfinite(x[k]);
    m = std::max(m, std::abs(x[k]));
  }
  out = m;
  return finite;
}

// ---- The factorisation ---------------------------------------------------

// The assembly rows of a pattern in an order: row v holds the entries
// (v, w) with w at or after v in the order. Stored as one stream, the rows in
// the order: v, the number of diagonal entries (v, v), the number of others,
// the diagonal ones' indices in the triplets, then the others as (w, index)
// pairs; each group in triplet order (so duplicates are summed in that
// order). Kept per thread and rebuilt only when the pattern or the order
// differs from the last call (Ipopt passes the same ones at every iteration).
struct Assembly {
  int n = -1, nnz = -1;
  std::vector<int> rows, cols, order;  // what it was built from
  std::vector<int> stream;

  bool matches(int n_, int nnz_, const int* r, const int* c, const int* o) const {
    if (n_ != n || nnz_ != nnz) return false;
    const auto same = [](const std::vector<int>& x, const int* y) {
      return x.empty() || std::memcmp(x.data(), y, x.size() * sizeof(int)) == 0;
    };
    return same(rows, r) && same(cols, c) && same(order, o);
  }

  void build(int n_, int nnz_, const int* r, const int* c, const int* o) {
    const auto N = static_cast<std::size_t>(n_), NZ = static_cast<std::size_t>(nnz_);
    n = nnz = -1;
    rows.assign(r, r + NZ);
    cols.assign(c, c + NZ);
    order.assign(o, o + N);
    std::vector<int> pos(N), start(N + 1, 0), diagonal_end(N, 0), other(NZ), source(NZ);
    for (int i = 0; i < n_; ++i) pos[static_cast<std::size_t>(o[i])] = i;
    for (std::size_t k = 0; k < NZ; ++k) {
      const int owner = pos[static_cast<std::size_t>(r[k])] <= pos[static_cast<std::size_t>(c[k])] ? r[k] : c[k];
      ++start[static_cast<std::size_t>(owner) + 1];
      if (r[k] == c[k]) ++diagonal_end[static_cast<std::size_t>(owner)];
    }
    for (std::size_t i = 0; i < N; ++i) start[i + 1] += start[i];
    std::vector<int> fill(start.begin(), start.end() - 1), fill_diagonal(fill);
    for (std::size_t i = 0; i < N; ++i) fill[i] += diagonal_end[i], diagonal_end[i] = fill[i];
    for (std::size_t k = 0; k < NZ; ++k) {
      const bool r_first = pos[static_cast<std::size_t>(r[k])] <= pos[static_cast<std::size_t>(c[k])];
      const int owner = r_first ? r[k] : c[k];
      const int at = r[k] == c[k] ? fill_diagonal[static_cast<std::size_t>(owner)]++ : fill[static_cast<std::size_t>(owner)]++;
      other[static_cast<std::size_t>(at)] = r_first ? c[k] : r[k];
      source[static_cast<std::size_t>(at)] = static_cast<int>(k);
    }
    stream.clear();
    stream.reserve(3 * N + 2 * NZ);
    for (std::size_t i = 0; i < N; ++i) {
      const auto v = static_cast<std::size_t>(o[i]);
      const int b = start[v], mid = diagonal_end[v], e = start[v + 1];
      stream.push_back(o[i]);
      stream.push_back(mid - b);
      stream.push_back(e - mid);
      for (int k = b; k < mid; ++k) stream.push_back(source[static_cast<std::size_t>(k)]);
      for (int k = mid; k < e; ++k) {
        stream.push_back(other[static_cast<std::size_t>(k)]);
        stream.push_back(source[static_cast<std::size_t>(k)]);
      }
    }
    n = n_;
    nnz = nnz_;
  }
};

// Per-thread storage, grown as needed and reused across calls.
struct Workspace {
  Assembly assembly;
  std::vector<double> front;           // cap columns of cap
  std::vector<double*> columns;        // slot -> its column in `front` (cap; a permutation of them)
  std::vector<int> vars;               // slot -> variable (cap)
  std::vector<double> c1, c2, l1, l2;  // pivot columns and multipliers by slot (cap)
  std::vector<int> slot_of;            // variable -> slot, -1 if not in the front (n)
  std::vector<int> cand;               // candidates (n)
  int cap = 0;
  int live = 0;  // front size a failed factorisation left
};

// One factorisation. The front F is a dense matrix over the variables in it
// (slots 0..size): slot s's column is columns[s], cap doubles (cap a multiple
// of 16); slots are moved by swapping these pointers. Both triangles are
// kept and updated, each with its own rounding (F(i,j) -= (F(i,p)/d) F(j,p)),
// and the pivot tests read columns: the arithmetic is that of the plain
// elimination, entry by entry. Invariant: every entry outside the live block
// (in the columns of slots past `size`, or in rows past `size`) is zero: a
// slot's row and column are cleared when it dies (and what a failed
// factorisation leaves live when the next one starts), so a new slot needs
// no clearing and the reads may run over zero rows to an even length or to
// the whole column; the updates write exactly the live rows.
//
// Factor records. iw: h = 2m + (0 for 1x1, 1 for 2x2), p, then for a 1x1
// pivot its slot s and for a 2x2 one r, the m other front variables, h again
// (to walk back); a: d or d11 d21 d22, then the m multipliers (1x1) or m
// pairs (2x2). A 2x2 record lists the variables in slot order at the time of
// the step; a 1x1 one in the order after the last slot has moved into s, so
// the reference order (slot order without s) is 0..s-1, s+1..m-1, s. Solve
// sums in the reference order.
class Elimination {
 public:
  Elimination(Workspace& ws, int n, double u, double tiny, double* a, long la, int* iw, long liw)
      : ws_(ws), u_(u), tiny_(tiny), a_(a), la_(la), iw_(iw), liw_(liw) {
    ws_.slot_of.assign(static_cast<std::size_t>(n), -1);
    if (ws_.cand.size() < static_cast<std::size_t>(n)) ws_.cand.resize(static_cast<std::size_t>(n));
    cand_ = ws_.cand.data();
    if (ws_.cap < 16) grow();
    bind();
    for (int s = 0; s < ws_.live; ++s) std::fill(columns_[s], columns_[s] + ld_, 0.0);  // left by a failure
    ws_.live = 0;
  }
  ~Elimination() { ws_.live = size_; }
  Elimination(const Elimination&) = delete;
  Elimination& operator=(const Elimination&) = delete;

  // Assembles the rows (as.stream), pivoting after each as the tests allow.
  FLOE_CLONES __attribute__((noinline)) void run(int n, const Assembly& as, const double* values) {
    const int* e = as.stream.data();
    for (int i = 0; i < n; ++i) {
      const int v = e[0], diagonal_count = e[1], count = e[2];
      assemble(v, e + 3, diagonal_count, e + 3 + diagonal_count, count, values);
      e += 3 + diagonal_count + 2 * count;
      pivot_after_row();
    }
  }

  bool has_candidates() const { return ncand_ > 0; }

  // One pivot among the candidates by the threshold tests; false if none passes.
  FLOE_CLONES __attribute__((noinline)) bool try_pivot() { return try_pivot_inline(); }
  FLOE_INLINE bool try_pivot_inline() {
    for (int i = 0; i < ncand_; ++i) {
      const int p = cand_[i];
      const int sp = slot_[p];
      const double d = at(sp, sp);
      if (std::abs(d) > tiny_ && passes_1x1(sp, d)) {
        eliminate1(i);
        return true;
      }
      int r = -1;
      double best = 0.0;
      for (int j = 0; j < ncand_; ++j) {
        const int q = cand_[j];
        if (q != p && std::abs(at(slot_[q], sp)) > best) best = std::abs(at(slot_[q], sp)), r = q;
      }
      if (r < 0) continue;
      const int sr = slot_[r];
      const double d11 = d, d21 = at(sr, sp), d22 = at(sr, sr);
      const double det = d11 * d22 - d21 * d21;
      if (!(std::abs(det) > tiny_ * tiny_ + 1e-300)) continue;
      const double cm1 = column_max(sp, sp, sr), cm2 = column_max(sr, sp, sr);
      const double g1 = (std::abs(d22) * cm1 + std::abs(d21) * cm2) / std::abs(det);
      const double g2 = (std::abs(d21) * cm1 + std::abs(d11) * cm2) / std::abs(det);
      if (g1 * u_ <= 1.0 && g2 * u_ <= 1.0) {
        eliminate2(p, r);
        return true;
      }
    }
    return false;
  }

  // The largest available pivot regardless of the tests; false if all are ~0.
  bool force_pivot() {
    int p1 = -1, q1 = -1, q2 = -1;
    double best1 = 0.0, best2 = 0.0;
    for (int i = 0; i < ncand_; ++i) {
      const int p = cand_[i];
      const int sp = slot_[p];
      if (std::abs(at(sp, sp)) > best1) best1 = std::abs(at(sp, sp)), p1 = p;
      for (int j = 0; j < ncand_; ++j) {
        const int q = cand_[j];
        if (q <= p) continue;
        const int sq = slot_[q];
        const double det = std::abs(at(sp, sp) * at(sq, sq) - at(sq, sp) * at(sq, sp));
        if (std::sqrt(det) > best2) best2 = std::sqrt(det), q1 = p, q2 = q;
      }
    }
    if (best2 > best1 && best2 > tiny_) {
      eliminate2(q1, q2);
      return true;
    }
    if (p1 >= 0 && best1 > tiny_) {
      eliminate1(candidate_index(p1));
      return true;
    }
    return false;
  }

  // Ok, or NeedMoreInt / NeedMoreReal with `required`.
  FrontalLdlt::Status finish(int n, int& negative_eigenvalues, long& required) const {
    negative_eigenvalues = negative_;
    required = 0;
    if (ii_ > liw_ || ai_ > la_) {
      if (ii_ > liw_) {
        required = ii_;
        return FrontalLdlt::Status::NeedMoreInt;
      }
      required = ai_;
      return FrontalLdlt::Status::NeedMoreReal;
    }
    iw_[0] = steps_;
    iw_[1] = n;
    return FrontalLdlt::Status::Ok;
  }

  int negative() const { return negative_; }

 private:
  double& at(int r, int c) { return columns_[c][r]; }

  // Adds row v's entries to the front (`diagonal` entries (v, v) by their
  // indices in the triplets, then `count` entries (v, w) as (w, index)
  // pairs) and makes v a candidate (the candidates: the fully summed
  // variables in the front, in the order they became so).
  FLOE_INLINE void assemble(int v, const int* diagonal, int diagonal_count, const int* pairs, int count,
                            const double* values) {
    const int* const slot = slot_;
    int sv = slot[v];
    if (sv < 0) sv = add_var(v);
    double* const* columns = columns_;
    double* column_v = columns[sv];  // F(., v)
    if (diagonal_count == 1)
      column_v[sv] += values[diagonal[0]];
    else
      for (int k = 0; k < diagonal_count; ++k) column_v[sv] += values[diagonal[k]];
    for (int k = 0; k < count; ++k) {
      const int w = pairs[2 * k];
      const double x = values[pairs[2 * k + 1]];
      int sw = slot[w];
      if (sw < 0) {
        sw = add_var(w);
        columns = columns_, column_v = columns[sv];
      }
      column_v[sw] += x;
      columns[sw][sv] += x;
    }
    cand_[ncand_++] = v;
  }

  // Pivots after a row: as many as pass the tests. With v the only
  // candidate that is the 1x1 test on v alone (no partner for a 2x2).
  FLOE_INLINE void pivot_after_row() {
    if (ncand_ == 1) {
      const int sp = slot_[cand_[0]];
      const double d = at(sp, sp);
      if (std::abs(d) > tiny_ && passes_1x1(sp, d)) eliminate1(0);
      return;
    }
    while (ncand_ > 0 && try_pivot_inline()) {
    }
  }

  __attribute__((noinline, cold)) void grow_and_bind() { grow(), bind(); }
  // Doubles the capacity; the slots' columns become the first ones in order.
  void grow() {
    const int old_cap = ws_.cap, new_cap = std::max(16, 2 * old_cap);
    std::vector<double> G(static_cast<std::size_t>(new_cap) * static_cast<std::size_t>(new_cap), 0.0);
    for (int b = 0; b < size_; ++b)
      std::copy(ws_.columns[static_cast<std::size_t>(b)], ws_.columns[static_cast<std::size_t>(b)] + size_,
                G.data() + static_cast<std::ptrdiff_t>(b) * new_cap);
    ws_.front.swap(G);
    ws_.cap = new_cap;
    ws_.columns.resize(static_cast<std::size_t>(new_cap));
    for (int b = 0; b < new_cap; ++b)
      ws_.columns[static_cast<std::size_t>(b)] = ws_.front.data() + static_cast<std::ptrdiff_t>(b) * new_cap;
    ws_.vars.resize(static_cast<std::size_t>(new_cap));
    for (auto* v : {&ws_.c1, &ws_.c2, &ws_.l1, &ws_.l2}) v->resize(static_cast<std::size_t>(new_cap), 0.0);
  }
  void bind() {
    columns_ = ws_.columns.data();
    ld_ = ws_.cap;
    vars_ = ws_.vars.data();
    slot_ = ws_.slot_of.data();
    c1_ = ws_.c1.data(), c2_ = ws_.c2.data(), l1_ = ws_.l1.data(), l2_ = ws_.l2.data();
  }

  // v into a new slot (v not in the front; the slot's row and column are zero).
  FLOE_INLINE int add_var(int v) {
    if (size_ == ld_) grow_and_bind();
    const int s = size_++;
    vars_[s] = v;
    slot_[v] = s;
    return s;
  }

  // MA27's 1x1 test |d| >= u max_{t != s} |F(t, s)| for d = F(s, s). With
  // u <= 1 the max may include |d| itself (if |d| is the largest both
  // sides pass: fl(u |d|) <= |d|), so the column is scanned as it is (no
  // store to hide the diagonal: no store-forwarding stall either).
  FLOE_INLINE bool passes_1x1(int s, double d) {
    if (!(u_ <= 1.0)) return std::abs(d) >= u_ * column_max(s, s, -1);
    const double* cs = columns_[s];
    return std::abs(d) >= u_ * (ld_ == 16 ? abs_max(cs, 16) : abs_max(cs, round_even(size_)));
  }

  // max_t |F(t, s)| over the front but rows skip1, skip2 (-1: none). The
  // rows past the front are zero: a front of the first capacity is scanned
  // whole (no loop).
  FLOE_INLINE double column_max(int s, int skip1, int skip2) {
    double* cs = columns_[s];
    const double k1 = cs[skip1];
    cs[skip1] = 0.0;
    double k2 = 0.0;
    if (skip2 >= 0) k2 = cs[skip2], cs[skip2] = 0.0;
    const double m = ld_ == 16 ? abs_max(cs, 16) : abs_max(cs, round_even(size_));
    cs[skip1] = k1;
    if (skip2 >= 0) cs[skip2] = k2;
    return m;
  }

  void drop_candidate_at(int i) {
    for (; i + 1 < ncand_; ++i) cand_[i] = cand_[i + 1];
    --ncand_;
  }
  int candidate_index(int v) const {
    int i = 0;
    while (cand_[i] != v) ++i;
    return i;
  }

  // Whether a record of ni ints and na reals fits (once one does not, no later one does).
  bool fits(long ni, long na) const { return ii_ + ni <= liw_ && ai_ + na <= la_; }

  // Eliminates candidate i (a 1x1 pivot).
  FLOE_CLONES __attribute__((noinline)) void eliminate1(int i) {
    switch (size_) {
#define FLOE_CASE(S) \
  case S: eliminate1_fixed<S - 1>(i); return;
      FLOE_CASE(1) FLOE_CASE(2) FLOE_CASE(3) FLOE_CASE(4) FLOE_CASE(5) FLOE_CASE(6) FLOE_CASE(7) FLOE_CASE(8)
      FLOE_CASE(9) FLOE_CASE(10) FLOE_CASE(11) FLOE_CASE(12) FLOE_CASE(13) FLOE_CASE(14) FLOE_CASE(15) FLOE_CASE(16)
#undef FLOE_CASE
      default: eliminate1_fixed<-1>(i); return;
    }
  }

  // eliminate1 for a front of M + 1 slots (the loops unrolled), or any size if M < 0.
  template <int M>
  FLOE_INLINE void eliminate1_fixed(int i) {
    const int m = M >= 0 ? M : size_ - 1;  // also the last slot
    const int p = cand_[i];
    const int sp = slot_[p];
    double** const columns = columns_;
    double* const cp = columns[sp];  // the pivot column: d at sp, the update's column factors elsewhere
    const double d = cp[sp];
    if (d < 0) ++negative_;
    const int pad1 = round_even(m + 1);
    // The multipliers, in the slot order after the last slot moves into sp
    // (straight into the record when there is room for the padding).
    const bool roomy = fits(4 + m, 1 + pad1);
    const bool out = roomy || fits(4 + m, 1 + m);
    double* const l = roomy ? a_ + ai_ + 1 : l1_;
    divide(cp, d, l, pad1);
    int* const vars = vars_;
    slot_[p] = -1;
    const double l_moved = l[m];  // l[sp] once the last slot has moved (stored after the update)
    if (sp != m) {
      // The last slot moves into sp: its column pointer here, its row (and
      // the pivot column's entry for it) in the loop below.
      const int w = vars[m];
      vars[sp] = w;
      slot_[w] = sp;
      columns[sp] = columns[m];
      columns[m] = cp;
    }
    if (out) {
      int* w = iw_ + ii_;
      w[0] = w[3 + m] = 2 * m;
      w[1] = p;
      w[2] = sp;
      copy_ints(vars, w + 3, m);
    }
    // Rank-1 update of the remaining m x m front: column b -= l F(b, p),
    // skipped where F(b, p) = 0 (as by the plain elimination: not even a -0
    // is added). Row m dies; when sp != m it moves into row sp, whose entry
    // is computed apart after the vector update (which gives it a value of
    // no use): no narrow store under the wide loads (a store-forwarding
    // stall), and l[sp] is stored last for the same reason.
    if (sp == m) {
      for (int b = 0; b < m; ++b) {
        double* const cb = columns[b];
        cb[m] = 0.0;
        if (is_zero(cp + b)) continue;
        const double* f = cp + b;
        FLOE_OPAQUE_INT(f);  // reload the factor as a double (a broadcast from memory)
        sub_scaled(cb, l, *f, m);
      }
    } else {
      cp[sp] = cp[m];
      for (int b = 0; b < m; ++b) {
        double* const cb = columns[b];
        const double moved = cb[m];
        cb[m] = 0.0;
        if (is_zero(cp + b)) {
          cb[sp] = moved;
          continue;
        }
        const double* f = cp + b;
        FLOE_OPAQUE_INT(f);
        sub_scaled(cb, l, *f, m);
        cb[sp] = moved - l_moved * *f;
      }
      l[sp] = l_moved;
    }
    if (out) {
      a_[ai_] = d;
      if (l != a_ + ai_ + 1) std::copy(l, l + m, a_ + ai_ + 1);
    }
    ii_ += 4 + m, ai_ += 1 + m;
    size_ = m;
    drop_candidate_at(i);
    ++steps_;
    zero_padded(cp, pad1);  // the pivot's column, now dead
  }

  // Eliminates candidates p and r (a 2x2 pivot).
  FLOE_CLONES __attribute__((noinline)) void eliminate2(int p, int r) {
    switch (size_) {
#define FLOE_CASE(S) \
  case S: eliminate2_fixed<S - 2>(p, r); return;
      FLOE_CASE(2) FLOE_CASE(3) FLOE_CASE(4) FLOE_CASE(5) FLOE_CASE(6) FLOE_CASE(7) FLOE_CASE(8) FLOE_CASE(9)
      FLOE_CASE(10) FLOE_CASE(11) FLOE_CASE(12) FLOE_CASE(13) FLOE_CASE(14) FLOE_CASE(15) FLOE_CASE(16)
#undef FLOE_CASE
      default: eliminate2_fixed<-1>(p, r); return;
    }
  }

  // eliminate2 for a front of M + 2 slots (the loops unrolled), or any size if M < 0.
  template <int M>
  FLOE_INLINE void eliminate2_fixed(int p, int r) {
    const int m = M >= 0 ? M : size_ - 2;  // remaining slots
    const int last = m + 1;
    const int sp = slot_[p], sr = slot_[r];
    double** const columns = columns_;
    double* const c1 = c1_;
    double* const c2 = c2_;
    double* const l1 = l1_;
    double* const l2 = l2_;
    const double d11 = columns[sp][sp], d21 = columns[sp][sr], d22 = columns[sr][sr];
    const double det = d11 * d22 - d21 * d21;
    if (det < 0)
      negative_ += 1;
    else if (d11 + d22 < 0)
      negative_ += 2;
    const double i11 = d22 / det, i21 = -d21 / det, i22 = d11 / det;
    const int pad = round_even(last + 1);
    copy_padded(columns[sp], c1, pad);
    copy_padded(columns[sr], c2, pad);
    for (int t = 0; t < pad; t += 2) {
      const v2d f1 = FLOE_CV2(c1 + t), f2 = FLOE_CV2(c2 + t);
      FLOE_V2(l1 + t) = f1 * i11 + f2 * i21;
      FLOE_V2(l2 + t) = f1 * i21 + f2 * i22;
    }
    const int hi = std::max(sp, sr), lo = std::min(sp, sr);
    if (fits(4 + m, 3 + 2L * m)) {
      int* w = iw_ + ii_;
      double* x = a_ + ai_;
      w[0] = w[3 + m] = 2 * m + 1;
      w[1] = p, w[2] = r;
      x[0] = d11, x[1] = d21, x[2] = d22;
      // The slots but lo and hi, in order.
      const auto put = [&](int k, int t) {
        w[3 + k] = vars_[t];
        x[3 + 2 * k] = l1[t];
        x[4 + 2 * k] = l2[t];
      };
      for (int t = 0; t < lo; ++t) put(t, t);
      for (int t = lo + 1; t < hi; ++t) put(t - 1, t);
      for (int t = hi + 1; t <= last; ++t) put(t - 2, t);
    }
    ii_ += 4 + m, ai_ += 3 + 2L * m;
    drop_candidate_at(candidate_index(p));
    drop_candidate_at(candidate_index(r));
    ++steps_;
    // The two slots leave as by removing the higher then the lower one, each
    // time the last slot moving into the hole: slot hi takes slot `last`,
    // then slot lo takes slot m. The columns move here, the rows (and the
    // per-slot vectors) in the loop; rows m and last die, and the two pivot
    // columns end as slots m and last.
    slot_[p] = slot_[r] = -1;
    const auto move = [&](int from, int to) {
      if (from == to) return;
      std::swap(columns[from], columns[to]);
      const int w = vars_[from];
      vars_[to] = w;
      slot_[w] = to;
      c1[to] = c1[from], c2[to] = c2[from], l1[to] = l1[from], l2[to] = l2[from];
    };
    move(last, hi);
    move(m, lo);
    // Rank-2 update of the remaining m x m front, skipped for the columns b
    // with F(b, p) = F(b, r) = 0.
    const int hi_from = hi != last ? last : hi, lo_from = lo != m ? m : lo;
    for (int b = 0; b < m; ++b) {
      double* cb = columns[b];
      cb[hi] = cb[hi_from];
      cb[lo] = cb[lo_from];
      cb[m] = cb[last] = 0.0;
      const double f1 = c1[b], f2 = c2[b];
      if (f1 == 0.0 && f2 == 0.0) continue;
      sub_scaled2(cb, l1, l2, f1, f2, m);
    }
    zero_padded(columns[m], pad);
    zero_padded(columns[last], pad);
    size_ = m;
  }

  Workspace& ws_;
  const double u_, tiny_;
  double* const a_;
  const long la_;
  int* const iw_;
  const long liw_;
  double** columns_ = nullptr;
  int ld_ = 0;
  int size_ = 0;
  int* vars_ = nullptr;
  int* slot_ = nullptr;
  int* cand_ = nullptr;
  int ncand_ = 0;
  double *c1_ = nullptr, *c2_ = nullptr, *l1_ = nullptr, *l2_ = nullptr;
  long ai_ = 0, ii_ = 2;  // write positions in a and iw (iw[0]: steps, iw[1]: n)
  int steps_ = 0;
  int negative_ = 0;
};

}  // namespace

void FrontalLdlt::analyse(int n, int nnz, const int* rows, const int* cols, int* order, long& real_estimate,
                          long& int_estimate) {
  std::vector<int> start, adj;
  adjacency(n, nnz, rows, cols, start, adj);
  const auto degree = [&](int v) { return start[static_cast<std::size_t>(v) + 1] - start[static_cast<std::size_t>(v)]; };
  std::vector<char> done(static_cast<std::size_t>(n), 0);
  std::vector<int> mark(static_cast<std::size_t>(n), -1);
  std::vector<int> cm;
  cm.reserve(static_cast<std::size_t>(n));
  int stamp = 0;
  for (int seed = 0; seed < n; ++seed) {
    if (done[static_cast<std::size_t>(seed)]) continue;
    // A pseudo-peripheral root of seed's component (George-Liu: a few BFS sweeps).
    int root = seed;
    int depth = 0, last_depth = -1;
    for (int sweep = 0; sweep < 4; ++sweep) {
      const std::vector<int> last = bfs_last_level(root, start, adj, done, mark, ++stamp, depth);
      if (depth <= last_depth) break;
      last_depth = depth;
      root = *std::min_element(last.begin(), last.end(), [&](int a, int b) { return degree(a) < degree(b); });
    }
    // Cuthill-McKee from the root, neighbours by increasing degree.
    std::size_t head = cm.size();
    cm.push_back(root);
    done[static_cast<std::size_t>(root)] = 1;
    std::vector<int> nb;
    while (head < cm.size()) {
      const int v = cm[head++];
      nb.clear();
      for (int k = start[static_cast<std::size_t>(v)]; k < start[static_cast<std::size_t>(v) + 1]; ++k) {
        const int w = adj[static_cast<std::size_t>(k)];
        if (!done[static_cast<std::size_t>(w)]) {
          done[static_cast<std::size_t>(w)] = 1;
          nb.push_back(w);
        }
      }
      std::stable_sort(nb.begin(), nb.end(), [&](int a, int b) { return degree(a) < degree(b); });
      cm.insert(cm.end(), nb.begin(), nb.end());
    }
  }
  std::reverse(cm.begin(), cm.end());
  std::copy(cm.begin(), cm.end(), order);

  // Storage without delays: the front after each elimination.
  std::vector<int> pos(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) pos[static_cast<std::size_t>(order[i])] = i;
  std::vector<char> in_front(static_cast<std::size_t>(n), 0);
  long front = 0, entries = 0;
  for (int i = 0; i < n; ++i) {
    const int v = order[i];
    if (!in_front[static_cast<std::size_t>(v)]) in_front[static_cast<std::size_t>(v)] = 1, ++front;
    for (int k = start[static_cast<std::size_t>(v)]; k < start[static_cast<std::size_t>(v) + 1]; ++k) {
      const int w = adj[static_cast<std::size_t>(k)];
      if (pos[static_cast<std::size_t>(w)] > i && !in_front[static_cast<std::size_t>(w)]) in_front[static_cast<std::size_t>(w)] = 1, ++front;
    }
    --front;  // v eliminated
    in_front[static_cast<std::size_t>(v)] = 0;
    entries += front;
  }
  real_estimate = 2 * entries + 3L * n + 16;
  int_estimate = entries + 4L * n + 16;
}

FrontalLdlt::Status FrontalLdlt::factor(int n, int nnz, const int* rows, const int* cols, const double* values,
                                        const int* order, double u, double* a, long la, int* iw, long liw,
                                        int& negative_eigenvalues, long& required) {
  double anorm = 0.0;
  if (!finite_abs_max(values, nnz, anorm)) return Status::Singular;
  const double tiny = 1e-300 + 1e-20 * anorm;

  thread_local Workspace ws;
  Assembly& as = ws.assembly;
  if (!as.matches(n, nnz, rows, cols, order)) as.build(n, nnz, rows, cols, order);
  Elimination e(ws, n, u, tiny, a, la, iw, liw);
  e.run(n, as, values);
  while (e.has_candidates())
    if (!e.try_pivot() && !e.force_pivot()) {
      negative_eigenvalues = e.negative();
      return Status::Singular;
    }
  return e.finish(n, negative_eigenvalues, required);
}

void FrontalLdlt::solve(const double* a, const int* iw, double* y) {
  const int steps = iw[0];
  // Forward: L z = b.
  long ai = 0, ii = 2;
  for (int s = 0; s < steps; ++s) {
    const int h = iw[ii], m = h >> 1;
    const int* idx = iw + ii + 3;
    if ((h & 1) == 0) {
      const int p = iw[ii + 1];
      const double* l = a + ai + 1;
      const double t = y[p];
#pragma GCC unroll 4
      for (int k = 0; k < m; ++k) y[idx[k]] -= l[k] * t;
      ai += 1 + m;
    } else {
      const int p = iw[ii + 1], r = iw[ii + 2];
      const double* l = a + ai + 3;
      const double t1 = y[p], t2 = y[r];
#pragma GCC unroll 4
      for (int k = 0; k < m; ++k) y[idx[k]] -= l[2 * k] * t1 + l[2 * k + 1] * t2;
      ai += 3 + 2L * m;
    }
    ii += 4 + m;
  }
  // Diagonal and backward: D L^T x = z, the records in reverse (each ends with its h).
  for (int s = steps - 1; s >= 0; --s) {
    const int h = iw[ii - 1], m = h >> 1;
    ii -= 4 + m;
    const int* idx = iw + ii + 3;
    if ((h & 1) == 0) {
      ai -= 1 + m;
      const int p = iw[ii + 1], sp = iw[ii + 2];
      const double* l = a + ai + 1;
      double t = y[p] / a[ai];
#pragma GCC unroll 4
      for (int k = 0; k < sp; ++k) t -= l[k] * y[idx[k]];
#pragma GCC unroll 4
      for (int k = sp + 1; k < m; ++k) t -= l[k] * y[idx[k]];
      if (sp < m) t -= l[sp] * y[idx[sp]];
      y[p] = t;
    } else {
      ai -= 3 + 2L * m;
      const int p = iw[ii + 1], r = iw[ii + 2];
      const double d11 = a[ai], d21 = a[ai + 1], d22 = a[ai + 2];
      const double det = d11 * d22 - d21 * d21;
      double t1 = (d22 * y[p] - d21 * y[r]) / det, t2 = (d11 * y[r] - d21 * y[p]) / det;
      const double* l = a + ai + 3;
#pragma GCC unroll 4
      for (int k = 0; k < m; ++k) t1 -= l[2 * k] * y[idx[k]], t2 -= l[2 * k + 1] * y[idx[k]];
      y[p] = t1;
      y[r] = t2;
    }
  }
}

// ---- MA27 calling convention (see IpMa27TSolverInterface: Fortran 1-based
// triplets, values in A[0..NZ) on entry to MA27BD, factors kept in A / IW,
// the pivot order in IKEEP) ---------------------------------------------------

namespace {

void ma27id(ipfint* ICNTL, double* CNTL) {
  for (int i = 0; i < 30; ++i) ICNTL[i] = 0;
  for (int i = 0; i < 5; ++i) CNTL[i] = 0.0;
  CNTL[0] = 0.1;  // pivot tolerance u (Ipopt sets its own before each factorisation)
}

void zero_based(int nz, const ipfint* irn, const ipfint* icn, std::vector<int>& r, std::vector<int>& c) {
  r.resize(static_cast<std::size_t>(nz));
  c.resize(static_cast<std::size_t>(nz));
  for (int k = 0; k < nz; ++k) r[static_cast<std::size_t>(k)] = irn[k] - 1, c[static_cast<std::size_t>(k)] = icn[k] - 1;
}

void ma27ad(ipfint* N, ipfint* NZ, const ipfint* IRN, const ipfint* ICN, ipfint*, ipfint*, ipfint* IKEEP, ipfint*,
            ipfint* NSTEPS, ipfint*, ipfint*, double*, ipfint* INFO, double* OPS) {
  for (int i = 0; i < 20; ++i) INFO[i] = 0;
  thread_local std::vector<int> r, c;
  for (int k = 0; k < *NZ; ++k)
    if (IRN[k] < 1 || IRN[k] > *N || ICN[k] < 1 || ICN[k] > *N) {
      INFO[0] = 1;  // index out of range (Ipopt treats any non-zero flag as fatal)
      return;
    }
  zero_based(*NZ, IRN, ICN, r, c);
  long real_estimate = 0, int_estimate = 0;
  FrontalLdlt::analyse(*N, *NZ, r.data(), c.data(), IKEEP, real_estimate, int_estimate);
  INFO[4] = static_cast<ipfint>(std::min<long>(real_estimate, std::numeric_limits<ipfint>::max() / 8));
  INFO[5] = static_cast<ipfint>(std::min<long>(int_estimate, std::numeric_limits<ipfint>::max() / 8));
  *NSTEPS = std::max<ipfint>(1, *N);
  *OPS = static_cast<double>(real_estimate);
}

void ma27bd(ipfint* N, ipfint* NZ, const ipfint* IRN, const ipfint* ICN, double* A, ipfint* LA, ipfint* IW, ipfint* LIW,
            ipfint* IKEEP, ipfint*, ipfint* MAXFRT, ipfint*, ipfint*, double* CNTL, ipfint* INFO) {
  for (int i = 0; i < 20; ++i) INFO[i] = 0;
  thread_local std::vector<int> irn, icn, r, c;  // the last pattern, 1- and 0-based
  thread_local std::vector<double> values;
  const auto nz = static_cast<std::size_t>(*NZ);
  const auto same = [nz](const std::vector<int>& x, const ipfint* y) {
    return nz == 0 || std::memcmp(x.data(), y, nz * sizeof(int)) == 0;
  };
  static_assert(sizeof(ipfint) == sizeof(int), "ipfint is int");
  if (irn.size() != nz || !same(irn, IRN) || !same(icn, ICN)) {  // Ipopt sends the same one every time
    irn.assign(IRN, IRN + nz);
    icn.assign(ICN, ICN + nz);
    zero_based(*NZ, IRN, ICN, r, c);
  }
  values.assign(A, A + *NZ);  // the factors overwrite A
  int neg = 0;
  long required = 0;
  const FrontalLdlt::Status s = FrontalLdlt::factor(*N, *NZ, r.data(), c.data(), values.data(), IKEEP, CNTL[0], A,
                                                    *LA, IW, *LIW, neg, required);
  *MAXFRT = std::max<ipfint>(1, *N);
  INFO[14] = neg;
  switch (s) {
    case FrontalLdlt::Status::Ok: break;
    case FrontalLdlt::Status::Singular: INFO[0] = 3; INFO[1] = *N - 1; break;
    case FrontalLdlt::Status::NeedMoreInt: INFO[0] = -3; INFO[1] = static_cast<ipfint>(required); break;
    case FrontalLdlt::Status::NeedMoreReal: INFO[0] = -4; INFO[1] = static_cast<ipfint>(required); break;
  }
  if (s != FrontalLdlt::Status::Ok) {
    // MA27BD overwrote A; Ipopt re-sends the values on SYMSOLVER_CALL_AGAIN only for
    // -3/-4 (it copies A[0..NZ) into the bigger array): restore them.
    std::copy(values.begin(), values.end(), A);
  }
}

void ma27cd(ipfint*, double* A, ipfint*, ipfint* IW, ipfint*, double*, ipfint*, double* RHS, ipfint*, ipfint*, ipfint*,
            double*) {
  FrontalLdlt::solve(A, IW, RHS);
}

}  // namespace

void register_frontal_ldlt_as_ma27() {
  static std::once_flag once;
  std::call_once(once, [] { LSL_setMA27(&ma27ad, &ma27bd, &ma27cd, &ma27id); });
}

}  // namespace floe::ipopt_support
