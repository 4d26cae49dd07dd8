// Numerics study behind NumericsOptions' defaults (not a benchmark; prints a table).
//
// For a lawnmower survey (samples 10 m apart) and the paper's kernel, builds
// the model incrementally (double) and compares its predictions with a dense
// long-double solve of the same jittered system (rounding error), and the
// long-double jittered solve with the long-double un-jittered one (jitter bias).
//   gp_numerics_study [n]
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "floe/gp/gaussian_process.hpp"
#include "gp_test_support.hpp"  // test/unit/gp: lawnmower(), chla()

namespace {

using floe::gp::Derivatives;
using floe::gp::GaussianProcess;
using floe::gp::GpOptions;
using floe::gp::Hyperparameters;
using floe::gp::PriorMean;
using LMat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
using LVec = Eigen::Matrix<long double, Eigen::Dynamic, 1>;

struct LongDenseGp {
  LMat X;
  Eigen::LLT<LMat> llt;
  LVec alpha;
  Hyperparameters h;
  PriorMean prior;
  LongDenseGp(const Hyperparameters& hyper, const PriorMean& pm, const std::vector<Eigen::Vector3d>& xs,
              const std::vector<double>& ys, long double diag)
      : h(hyper), prior(pm) {
    const Eigen::Index n = static_cast<Eigen::Index>(xs.size());
    X.resize(3, n);
    for (Eigen::Index i = 0; i < n; ++i) X.col(i) = xs[i].cast<long double>();
    LMat K(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) K(i, j) = k(X.col(i), X.col(j));
    K.diagonal().array() += diag;
    llt.compute(K);
    LVec r(n);
    for (Eigen::Index i = 0; i < n; ++i) r[i] = ys[i] - prior.value_at(xs[i]);
    alpha = llt.solve(r);
  }
  long double k(const LVec& a, const LVec& b) const {
    long double e = 0;
    for (int q = 0; q < 3; ++q) {
      const long double d = (a[q] - b[q]) / h.lengthscales[q];
      e += d * d;
    }
    return (long double)h.signal_std * h.signal_std * std::exp(-0.5L * e);
  }
  void predict(const Eigen::Vector3d& p, long double& m, long double& v) const {
    const LVec pl = p.cast<long double>();
    LVec kv(X.cols());
    for (Eigen::Index i = 0; i < X.cols(); ++i) kv[i] = k(X.col(i), pl);
    m = prior.value_at(p) + kv.dot(alpha);
    v = (long double)h.signal_std * h.signal_std - kv.dot(llt.solve(kv));
  }
};

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 1000;
  const auto xs = floe::gp::test::lawnmower(n);
  std::mt19937_64 eng(1);
  std::vector<double> ys(n);
  for (std::size_t i = 0; i < n; ++i) ys[i] = floe::gp::test::chla(xs[i]) + 0.001 * ((double)(eng() >> 11) * 0x1.0p-53 - 0.5) * 3.46;
  std::vector<Eigen::Vector3d> queries;
  for (int q = 0; q < 200; ++q)
    queries.emplace_back((eng() >> 11) * 0x1.0p-53 * 300, (eng() >> 11) * 0x1.0p-53 * 300, (eng() >> 11) * 0x1.0p-53 * 30);
  for (std::size_t i = 0; i + 1 < n; i += std::max<std::size_t>(1, n / 100)) queries.push_back(0.5 * (xs[i] + xs[i + 1]));

  const PriorMean prior = floe::gp::test::paper_prior();
  std::printf("n = %zu lawnmower samples 10 m apart, sigma = 0.175, l = [125, 125, 6.3]\n", n);
  std::printf("%9s %9s %11s | %11s %11s | %11s %11s | %s\n", "sigma_n", "c", "diag/s^2", "mean err", "var err/s^2",
              "mean bias", "var bias/s2", "fallbacks (merged/skipped/escalations), min pivot/diag");
  for (double sn : {1e-3, 1e-4, 1e-5, 0.0}) {
    for (double c : {1e-15, 1e-12, 1e-10, 1e-8, 1e-6}) {
      Hyperparameters h;
      h.noise_std = sn;
      GpOptions opt;
      opt.numerics.jitter_ratio = c;
      GaussianProcess gp(h, prior, opt);
      for (std::size_t i = 0; i < n; ++i) gp.add(i, xs[i], ys[i]);
      const double s2 = h.signal_std * h.signal_std;
      const double diag = gp.diagonal();
      // The reference solves the model's samples (merges change values) with its final diagonal.
      std::vector<Eigen::Vector3d> mx;
      std::vector<double> my;
      for (const auto& s : gp.samples()) {
        mx.push_back(s.position);
        my.push_back(s.value);
      }
      const LongDenseGp ref(h, prior, mx, my, diag);
      const LongDenseGp raw(h, prior, mx, my, (long double)sn * sn);
      double em = 0, ev = 0, bm = 0, bv = 0;
      bool finite = true;
      for (const auto& q : queries) {
        const auto p = gp.predict(q, Derivatives::Gradient);
        finite = finite && std::isfinite(p.mean) && std::isfinite(p.variance) && p.mean_gradient.allFinite() &&
                 p.variance_gradient.allFinite();
        long double m, v, m0, v0;
        ref.predict(q, m, v);
        em = std::max(em, (double)std::abs(p.mean - m));
        ev = std::max(ev, (double)std::abs(p.variance - std::max(0.0L, v)) / s2);
        if (raw.llt.info() == Eigen::Success) {
          raw.predict(q, m0, v0);
          bm = std::max(bm, (double)std::abs(m - m0));
          bv = std::max(bv, (double)std::abs(v - v0) / s2);
        } else {
          bm = bv = NAN;
        }
      }
      const auto& st = gp.statistics();
      std::printf("%9.1e %9.1e %11.3e | %11.3e %11.3e | %11.3e %11.3e | %llu/%llu/%llu %.3g %s\n", sn, c, diag / s2, em,
                  ev, bm, bv, (unsigned long long)st.merged, (unsigned long long)st.skipped,
                  (unsigned long long)st.jitter_escalations, st.min_pivot / diag, finite ? "" : "NON-FINITE");
    }
  }
  return 0;
}
