#include "floe/planning/frontal_ldlt.hpp"

#include <HSLLoader.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <queue>

namespace floe::planning {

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

struct Front {
  int cap = 0;
  int size = 0;
  std::vector<double> F;  // cap x cap, column-major, full symmetric
  std::vector<int> vars;  // slot -> variable
  double& at(int a, int b) { return F[static_cast<std::size_t>(b) * static_cast<std::size_t>(cap) + static_cast<std::size_t>(a)]; }
  void grow() {
    const int new_cap = std::max(16, 2 * cap);
    std::vector<double> G(static_cast<std::size_t>(new_cap) * static_cast<std::size_t>(new_cap), 0.0);
    for (int b = 0; b < size; ++b)
      for (int a = 0; a < size; ++a) G[static_cast<std::size_t>(b) * static_cast<std::size_t>(new_cap) + static_cast<std::size_t>(a)] = at(a, b);
    F.swap(G);
    cap = new_cap;
    vars.resize(static_cast<std::size_t>(cap));
  }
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
  thread_local std::vector<int> row_start, row_col, pos, slot_of;
  thread_local std::vector<double> row_val;
  thread_local std::vector<char> fully_summed;
  thread_local Front fr;
  thread_local std::vector<int> cand;

  pos.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) pos[static_cast<std::size_t>(order[i])] = i;
  // Row i holds the entries (v, w) with pos[w] >= pos[v]: each entry is assembled once.
  row_start.assign(static_cast<std::size_t>(n) + 1, 0);
  double anorm = 0.0;
  for (int k = 0; k < nnz; ++k) {
    const int r = rows[k], c = cols[k];
    const int owner = pos[static_cast<std::size_t>(r)] <= pos[static_cast<std::size_t>(c)] ? r : c;
    ++row_start[static_cast<std::size_t>(owner) + 1];
    anorm = std::max(anorm, std::abs(values[k]));
    if (!std::isfinite(values[k])) return Status::Singular;
  }
  for (int i = 0; i < n; ++i) row_start[static_cast<std::size_t>(i) + 1] += row_start[static_cast<std::size_t>(i)];
  row_col.resize(static_cast<std::size_t>(nnz));
  row_val.resize(static_cast<std::size_t>(nnz));
  {
    std::vector<int> fill(row_start.begin(), row_start.end() - 1);
    for (int k = 0; k < nnz; ++k) {
      const int r = rows[k], c = cols[k];
      const bool r_first = pos[static_cast<std::size_t>(r)] <= pos[static_cast<std::size_t>(c)];
      const int owner = r_first ? r : c, other = r_first ? c : r;
      const int at = fill[static_cast<std::size_t>(owner)]++;
      row_col[static_cast<std::size_t>(at)] = other;
      row_val[static_cast<std::size_t>(at)] = values[k];
    }
  }
  const double tiny = 1e-300 + 1e-20 * anorm;

  slot_of.assign(static_cast<std::size_t>(n), -1);
  fully_summed.assign(static_cast<std::size_t>(n), 0);
  fr.size = 0;
  if (fr.cap < 16) fr.grow();
  cand.clear();
  negative_eigenvalues = 0;
  long ai = 0, ii = 2;  // write positions in a and iw (iw[0]: steps, iw[1]: n)
  int steps = 0;
  bool fits = true;

  const auto add_var = [&](int v) {
    if (slot_of[static_cast<std::size_t>(v)] >= 0) return slot_of[static_cast<std::size_t>(v)];
    if (fr.size == fr.cap) fr.grow();
    const int s = fr.size++;
    fr.vars[static_cast<std::size_t>(s)] = v;
    slot_of[static_cast<std::size_t>(v)] = s;
    for (int t = 0; t < fr.size; ++t) fr.at(t, s) = fr.at(s, t) = 0.0;
    return s;
  };
  const auto remove_slot = [&](int s) {
    const int last = fr.size - 1;
    const int v = fr.vars[static_cast<std::size_t>(s)];
    if (s != last) {
      const int w = fr.vars[static_cast<std::size_t>(last)];
      for (int t = 0; t < fr.size; ++t) fr.at(t, s) = fr.at(t, last);
      for (int t = 0; t < fr.size; ++t) fr.at(s, t) = fr.at(last, t);
      fr.at(s, s) = fr.at(last, last);
      fr.vars[static_cast<std::size_t>(s)] = w;
      slot_of[static_cast<std::size_t>(w)] = s;
    }
    slot_of[static_cast<std::size_t>(v)] = -1;
    fr.size = last;
  };
  const auto column_max = [&](int s, int skip1, int skip2) {
    double m = 0.0;
    for (int t = 0; t < fr.size; ++t)
      if (t != skip1 && t != skip2) m = std::max(m, std::abs(fr.at(t, s)));
    return m;
  };
  const auto put_int = [&](int v) {
    if (ii < liw) iw[ii] = v;
    else fits = false;
    ++ii;
  };
  const auto put_real = [&](double v) {
    if (ai < la) a[ai] = v;
    else fits = false;
    ++ai;
  };
  const auto drop_candidate = [&](int v) { cand.erase(std::find(cand.begin(), cand.end(), v)); };

  const auto eliminate1 = [&](int p) {
    const int sp = slot_of[static_cast<std::size_t>(p)];
    const double d = fr.at(sp, sp);
    if (d < 0) ++negative_eigenvalues;
    const int m = fr.size - 1;
    put_int(1), put_int(p), put_int(-1), put_int(m);
    for (int t = 0; t < fr.size; ++t)
      if (t != sp) put_int(fr.vars[static_cast<std::size_t>(t)]);
    put_real(d);
    thread_local std::vector<double> l;
    l.assign(static_cast<std::size_t>(fr.size), 0.0);
    for (int t = 0; t < fr.size; ++t)
      if (t != sp) {
        l[static_cast<std::size_t>(t)] = fr.at(t, sp) / d;
        put_real(l[static_cast<std::size_t>(t)]);
      }
    for (int b = 0; b < fr.size; ++b) {
      if (b == sp) continue;
      const double fb = fr.at(b, sp);
      if (fb == 0.0) continue;
      for (int t = 0; t < fr.size; ++t)
        if (t != sp) fr.at(t, b) -= l[static_cast<std::size_t>(t)] * fb;
    }
    remove_slot(sp);
    drop_candidate(p);
    ++steps;
  };
  const auto eliminate2 = [&](int p, int r) {
    const int sp = slot_of[static_cast<std::size_t>(p)], sr = slot_of[static_cast<std::size_t>(r)];
    const double d11 = fr.at(sp, sp), d21 = fr.at(sr, sp), d22 = fr.at(sr, sr);
    const double det = d11 * d22 - d21 * d21;
    if (det < 0)
      negative_eigenvalues += 1;
    else if (d11 + d22 < 0)
      negative_eigenvalues += 2;
    const double i11 = d22 / det, i21 = -d21 / det, i22 = d11 / det;
    const int m = fr.size - 2;
    put_int(2), put_int(p), put_int(r), put_int(m);
    for (int t = 0; t < fr.size; ++t)
      if (t != sp && t != sr) put_int(fr.vars[static_cast<std::size_t>(t)]);
    put_real(d11), put_real(d21), put_real(d22);
    thread_local std::vector<double> l1, l2;
    l1.assign(static_cast<std::size_t>(fr.size), 0.0);
    l2.assign(static_cast<std::size_t>(fr.size), 0.0);
    for (int t = 0; t < fr.size; ++t)
      if (t != sp && t != sr) {
        const double f1 = fr.at(t, sp), f2 = fr.at(t, sr);
        l1[static_cast<std::size_t>(t)] = f1 * i11 + f2 * i21;
        l2[static_cast<std::size_t>(t)] = f1 * i21 + f2 * i22;
        put_real(l1[static_cast<std::size_t>(t)]);
        put_real(l2[static_cast<std::size_t>(t)]);
      }
    for (int b = 0; b < fr.size; ++b) {
      if (b == sp || b == sr) continue;
      const double f1 = fr.at(b, sp), f2 = fr.at(b, sr);
      if (f1 == 0.0 && f2 == 0.0) continue;
      for (int t = 0; t < fr.size; ++t)
        if (t != sp && t != sr) fr.at(t, b) -= l1[static_cast<std::size_t>(t)] * f1 + l2[static_cast<std::size_t>(t)] * f2;
    }
    // Remove the higher slot first so the lower one stays valid.
    remove_slot(std::max(sp, sr));
    remove_slot(std::min(sp, sr));
    drop_candidate(p);
    drop_candidate(r);
    ++steps;
  };
  // One pivot among the fully summed candidates by the threshold tests; false if none passes.
  const auto try_pivot = [&]() {
    for (const int p : cand) {
      const int sp = slot_of[static_cast<std::size_t>(p)];
      const double d = fr.at(sp, sp);
      const double cmax = column_max(sp, sp, -1);
      if (std::abs(d) > tiny && std::abs(d) >= u * cmax) {
        eliminate1(p);
        return true;
      }
      int r = -1;
      double best = 0.0;
      for (const int q : cand)
        if (q != p && std::abs(fr.at(slot_of[static_cast<std::size_t>(q)], sp)) > best)
          best = std::abs(fr.at(slot_of[static_cast<std::size_t>(q)], sp)), r = q;
      if (r < 0) continue;
      const int sr = slot_of[static_cast<std::size_t>(r)];
      const double d11 = d, d21 = fr.at(sr, sp), d22 = fr.at(sr, sr);
      const double det = d11 * d22 - d21 * d21;
      if (!(std::abs(det) > tiny * tiny + 1e-300)) continue;
      const double c1 = column_max(sp, sp, sr), c2 = column_max(sr, sp, sr);
      const double g1 = (std::abs(d22) * c1 + std::abs(d21) * c2) / std::abs(det);
      const double g2 = (std::abs(d21) * c1 + std::abs(d11) * c2) / std::abs(det);
      if (g1 * u <= 1.0 && g2 * u <= 1.0) {
        eliminate2(p, r);
        return true;
      }
    }
    return false;
  };
  // The largest available pivot regardless of the tests; false if all are ~0.
  const auto force_pivot = [&]() {
    int p1 = -1, q1 = -1, q2 = -1;
    double best1 = 0.0, best2 = 0.0;
    for (const int p : cand) {
      const int sp = slot_of[static_cast<std::size_t>(p)];
      if (std::abs(fr.at(sp, sp)) > best1) best1 = std::abs(fr.at(sp, sp)), p1 = p;
      for (const int q : cand) {
        if (q <= p) continue;
        const int sq = slot_of[static_cast<std::size_t>(q)];
        const double det = std::abs(fr.at(sp, sp) * fr.at(sq, sq) - fr.at(sq, sp) * fr.at(sq, sp));
        if (std::sqrt(det) > best2) best2 = std::sqrt(det), q1 = p, q2 = q;
      }
    }
    if (best2 > best1 && best2 > tiny) {
      eliminate2(q1, q2);
      return true;
    }
    if (p1 >= 0 && best1 > tiny) {
      eliminate1(p1);
      return true;
    }
    return false;
  };

  for (int i = 0; i < n; ++i) {
    const int v = order[i];
    const int sv = add_var(v);
    for (int k = row_start[static_cast<std::size_t>(v)]; k < row_start[static_cast<std::size_t>(v) + 1]; ++k) {
      const int w = row_col[static_cast<std::size_t>(k)];
      const double x = row_val[static_cast<std::size_t>(k)];
      const int sw = add_var(w);
      const int s_v = slot_of[static_cast<std::size_t>(v)];  // add_var may not move v, but be safe
      (void)sv;
      if (sw == s_v)
        fr.at(s_v, s_v) += x;
      else
        fr.at(sw, s_v) += x, fr.at(s_v, sw) += x;
    }
    fully_summed[static_cast<std::size_t>(v)] = 1;
    cand.push_back(v);
    while (!cand.empty() && try_pivot()) {
    }
  }
  while (!cand.empty())
    if (!try_pivot() && !force_pivot()) return Status::Singular;

  required = 0;
  if (!fits || ii > liw || ai > la) {
    if (ii > liw) {
      required = ii;
      return Status::NeedMoreInt;
    }
    required = ai;
    return Status::NeedMoreReal;
  }
  iw[0] = steps;
  iw[1] = n;
  return Status::Ok;
}

void FrontalLdlt::solve(const double* a, const int* iw, double* y) {
  const int steps = iw[0];
  // Forward: L z = b.
  long ai = 0, ii = 2;
  for (int s = 0; s < steps; ++s) {
    const int type = iw[ii], p = iw[ii + 1], r = iw[ii + 2], m = iw[ii + 3];
    const int* idx = iw + ii + 4;
    if (type == 1) {
      const double* l = a + ai + 1;
      const double t = y[p];
      for (int k = 0; k < m; ++k) y[idx[k]] -= l[k] * t;
      ai += 1 + m;
    } else {
      const double* l = a + ai + 3;
      const double t1 = y[p], t2 = y[r];
      for (int k = 0; k < m; ++k) y[idx[k]] -= l[2 * k] * t1 + l[2 * k + 1] * t2;
      ai += 3 + 2L * m;
    }
    ii += 4 + m;
  }
  // Diagonal and backward: D L^T x = z, steps in reverse (positions recomputed on the way).
  thread_local std::vector<long> step_a, step_i;
  step_a.resize(static_cast<std::size_t>(steps));
  step_i.resize(static_cast<std::size_t>(steps));
  ai = 0, ii = 2;
  for (int s = 0; s < steps; ++s) {
    step_a[static_cast<std::size_t>(s)] = ai;
    step_i[static_cast<std::size_t>(s)] = ii;
    const int type = iw[ii], m = iw[ii + 3];
    ai += type == 1 ? 1 + m : 3 + 2L * m;
    ii += 4 + m;
  }
  for (int s = steps - 1; s >= 0; --s) {
    const long i0 = step_i[static_cast<std::size_t>(s)], a0 = step_a[static_cast<std::size_t>(s)];
    const int type = iw[i0], p = iw[i0 + 1], r = iw[i0 + 2], m = iw[i0 + 3];
    const int* idx = iw + i0 + 4;
    if (type == 1) {
      const double* l = a + a0 + 1;
      double t = y[p] / a[a0];
      for (int k = 0; k < m; ++k) t -= l[k] * y[idx[k]];
      y[p] = t;
    } else {
      const double d11 = a[a0], d21 = a[a0 + 1], d22 = a[a0 + 2];
      const double det = d11 * d22 - d21 * d21;
      double t1 = (d22 * y[p] - d21 * y[r]) / det, t2 = (d11 * y[r] - d21 * y[p]) / det;
      const double* l = a + a0 + 3;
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
  thread_local std::vector<int> r, c;
  thread_local std::vector<double> values;
  zero_based(*NZ, IRN, ICN, r, c);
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

}  // namespace floe::planning
