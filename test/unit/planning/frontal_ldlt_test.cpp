// FrontalLdlt against dense Eigen: solutions and inertia on random sparse
// symmetric indefinite matrices, KKT-like ones with zero diagonal blocks,
// large fronts, and a singular one; the per-thread state (pattern cache,
// front) never shows in the results (same bits as in a fresh thread, whatever
// came before); the NeedMore* protocol; and the MA27 route through Ipopt
// agrees with MUMPS.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <thread>

#include "floe/ipopt_support/frontal_ldlt.hpp"
#include "floe/planning/generator.hpp"
#include "floe/planning/solver.hpp"

namespace fp = floe::planning;
namespace fis = floe::ipopt_support;

namespace {

struct Triplets {
  int n = 0;
  std::vector<int> r, c;
  std::vector<double> v;
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t k = 0; k < v.size(); ++k) {
      A(r[k], c[k]) += v[k];
      if (r[k] != c[k]) A(c[k], r[k]) += v[k];
    }
    return A;
  }
};

// A banded chain of KKT-like stages: per stage 4 "variables" (random symmetric,
// possibly indefinite Hessian block) and 2 "constraints" (zero diagonal),
// coupled to the next stage. Entries come in random order, some duplicated.
Triplets kkt_chain(int stages, std::mt19937_64& rng, bool indefinite) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Triplets t;
  t.n = 6 * stages;
  const auto add = [&](int i, int j, double x) {
    if (U(rng) < 0.5) std::swap(i, j);  // either triangle
    if (U(rng) < 0.2) {                 // split into duplicates
      t.r.push_back(i), t.c.push_back(j), t.v.push_back(0.5 * x);
      x *= 0.5;
    }
    t.r.push_back(i), t.c.push_back(j), t.v.push_back(x);
  };
  for (int s = 0; s < stages; ++s) {
    const int v0 = 6 * s, c0 = 6 * s + 4;
    for (int a = 0; a < 4; ++a) {
      add(v0 + a, v0 + a, indefinite ? 2.0 * U(rng) : 1.0 + std::abs(U(rng)));
      for (int b = 0; b < a; ++b) add(v0 + a, v0 + b, 0.3 * U(rng));
    }
    for (int k = 0; k < 2; ++k) {
      add(c0 + k, c0 + k, 0.0);  // structural zero diagonal (as in Ipopt's KKT)
      for (int a = 0; a < 4; ++a) add(c0 + k, v0 + a, U(rng));
      if (s + 1 < stages)
        for (int a = 0; a < 2; ++a) add(c0 + k, 6 * (s + 1) + a, U(rng));
    }
  }
  std::vector<std::size_t> perm(t.v.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  Triplets s = t;
  for (std::size_t i = 0; i < perm.size(); ++i) s.r[i] = t.r[perm[i]], s.c[i] = t.c[perm[i]], s.v[i] = t.v[perm[i]];
  return s;
}

struct Factored {
  fis::FrontalLdlt::Status status;
  int negative = 0;
  std::vector<double> a;
  std::vector<int> iw;
};

Factored factor(const Triplets& t, double u) {
  std::vector<int> order(static_cast<std::size_t>(t.n));
  long re = 0, ie = 0;
  fis::FrontalLdlt::analyse(t.n, static_cast<int>(t.v.size()), t.r.data(), t.c.data(), order.data(), re, ie);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < t.n; ++i) EXPECT_EQ(sorted[static_cast<std::size_t>(i)], i) << "order is a permutation";
  Factored f;
  long la = re, liw = ie, required = 0;
  for (int attempt = 0; attempt < 4; ++attempt) {
    f.a.assign(static_cast<std::size_t>(la), 0.0);
    f.iw.assign(static_cast<std::size_t>(liw), 0);
    f.status = fis::FrontalLdlt::factor(t.n, static_cast<int>(t.v.size()), t.r.data(), t.c.data(), t.v.data(), order.data(), u,
                                       f.a.data(), la, f.iw.data(), liw, f.negative, required);
    if (f.status == fis::FrontalLdlt::Status::NeedMoreReal) la = required;
    else if (f.status == fis::FrontalLdlt::Status::NeedMoreInt) liw = required;
    else break;
  }
  return f;
}

int dense_negative(const Eigen::MatrixXd& A) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues();
  return static_cast<int>((ev.array() < 0).count());
}

std::vector<int> analysed_order(const Triplets& t) {
  std::vector<int> order(static_cast<std::size_t>(t.n));
  long re = 0, ie = 0;
  fis::FrontalLdlt::analyse(t.n, static_cast<int>(t.v.size()), t.r.data(), t.c.data(), order.data(), re, ie);
  return order;
}

// What one factorisation in a given order gives: status, inertia, the
// solution for a fixed right-hand side.
struct Outcome {
  fis::FrontalLdlt::Status status = fis::FrontalLdlt::Status::Singular;
  int negative = -1;
  std::vector<double> x;
};

Outcome outcome(const Triplets& t, const std::vector<int>& order, double u) {
  Outcome o;
  const long la = 40L * t.n * t.n + 64, liw = 40L * t.n * t.n + 64;  // ample
  std::vector<double> a(static_cast<std::size_t>(la));
  std::vector<int> iw(static_cast<std::size_t>(liw));
  long required = 0;
  o.status = fis::FrontalLdlt::factor(t.n, static_cast<int>(t.v.size()), t.r.data(), t.c.data(), t.v.data(),
                                     order.data(), u, a.data(), la, iw.data(), liw, o.negative, required);
  if (o.status == fis::FrontalLdlt::Status::Ok) {
    o.x.resize(static_cast<std::size_t>(t.n));
    for (int i = 0; i < t.n; ++i) o.x[static_cast<std::size_t>(i)] = std::sin(1.0 + i);
    fis::FrontalLdlt::solve(a.data(), iw.data(), o.x.data());
  }
  return o;
}

// The same in a new thread (fresh per-thread state).
Outcome fresh_outcome(const Triplets& t, const std::vector<int>& order, double u) {
  Outcome o;
  std::thread([&] { o = outcome(t, order, u); }).join();
  return o;
}

bool same_bits(const Outcome& a, const Outcome& b) {
  return a.status == b.status && a.negative == b.negative && a.x.size() == b.x.size() &&
         (a.x.empty() || std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(double)) == 0);
}

// t with its variables renumbered by a random permutation (same n and nnz, another pattern).
Triplets relabelled(const Triplets& t, std::mt19937_64& rng) {
  std::vector<int> perm(static_cast<std::size_t>(t.n));
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  Triplets s = t;
  for (std::size_t k = 0; k < t.v.size(); ++k)
    s.r[k] = perm[static_cast<std::size_t>(t.r[k])], s.c[k] = perm[static_cast<std::size_t>(t.c[k])];
  return s;
}

void expect_solves(const Triplets& t, const Outcome& o, const char* what) {
  const Eigen::MatrixXd A = t.dense();
  ASSERT_EQ(o.status, fis::FrontalLdlt::Status::Ok) << what;
  EXPECT_EQ(o.negative, dense_negative(A)) << what;
  Eigen::VectorXd b(t.n);
  for (int i = 0; i < t.n; ++i) b(i) = std::sin(1.0 + i);
  const Eigen::Map<const Eigen::VectorXd> x(o.x.data(), t.n);
  EXPECT_LT((A * x - b).norm(), 1e-9 * (1 + A.norm() * x.norm())) << what;
}

}  // namespace

TEST(FrontalLdlt, SolvesAndCountsInertiaOnKktChains) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 60; ++trial) {
    const Triplets t = kkt_chain(2 + trial % 25, rng, trial % 2 == 0);
    const Eigen::MatrixXd A = t.dense();
    for (const double u : {1e-8, 0.1}) {
      const Factored f = factor(t, u);
      ASSERT_EQ(f.status, fis::FrontalLdlt::Status::Ok) << "trial " << trial;
      EXPECT_EQ(f.negative, dense_negative(A)) << "trial " << trial << " u " << u;
      Eigen::VectorXd b = Eigen::VectorXd::Random(t.n), x = b;
      fis::FrontalLdlt::solve(f.a.data(), f.iw.data(), x.data());
      EXPECT_LT((A * x - b).norm(), 1e-9 * (1 + A.norm() * x.norm())) << "trial " << trial << " u " << u;
    }
  }
}

TEST(FrontalLdlt, RandomSparseIndefinite) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    Triplets t;
    t.n = 5 + trial;
    for (int i = 0; i < t.n; ++i) {
      t.r.push_back(i), t.c.push_back(i), t.v.push_back(trial % 3 == 0 ? 0.0 : U(rng));
      for (int j = 0; j < i; ++j)
        if (U(rng) > 0.7) t.r.push_back(i), t.c.push_back(j), t.v.push_back(U(rng));
    }
    const Eigen::MatrixXd A = t.dense();
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues();
    if (ev.cwiseAbs().minCoeff() < 1e-6) continue;  // (nearly) singular draw
    const Factored f = factor(t, 0.1);
    ASSERT_EQ(f.status, fis::FrontalLdlt::Status::Ok) << "trial " << trial;
    EXPECT_EQ(f.negative, dense_negative(A)) << "trial " << trial;
    Eigen::VectorXd b = Eigen::VectorXd::Random(t.n), x = b;
    fis::FrontalLdlt::solve(f.a.data(), f.iw.data(), x.data());
    EXPECT_LT((A * x - b).norm(), 1e-8 * (1 + A.norm() * x.norm())) << "trial " << trial;
  }
}

TEST(FrontalLdlt, ReportsASingularMatrix) {
  Triplets t;
  t.n = 3;
  // [[1, 1, 0], [1, 1, 0], [0, 0, 0]]: rank 1.
  t.r = {0, 1, 1, 2};
  t.c = {0, 0, 1, 2};
  t.v = {1.0, 1.0, 1.0, 0.0};
  EXPECT_EQ(factor(t, 0.1).status, fis::FrontalLdlt::Status::Singular);
}

TEST(FrontalLdlt, ReportsNonFiniteValuesAsSingular) {
  std::mt19937_64 rng(14);
  const Triplets t = kkt_chain(6, rng, true);
  const std::vector<int> order = analysed_order(t);
  for (const double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()})
    for (const std::size_t k : {std::size_t{0}, t.v.size() / 2, t.v.size() - 1}) {
      Triplets u = t;
      u.v[k] = bad;
      EXPECT_EQ(outcome(u, order, 0.1).status, fis::FrontalLdlt::Status::Singular) << bad << " at " << k;
    }
  expect_solves(t, outcome(t, order, 0.1), "finite again");
}

TEST(FrontalLdlt, IpoptWithItMatchesMumps) {
  fp::SolverOptions mumps, frontal;
  mumps.linear_solver = "mumps";
  frontal.linear_solver = "frontal";
  fp::NlpSolver with_mumps(mumps), with_frontal(frontal);
  // The STP has one optimum: both must find it.
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const fp::GeneratedStp g = fp::generate_stp(0, 600 + seed);
    const fp::Solution a = with_mumps.solve(g.problem), b = with_frontal.solve(g.problem);
    ASSERT_EQ(a.status, fp::SolveStatus::Solved);
    ASSERT_EQ(b.status, fp::SolveStatus::Solved);
    EXPECT_NEAR(a.objective, b.objective, 1e-7 * std::max(1.0, std::abs(a.objective))) << "seed " << seed;
    EXPECT_LT((a.inputs - b.inputs).cwiseAbs().maxCoeff(), 1e-4) << "seed " << seed;
  }
  // The LTP is non-convex: different rounding may end in different local optima; both must solve.
  for (const int n : {0, 100}) {
    const fp::GeneratedLtp g = fp::generate_ltp(n, 501 + static_cast<std::uint64_t>(n));
    EXPECT_EQ(with_mumps.solve(g.problem).status, fp::SolveStatus::Solved) << n;
    const fp::Solution b = with_frontal.solve(g.problem);
    EXPECT_EQ(b.status, fp::SolveStatus::Solved) << n;
    EXPECT_LE(b.max_constraint_violation, 1e-6) << n;
  }
}

TEST(FrontalLdlt, PerThreadStateFollowsPatternValuesAndOrder) {
  // Same n and nnz, other patterns; the same pattern in two orders; new
  // values on a known pattern: factored alternately, each must give the bits
  // a fresh thread gives (so the cached assembly is rebuilt exactly when the
  // pattern or the order changes) and solve the system.
  std::mt19937_64 rng(11);
  const Triplets a = kkt_chain(14, rng, true);
  const Triplets b = relabelled(a, rng);
  Triplets a2 = a;
  for (double& x : a2.v) x *= 1.0 + 0.5 * std::sin(x);
  const std::vector<int> oa = analysed_order(a), ob = analysed_order(b);
  std::vector<int> oa_reversed(oa.rbegin(), oa.rend());
  struct Case {
    const Triplets* t;
    const std::vector<int>* order;
    const char* what;
  };
  const Case cases[] = {{&a, &oa, "a"}, {&b, &ob, "b"}, {&a, &oa_reversed, "a reversed order"}, {&a2, &oa, "a new values"}};
  std::vector<Outcome> reference;
  for (const Case& c : cases) reference.push_back(fresh_outcome(*c.t, *c.order, 0.1));
  for (std::size_t i = 0; i < 4; ++i) expect_solves(*cases[i].t, reference[i], cases[i].what);
  for (const std::size_t i : {0, 1, 0, 2, 2, 1, 3, 0, 3, 1}) {
    const Outcome o = outcome(*cases[i].t, *cases[i].order, 0.1);
    EXPECT_TRUE(same_bits(o, reference[i])) << cases[i].what;
  }
  // The pattern compared by content, not by address: overwrite the arrays in place.
  Triplets buffer = a;
  EXPECT_TRUE(same_bits(outcome(buffer, oa, 0.1), reference[0]));
  buffer.r = b.r, buffer.c = b.c;  // same sizes: the vectors keep their storage
  EXPECT_TRUE(same_bits(outcome(buffer, ob, 0.1), reference[1]));
}

TEST(FrontalLdlt, LargeFrontsAndStateLeftByASingularMatrix) {
  // A dense indefinite matrix (one front of 40: the front storage grows),
  // a singular one (the factorisation stops with non-zero entries left in
  // the front), then a chain again: all as in a fresh thread.
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Triplets dense;
  dense.n = 40;
  for (int i = 0; i < dense.n; ++i)
    for (int j = 0; j <= i; ++j) dense.r.push_back(i), dense.c.push_back(j), dense.v.push_back(i == j ? 0.1 * U(rng) : U(rng));
  // Singular by the pivot threshold (1e-20 max |a_ij| = 1e10): the 2x2
  // block's entries stay in the front when the factorisation gives up.
  Triplets singular;
  singular.n = 3;
  singular.r = {0, 1, 2, 2};
  singular.c = {0, 1, 1, 2};
  singular.v = {1e30, 5e9, 2e9, 5e9};
  const Triplets chain = kkt_chain(10, rng, true);
  const std::vector<int> od = analysed_order(dense), os = analysed_order(singular), oc = analysed_order(chain);
  const Outcome dense_ref = fresh_outcome(dense, od, 0.1), chain_ref = fresh_outcome(chain, oc, 0.1);
  expect_solves(dense, dense_ref, "dense");
  expect_solves(chain, chain_ref, "chain");
  std::thread([&] {
    EXPECT_TRUE(same_bits(outcome(chain, oc, 0.1), chain_ref));
    EXPECT_TRUE(same_bits(outcome(dense, od, 0.1), dense_ref));
    EXPECT_TRUE(same_bits(outcome(chain, oc, 0.1), chain_ref)) << "after a large front";
    EXPECT_EQ(outcome(singular, os, 0.1).status, fis::FrontalLdlt::Status::Singular);
    EXPECT_TRUE(same_bits(outcome(chain, oc, 0.1), chain_ref)) << "after a singular matrix";
    EXPECT_EQ(outcome(singular, os, 0.1).status, fis::FrontalLdlt::Status::Singular);
    EXPECT_TRUE(same_bits(outcome(dense, od, 0.1), dense_ref)) << "after a singular matrix";
  }).join();
}

TEST(FrontalLdlt, AsksForStorageAndThenFitsInExactlyThat) {
  // MA27's protocol: too small arrays give NeedMoreInt / NeedMoreReal with the
  // size needed; with exactly that the factors are the same as with ample
  // room, one less is still too small.
  std::mt19937_64 rng(13);
  const Triplets t = kkt_chain(9, rng, true);
  const std::vector<int> order = analysed_order(t);
  const Outcome ample = outcome(t, order, 0.1);
  expect_solves(t, ample, "ample");
  const int nnz = static_cast<int>(t.v.size());
  long la = 1, liw = 1, required = 0;
  int negative = 0;
  std::vector<double> a(1);
  std::vector<int> iw(1);
  const auto factor = [&] {
    a.assign(static_cast<std::size_t>(la), 0.0);
    iw.assign(static_cast<std::size_t>(liw), 0);
    return fis::FrontalLdlt::factor(t.n, nnz, t.r.data(), t.c.data(), t.v.data(), order.data(), 0.1, a.data(), la,
                                   iw.data(), liw, negative, required);
  };
  ASSERT_EQ(factor(), fis::FrontalLdlt::Status::NeedMoreInt);
  const long int_needed = required;
  ASSERT_GT(int_needed, 1);
  liw = int_needed - 1;
  ASSERT_EQ(factor(), fis::FrontalLdlt::Status::NeedMoreInt);
  EXPECT_EQ(required, int_needed);
  liw = int_needed;
  ASSERT_EQ(factor(), fis::FrontalLdlt::Status::NeedMoreReal);
  const long real_needed = required;
  la = real_needed - 1;
  ASSERT_EQ(factor(), fis::FrontalLdlt::Status::NeedMoreReal);
  EXPECT_EQ(required, real_needed);
  la = real_needed;
  ASSERT_EQ(factor(), fis::FrontalLdlt::Status::Ok);
  EXPECT_EQ(negative, ample.negative);
  std::vector<double> x(static_cast<std::size_t>(t.n));
  for (int i = 0; i < t.n; ++i) x[static_cast<std::size_t>(i)] = std::sin(1.0 + i);
  fis::FrontalLdlt::solve(a.data(), iw.data(), x.data());
  EXPECT_EQ(0, std::memcmp(x.data(), ample.x.data(), x.size() * sizeof(double)));
}
