// Survey products (report/science.hpp) against dense references built here
// from scratch: Gauss-Legendre quadrature of an explicitly assembled
// posterior for the inventory, brute-force joint sampling of the full grid
// posterior for the volume, and calibration on truths drawn from the prior.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "floe/core/error.hpp"
#include "floe/core/random.hpp"
#include "floe/report/science.hpp"

namespace {

using floe::gp::GaussianProcess;
using floe::gp::Hyperparameters;
using floe::gp::PriorMean;
using floe::report::ScienceOptions;
using floe::world::MissionBox;

// Gauss-Legendre nodes and weights on [a, b] (Golub-Welsch).
void gauss_legendre(int k, double a, double b, std::vector<double>& x, std::vector<double>& w) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(k, k);
  for (int i = 1; i < k; ++i) J(i, i - 1) = J(i - 1, i) = i / std::sqrt(4.0 * i * i - 1.0);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
  x.resize(k);
  w.resize(k);
  for (int i = 0; i < k; ++i) {
    x[i] = 0.5 * (a + b) + 0.5 * (b - a) * es.eigenvalues()[i];
    w[i] = (b - a) * es.eigenvectors()(0, i) * es.eigenvectors()(0, i);
  }
}

// The dense posterior of `gp` at points P (3 x m), assembled from the kernel.
struct DensePosterior {
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
};
DensePosterior dense_posterior(const GaussianProcess& gp, const Eigen::Matrix3Xd& P) {
  const Hyperparameters& h = gp.hyperparameters();
  const Eigen::Matrix3Xd X = gp.positions();
  const Eigen::VectorXd y = gp.values();
  const Eigen::Index n = X.cols(), m = P.cols();
  Eigen::MatrixXd K(n, n), Kxp(n, m), Kpp(m, m);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) K(i, j) = floe::gp::se_ard_kernel(h, X.col(i), X.col(j)) + (i == j ? gp.diagonal() : 0.0);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < m; ++j) Kxp(i, j) = floe::gp::se_ard_kernel(h, X.col(i), P.col(j));
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j) Kpp(i, j) = floe::gp::se_ard_kernel(h, P.col(i), P.col(j));
  Eigen::VectorXd r(n);
  for (Eigen::Index i = 0; i < n; ++i) r[i] = y[i] - gp.prior_mean().value_at(X.col(i));
  const Eigen::LLT<Eigen::MatrixXd> llt(K);
  DensePosterior d;
  d.mean.resize(m);
  const Eigen::VectorXd a = llt.solve(r);
  for (Eigen::Index j = 0; j < m; ++j) d.mean[j] = gp.prior_mean().value_at(P.col(j)) + Kxp.col(j).dot(a);
  d.cov = Kpp - Kxp.transpose() * llt.solve(Kxp);
  return d;
}

// A small model: box 40 x 30 x 6 m, 20 samples of a bump, Gaussian prior mean.
MissionBox small_box() {
  MissionBox b;
  b.min = Eigen::Vector3d(0, 0, 0);
  b.max = Eigen::Vector3d(40, 30, 6);
  return b;
}
GaussianProcess small_model(double level_offset = 0.0) {
  Hyperparameters h;
  h.signal_std = 0.4;
  h.lengthscales = Eigen::Vector3d(9, 7, 1.8);
  h.noise_std = 0.02;
  PriorMean prior;
  prior.kind = PriorMean::Kind::Gaussian;
  prior.amplitude = 0.5;
  prior.center = Eigen::Vector3d(20, 15, 3);
  prior.lengthscales = Eigen::Vector3d(15, 12, 3);
  GaussianProcess gp(h, prior);
  floe::core::Rng rng(7);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d p(40 * rng.uniform(), 30 * rng.uniform(), 6 * rng.uniform());
    const double v = level_offset + 1.2 * std::exp(-std::pow((p[0] - 25) / 10, 2) - std::pow((p[1] - 12) / 8, 2) -
                                                   std::pow((p[2] - 3) / 2, 2));
    gp.add_sample(p, v);
  }
  return gp;
}

TEST(Science, InventoryAndColumnsMatchGaussLegendreOnTheDensePosterior) {
  const GaussianProcess gp = small_model();
  const MissionBox box = small_box();
  ScienceOptions o;
  o.cells = Eigen::Vector3i(8, 6, 3);
  o.draws = 10;
  const auto res = floe::report::compute_science(gp, box, o);

  std::vector<double> gx, wx, gy, wy, gz, wz;
  gauss_legendre(14, box.min[0], box.max[0], gx, wx);
  gauss_legendre(14, box.min[1], box.max[1], gy, wy);
  gauss_legendre(10, box.min[2], box.max[2], gz, wz);
  Eigen::Matrix3Xd P(3, 14 * 14 * 10);
  Eigen::VectorXd w(P.cols());
  Eigen::Index c = 0;
  for (int i = 0; i < 14; ++i)
    for (int j = 0; j < 14; ++j)
      for (int k = 0; k < 10; ++k) {
        P.col(c) = Eigen::Vector3d(gx[i], gy[j], gz[k]);
        w[c++] = wx[i] * wy[j] * wz[k];
      }
  const DensePosterior d = dense_posterior(gp, P);
  const double ref_mean = w.dot(d.mean), ref_sd = std::sqrt(w.dot(d.cov * w));
  EXPECT_NEAR(res.estimates.inventory_mg, ref_mean, 1e-6 * std::abs(ref_mean));
  EXPECT_NEAR(res.estimates.inventory_sd_mg, ref_sd, 1e-5 * ref_sd);
  EXPECT_GT(ref_sd, 1.0);  // the box is not fully observed: the sd is material

  // One water column (cell (5, 2)): int f dz by GL in z.
  const Eigen::Vector3d centre = res.grid.center(5, 2, 0);
  Eigen::Matrix3Xd Q(3, 10);
  for (int k = 0; k < 10; ++k) Q.col(k) = Eigen::Vector3d(centre[0], centre[1], gz[k]);
  const DensePosterior dc = dense_posterior(gp, Q);
  const Eigen::Map<const Eigen::VectorXd> wzv(wz.data(), 10);
  const std::size_t col = 5 + 8 * 2;
  EXPECT_NEAR(res.column[col], wzv.dot(dc.mean), 1e-7 * std::abs(res.column[col]) + 1e-12);
  EXPECT_NEAR(res.column_sd[col], std::sqrt(wzv.dot(dc.cov * wzv)), 1e-6 * res.column_sd[col] + 1e-9);
}

TEST(Science, FieldIntegralMatchesAFineMidpointSum) {
  const floe::world::ChlaField field = floe::world::ChlaField::paper();
  const MissionBox box;  // 300 x 300 x 30
  double sum = 0;
  const double hx = 2.0, hz = 0.25;
  for (double x = hx / 2; x < 300; x += hx)
    for (double y = hx / 2; y < 300; y += hx)
      for (double z = hz / 2; z < 30; z += hz) sum += field.value({x, y, z});
  sum *= hx * hx * hz;
  EXPECT_NEAR(floe::report::field_integral(field, box), sum, 1e-4 * sum);
}

// Reference: every cell of the grid drawn jointly (eigendecomposition of the
// full dense posterior covariance), many draws.
struct VolumeReference {
  double mean = 0, lo = 0, hi = 0;
};
VolumeReference brute_force_volume(const GaussianProcess& gp, const floe::report::ScienceGrid& grid, double level,
                                   int draws) {
  Eigen::Matrix3Xd P(3, static_cast<Eigen::Index>(grid.count()));
  for (std::size_t c = 0; c < grid.count(); ++c) P.col(static_cast<Eigen::Index>(c)) = grid.center(c);
  const DensePosterior d = dense_posterior(gp, P);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(d.cov);
  const Eigen::MatrixXd A = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  std::mt19937_64 engine(12345);
  std::normal_distribution<double> normal;
  std::vector<double> v;
  Eigen::VectorXd xi(P.cols());
  for (int s = 0; s < draws; ++s) {
    for (Eigen::Index i = 0; i < xi.size(); ++i) xi[i] = normal(engine);
    const Eigen::VectorXd f = d.mean + A * xi;
    v.push_back(static_cast<double>((f.array() >= level).count()) * grid.cell_volume());
  }
  std::sort(v.begin(), v.end());
  VolumeReference r;
  for (double x : v) r.mean += x / draws;
  r.lo = v[static_cast<std::size_t>(0.05 * (draws - 1))];
  r.hi = v[static_cast<std::size_t>(0.95 * (draws - 1))];
  return r;
}

TEST(Science, VolumeMatchesBruteForcePosteriorSampling) {
  const GaussianProcess gp = small_model();
  const MissionBox box = small_box();
  ScienceOptions o;
  o.level = 0.6;
  o.cells = Eigen::Vector3i(10, 8, 4);  // 320 cells, 4 x 3.75 x 1.5 m
  o.draws = 4000;
  const auto res = floe::report::compute_science(gp, box, o);
  const auto& e = res.estimates;
  const VolumeReference ref = brute_force_volume(gp, res.grid, o.level, 20000);
  const double dV = res.grid.cell_volume();
  ASSERT_GT(ref.hi - ref.lo, 4 * dV);  // a real spread to compare
  // E[V] is exact; the brute-force mean has a Monte Carlo error ~ (hi - lo) / 3.3 / sqrt(20000).
  EXPECT_NEAR(e.volume_mean_m3, ref.mean, 0.01 * (ref.hi - ref.lo) + 1e-9);
  EXPECT_NEAR(e.volume_draw_mean_m3, ref.mean, 0.03 * (ref.hi - ref.lo));
  EXPECT_NEAR(e.volume_lo_m3, ref.lo, 0.06 * (ref.hi - ref.lo) + dV);
  EXPECT_NEAR(e.volume_hi_m3, ref.hi, 0.06 * (ref.hi - ref.lo) + dV);
  EXPECT_LE(e.volume_truncation_bound_m3, 1e-4 * dV * res.grid.count());

  // A cap that forces truncation: the interval moves by no more than the
  // reported bound (plus the Monte Carlo tolerance).
  ScienceOptions capped = o;
  capped.max_joint_cells = 40;
  const auto rc = floe::report::compute_science(gp, box, capped);
  EXPECT_EQ(rc.estimates.joint_cells, 40u);
  EXPECT_GT(rc.estimates.volume_truncation_bound_m3, 0.0);
  EXPECT_NEAR(rc.estimates.volume_draw_mean_m3, ref.mean,
              rc.estimates.volume_truncation_bound_m3 + 0.03 * (ref.hi - ref.lo));

  // Uncapped, the factor is exact to the tolerance; a rank cap shows in the residual.
  EXPECT_LT(e.residual_variance_share, 1e-8);
  ScienceOptions low = o;
  low.max_rank = 5;
  const auto rl = floe::report::compute_science(gp, box, low);
  EXPECT_EQ(rl.estimates.joint_rank, 5u);
  EXPECT_GT(rl.estimates.residual_variance_share, 0.01);
}

TEST(Science, SameSeedSameResultsOtherSeedOtherDraws) {
  const GaussianProcess gp = small_model();
  ScienceOptions o;
  o.level = 0.6;
  o.cells = Eigen::Vector3i(10, 8, 4);
  o.draws = 300;
  const auto a = floe::report::compute_science(gp, small_box(), o);
  const auto b = floe::report::compute_science(gp, small_box(), o);
  EXPECT_EQ(a.estimates.volume_lo_m3, b.estimates.volume_lo_m3);
  EXPECT_EQ(a.estimates.volume_hi_m3, b.estimates.volume_hi_m3);
  EXPECT_EQ(a.estimates.volume_draw_mean_m3, b.estimates.volume_draw_mean_m3);
  EXPECT_EQ(a.estimates.peak_value_lo, b.estimates.peak_value_lo);
  EXPECT_EQ(a.estimates.peak_draw_mean, b.estimates.peak_draw_mean);
  o.seed = 2;
  const auto c = floe::report::compute_science(gp, small_box(), o);
  EXPECT_NE(a.estimates.peak_value_lo, c.estimates.peak_value_lo);
  EXPECT_EQ(a.estimates.volume_mean_m3, c.estimates.volume_mean_m3);  // exact, no draws
}

// Truth drawn from the prior (jointly with its exact box integral), noisy
// samples of it, the posterior's answers: their intervals must cover the
// truth at their nominal rates.
TEST(Science, EstimatesAreCalibratedWhenTheTruthIsAPriorDraw) {
  MissionBox box;
  box.min = Eigen::Vector3d(0, 0, 0);
  box.max = Eigen::Vector3d(30, 30, 4);
  Hyperparameters h;
  h.signal_std = 1.0;
  h.lengthscales = Eigen::Vector3d(6, 6, 2);
  h.noise_std = 0.05;
  PriorMean prior;  // constant 0
  ScienceOptions o;
  o.level = 1.0;
  o.cells = Eigen::Vector3i(10, 10, 2);
  o.draws = 400;
  floe::report::ScienceGrid grid;
  grid.min = box.min;
  grid.max = box.max;
  grid.cells = o.cells;
  const Eigen::Index G = static_cast<Eigen::Index>(grid.count());

  // Joint prior covariance of (f at the cell centres, int_box f), the
  // integral's row by Gauss-Legendre (10 nodes per axis; exact to ~1e-9 here).
  std::vector<double> gx, wx, gz, wz;
  gauss_legendre(16, 0, 30, gx, wx);
  gauss_legendre(8, 0, 4, gz, wz);
  Eigen::MatrixXd S(G + 1, G + 1);
  for (Eigen::Index i = 0; i < G; ++i)
    for (Eigen::Index j = 0; j < G; ++j)
      S(i, j) = floe::gp::se_ard_kernel(h, grid.center(static_cast<std::size_t>(i)), grid.center(static_cast<std::size_t>(j)));
  auto k1 = [&](double a, double b, double l) { return std::exp(-0.5 * (a - b) * (a - b) / (l * l)); };
  for (Eigen::Index i = 0; i < G; ++i) {
    const Eigen::Vector3d c = grid.center(static_cast<std::size_t>(i));
    double ix = 0, iy = 0, iz = 0;
    for (std::size_t q = 0; q < gx.size(); ++q) {
      ix += wx[q] * k1(gx[q], c[0], 6);
      iy += wx[q] * k1(gx[q], c[1], 6);
    }
    for (std::size_t q = 0; q < gz.size(); ++q) iz += wz[q] * k1(gz[q], c[2], 2);
    S(i, G) = S(G, i) = ix * iy * iz;
  }
  double ixx = 0, izz = 0;
  for (std::size_t p = 0; p < gx.size(); ++p)
    for (std::size_t q = 0; q < gx.size(); ++q) ixx += wx[p] * wx[q] * k1(gx[p], gx[q], 6);
  for (std::size_t p = 0; p < gz.size(); ++p)
    for (std::size_t q = 0; q < gz.size(); ++q) izz += wz[p] * wz[q] * k1(gz[p], gz[q], 2);
  S(G, G) = ixx * ixx * izz;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  const Eigen::MatrixXd A = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();

  floe::core::Rng rng(99);
  const int replicates = 200;
  int inv_in = 0, vol_in = 0, peak_in = 0, vol_runs = 0;
  double cover = 0, cover_n = 0, msse = 0;
  for (int r = 0; r < replicates; ++r) {
    Eigen::VectorXd xi(G + 1);
    for (Eigen::Index i = 0; i <= G; ++i) xi[i] = rng.normal();
    const Eigen::VectorXd f = A * xi;
    GaussianProcess gp(h, prior);
    for (int s = 0; s < 12; ++s) {  // samples at 12 random cell centres
      const std::size_t c = static_cast<std::size_t>(rng.uniform() * static_cast<double>(G));
      gp.add_sample(grid.center(c), f[static_cast<Eigen::Index>(c)] + h.noise_std * rng.normal());
    }
    o.seed = static_cast<std::uint64_t>(r + 1);
    const auto res = floe::report::compute_science(gp, box, o);
    floe::report::ScienceTruth truth;
    truth.values.assign(f.data(), f.data() + G);
    truth.inventory_mg = f[G];
    const Eigen::Index best = static_cast<Eigen::Index>(std::max_element(truth.values.begin(), truth.values.end()) - truth.values.begin());
    truth.peak_position = grid.center(static_cast<std::size_t>(best));
    truth.peak_value = f[best];
    const auto m = floe::report::compare_with_truth(res, truth);
    inv_in += std::abs(m.inventory_z) <= 1.645;
    if (res.estimates.volume_hi_m3 > res.estimates.volume_lo_m3 || m.volume_true_m3 > 0) {
      ++vol_runs;
      vol_in += m.volume_truth_in_interval;
    }
    peak_in += res.estimates.peak_value_lo <= truth.peak_value && truth.peak_value <= res.estimates.peak_value_hi;
    cover += m.coverage95_box * static_cast<double>(m.cells);
    cover_n += static_cast<double>(m.cells);
    msse += m.msse / replicates;
  }
  // Nominal 90 %: 200 replicates give a binomial sd of 2.1 %.
  EXPECT_GE(inv_in, 0.83 * replicates);
  EXPECT_LE(inv_in, 0.97 * replicates);
  ASSERT_GT(vol_runs, replicates / 2);
  EXPECT_GE(vol_in, 0.83 * vol_runs);
  EXPECT_LE(vol_in, 0.99 * vol_runs);  // discrete volumes: inclusive quantiles may cover a little more
  EXPECT_GE(peak_in, 0.83 * replicates);
  EXPECT_LE(peak_in, 0.99 * replicates);
  EXPECT_NEAR(cover / cover_n, 0.95, 0.02);
  EXPECT_NEAR(msse, 1.0, 0.15);
}

TEST(Science, TruthMetricDefinitions) {
  const GaussianProcess gp = small_model();
  const MissionBox box = small_box();
  ScienceOptions o;
  o.level = 0.6;
  o.cells = Eigen::Vector3i(10, 8, 4);
  o.draws = 20;
  const auto res = floe::report::compute_science(gp, box, o);
  floe::report::ScienceTruth truth;
  truth.values = res.mean;  // a truth equal to the map
  truth.inventory_mg = res.estimates.inventory_mg;
  truth.peak_position = res.estimates.peak_position;
  auto m = floe::report::compare_with_truth(res, truth);
  EXPECT_DOUBLE_EQ(m.coverage95_box, 1.0);
  EXPECT_DOUBLE_EQ(m.msse, 0.0);
  EXPECT_DOUBLE_EQ(m.confidently_wrong, 0.0);
  EXPECT_DOUBLE_EQ(m.iou, 1.0);
  EXPECT_DOUBLE_EQ(m.f1, 1.0);
  EXPECT_DOUBLE_EQ(m.rmse_box, 0.0);
  EXPECT_DOUBLE_EQ(m.peak_location_error_m, 0.0);
  EXPECT_DOUBLE_EQ(m.inventory_z, 0.0);
  EXPECT_NEAR(m.volume_true_m3, res.estimates.volume_plugin_m3, 1e-9);

  // Shift the truth by 0.6 mg/m^3: confidently wrong wherever the sd < 0.1.
  std::size_t sure = 0;
  for (std::size_t c = 0; c < truth.values.size(); ++c) {
    truth.values[c] += 0.6;
    sure += res.sd[c] < 0.1;
  }
  m = floe::report::compare_with_truth(res, truth);
  ASSERT_GT(sure, 0u);
  EXPECT_DOUBLE_EQ(m.confidently_wrong, static_cast<double>(sure) / static_cast<double>(truth.values.size()));
  EXPECT_NEAR(m.rmse_box, 0.6, 1e-12);
  EXPECT_LT(m.iou, 1.0);
}

TEST(Science, ExceedanceVolumeAndPeakOfAClearBump) {
  // Dense samples of a bump well above the level: the map is sure, the draws agree.
  Hyperparameters h;
  h.signal_std = 1.0;
  h.lengthscales = Eigen::Vector3d(8, 8, 2) / std::sqrt(2.0);  // the bump's own shape
  h.noise_std = 0.01;
  GaussianProcess gp(h, PriorMean{});
  auto bump = [](const Eigen::Vector3d& p) {
    return 2.0 * std::exp(-std::pow((p[0] - 22) / 8, 2) - std::pow((p[1] - 14) / 8, 2) - std::pow((p[2] - 3) / 2, 2));
  };
  for (double x = 1; x < 40; x += 3)
    for (double y = 1; y < 30; y += 3)
      for (double z = 0.5; z < 6; z += 1.0) gp.add_sample({x, y, z}, bump({x, y, z}));
  ScienceOptions o;
  o.level = 1.0;
  o.cells = Eigen::Vector3i(20, 15, 6);
  o.draws = 200;
  const auto res = floe::report::compute_science(gp, small_box(), o);
  const auto& e = res.estimates;
  EXPECT_NEAR(e.peak_position[0], 22, 0.3);
  EXPECT_NEAR(e.peak_position[1], 14, 0.3);
  EXPECT_NEAR(e.peak_position[2], 3, 0.1);
  EXPECT_NEAR(e.peak_value, 2.0, 0.02);
  EXPECT_LT(e.peak_draw_radius_90_m, 3.0);
  const double dV = res.grid.cell_volume();  // a sure map: the draws agree to a few cells
  EXPECT_LE(e.volume_lo_m3, e.volume_mean_m3 + dV);
  EXPECT_GE(e.volume_hi_m3, e.volume_mean_m3 - dV);
  EXPECT_LE(e.volume_hi_m3 - e.volume_lo_m3, 4 * dV);
  EXPECT_NEAR(e.volume_mean_m3, e.volume_plugin_m3, 0.05 * e.volume_plugin_m3);
  // The column map integrates to the inventory (midpoint in x, y).
  double total = 0;
  for (double c : res.column) total += c;
  total *= res.grid.cell_size()[0] * res.grid.cell_size()[1];
  EXPECT_NEAR(total, e.inventory_mg, 0.01 * e.inventory_mg);
}

TEST(Science, BadOptionsNameTheField) {
  ScienceOptions o;
  o.draws = 1;
  try {
    floe::report::validate(o);
    FAIL() << "no error";
  } catch (const floe::core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("draws"), std::string::npos) << e.what();
  }
  o = ScienceOptions{};
  o.cells = Eigen::Vector3i(0, 4, 4);
  EXPECT_THROW(floe::report::validate(o), floe::core::InputError);
  o = ScienceOptions{};
  o.interval = 1.0;
  EXPECT_THROW(floe::report::validate(o), floe::core::InputError);
}

}  // namespace

namespace {

TEST(Science, WithoutSamplesTheAnswersAreThePriors) {
  Hyperparameters h;
  h.signal_std = 0.3;
  h.lengthscales = Eigen::Vector3d(10, 8, 2);
  PriorMean prior;
  prior.kind = PriorMean::Kind::Gaussian;
  prior.amplitude = 0.9;
  prior.center = Eigen::Vector3d(20, 15, 3);
  prior.lengthscales = Eigen::Vector3d(12, 10, 2.5);
  const GaussianProcess gp(h, prior);
  ScienceOptions o;
  o.level = 0.5;
  o.cells = Eigen::Vector3i(8, 6, 3);
  o.draws = 50;
  const MissionBox box = small_box();
  const auto res = floe::report::compute_science(gp, box, o);
  EXPECT_EQ(res.samples, 0u);
  EXPECT_NEAR(res.estimates.inventory_mg, floe::report::prior_mean_integral(prior, box), 1e-9);
  // Var = sigma^2 prod_a int int exp(-(s - t)^2 / (2 l_a^2)), here by Gauss-Legendre.
  double var = h.signal_std * h.signal_std;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> x, w;
    gauss_legendre(40, box.min[a], box.max[a], x, w);
    double s = 0;
    for (std::size_t p = 0; p < x.size(); ++p)
      for (std::size_t q = 0; q < x.size(); ++q)
        s += w[p] * w[q] * std::exp(-0.5 * std::pow((x[p] - x[q]) / h.lengthscales[a], 2));
    var *= s;
  }
  EXPECT_NEAR(res.estimates.inventory_sd_mg, std::sqrt(var), 1e-8 * std::sqrt(var));
  for (std::size_t c = 0; c < res.sd.size(); ++c) ASSERT_NEAR(res.sd[c], h.signal_std, 1e-12);
}

}  // namespace
