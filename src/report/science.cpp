#include "floe/report/science.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <stdexcept>

#include "floe/core/error.hpp"
#include "floe/core/random.hpp"
#include "floe/gp/grid.hpp"

namespace floe::report {

namespace {

using floe::gp::GaussianProcess;
using floe::gp::Hyperparameters;
using floe::gp::PriorMean;

constexpr double kPi = 3.14159265358979323846;
constexpr double kZ95 = 1.959963984540054;  // two-sided 95 % normal quantile

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// int_a^b exp(-(t - c)^2 / L^2) dt
double gauss_integral(double a, double b, double c, double L) {
  return 0.5 * std::sqrt(kPi) * L * (std::erf((b - c) / L) - std::erf((a - c) / L));
}

// int_a^b int_a^b exp(-(t - s)^2 / (2 l^2)) dt ds, d = b - a
double kernel_double_integral(double d, double l) {
  const double r = d / (std::sqrt(2.0) * l);
  return 2.0 * (d * l * std::sqrt(kPi / 2.0) * std::erf(r) - l * l * (1.0 - std::exp(-r * r)));
}

// Linear-interpolation quantile (type 7) of a sorted sample.
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return NAN;
  const double h = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// int_{z_min}^{z_max} m0(x, y, z) dz
double prior_column_integral(const PriorMean& prior, double x, double y, double z_min, double z_max) {
  if (prior.kind == PriorMean::Kind::Constant) return prior.value * (z_max - z_min);
  const double dx = (x - prior.center[0]) / prior.lengthscales[0], dy = (y - prior.center[1]) / prior.lengthscales[1];
  return prior.amplitude * std::exp(-dx * dx - dy * dy) * gauss_integral(z_min, z_max, prior.center[2], prior.lengthscales[2]);
}

// Partial pivoted Cholesky of the posterior covariance on the points P
// (3 x m), Sigma = K_PP - V^T V with V = L^-1 K_XP given: Sigma ~ R R^T,
// R m x r, one column of Sigma formed per pivot (O(m (n + r)) each), stopping
// when the largest residual variance is <= tol or r reaches max_rank.
// `residual` gets the final residual diagonal (>= 0).
Eigen::MatrixXd pivoted_cholesky(const floe::gp::Hyperparameters& h, const Eigen::Matrix3Xd& P, const Eigen::MatrixXd& V,
                                 double tol, std::size_t max_rank, Eigen::VectorXd& residual) {
  const Eigen::Index m = P.cols();
  const double s2 = h.signal_std * h.signal_std;
  const Eigen::Array3d inv = 0.5 / h.lengthscales.array().square();
  residual.resize(m);
  for (Eigen::Index i = 0; i < m; ++i) residual[i] = std::max(0.0, s2 - (V.rows() ? V.col(i).squaredNorm() : 0.0));
  Eigen::MatrixXd R(m, std::min<Eigen::Index>(m, 64));
  std::vector<bool> pivoted(static_cast<std::size_t>(m), false);
  Eigen::Index r = 0;
  Eigen::VectorXd col(m);
  while (r < m && static_cast<std::size_t>(r) < max_rank) {
    Eigen::Index j = -1;
    double best = tol;
    for (Eigen::Index i = 0; i < m; ++i)
      if (!pivoted[static_cast<std::size_t>(i)] && residual[i] > best) {
        best = residual[i];
        j = i;
      }
    if (j < 0) break;
    if (r == R.cols()) R.conservativeResize(Eigen::NoChange, std::min<Eigen::Index>(m, 2 * R.cols()));
    for (Eigen::Index i = 0; i < m; ++i) col[i] = s2 * std::exp(-((P.col(i) - P.col(j)).array().square() * inv).sum());
    if (V.rows()) col.noalias() -= V.transpose() * V.col(j);
    if (r > 0) col.noalias() -= R.leftCols(r) * R.row(j).head(r).transpose();
    const double pivot = std::sqrt(best);
    col /= pivot;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (pivoted[static_cast<std::size_t>(i)]) {
        col[i] = 0.0;  // rounding only: the exact value is 0
      } else {
        residual[i] = std::max(0.0, residual[i] - col[i] * col[i]);
      }
    }
    col[j] = pivot;
    residual[j] = 0.0;
    pivoted[static_cast<std::size_t>(j)] = true;
    R.col(r) = col;
    ++r;
  }
  R.conservativeResize(Eigen::NoChange, r);
  return R;
}

// Kernel matrix c(X_i, P_j), n x m.
Eigen::MatrixXd cross_kernel(const Hyperparameters& h, const Eigen::Matrix3Xd& X, const Eigen::Matrix3Xd& P) {
  Eigen::MatrixXd K(X.cols(), P.cols());
  const Eigen::Array3d inv = 0.5 / h.lengthscales.array().square();
  const double s2 = h.signal_std * h.signal_std;
  for (Eigen::Index j = 0; j < P.cols(); ++j)
    for (Eigen::Index i = 0; i < X.cols(); ++i)
      K(i, j) = s2 * std::exp(-((X.col(i) - P.col(j)).array().square() * inv).sum());
  return K;
}

// Peak of the posterior mean: best cell, then projected gradient ascent in
// lengthscale-scaled coordinates (step grows on success, halves on failure).
void refine_peak(const GaussianProcess& gp, const floe::world::MissionBox& box, Eigen::Vector3d x, ScienceEstimates& e) {
  const Eigen::Vector3d l = gp.hyperparameters().lengthscales;
  auto pr = gp.predict(x, floe::gp::Derivatives::Gradient);
  double step = 0.05;  // lengthscales
  for (int it = 0; it < 20000 && step > 1e-9; ++it) {
    const Eigen::Vector3d g = pr.mean_gradient.cwiseProduct(l);  // gradient in scaled coordinates
    if (!(g.norm() > 0.0)) break;
    const Eigen::Vector3d trial = (x + step * l.cwiseProduct(g.normalized())).cwiseMax(box.min).cwiseMin(box.max);
    const auto tp = gp.predict(trial, floe::gp::Derivatives::Gradient);
    if (tp.mean > pr.mean) {
      x = trial;
      pr = tp;
      step *= 1.5;
    } else {
      step *= 0.5;
    }
  }
  e.peak_position = x;
  e.peak_value = pr.mean;
  e.peak_sd = std::sqrt(std::max(0.0, pr.variance));
}

void check(bool ok, const std::string& field, const std::string& expected, double got) {
  if (ok) return;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", got);
  throw floe::core::InputError("science: " + field + ": expected " + expected + ", got " + buf);
}

}  // namespace

void validate(const ScienceOptions& o) {
  check(std::isfinite(o.level), "level", "a finite number (mg/m^3)", o.level);
  for (int a = 0; a < 3; ++a) check(o.cells[a] >= 1 && o.cells[a] <= 2000, "cells", "integers in [1, 2000]", o.cells[a]);
  check(static_cast<double>(o.cells[0]) * o.cells[1] * o.cells[2] <= 5e6, "cells", "at most 5e6 cells in all",
        static_cast<double>(o.cells[0]) * o.cells[1] * o.cells[2]);
  check(o.draws >= 10 && o.draws <= 1000000, "draws", "an integer in [10, 1e6]", o.draws);
  check(o.interval > 0 && o.interval < 1, "interval", "a probability in (0, 1)", o.interval);
  check(o.max_joint_cells >= 1 && o.max_joint_cells <= 200000, "max_joint_cells", "an integer in [1, 200000]",
        static_cast<double>(o.max_joint_cells));
  check(o.max_rank >= 1 && o.max_rank <= 20000, "max_rank", "an integer in [1, 20000]", static_cast<double>(o.max_rank));
  check(static_cast<double>(o.max_rank) * static_cast<double>(o.max_joint_cells) <= 5e7, "max_rank * max_joint_cells",
        "at most 5e7 (the factor's doubles)", static_cast<double>(o.max_rank) * static_cast<double>(o.max_joint_cells));
  check(o.tail >= 0 && o.tail < 0.5, "tail", "a probability in [0, 0.5)", o.tail);
  check(o.peak_k > 0 && o.peak_k <= 10, "peak_k", "a number in (0, 10]", o.peak_k);
  check(o.pivot_tolerance > 0 && o.pivot_tolerance < 1, "pivot_tolerance", "a number in (0, 1)", o.pivot_tolerance);
  check(o.wrong_error > 0, "wrong_error", "a positive number (mg/m^3)", o.wrong_error);
  check(o.wrong_sd > 0, "wrong_sd", "a positive number (mg/m^3)", o.wrong_sd);
}

Eigen::Vector3d ScienceGrid::center(std::size_t index) const {
  const std::size_t nx = static_cast<std::size_t>(cells[0]), ny = static_cast<std::size_t>(cells[1]);
  return center(static_cast<int>(index % nx), static_cast<int>((index / nx) % ny), static_cast<int>(index / (nx * ny)));
}

double prior_mean_integral(const PriorMean& prior, const floe::world::MissionBox& box) {
  if (prior.kind == PriorMean::Kind::Constant) return prior.value * box.size().prod();
  double v = prior.amplitude;
  for (int a = 0; a < 3; ++a) v *= gauss_integral(box.min[a], box.max[a], prior.center[a], prior.lengthscales[a]);
  return v;
}

double field_integral(const floe::world::ChlaField& field, const floe::world::MissionBox& box) {
  double total = 0;
  for (const auto& b : field.blobs()) {
    double v = b.amplitude;
    for (int a = 0; a < 3; ++a) v *= gauss_integral(box.min[a], box.max[a], b.center[a], b.lengthscales[a]);
    total += v;
  }
  return total;
}

ScienceResult compute_science(const GaussianProcess& gp, const floe::world::MissionBox& box, const ScienceOptions& o) {
  validate(o);
  ScienceResult res;
  res.options = o;
  res.hyper = gp.hyperparameters();
  res.samples = gp.size();
  res.grid.min = box.min;
  res.grid.max = box.max;
  res.grid.cells = o.cells;
  const ScienceGrid& grid = res.grid;
  const Hyperparameters& hyper = res.hyper;
  const double s2 = hyper.signal_std * hyper.signal_std;
  const double dV = grid.cell_volume();
  const std::size_t G = grid.count();
  ScienceEstimates& e = res.estimates;

  // ---- marginal maps ----
  const Eigen::Vector3d h = grid.cell_size();
  const auto pred = floe::gp::predict_grid(gp, box.min + 0.5 * h, box.max - 0.5 * h, o.cells);
  res.mean = pred.mean;
  res.sd.resize(G);
  res.p_exceed.resize(G);
  for (std::size_t c = 0; c < G; ++c) {
    res.sd[c] = std::sqrt(std::max(0.0, pred.variance[c]));
    res.p_exceed[c] = res.sd[c] > 0 ? normal_cdf((res.mean[c] - o.level) / res.sd[c]) : (res.mean[c] >= o.level ? 1.0 : 0.0);
    e.volume_mean_m3 += res.p_exceed[c] * dV;
    if (res.mean[c] >= o.level) e.volume_plugin_m3 += dV;
  }

  // ---- model pieces for the closed forms and the joint draws ----
  const Eigen::Index n = static_cast<Eigen::Index>(gp.size());
  const Eigen::Matrix3Xd X = gp.positions();
  const Eigen::MatrixXd L = gp.cholesky_factor();
  const Eigen::VectorXd alpha = gp.alpha();
  const auto solve_L = [&](Eigen::MatrixXd& B) {
    if (n > 0) L.triangularView<Eigen::Lower>().solveInPlace(B);
  };

  // ---- inventory (closed form over the box) ----
  {
    Eigen::MatrixXd z(n, 1);
    for (Eigen::Index i = 0; i < n; ++i) {
      double v = s2;
      for (int a = 0; a < 3; ++a)
        v *= gauss_integral(box.min[a], box.max[a], X(a, i), std::sqrt(2.0) * hyper.lengthscales[a]);
      z(i, 0) = v;
    }
    double prior_var = s2;
    for (int a = 0; a < 3; ++a) prior_var *= kernel_double_integral(box.max[a] - box.min[a], hyper.lengthscales[a]);
    e.inventory_mg = prior_mean_integral(gp.prior_mean(), box) + (n > 0 ? z.col(0).dot(alpha) : 0.0);
    solve_L(z);
    e.inventory_sd_mg = std::sqrt(std::max(0.0, prior_var - (n > 0 ? z.squaredNorm() : 0.0)));
  }

  // ---- depth-integrated map (closed form in z per column) ----
  {
    const int nx = o.cells[0], ny = o.cells[1];
    const Eigen::Index ncol = static_cast<Eigen::Index>(nx) * ny;
    Eigen::MatrixXd Z(n, ncol);
    const double lz = hyper.lengthscales[2];
    Eigen::VectorXd jz(n);
    for (Eigen::Index i = 0; i < n; ++i) jz[i] = gauss_integral(box.min[2], box.max[2], X(2, i), std::sqrt(2.0) * lz);
    res.column.assign(static_cast<std::size_t>(ncol), 0.0);
    res.column_sd.assign(static_cast<std::size_t>(ncol), 0.0);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Eigen::Index c = i + static_cast<Eigen::Index>(nx) * j;
        const Eigen::Vector3d p = grid.center(i, j, 0);
        for (Eigen::Index s = 0; s < n; ++s) {
          const double dx = (p[0] - X(0, s)) / hyper.lengthscales[0], dy = (p[1] - X(1, s)) / hyper.lengthscales[1];
          Z(s, c) = s2 * std::exp(-0.5 * (dx * dx + dy * dy)) * jz[s];
        }
        res.column[static_cast<std::size_t>(c)] =
            prior_column_integral(gp.prior_mean(), p[0], p[1], box.min[2], box.max[2]) + (n > 0 ? Z.col(c).dot(alpha) : 0.0);
      }
    solve_L(Z);
    const double prior_var = s2 * kernel_double_integral(box.max[2] - box.min[2], lz);
    for (Eigen::Index c = 0; c < ncol; ++c)
      res.column_sd[static_cast<std::size_t>(c)] = std::sqrt(std::max(0.0, prior_var - (n > 0 ? Z.col(c).squaredNorm() : 0.0)));
  }

  // ---- peak of the posterior mean ----
  const std::size_t best_cell = static_cast<std::size_t>(std::max_element(res.mean.begin(), res.mean.end()) - res.mean.begin());
  refine_peak(gp, box, grid.center(best_cell), e);

  // ---- the cells drawn jointly ----
  std::vector<std::size_t> peak_cand, vol_cand;
  double lower_best = -HUGE_VAL;
  for (std::size_t c = 0; c < G; ++c) lower_best = std::max(lower_best, res.mean[c] - o.peak_k * res.sd[c]);
  for (std::size_t c = 0; c < G; ++c) {
    if (res.mean[c] + o.peak_k * res.sd[c] >= lower_best) peak_cand.push_back(c);
    if (std::min(res.p_exceed[c], 1.0 - res.p_exceed[c]) >= o.tail && res.sd[c] > 0) vol_cand.push_back(c);
  }
  e.peak_candidates = peak_cand.size();
  e.volume_candidates = vol_cand.size();
  // Likeliest maxima first (by P(f_i >= the best lower bound)), at most half
  // the cap; then the most uncertain exceedance cells. Ties broken by the cell
  // index (deterministic).
  const auto above_best = [&](std::size_t c) {
    return res.sd[c] > 0 ? normal_cdf((res.mean[c] - lower_best) / res.sd[c]) : (res.mean[c] >= lower_best ? 1.0 : 0.0);
  };
  std::stable_sort(peak_cand.begin(), peak_cand.end(), [&](std::size_t a, std::size_t b) { return above_best(a) > above_best(b); });
  std::stable_sort(vol_cand.begin(), vol_cand.end(), [&](std::size_t a, std::size_t b) {
    return std::min(res.p_exceed[a], 1 - res.p_exceed[a]) > std::min(res.p_exceed[b], 1 - res.p_exceed[b]);
  });
  std::vector<char> in_c(G, 0);
  std::vector<std::size_t> C;
  const std::size_t peak_cap = std::max<std::size_t>(1, o.max_joint_cells / 2);
  for (std::size_t q = 0; q < peak_cand.size() && C.size() < peak_cap; ++q) {
    C.push_back(peak_cand[q]);
    in_c[peak_cand[q]] = 1;
  }
  for (std::size_t q = 0; q < vol_cand.size() && C.size() < o.max_joint_cells; ++q)
    if (!in_c[vol_cand[q]]) {
      C.push_back(vol_cand[q]);
      in_c[vol_cand[q]] = 1;
    }
  std::sort(C.begin(), C.end());
  e.joint_cells = C.size();

  // Truncation bounds and the fixed part of the volume.
  double fixed_above = 0;
  double lower_c = -HUGE_VAL;
  for (const std::size_t c : C) lower_c = std::max(lower_c, res.mean[c] - o.peak_k * res.sd[c]);
  e.peak_truncation_bound = normal_cdf(-o.peak_k);
  for (std::size_t c = 0; c < G; ++c) {
    if (in_c[c]) continue;
    const double p = res.p_exceed[c];
    e.volume_truncation_bound_m3 += std::min(p, 1.0 - p) * dV;
    if (p >= 0.5) fixed_above += dV;
    e.peak_truncation_bound += res.sd[c] > 0 ? normal_cdf((res.mean[c] - lower_c) / res.sd[c]) : (res.mean[c] >= lower_c ? 1.0 : 0.0);
  }
  e.peak_truncation_bound = std::min(1.0, e.peak_truncation_bound);

  // ---- posterior covariance on C: its pivoted Cholesky factor ----
  // The points drawn: the cells of C, then the peak of the mean itself (so
  // that the draws' maximum is not limited to cell centres; not a volume cell).
  const Eigen::Index mc = static_cast<Eigen::Index>(C.size()), m = mc + 1;
  Eigen::Matrix3Xd P(3, m);
  for (Eigen::Index q = 0; q < mc; ++q) P.col(q) = grid.center(C[static_cast<std::size_t>(q)]);
  P.col(mc) = e.peak_position;
  Eigen::MatrixXd V(n, m);
  if (n > 0) {
    V = cross_kernel(hyper, X, P);
    solve_L(V);
  }
  Eigen::VectorXd residual;
  const Eigen::MatrixXd R = pivoted_cholesky(hyper, P, V, o.pivot_tolerance * s2, o.max_rank, residual);
  V.resize(0, 0);
  e.joint_rank = static_cast<std::size_t>(R.cols());
  e.residual_variance_max = residual.maxCoeff();
  double total_var = 0;
  for (const std::size_t c : C) total_var += res.sd[c] * res.sd[c];
  total_var += e.peak_sd * e.peak_sd;
  e.residual_variance_share = total_var > 0 ? residual.sum() / total_var : 0.0;
  const Eigen::VectorXd residual_sd = residual.cwiseSqrt();
  Eigen::VectorXd mean_c(m);
  for (Eigen::Index q = 0; q < mc; ++q) mean_c[q] = res.mean[C[static_cast<std::size_t>(q)]];
  mean_c[mc] = e.peak_value;

  // ---- draws, in batches; deviates in draw order (rank part, then residual part) ----
  floe::core::Rng rng(o.seed);
  std::vector<double> volumes, maxima;
  std::vector<Eigen::Vector3d> argmax;
  volumes.reserve(static_cast<std::size_t>(o.draws));
  const Eigen::Index r = R.cols();
  constexpr int kBatch = 64;
  for (int start = 0; start < o.draws; start += kBatch) {
    const int b = std::min(kBatch, o.draws - start);
    Eigen::MatrixXd Xi(r, b), Eta(m, b);
    for (int d = 0; d < b; ++d) {
      for (Eigen::Index q = 0; q < r; ++q) Xi(q, d) = rng.normal();
      for (Eigen::Index q = 0; q < m; ++q) Eta(q, d) = rng.normal();
    }
    Eigen::MatrixXd F = Eta.array().colwise() * residual_sd.array();
    F.colwise() += mean_c;
    if (r > 0) F.noalias() += R * Xi;
    for (int d = 0; d < b; ++d) {
      double v = fixed_above;
      Eigen::Index best = 0;
      for (Eigen::Index q = 0; q < m; ++q) {
        if (q < mc && F(q, d) >= o.level) v += dV;
        if (F(q, d) > F(best, d)) best = q;
      }
      volumes.push_back(v);
      maxima.push_back(F(best, d));
      argmax.push_back(P.col(best));
    }
  }
  e.volume_draw_mean_m3 = std::accumulate(volumes.begin(), volumes.end(), 0.0) / static_cast<double>(volumes.size());
  std::sort(volumes.begin(), volumes.end());
  const double lo_q = 0.5 * (1.0 - o.interval), hi_q = 1.0 - lo_q;
  e.volume_lo_m3 = quantile(volumes, lo_q);
  e.volume_hi_m3 = quantile(volumes, hi_q);
  if (!argmax.empty()) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
    for (const auto& a : argmax) sum += a;
    e.peak_draw_mean = sum / static_cast<double>(argmax.size());
    std::vector<double> radius;
    for (const auto& a : argmax) {
      sq += (a - e.peak_draw_mean).cwiseAbs2();
      radius.push_back((a - e.peak_draw_mean).norm());
    }
    e.peak_draw_sd = (sq / static_cast<double>(argmax.size())).cwiseSqrt();
    std::sort(radius.begin(), radius.end());
    e.peak_draw_radius_90_m = quantile(radius, 0.9);
    std::sort(maxima.begin(), maxima.end());
    e.peak_value_lo = quantile(maxima, lo_q);
    e.peak_value_hi = quantile(maxima, hi_q);
  }
  return res;
}

ScienceTruth truth_from_field(const floe::world::ChlaField& field, const floe::world::MissionBox& box,
                              const ScienceGrid& grid) {
  ScienceTruth t;
  t.values.resize(grid.count());
  for (std::size_t c = 0; c < grid.count(); ++c) t.values[c] = field.value(grid.center(c));
  t.column.resize(static_cast<std::size_t>(grid.cells[0]) * grid.cells[1]);
  for (int j = 0; j < grid.cells[1]; ++j)
    for (int i = 0; i < grid.cells[0]; ++i) {
      const Eigen::Vector3d p = grid.center(i, j, 0);
      double v = 0;
      for (const auto& b : field.blobs()) {
        const double dx = (p[0] - b.center[0]) / b.lengthscales[0], dy = (p[1] - b.center[1]) / b.lengthscales[1];
        v += b.amplitude * std::exp(-dx * dx - dy * dy) * gauss_integral(box.min[2], box.max[2], b.center[2], b.lengthscales[2]);
      }
      t.column[i + static_cast<std::size_t>(grid.cells[0]) * j] = v;
    }
  t.inventory_mg = field_integral(field, box);
  const auto peak = floe::world::locate_maximum(field, box, 2.0);
  t.peak_position = peak.position;
  t.peak_value = peak.value;
  return t;
}

TruthMetrics compare_with_truth(const ScienceResult& res, const ScienceTruth& truth) {
  if (truth.values.size() != res.mean.size())
    throw std::invalid_argument("compare_with_truth: the truth has " + std::to_string(truth.values.size()) +
                                " cells, the grid " + std::to_string(res.mean.size()));
  const ScienceOptions& o = res.options;
  const double level = o.level;
  const double var_floor = 1e-12 * res.hyper.signal_std * res.hyper.signal_std;
  TruthMetrics m;
  double se = 0, se_hot = 0, sse = 0, nlpd = 0;
  std::size_t cover = 0, cover_hot = 0, wrong = 0, tp = 0, fp = 0, fn = 0;
  const double dV = res.grid.cell_volume();
  for (std::size_t c = 0; c < res.mean.size(); ++c) {
    const double t = truth.values[c], err = res.mean[c] - t, s = res.sd[c];
    const double var = std::max(s * s, var_floor);
    const bool hot = t >= level, est = res.mean[c] >= level;
    ++m.cells;
    se += err * err;
    sse += err * err / var;
    nlpd += 0.5 * std::log(2 * kPi * var) + 0.5 * err * err / var;
    const bool inside = std::abs(err) <= kZ95 * std::sqrt(var);
    cover += inside;
    if (std::abs(err) > o.wrong_error && s < o.wrong_sd) ++wrong;
    if (hot) {
      ++m.hotspot_cells;
      se_hot += err * err;
      cover_hot += inside;
      m.volume_true_m3 += dV;
    }
    tp += hot && est;
    fp += !hot && est;
    fn += hot && !est;
  }
  const double N = static_cast<double>(m.cells), Nh = static_cast<double>(m.hotspot_cells);
  m.rmse_box = std::sqrt(se / N);
  m.rmse_hotspot = m.hotspot_cells ? std::sqrt(se_hot / Nh) : NAN;
  m.coverage95_box = static_cast<double>(cover) / N;
  m.coverage95_hotspot = m.hotspot_cells ? static_cast<double>(cover_hot) / Nh : NAN;
  m.msse = sse / N;
  m.nlpd = nlpd / N;
  m.confidently_wrong = static_cast<double>(wrong) / N;
  const double uni = static_cast<double>(tp + fp + fn);
  m.iou = uni > 0 ? static_cast<double>(tp) / uni : NAN;
  m.f1 = uni > 0 ? 2.0 * static_cast<double>(tp) / (2.0 * static_cast<double>(tp) + static_cast<double>(fp + fn)) : NAN;
  const ScienceEstimates& e = res.estimates;
  m.volume_error_rel = m.volume_true_m3 > 0 ? (e.volume_mean_m3 - m.volume_true_m3) / m.volume_true_m3 : NAN;
  m.volume_truth_in_interval = e.volume_lo_m3 <= m.volume_true_m3 && m.volume_true_m3 <= e.volume_hi_m3;
  m.inventory_true_mg = truth.inventory_mg;
  m.inventory_error_rel = truth.inventory_mg != 0 ? (e.inventory_mg - truth.inventory_mg) / truth.inventory_mg : NAN;
  m.inventory_z = e.inventory_sd_mg > 0 ? (e.inventory_mg - truth.inventory_mg) / e.inventory_sd_mg : NAN;
  m.peak_location_error_m = (e.peak_position - truth.peak_position).norm();
  m.peak_depth_error_m = e.peak_position[2] - truth.peak_position[2];
  m.peak_value_error = e.peak_value - truth.peak_value;
  return m;
}

namespace {
std::vector<double> vec3(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }
}  // namespace

void write_science_json(floe::core::JsonWriter& w, const ScienceResult& res, const TruthMetrics* t) {
  const ScienceEstimates& e = res.estimates;
  const ScienceOptions& o = res.options;
  w.key("science").begin_object();
  w.key("hyperparameters").begin_object();
  w.field("signal_std", res.hyper.signal_std).field("lengthscales", vec3(res.hyper.lengthscales));
  w.field("noise_std", res.hyper.noise_std).end_object();
  w.field("samples", res.samples);
  w.field("level", o.level);
  w.key("grid").begin_object();
  w.field("min", vec3(res.grid.min)).field("max", vec3(res.grid.max));
  w.field("cells", std::vector<double>{static_cast<double>(o.cells[0]), static_cast<double>(o.cells[1]),
                                       static_cast<double>(o.cells[2])});
  w.field("cell_size_m", vec3(res.grid.cell_size())).end_object();
  w.key("volume").begin_object();
  w.field("mean_m3", e.volume_mean_m3).field("plugin_m3", e.volume_plugin_m3);
  w.field("interval", o.interval).field("lo_m3", e.volume_lo_m3).field("hi_m3", e.volume_hi_m3);
  w.field("draw_mean_m3", e.volume_draw_mean_m3).field("truncation_bound_m3", e.volume_truncation_bound_m3);
  w.end_object();
  w.key("inventory").begin_object();
  w.field("mean_mg", e.inventory_mg).field("sd_mg", e.inventory_sd_mg).field("column_map", std::string("science_column.csv"));
  w.end_object();
  w.key("peak").begin_object();
  w.field("position_m", vec3(e.peak_position)).field("depth_m", e.peak_position[2]);
  w.field("value", e.peak_value).field("sd", e.peak_sd);
  w.field("draw_argmax_mean_m", vec3(e.peak_draw_mean)).field("draw_argmax_sd_m", vec3(e.peak_draw_sd));
  w.field("draw_argmax_radius90_m", e.peak_draw_radius_90_m);
  w.field("draw_max_lo", e.peak_value_lo).field("draw_max_hi", e.peak_value_hi);
  w.field("truncation_bound", e.peak_truncation_bound).end_object();
  w.key("draws").begin_object();
  w.field("count", o.draws).field("seed", static_cast<std::int64_t>(o.seed));
  w.field("joint_cells", e.joint_cells).field("rank", e.joint_rank);
  w.field("volume_candidates", e.volume_candidates).field("peak_candidates", e.peak_candidates);
  w.field("residual_variance_max", e.residual_variance_max).field("residual_variance_share", e.residual_variance_share);
  w.field("max_joint_cells", o.max_joint_cells).field("max_rank", o.max_rank);
  w.field("tail", o.tail).field("peak_k", o.peak_k).field("pivot_tolerance", o.pivot_tolerance);
  w.end_object();
  w.field("exceedance_map", std::string("science_map.csv"));
  if (t) {
    w.key("truth").begin_object();
    w.field("cells", t->cells).field("hotspot_cells", t->hotspot_cells);
    w.field("rmse_box", t->rmse_box).field("rmse_hotspot", t->rmse_hotspot);
    w.field("coverage95_box", t->coverage95_box).field("coverage95_hotspot", t->coverage95_hotspot);
    w.field("msse", t->msse).field("nlpd", t->nlpd);
    w.field("confidently_wrong", t->confidently_wrong);
    w.field("iou", t->iou).field("f1", t->f1);
    w.field("volume_true_m3", t->volume_true_m3).field("volume_error_rel", t->volume_error_rel);
    w.field("volume_truth_in_interval", t->volume_truth_in_interval);
    w.field("inventory_true_mg", t->inventory_true_mg).field("inventory_error_rel", t->inventory_error_rel);
    w.field("inventory_z", t->inventory_z);
    w.field("peak_location_error_m", t->peak_location_error_m).field("peak_depth_error_m", t->peak_depth_error_m);
    w.field("peak_value_error", t->peak_value_error);
    w.end_object();
  }
  w.end_object();
}

void write_science_csvs(const std::string& dir, const ScienceResult& res, const ScienceTruth* truth) {
  namespace fs = std::filesystem;
  const bool with_truth = truth && truth->values.size() == res.mean.size();
  const fs::path map_path = fs::path(dir) / "science_map.csv";
  std::ofstream map(map_path);
  if (!map) throw std::runtime_error(map_path.string() + ": cannot write");
  map << (with_truth ? "x,y,z,mean,sd,p_exceed,true\n" : "x,y,z,mean,sd,p_exceed\n");
  char row[192];
  for (std::size_t c = 0; c < res.mean.size(); ++c) {
    const Eigen::Vector3d p = res.grid.center(c);
    int len = std::snprintf(row, sizeof row, "%.6g,%.6g,%.6g,%.9g,%.9g,%.9g", p[0], p[1], p[2], res.mean[c], res.sd[c],
                            res.p_exceed[c]);
    if (with_truth) len += std::snprintf(row + len, sizeof row - static_cast<std::size_t>(len), ",%.9g", truth->values[c]);
    map << row << '\n';
  }
  const fs::path col_path = fs::path(dir) / "science_column.csv";
  std::ofstream col(col_path);
  if (!col) throw std::runtime_error(col_path.string() + ": cannot write");
  const bool col_truth = truth && truth->column.size() == res.column.size();
  col << (col_truth ? "x,y,column_mg_m2,column_sd_mg_m2,true_column_mg_m2\n" : "x,y,column_mg_m2,column_sd_mg_m2\n");
  for (int j = 0; j < res.grid.cells[1]; ++j)
    for (int i = 0; i < res.grid.cells[0]; ++i) {
      const std::size_t c = i + static_cast<std::size_t>(res.grid.cells[0]) * j;
      const Eigen::Vector3d p = res.grid.center(i, j, 0);
      int len = std::snprintf(row, sizeof row, "%.6g,%.6g,%.9g,%.9g", p[0], p[1], res.column[c], res.column_sd[c]);
      if (col_truth) len += std::snprintf(row + len, sizeof row - static_cast<std::size_t>(len), ",%.9g", truth->column[c]);
      col << row << '\n';
    }
  if (!map || !col) throw std::runtime_error(dir + ": writing the science CSVs failed");
}

}  // namespace floe::report
