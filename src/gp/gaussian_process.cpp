// Gaussian-process model: incremental Cholesky factor, prediction with
// derivatives, sample removal, canonical rebuild (see gaussian_process.hpp).
#include "floe/gp/gaussian_process.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <unordered_set>

#include "linalg.hpp"
#include "predict_kernels.hpp"

namespace floe::gp {

// ---- prior mean, kernel, filter -------------------------------------------

double PriorMean::value_at(const Eigen::Vector3d& p) const {
  if (kind == Kind::Constant) return value;
  const Eigen::Array3d d = (p - center).array() / lengthscales.array();
  return amplitude * std::exp(-d.square().sum());
}

Eigen::Vector3d PriorMean::gradient(const Eigen::Vector3d& p) const {
  if (kind == Kind::Constant) return Eigen::Vector3d::Zero();
  // d/dp of A exp(-sum (p-c)^2 / L^2) = m0 * (-2 (p - c) / L^2)
  const Eigen::Array3d inv_l2 = lengthscales.array().square().inverse();
  return value_at(p) * (-2.0 * (p - center).array() * inv_l2).matrix();
}

Eigen::Matrix3d PriorMean::hessian(const Eigen::Vector3d& p) const {
  if (kind == Kind::Constant) return Eigen::Matrix3d::Zero();
  const Eigen::Vector3d inv_l2 = lengthscales.array().square().inverse().matrix();
  const Eigen::Vector3d g = -2.0 * (p - center).cwiseProduct(inv_l2);  // gradient of the exponent
  Eigen::Matrix3d h = g * g.transpose();
  h.diagonal() -= 2.0 * inv_l2;
  return value_at(p) * h;
}

double se_ard_kernel(const Hyperparameters& hyper, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Array3d d = (a - b).array() / hyper.lengthscales.array();
  return hyper.signal_std * hyper.signal_std * std::exp(-0.5 * d.square().sum());
}

SampleFilter::Verdict SampleFilter::check(const Eigen::Vector3d& position, double v) const {
  if (!position.allFinite() || !std::isfinite(v)) return Verdict::NonFinite;
  for (int a = 0; a < 3; ++a)
    if (!(position[a] >= box_min[a] && position[a] <= box_max[a])) return Verdict::OutsideBox;
  if (!(v >= value_min && v <= value_max)) return Verdict::OutOfRange;
  return Verdict::Accept;
}

const char* to_string(AddResult result) {
  switch (result) {
    case AddResult::Added: return "added";
    case AddResult::Merged: return "merged";
    case AddResult::Skipped: return "skipped";
    case AddResult::RejectedNonFinite: return "rejected_nonfinite";
    case AddResult::RejectedOutsideBox: return "rejected_outside_box";
    case AddResult::RejectedOutOfRange: return "rejected_out_of_range";
    case AddResult::RejectedDuplicateId: return "rejected_duplicate_id";
  }
  return "unknown";
}

namespace {

constexpr std::size_t round_up(std::size_t v, std::size_t k) { return (v + k - 1) / k * k; }

// 64-byte aligned array of doubles that only grows. Growing discards the
// contents unless `keep` doubles are asked to be preserved.
class AlignedBuffer {
 public:
  AlignedBuffer() = default;
  AlignedBuffer(const AlignedBuffer& o) { copy_from(o); }
  AlignedBuffer& operator=(const AlignedBuffer& o) {
    if (this != &o) copy_from(o);
    return *this;
  }
  ~AlignedBuffer() { std::free(data_); }

  double* data() { return data_; }
  const double* data() const { return data_; }
  std::size_t capacity() const { return capacity_; }

  void reserve(std::size_t count) {
    if (count <= capacity_) return;
    std::free(data_);
    data_ = allocate(count);
    capacity_ = count;
  }

 private:
  static double* allocate(std::size_t count) {
    const std::size_t bytes = round_up(std::max<std::size_t>(count, 1) * sizeof(double), 64);
    auto* p = static_cast<double*>(std::aligned_alloc(64, bytes));
    if (!p) throw std::bad_alloc();
    return p;
  }
  void copy_from(const AlignedBuffer& o) {
    std::free(data_);
    data_ = nullptr;
    capacity_ = 0;
    if (o.capacity_ == 0) return;
    data_ = allocate(o.capacity_);
    capacity_ = o.capacity_;
    std::memcpy(data_, o.data_, capacity_ * sizeof(double));
  }

  double* data_ = nullptr;
  std::size_t capacity_ = 0;
};

constexpr std::size_t kChunk = detail::kMaxPoints;  // points per block of right-hand sides

// Identity of a model state: a process-wide counter, drawn anew by every
// mutation (mutable_impl) and by every construction, so two states never
// share one (no reuse of a freed state's address can alias).
std::atomic<std::uint64_t> g_next_epoch{1};
std::uint64_t next_epoch() { return g_next_epoch.fetch_add(1, std::memory_order_relaxed); }

std::atomic<bool> g_reuse_enabled{true};

// What the reuse buffer holds: v = L^-1 k for `count` points (bitwise
// coordinates) of the model state `epoch`, solved by the kernel set `kernels`.
struct ReuseKey {
  bool valid = false;
  std::uint64_t epoch = 0;
  const char* kernels = nullptr;
  std::size_t n = 0, count = 0;
  double xyz[3 * kChunk] = {};

  bool matches(std::uint64_t e, const char* k, std::size_t m, const double* pts, std::size_t nc) const {
    return valid && epoch == e && kernels == k && n == m && count == nc &&
           std::memcmp(xyz, pts, 3 * nc * sizeof(double)) == 0;
  }
  void set(std::uint64_t e, const char* k, std::size_t m, const double* pts, std::size_t nc) {
    epoch = e;
    kernels = k;
    n = m;
    count = nc;
    std::memcpy(xyz, pts, 3 * nc * sizeof(double));
    valid = true;
  }
};

// Per-thread scratch space of the predictions (the model itself is shared
// read-only between threads).
struct Workspace {
  AlignedBuffer kernel;  // n x ldk, k(x_i, p_j)
  AlignedBuffer rhs;     // n x ldr, [dk/dp | k] then L^-1 of it (Hessian)
  AlignedBuffer beta;    // n x ldk, v then beta = L^-T v (Gradient, Hessian)
  AlignedBuffer reuse;   // n x ldk, v = L^-1 k of the last Derivatives::None solve
  ReuseKey key;          // of `reuse`
  unsigned long long hits = 0;
};
Workspace& workspace() {
  thread_local Workspace ws;
  return ws;
}

}  // namespace

// ---- the model ------------------------------------------------------------

struct GaussianProcess::Impl {
  Hyperparameters hyper;
  PriorMean prior;
  GpOptions options;
  GpStatistics stats;
  std::uint64_t version = 0;
  std::uint64_t next_auto_id = 0;
  std::uint64_t epoch = next_epoch();  // identity of this state (prediction reuse), see mutable_impl

  // Ordered samples.
  std::vector<std::uint64_t> ids;
  std::vector<double> xs;  // 3 per sample
  std::vector<double> ys;
  std::vector<std::uint32_t> counts;
  std::vector<double> resid;      // r = y - m0(x)
  std::vector<double> z;          // L^-1 r
  std::vector<double> alpha;      // L^-T z = K^-1 r
  std::vector<double> kinv_diag;  // diag(K^-1), kept iff removal == LeastInformative

  AlignedBuffer lbuf;  // L, row-major, row stride `cap`
  std::size_t cap = 0;
  double jitter = 0.0;

  // Derived from hyper.
  double sigma2 = 0.0;
  Eigen::Vector3d inv_l2 = Eigen::Vector3d::Ones();

  std::size_t n() const { return ids.size(); }
  double* row(std::size_t i) { return lbuf.data() + i * cap; }
  const double* row(std::size_t i) const { return lbuf.data() + i * cap; }
  double diag_noise() const { return hyper.noise_std * hyper.noise_std + jitter; }
  bool keep_kinv_diag() const { return options.budget.removal == RemovalPolicy::LeastInformative; }

  void validate() const {
    if (!(hyper.signal_std > 0) || !std::isfinite(hyper.signal_std))
      throw std::invalid_argument("gp: signal_std must be a finite number > 0");
    for (int a = 0; a < 3; ++a)
      if (!(hyper.lengthscales[a] > 0) || !std::isfinite(hyper.lengthscales[a]))
        throw std::invalid_argument("gp: lengthscales must be finite numbers > 0");
    if (!(hyper.noise_std >= 0) || !std::isfinite(hyper.noise_std))
      throw std::invalid_argument("gp: noise_std must be a finite number >= 0");
    if (prior.kind == PriorMean::Kind::Gaussian)
      for (int a = 0; a < 3; ++a)
        if (!(prior.lengthscales[a] > 0)) throw std::invalid_argument("gp: prior_mean lengthscales must be > 0");
    const auto& num = options.numerics;
    if (!(num.jitter_ratio >= 1e-15 && num.jitter_ratio <= 1) || !(num.min_pivot_ratio > 0 && num.min_pivot_ratio <= 1e6) ||
        !(num.jitter_growth > 1) || !(num.max_jitter_ratio > 0))
      throw std::invalid_argument("gp: invalid numerics options");
    if (options.budget.max_samples < 1) throw std::invalid_argument("gp: budget.max_samples must be >= 1");
  }

  void derive() {
    sigma2 = hyper.signal_std * hyper.signal_std;
    inv_l2 = hyper.lengthscales.array().square().inverse().matrix();
  }

  double base_jitter() const {
    const double sn2 = hyper.noise_std * hyper.noise_std;
    return std::max(0.0, options.numerics.jitter_ratio * sigma2 - sn2);
  }
  // Jitter after one escalation step.
  double escalated_jitter() const {
    const double sn2 = hyper.noise_std * hyper.noise_std;
    const double s2 = std::max(diag_noise(), 1e-15 * sigma2);
    return s2 * options.numerics.jitter_growth - sn2;
  }

  double kernel(const double* a, const double* b) const {
    const double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return sigma2 * std::exp(-0.5 * (d0 * d0 * inv_l2[0] + d1 * d1 * inv_l2[1] + d2 * d2 * inv_l2[2]));
  }

  // Capacity for `count` rows; preserves the first `keep` rows.
  void ensure_capacity(std::size_t count, std::size_t keep) {
    if (count <= cap) return;
    std::size_t new_cap = round_up(std::max<std::size_t>(count, cap + cap / 2 + 8), 8);
    const std::size_t budget = options.budget.max_samples;
    if (budget < std::numeric_limits<std::size_t>::max() - 16)
      new_cap = std::max(round_up(count, 8), std::min(new_cap, round_up(budget + 1, 8)));
    AlignedBuffer fresh;
    fresh.reserve(new_cap * new_cap);
    for (std::size_t i = 0; i < keep; ++i) std::memcpy(fresh.data() + i * new_cap, row(i), (i + 1) * sizeof(double));
    lbuf = std::move(fresh);
    cap = new_cap;
  }

  // z = L^-1 r and alpha = L^-T z from the current factor.
  void recompute_weights() {
    z = resid;
    detail::forward_solve_vector(lbuf.data(), cap, n(), z.data());
    alpha = z;
    detail::backward_solve_vector(lbuf.data(), cap, n(), alpha.data());
  }

  // diag(K^-1) = column sums of squares of L^-1, O(n^3): only on full refactorisations.
  void recompute_kinv_diag() {
    kinv_diag.assign(n(), 0.0);
    if (!keep_kinv_diag() || n() == 0) return;
    detail::inverse_diagonal(lbuf.data(), cap, n(), kinv_diag.data());
  }

  // Lower triangle of row i of C + s2 I (columns 0..i) into `out`.
  void kernel_row(std::size_t i, double s2, double* out) const {
    const double* x = &xs[3 * i];
    for (std::size_t j = 0; j < i; ++j) {
      const double* y = &xs[3 * j];
      const double d0 = x[0] - y[0], d1 = x[1] - y[1], d2 = x[2] - y[2];
      out[j] = -0.5 * (d0 * d0 * inv_l2[0] + d1 * d1 * inv_l2[1] + d2 * d2 * inv_l2[2]);
    }
    detail::exp_scaled(out, i, sigma2);
    out[i] = sigma2 + s2;
  }

  // Full factorisation at jitter `start_jitter`, raised until every pivot is
  // healthy (this always terminates: K + c I is diagonally dominant for c >~ n sigma^2).
  void factorize(double start_jitter) {
    const std::size_t m = n();
    jitter = start_jitter;
    ensure_capacity(m, 0);
    std::vector<double> work;
    for (;;) {
      const double s2 = diag_noise();
      for (std::size_t i = 0; i < m; ++i) kernel_row(i, s2, row(i));
      double min_pivot = std::numeric_limits<double>::infinity();
      const bool ok = detail::cholesky(lbuf.data(), cap, m, work, min_pivot);
      ++stats.refactorizations;
      if (ok && (m == 0 || min_pivot >= options.numerics.min_pivot_ratio * s2)) {
        stats.min_pivot = std::min(stats.min_pivot, min_pivot);
        break;
      }
      jitter = escalated_jitter();
      ++stats.jitter_escalations;
    }
    stats.jitter = jitter;
    recompute_weights();
    recompute_kinv_diag();
  }

  void rebuild() {
    derive();
    for (std::size_t i = 0; i < n(); ++i) resid[i] = ys[i] - prior.value_at(Eigen::Vector3d(&xs[3 * i]));
    factorize(base_jitter());
  }

  std::ptrdiff_t index_of(std::uint64_t id) const {
    for (std::size_t i = 0; i < n(); ++i)
      if (ids[i] == id) return static_cast<std::ptrdiff_t>(i);
    return -1;
  }

  std::size_t nearest(const double* p) const {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n(); ++i) {
      const double* x = &xs[3 * i];
      const double d0 = x[0] - p[0], d1 = x[1] - p[1], d2 = x[2] - p[2];
      const double d = d0 * d0 * inv_l2[0] + d1 * d1 * inv_l2[1] + d2 * d2 * inv_l2[2];
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    return best;
  }

  // Rank-one append of a sample that passed the filter.
  AddResult append(std::uint64_t id, const Eigen::Vector3d& p, double y) {
    const std::size_t m = n();
    ensure_capacity(m + 1, m);
    double* l = row(m);
    for (std::size_t i = 0; i < m; ++i) {
      const double* x = &xs[3 * i];
      const double d0 = x[0] - p[0], d1 = x[1] - p[1], d2 = x[2] - p[2];
      l[i] = -0.5 * (d0 * d0 * inv_l2[0] + d1 * d1 * inv_l2[1] + d2 * d2 * inv_l2[2]);
    }
    detail::exp_scaled(l, m, sigma2);
    detail::forward_solve_vector(lbuf.data(), cap, m, l);
    double ll = 0.0;
    for (std::size_t i = 0; i < m; ++i) ll += l[i] * l[i];
    const double s2 = diag_noise();
    const double d2 = sigma2 + s2 - ll;
    stats.last_pivot = d2;
    if (!(d2 >= options.numerics.min_pivot_ratio * s2) || !std::isfinite(d2)) {
      switch (options.numerics.duplicate_policy) {
        case DuplicatePolicy::Skip:
          ++stats.skipped;
          return AddResult::Skipped;
        case DuplicatePolicy::Merge: {
          if (m == 0) {  // cannot happen (d2 = sigma^2 + s2 > 0), but stay safe
            ++stats.skipped;
            return AddResult::Skipped;
          }
          const std::size_t i = nearest(p.data());
          const double c = counts[i];
          ys[i] = (c * ys[i] + y) / (c + 1.0);
          counts[i] += 1;
          resid[i] = ys[i] - prior.value_at(Eigen::Vector3d(&xs[3 * i]));
          recompute_weights();
          ++stats.merged;
          return AddResult::Merged;
        }
        case DuplicatePolicy::Refactor: {
          const double next = escalated_jitter();
          if (hyper.noise_std * hyper.noise_std + next > options.numerics.max_jitter_ratio * sigma2) {
            ++stats.skipped;
            return AddResult::Skipped;
          }
          ++stats.jitter_escalations;
          factorize(next);
          return append(id, p, y);
        }
      }
    }
    const double lnn = std::sqrt(d2);
    l[m] = lnn;
    stats.min_pivot = std::min(stats.min_pivot, d2);
    // diag(K^-1) before the sample enters: b = K^-1 k = L^-T l (old factor).
    if (keep_kinv_diag()) {
      std::vector<double> b(l, l + m);
      detail::backward_solve_vector(lbuf.data(), cap, m, b.data());
      for (std::size_t i = 0; i < m; ++i) kinv_diag[i] += b[i] * b[i] / d2;
      kinv_diag.push_back(1.0 / d2);
    }
    const double r = y - prior.value_at(p);
    double lz = 0.0;
    for (std::size_t i = 0; i < m; ++i) lz += l[i] * z[i];
    ids.push_back(id);
    xs.insert(xs.end(), p.data(), p.data() + 3);
    ys.push_back(y);
    counts.push_back(1);
    resid.push_back(r);
    z.push_back((r - lz) / lnn);
    alpha = z;
    detail::backward_solve_vector(lbuf.data(), cap, m + 1, alpha.data());
    ++stats.added;
    return AddResult::Added;
  }

  // Deletes sample k: drop row/column k of L, then restore the trailing
  // block with a rank-one update L33' L33'^T = L33 L33^T + v v^T, v = old L[k+1:, k].
  void remove_index(std::size_t k) {
    const std::size_t m = n();
    if (keep_kinv_diag()) {
      // K^-1 without sample k: P11 - p p^T / p_kk with p = K^-1 e_k.
      std::vector<double> p(m, 0.0);
      p[k] = 1.0;
      detail::forward_solve_vector(lbuf.data(), cap, m, p.data());
      detail::backward_solve_vector(lbuf.data(), cap, m, p.data());
      const double pkk = p[k];
      for (std::size_t i = 0; i < m; ++i) kinv_diag[i] -= p[i] * p[i] / pkk;
      kinv_diag.erase(kinv_diag.begin() + static_cast<std::ptrdiff_t>(k));
    }
    std::vector<double> v(m - k - 1);
    for (std::size_t i = k + 1; i < m; ++i) v[i - k - 1] = row(i)[k];
    for (std::size_t i = k + 1; i < m; ++i) {
      double* dst = row(i - 1);
      const double* src = row(i);
      std::memmove(dst, src, k * sizeof(double));
      std::memmove(dst + k, src + k + 1, (i - k) * sizeof(double));
    }
    // Row-oriented Givens sweep over the trailing block (rows/columns k .. m-2):
    // row a meets rotations 0 .. a-1 in order, then defines rotation a from
    // its diagonal. Four rows go through the known rotations together (four
    // independent dependency chains); the order of operations per row is
    // the same as one row at a time.
    const std::size_t t = m - 1 - k;
    std::vector<double> cs(t), sn(t);
    auto rotate = [&](double* li, double& va, std::size_t b) {
      const double lb = (li[b] + sn[b] * va) / cs[b];
      va = cs[b] * va - sn[b] * lb;
      li[b] = lb;
    };
    for (std::size_t a = 0; a < t; a += 4) {
      const std::size_t g = std::min<std::size_t>(4, t - a);
      double* li[4] = {nullptr, nullptr, nullptr, nullptr};
      double va[4] = {0.0, 0.0, 0.0, 0.0};
      for (std::size_t r = 0; r < g; ++r) {
        li[r] = row(k + a + r) + k;
        va[r] = v[a + r];
      }
      if (g == 4) {
        for (std::size_t b = 0; b < a; ++b) {
          rotate(li[0], va[0], b);
          rotate(li[1], va[1], b);
          rotate(li[2], va[2], b);
          rotate(li[3], va[3], b);
        }
      } else {
        for (std::size_t r = 0; r < g; ++r)
          for (std::size_t b = 0; b < a; ++b) rotate(li[r], va[r], b);
      }
      for (std::size_t r = 0; r < g; ++r) {
        for (std::size_t b = a; b < a + r; ++b) rotate(li[r], va[r], b);
        const double d = li[r][a + r];
        const double rr = std::sqrt(d * d + va[r] * va[r]);
        cs[a + r] = rr / d;
        sn[a + r] = va[r] / d;
        li[r][a + r] = rr;
      }
    }
    const auto kk = static_cast<std::ptrdiff_t>(k);
    ids.erase(ids.begin() + kk);
    xs.erase(xs.begin() + 3 * kk, xs.begin() + 3 * kk + 3);
    ys.erase(ys.begin() + kk);
    counts.erase(counts.begin() + kk);
    resid.erase(resid.begin() + kk);
    recompute_weights();
    ++stats.removed;
  }

  std::size_t removal_candidate() const {
    if (options.budget.removal == RemovalPolicy::Oldest || kinv_diag.size() != n()) return 0;
    // Largest [K^-1]_ii = smallest leave-one-out variance; first wins ties.
    std::size_t best = 0;
    for (std::size_t i = 1; i < n(); ++i)
      if (kinv_diag[i] > kinv_diag[best]) best = i;
    return best;
  }

  AddResult add(std::uint64_t id, const Eigen::Vector3d& p, double y) {
    switch (options.filter.check(p, y)) {
      case SampleFilter::Verdict::NonFinite: ++stats.rejected_nonfinite; return AddResult::RejectedNonFinite;
      case SampleFilter::Verdict::OutsideBox: ++stats.rejected_outside_box; return AddResult::RejectedOutsideBox;
      case SampleFilter::Verdict::OutOfRange: ++stats.rejected_out_of_range; return AddResult::RejectedOutOfRange;
      case SampleFilter::Verdict::Accept: break;
    }
    if (index_of(id) >= 0) {
      ++stats.rejected_duplicate_id;
      return AddResult::RejectedDuplicateId;
    }
    next_auto_id = std::max(next_auto_id, id + 1);
    const AddResult result = append(id, p, y);
    if (result == AddResult::Added || result == AddResult::Merged) ++version;
    while (n() > options.budget.max_samples) {
      remove_index(removal_candidate());
      ++stats.removed_by_budget;
    }
    return result;
  }

  // ---- prediction ----
  void predict(const double* pts, std::size_t count, Derivatives deriv, PointPrediction* out) const;
  void predict_chunk(const double* pts, std::size_t nc, Derivatives deriv, PointPrediction* out) const;
};

void GaussianProcess::Impl::predict(const double* pts, std::size_t count, Derivatives deriv,
                                    PointPrediction* out) const {
  for (std::size_t s = 0; s < count; s += kChunk)
    predict_chunk(pts + 3 * s, std::min(kChunk, count - s), deriv, out + s);
}

void GaussianProcess::Impl::predict_chunk(const double* pts, std::size_t nc, Derivatives deriv,
                                          PointPrediction* out) const {
  const bool grad = deriv != Derivatives::None;
  const bool hess = deriv == Derivatives::Hessian;
  const int level = hess ? 2 : (grad ? 1 : 0);
  const std::size_t m = n();
  // Stride of the n x ldk blocks: whole 64-byte lines on AVX-512 (a 20-point
  // row split across lines costs the solves ~25%), else a multiple of 4 (the
  // kernels' need). Padding columns hold k = 0 and change no other column.
  const char* kset = detail::kernel_name();
  const std::size_t lane = std::strcmp(kset, "avx512") == 0 ? 8 : 4;
  const std::size_t ldk = round_up(nc, lane);
  // Hessian right-hand sides [dk/dp_x | dk/dp_y | dk/dp_z | k | padding]: the
  // dk/dp block starts each row (aligned; alone it is what a reuse hit solves).
  const std::size_t voff = 3 * nc;
  const Eigen::Matrix3d lambda = inv_l2.asDiagonal();

  detail::PointBlock P;
  P.count = nc;
  P.ldk = ldk;
  for (std::size_t j = 0; j < kChunk; ++j) {
    const bool real = j < nc;
    P.x[j] = real ? pts[3 * j] : 0.0;
    P.y[j] = real ? pts[3 * j + 1] : 0.0;
    P.z[j] = real ? pts[3 * j + 2] : 0.0;
  }

  detail::PointSums A;   // alpha sums (mean)
  detail::PointSums Bs;  // beta sums (variance)
  alignas(64) double q[kChunk] = {};      // |L^-1 k|^2
  alignas(64) double uu[6][kChunk] = {};  // (L^-1 dk/dp)^T (L^-1 dk/dp), Hessian only

  if (m > 0) {
    Workspace& ws = workspace();
    const std::size_t ldr = round_up(voff + nc, lane);
    ws.kernel.reserve(m * ldk);
    // Growing the reuse buffer discards its contents (a larger model's call
    // may grow it between a None call and the Hessian call that would reuse it).
    if (ws.reuse.capacity() < m * ldk) ws.key.valid = false;
    ws.reuse.reserve(m * ldk);
    ws.beta.reserve(m * ldk);
    if (hess) ws.rhs.reserve(m * ldr);
    const double* L = lbuf.data();
    // v = L^-1 k of these very points and this very state already in the
    // workspace (the planner's None at a trial point, then Hessian there).
    const bool hit = g_reuse_enabled.load(std::memory_order_relaxed) && ws.key.matches(epoch, kset, m, pts, nc);
    if (hit) ++ws.hits;
    // A None solve without a hit builds k in the reuse buffer and solves in place.
    double* kern = (!grad && !hit) ? ws.reuse.data() : ws.kernel.data();
    if (kern == ws.reuse.data()) ws.key.valid = false;

    // k_ij = sigma^2 exp(e_ij); padding columns get e = -inf, i.e. k = 0
    // (exp_scaled flushes e < -300 to 0: no denormal reaches the solves).
    detail::kernel_exponents(P, xs.data(), m, inv_l2.data(), kern);
    detail::exp_scaled(kern, m * ldk, sigma2);
    detail::point_sums(level, P, xs.data(), m, kern, alpha.data(), nullptr, 0, A);

    if (!grad) {
      if (!hit) {
        detail::forward_solve(L, cap, m, kern, ldk, ldk);
        ws.key.set(epoch, kset, m, pts, nc);
      }
      detail::square_sums(P, m, ws.reuse.data(), ldk, nullptr, 0, q, nullptr);
    } else {
      // beta = K^-1 k = L^-T v, solved in a compact n x ldk block.
      double* beta = ws.beta.data();
      const double* v = nullptr;  // L^-1 k, stride ldv
      std::size_t ldv = ldk;
      if (hess) {
        // On a hit only the dk/dp columns are solved (v is in the reuse
        // buffer; the k columns stay zero and take no part).
        double* rhs = ws.rhs.data();
        detail::hessian_rhs(P, xs.data(), m, kern, inv_l2.data(), rhs, ldr, ldr, !hit);
        if (hit) {
          detail::forward_solve(L, cap, m, rhs, ldr, round_up(voff, 4));
          v = ws.reuse.data();
        } else {
          detail::forward_solve(L, cap, m, rhs, ldr, ldr);
          v = rhs + voff;
          ldv = ldr;
        }
        detail::square_sums(P, m, v, ldv, rhs, ldr, q, uu);
        for (std::size_t i = 0; i < m; ++i) {
          std::memcpy(beta + i * ldk, v + i * ldv, nc * sizeof(double));
          std::fill(beta + i * ldk + nc, beta + (i + 1) * ldk, 0.0);
        }
      } else {
        if (hit) {
          std::memcpy(beta, ws.reuse.data(), m * ldk * sizeof(double));
        } else {
          std::memcpy(beta, kern, m * ldk * sizeof(double));
          detail::forward_solve(L, cap, m, beta, ldk, ldk);
        }
        detail::square_sums(P, m, beta, ldk, nullptr, 0, q, nullptr);
      }
      detail::backward_solve(L, cap, m, beta, ldk, ldk);
      detail::point_sums(level, P, xs.data(), m, kern, nullptr, beta, ldk, Bs);
    }
  } else {
    A = detail::PointSums{};
    Bs = detail::PointSums{};
  }

  auto sym = [](const detail::PointSums& S, std::size_t j) {
    Eigen::Matrix3d h;
    h << S.s[4][j], S.s[5][j], S.s[6][j], S.s[5][j], S.s[7][j], S.s[8][j], S.s[6][j], S.s[8][j], S.s[9][j];
    return h;
  };
  for (std::size_t j = 0; j < nc; ++j) {
    const Eigen::Vector3d p(P.x[j], P.y[j], P.z[j]);
    PointPrediction& o = out[j];
    const double v = sigma2 - q[j];
    o.variance = v > 0 ? v : (std::isnan(v) ? v : 0.0);
    o.mean = prior.value_at(p) + A.s[0][j];
    o.mean_gradient.setZero();
    o.variance_gradient.setZero();
    o.mean_hessian.setZero();
    o.variance_hessian.setZero();
    if (!grad) continue;
    // dm/dp = dm0/dp - Lambda sum a_i k_i d_i;  dV/dp = 2 Lambda sum beta_i k_i d_i
    const Eigen::Vector3d a1(A.s[1][j], A.s[2][j], A.s[3][j]);
    const Eigen::Vector3d b1(Bs.s[1][j], Bs.s[2][j], Bs.s[3][j]);
    o.mean_gradient = prior.gradient(p) - a1.cwiseProduct(inv_l2);
    o.variance_gradient = 2.0 * b1.cwiseProduct(inv_l2);
    if (!hess) continue;
    // d2m/dp2 = d2m0/dp2 + Lambda S2 Lambda - S0 Lambda
    o.mean_hessian = prior.hessian(p) + lambda * sym(A, j) * lambda - A.s[0][j] * lambda;
    // d2V/dp2 = -2 [ (L^-1 J)^T (L^-1 J) + Lambda T2 Lambda - T0 Lambda ]
    Eigen::Matrix3d U;
    U << uu[0][j], uu[1][j], uu[2][j], uu[1][j], uu[3][j], uu[4][j], uu[2][j], uu[4][j], uu[5][j];
    o.variance_hessian = -2.0 * (U + lambda * sym(Bs, j) * lambda - Bs.s[0][j] * lambda);
  }
}

namespace detail {
void set_prediction_reuse(bool enabled) { g_reuse_enabled.store(enabled, std::memory_order_relaxed); }
unsigned long long prediction_reuse_hits() { return workspace().hits; }
}  // namespace detail

// ---- public API -------------------------------------------------------------

GaussianProcess::GaussianProcess() : GaussianProcess(Hyperparameters{}, PriorMean{}, GpOptions{}) {}

GaussianProcess::GaussianProcess(const Hyperparameters& hyper, const PriorMean& prior)
    : GaussianProcess(hyper, prior, GpOptions{}) {}

GaussianProcess::GaussianProcess(const Hyperparameters& hyper, const PriorMean& prior, const GpOptions& options)
    : impl_(std::make_shared<Impl>()) {
  impl_->hyper = hyper;
  impl_->prior = prior;
  impl_->options = options;
  impl_->validate();
  impl_->derive();
  impl_->jitter = impl_->base_jitter();
  impl_->stats.jitter = impl_->jitter;
}

GaussianProcess GaussianProcess::from_snapshot(const Hyperparameters& hyper, const PriorMean& prior,
                                               const GpOptions& options, const std::vector<Sample>& samples,
                                               std::uint64_t version) {
  GaussianProcess gp(hyper, prior, options);
  Impl& s = *gp.impl_;
  std::unordered_set<std::uint64_t> seen;
  for (const Sample& sample : samples) {
    if (!sample.position.allFinite() || !std::isfinite(sample.value) || sample.count < 1)
      throw std::invalid_argument("gp: snapshot sample " + std::to_string(sample.id) + " is not finite");
    if (!seen.insert(sample.id).second)
      throw std::invalid_argument("gp: snapshot has sample id " + std::to_string(sample.id) + " twice");
    s.ids.push_back(sample.id);
    s.xs.insert(s.xs.end(), sample.position.data(), sample.position.data() + 3);
    s.ys.push_back(sample.value);
    s.counts.push_back(sample.count);
    s.next_auto_id = std::max(s.next_auto_id, sample.id + 1);
  }
  s.resid.resize(s.n());
  s.rebuild();
  s.version = version;
  s.epoch = next_epoch();
  return gp;
}

const Hyperparameters& GaussianProcess::hyperparameters() const { return impl_->hyper; }
const PriorMean& GaussianProcess::prior_mean() const { return impl_->prior; }
std::size_t GaussianProcess::size() const { return impl_->n(); }
const GpOptions& GaussianProcess::options() const { return impl_->options; }
const GpStatistics& GaussianProcess::statistics() const { return impl_->stats; }
std::uint64_t GaussianProcess::version() const { return impl_->version; }

GaussianProcess::Impl& GaussianProcess::mutable_impl() {
  if (impl_.use_count() > 1) impl_ = std::make_shared<Impl>(*impl_);
  // Every mutation goes through here: a new identity for the state to be,
  // so no prediction reuse can find the old state's v (a copy keeps it).
  impl_->epoch = next_epoch();
  return *impl_;
}

void GaussianProcess::add_sample(const Eigen::Vector3d& position, double value) {
  Impl& s = mutable_impl();
  s.add(s.next_auto_id, position, value);
}

AddResult GaussianProcess::add(std::uint64_t id, const Eigen::Vector3d& position, double value) {
  return mutable_impl().add(id, position, value);
}

bool GaussianProcess::remove(std::uint64_t id) {
  const std::ptrdiff_t k = impl_->index_of(id);
  if (k < 0) return false;
  Impl& s = mutable_impl();
  s.remove_index(static_cast<std::size_t>(k));
  ++s.version;
  return true;
}

void GaussianProcess::set_hyperparameters(const Hyperparameters& hyper) {
  Impl& s = mutable_impl();
  const Hyperparameters old = s.hyper;
  s.hyper = hyper;
  try {
    s.validate();
  } catch (...) {
    s.hyper = old;
    throw;
  }
  s.rebuild();
  ++s.version;
}

void GaussianProcess::rebuild() {
  Impl& s = mutable_impl();
  s.rebuild();
  ++s.version;
}

PointPrediction GaussianProcess::predict(const Eigen::Vector3d& p, Derivatives derivatives) const {
  PointPrediction out;
  impl_->predict(p.data(), 1, derivatives, &out);
  return out;
}

void GaussianProcess::predict_batch(const Eigen::Matrix3Xd& points, Derivatives derivatives,
                                    std::vector<PointPrediction>& out) const {
  out.resize(static_cast<std::size_t>(points.cols()));
  if (points.cols() == 0) return;
  impl_->predict(points.data(), out.size(), derivatives, out.data());
}

void GaussianProcess::predict_points(const double* xyz, std::size_t count, Derivatives derivatives,
                                     PointPrediction* out) const {
  if (count == 0) return;
  impl_->predict(xyz, count, derivatives, out);
}

std::vector<Sample> GaussianProcess::samples() const {
  const Impl& s = *impl_;
  std::vector<Sample> out(s.n());
  for (std::size_t i = 0; i < s.n(); ++i) {
    out[i].id = s.ids[i];
    out[i].position = Eigen::Vector3d(&s.xs[3 * i]);
    out[i].value = s.ys[i];
    out[i].count = s.counts[i];
  }
  return out;
}

std::vector<std::uint64_t> GaussianProcess::ids() const { return impl_->ids; }

Eigen::Matrix3Xd GaussianProcess::positions() const {
  const Impl& s = *impl_;
  Eigen::Matrix3Xd X(3, static_cast<Eigen::Index>(s.n()));
  for (std::size_t i = 0; i < s.n(); ++i) X.col(static_cast<Eigen::Index>(i)) = Eigen::Vector3d(&s.xs[3 * i]);
  return X;
}

Eigen::VectorXd GaussianProcess::values() const {
  return Eigen::Map<const Eigen::VectorXd>(impl_->ys.data(), static_cast<Eigen::Index>(impl_->n()));
}

Eigen::MatrixXd GaussianProcess::cholesky_factor() const {
  const Impl& s = *impl_;
  const auto m = static_cast<Eigen::Index>(s.n());
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) L(i, j) = s.row(static_cast<std::size_t>(i))[j];
  return L;
}

Eigen::VectorXd GaussianProcess::alpha() const {
  return Eigen::Map<const Eigen::VectorXd>(impl_->alpha.data(), static_cast<Eigen::Index>(impl_->n()));
}

double GaussianProcess::diagonal() const { return impl_->diag_noise(); }

std::uint64_t GaussianProcess::state_hash() const {
  const Impl& s = *impl_;
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  };
  mix(s.ids.data(), s.ids.size() * sizeof(std::uint64_t));
  mix(s.xs.data(), s.xs.size() * sizeof(double));
  mix(s.ys.data(), s.ys.size() * sizeof(double));
  mix(s.counts.data(), s.counts.size() * sizeof(std::uint32_t));
  const double diag = s.diag_noise();
  mix(&diag, sizeof diag);
  for (std::size_t i = 0; i < s.n(); ++i) mix(s.row(i), (i + 1) * sizeof(double));
  mix(s.alpha.data(), s.alpha.size() * sizeof(double));
  return h;
}

double GaussianProcess::log_marginal_likelihood() const {
  const Impl& s = *impl_;
  double fit = 0.0, logdet = 0.0;
  for (std::size_t i = 0; i < s.n(); ++i) {
    fit += s.resid[i] * s.alpha[i];
    logdet += std::log(s.row(i)[i]);
  }
  return -0.5 * fit - logdet - 0.5 * static_cast<double>(s.n()) * std::log(2.0 * M_PI);
}

}  // namespace floe::gp
