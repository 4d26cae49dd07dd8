// Gaussian-process spatial model of the Chla field (paper Sections 2.2, 3.1).
//
// Kernel (SE-ARD), p, p' in NED metres:
//   c(p, p') = sigma^2 exp( -sum_i (p_i - p'_i)^2 / (2 l_i^2) )
// Prior mean m0(p): constant, or the paper's Gaussian (Section 4.4)
//   m0(p) = amplitude * exp( -sum_i (p_i - c_i)^2 / L_i^2 )       (no factor 2)
// Posterior, with K = [c(x_i, x_j)] + (sigma_n^2 + jitter) I = L L^T:
//   mean      m(p) = m0(p) + k(p)^T K^{-1} (y - m0(X))
//   variance  V(p) = sigma^2 - k(p)^T K^{-1} k(p)     (latent: noise excluded)
// with gradient and Hessian with respect to the query position p.
//
// THIS HEADER IS A CONTRACT between the GP library (src/gp) and the planners
// (src/planning). Extend it freely; do not change the declarations below
// without updating every user (grep the repo).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "floe/core/config.hpp"

namespace floe::gp {

struct Hyperparameters {
  double signal_std = 0.175;                               // sigma (mg/m^3)
  Eigen::Vector3d lengthscales{125.0, 125.0, 6.3};         // l_x, l_y, l_z (m)
  double noise_std = 0.001;                                // sigma_n (mg/m^3)
};

struct PriorMean {
  enum class Kind { Constant, Gaussian };
  Kind kind = Kind::Constant;
  double value = 0.0;                                      // Constant: m0 = value
  double amplitude = 1.0;                                  // Gaussian
  Eigen::Vector3d center{150.0, 150.0, 10.0};              // Gaussian (m)
  Eigen::Vector3d lengthscales{125.0, 125.0, 6.3};         // Gaussian L_i (m)

  double value_at(const Eigen::Vector3d& p) const;
  Eigen::Vector3d gradient(const Eigen::Vector3d& p) const;
  Eigen::Matrix3d hessian(const Eigen::Vector3d& p) const;
};

enum class Derivatives { None, Gradient, Hessian };

struct PointPrediction {
  double mean = 0.0;                                       // m(p), prior included
  double variance = 0.0;                                   // V(p) >= 0, noise excluded
  Eigen::Vector3d mean_gradient = Eigen::Vector3d::Zero();      // dm/dp   (Gradient, Hessian)
  Eigen::Vector3d variance_gradient = Eigen::Vector3d::Zero();  // dV/dp   (Gradient, Hessian)
  Eigen::Matrix3d mean_hessian = Eigen::Matrix3d::Zero();       // d2m/dp2 (Hessian)
  Eigen::Matrix3d variance_hessian = Eigen::Matrix3d::Zero();   // d2V/dp2 (Hessian)
};

// ---- additions beyond the original contract (below; the contract is unchanged) ----

// SE-ARD kernel c(a, b) above.
double se_ard_kernel(const Hyperparameters& hyper, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// What to do when appending a sample gives a numerically broken pivot (see
// NumericsOptions::min_pivot_ratio): the sample is (almost) a duplicate of
// data already in the model and rounding has eaten its conditional variance.
enum class DuplicatePolicy {
  Merge,     // average its value into the nearest sample (scaled distance); that
             // sample keeps the per-sample noise sigma_n^2 (conservative: an average
             // of k measurements really has sigma_n^2 / k); factor unchanged
  Skip,      // drop it (counted in GpStatistics::skipped)
  Refactor,  // multiply the jitter by jitter_growth, refactor once, retry the append;
             // if the jitter would exceed max_jitter_ratio * sigma^2: Skip
};

// Which sample to drop when the model exceeds its size budget.
enum class RemovalPolicy {
  Oldest,            // the first sample of the ordered list
  LeastInformative,  // the sample best predicted by the others: smallest
                     // leave-one-out variance 1 / [K^-1]_ii (ties: the older)
};

// Conditioning of K = C + (sigma_n^2 + jitter) I.
//   jitter = max(0, jitter_ratio * sigma^2 - sigma_n^2)
// i.e. the diagonal never drops below jitter_ratio * sigma^2 (>= 1e-15).
// With the paper's values (sigma = 0.175, sigma_n = 0.001) sigma_n^2 / sigma^2
// = 3.3e-5 >> the default ratio, so the jitter is exactly 0 in the mission.
// Default 1e-8, from test/bench/gp/gp_numerics_study (n = 1000 lawnmower
// samples 10 m apart, the paper's kernel, incremental double vs a long-double
// solve of the same system, max over 300 query points): with the diagonal at
// 1e-8 sigma^2 the rounding error stays ~1e-6 mg/m^3 in the mean and ~7e-10
// sigma^2 in the variance even when sigma_n -> 0, while 1e-10 gives ~4e-4 and
// 1e-12 ~0.14 mg/m^3 (and 1e-15 breaks down). The paper's setting itself
// (diagonal 3.3e-5 sigma^2): ~2e-11 mg/m^3 and ~7e-13 sigma^2.
struct NumericsOptions {
  double jitter_ratio = 1e-8;
  // A new sample is a near-duplicate when its computed Cholesky pivot d^2
  // (its conditional variance given the model's samples, noise included) is
  // below min_pivot_ratio * (sigma_n^2 + jitter); then duplicate_policy applies.
  // The exact pivot is >= sigma_n^2 + jitter, so a ratio < 1 catches only a
  // rounding breakdown (default 0.5); a ratio r > 1 also catches samples whose
  // latent conditional variance is below (r - 1)(sigma_n^2 + jitter), i.e. that
  // add (almost) nothing the model does not already know. Range (0, 1e6].
  double min_pivot_ratio = 0.5;
  DuplicatePolicy duplicate_policy = DuplicatePolicy::Merge;
  double jitter_growth = 10.0;       // Refactor: jitter *= growth (at least to the floor)
  double max_jitter_ratio = 1e-3;    // Refactor: cap of (sigma_n^2 + jitter) / sigma^2
};

struct BudgetOptions {
  std::size_t max_samples = std::numeric_limits<std::size_t>::max();  // unlimited by default
  RemovalPolicy removal = RemovalPolicy::Oldest;
};

// Data hygiene: a sample that fails is rejected, counted by reason, and never
// enters the model. Defaults accept every finite sample.
struct SampleFilter {
  enum class Verdict { Accept, NonFinite, OutsideBox, OutOfRange };
  Eigen::Vector3d box_min = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());  // m, NED
  Eigen::Vector3d box_max = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());   // m, NED
  double value_min = -std::numeric_limits<double>::infinity();  // mg/m^3
  double value_max = std::numeric_limits<double>::infinity();   // mg/m^3
  Verdict check(const Eigen::Vector3d& position, double value) const;
};

struct GpOptions {
  NumericsOptions numerics;
  BudgetOptions budget;
  SampleFilter filter;
};

// What the model did; counters accumulate over the model's life.
struct GpStatistics {
  std::uint64_t added = 0;                  // appended to the factor
  std::uint64_t removed = 0;                // removed, explicitly or by the budget
  std::uint64_t removed_by_budget = 0;
  std::uint64_t rejected_nonfinite = 0;     // SampleFilter verdicts
  std::uint64_t rejected_outside_box = 0;
  std::uint64_t rejected_out_of_range = 0;
  std::uint64_t rejected_duplicate_id = 0;  // add() with an id already in the model
  std::uint64_t merged = 0;                 // DuplicatePolicy::Merge applied
  std::uint64_t skipped = 0;                // DuplicatePolicy::Skip (or Refactor at the cap)
  std::uint64_t refactorizations = 0;       // full O(n^3) factorisations
  std::uint64_t jitter_escalations = 0;     // jitter raised (Refactor policy or a failed rebuild)
  double jitter = 0.0;                      // current jitter on the diagonal, (mg/m^3)^2
  double min_pivot = std::numeric_limits<double>::infinity();  // smallest accepted d^2, (mg/m^3)^2
  double last_pivot = std::numeric_limits<double>::infinity(); // d^2 of the last append attempt
};

enum class AddResult { Added, Merged, Skipped, RejectedNonFinite, RejectedOutsideBox, RejectedOutOfRange, RejectedDuplicateId };
const char* to_string(AddResult result);

// One sample of the ordered list. `count` > 1 when measurements were merged into it.
struct Sample {
  std::uint64_t id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, NED
  double value = 0.0;                                   // mg/m^3 (raw, prior not subtracted)
  std::uint32_t count = 1;
};

// Copies share their state (copy-on-write): copying is O(1); the first
// mutation of a shared state clones it (a copy of the n x n factor, ~8 n^2
// bytes). Const calls on one object may run concurrently (the predictions use
// a per-thread workspace); a mutation needs exclusive access to its object.
// The factor is stored row-major with a stride that grows by 1.5x (capped by
// budget.max_samples + 1), so appends reallocate O(log n) times.
class GaussianProcess {
 public:
  GaussianProcess();  // default hyperparameters, constant zero prior, no data
  GaussianProcess(const Hyperparameters& hyper, const PriorMean& prior);

  const Hyperparameters& hyperparameters() const;
  const PriorMean& prior_mean() const;
  std::size_t size() const;                                // number of samples n

  // Adds one sample (rank-one append of the Cholesky factor, O(n^2)).
  void add_sample(const Eigen::Vector3d& position, double value);

  // Prediction at one point / a batch of points (columns of `points`).
  PointPrediction predict(const Eigen::Vector3d& p, Derivatives derivatives) const;
  void predict_batch(const Eigen::Matrix3Xd& points, Derivatives derivatives,
                     std::vector<PointPrediction>& out) const;
  // Notes on both (additions to the contract's comment):
  //  - V(p) = max(0, sigma^2 - |L^-1 k(p)|^2): the clamp only hides rounding
  //    (the exact value is >= 0); the derivatives are those of the unclamped
  //    expression, so they stay smooth where V ~ 0 (at a sample, both ~ 0).
  //  - Cost for N points and n samples: one triangular solve with N right-hand
  //    sides (variance), a second one for dV/dp (beta = K^-1 k), and 3N more
  //    right-hand sides in the first for d2V/dp2. No heap allocation once the
  //    per-thread workspace has grown to the largest (n, N) seen; thread-safe.
  //  - A non-finite query coordinate gives non-finite outputs for that point.
  //  - Reuse (an addition): each thread keeps v = L^-1 k of its last
  //    Derivatives::None solve (its last block of at most 32 points). A later
  //    call on that thread at exactly those points (bitwise, same count) on
  //    the same model state skips that solve: a Hessian right after a None
  //    at the same points (Ipopt's trial point, then its derivatives) solves
  //    3N instead of 4N right-hand sides, a Gradient only the backward solve
  //    for beta = L^-T v. A model
  //    state is the shared state of copies; every mutation, of any copy,
  //    makes a new one, as does every construction. Results are bit-identical
  //    with and without a hit.
  // Same, for `count` points stored as x, y, z triples, into out[0 .. count).
  void predict_points(const double* xyz, std::size_t count, Derivatives derivatives,
                      PointPrediction* out) const;

  // ---- additions beyond the original contract ----
  GaussianProcess(const Hyperparameters& hyper, const PriorMean& prior, const GpOptions& options);

  // Replica construction: the model a master has right after rebuild() with
  // the same ordered samples. Determinism contract: the state of a model is
  // a pure function of (hyper, prior, options) and the ordered log of
  // operations add / remove / set_hyperparameters / rebuild; a model made by
  // from_snapshot(...) and then given operations o1..ok is bit-identical
  // (factor, alpha, every prediction) to a master that called rebuild() at the
  // snapshot point and then applied o1..ok, on the same binary and CPU
  // (the linear-algebra kernels are dispatched on the CPU's instruction set).
  // A snapshot is n * (8 id + 24 position + 8 value + 4 count) = 44 n bytes of
  // samples plus the fixed-size hyperparameters/prior/options; the n x n
  // factor is never sent. The samples are taken as given (no filter; a
  // snapshot above budget.max_samples is trimmed by the next add).
  // std::invalid_argument on a non-finite sample, a repeated id or count 0.
  static GaussianProcess from_snapshot(const Hyperparameters& hyper, const PriorMean& prior,
                                       const GpOptions& options, const std::vector<Sample>& samples,
                                       std::uint64_t version = 0);

  // Adds sample `id` (filter, rank-one append O(n^2), duplicate policy, then
  // the size budget). add_sample(p, y) above uses id = 1 + the largest id
  // ever added (not replicated state: replicas must use explicit ids).
  AddResult add(std::uint64_t id, const Eigen::Vector3d& position, double value);
  // Removes sample `id` in O(n^2) (Givens rank-one update of the trailing
  // block); false when no such sample.
  bool remove(std::uint64_t id);
  // New hyperparameters: one canonical rebuild.
  void set_hyperparameters(const Hyperparameters& hyper);
  // Canonical full refactorisation from the ordered samples, jitter reset to
  // the policy value and raised (x jitter_growth) only if the factorisation
  // has a broken pivot.
  void rebuild();

  const GpOptions& options() const;
  const GpStatistics& statistics() const;
  // Incremented by every operation that changes the model.
  std::uint64_t version() const;
  std::vector<Sample> samples() const;              // ordered
  std::vector<std::uint64_t> ids() const;           // ordered
  Eigen::Matrix3Xd positions() const;               // X, 3 x n
  Eigen::VectorXd values() const;                   // y, n
  Eigen::MatrixXd cholesky_factor() const;          // L, n x n lower
  Eigen::VectorXd alpha() const;                    // K^-1 (y - m0(X))
  double diagonal() const;                          // sigma_n^2 + jitter, (mg/m^3)^2
  // FNV-1a 64 over the replicated state's bytes (ids, X, y, counts, the
  // diagonal, the factor's lower triangle row by row, alpha), without copying
  // the factor: equal on two bit-identical replicas.
  std::uint64_t state_hash() const;
  // log p(y | X, hyper) = -1/2 r^T K^-1 r - sum log L_ii - n/2 log(2 pi), r = y - m0(X).
  double log_marginal_likelihood() const;

 private:
  struct Impl;
  Impl& mutable_impl();  // clones a shared state first (copy-on-write)
  std::shared_ptr<Impl> impl_;  // shared_ptr keeps the class copyable (copy-on-write in the .cpp)
};

// Reads the `gp` object of a planning-problem file (shared/spec/planning-problem.md):
//   {signal_std, lengthscales[3], noise_std, prior_mean{type: gaussian|constant, ...}, X[[x,y,z]...], y[...]}
// through a ConfigReader positioned on that object; errors (ConfigError) name
// the field, e.g. "p.json: gp.X[3]: expected a sequence of 3 finite numbers, got ...".
GaussianProcess load_gp_object(floe::core::ConfigReader reader);

// Reads a prior_mean object {type: gaussian, amplitude, center, lengthscales}
// or {type: constant, value} (also used by load_gp_config).
void load_prior_mean(floe::core::ConfigReader reader, PriorMean& prior);

}  // namespace floe::gp
