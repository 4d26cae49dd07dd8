// Survey products of a GP Chla map: what a biological oceanographer asks of
// the final posterior, each with its uncertainty, and (in simulation) how
// well those answers match the true field. Pure library: a GaussianProcess
// in, numbers and grids out (no LCM, no clocks, no files except the writers).
//
// Grid: the mission box cut into cells (cells[a] along each axis); every
// quantity "on the grid" is evaluated at the cell centres and a cell counts
// with its volume dV (cell-centred midpoint rule, as world::fraction_above).
//
// Estimates (from the posterior alone):
//  - exceedance map      p_i = P(f(c_i) >= level) = Phi((m_i - level) / s_i)
//  - bloom volume        V = sum_i [f(c_i) >= level] dV  (m^3). Its posterior
//                        mean is exact: E[V] = sum_i p_i dV. Its 90 % interval
//                        comes from joint posterior draws (below).
//  - inventory           I = integral over the box of f (mg), mean and sd in
//                        closed form: the SE-ARD kernel and the Gaussian prior
//                        mean integrate over a box to products of erf terms,
//                          E[I] = int m0 + z^T K^-1 (y - m0(X)),
//                          Var[I] = int int c - |L^-1 z|^2,  z_i = int c(p, x_i) dp,
//                        so no quadrature error enters either (exact continuous
//                        integrals, not grid sums).
//  - column map          the same per water column (x_i, y_j): int f dz (mg/m^2)
//                        with its sd, closed form in z.
//  - peak                the maximum of the posterior mean (best cell, then
//                        lengthscale-preconditioned projected gradient ascent),
//                        with the posterior sd of f there; and the distribution
//                        of the argmax and of the maximum over the draws.
//
// Joint draws: exact draws of the grid posterior restricted to the cells that
// matter, C = the cells whose exceedance is uncertain (min(p, 1-p) >= tail)
// plus the cells that can hold the maximum (m + k s >= max_j (m_j - k s_j)),
// at most max_joint_cells of them (the likeliest maxima first, up to half,
// then the most uncertain). On C the posterior covariance
// Sigma = K_CC - V^T V, V = L^-1 K_XC, is factored by a partial pivoted
// Cholesky Sigma ~ R R^T (one exact column of Sigma per pivot; Sigma itself
// is never stored) that stops when every residual variance is below
// pivot_tolerance * sigma^2 or at max_rank columns. A smooth posterior has a
// low numerical rank (a few hundred on the paper's box), so the factor is
// exact to the tolerance at a fraction of a dense Cholesky's cost. The
// residual diagonal is drawn as independent noise, so every draw has exactly
// the posterior marginals; the joint covariance is exact to within the
// residual, whose largest value and share of the variance are reported
// (they are ~0 unless max_rank stopped the factorisation).
// The peak of the mean is drawn jointly with C, so the draws' maximum is not
// limited to cell centres. Cells outside C are fixed at their more likely
// side of the level. This is
// honest because the error it can cause is bounded and reported:
//   E |V_draw - V_exact draw| <= sum_{i not in C} min(p_i, 1-p_i) dV
//                                                (volume_truncation_bound_m3)
//   P(argmax outside C) <= Phi(-k) + sum_{i not in C} Phi((m_i - L_C) / s_i),
//   L_C = max_{j in C} (m_j - k s_j)              (peak_truncation_bound)
// Normal deviates come from floe::core::Rng(seed): same model, options and
// seed give identical results.
//
// Against a truth (simulation only), on the same grid cells:
//   coverage95_box / _hotspot  share of cells (all / true >= level) with
//                              |m - t| <= 1.96 s
//   msse                       mean of (m - t)^2 / s^2 (1 when calibrated)
//   nlpd                       mean of 1/2 log(2 pi s^2) + (m - t)^2 / (2 s^2)
//   confidently_wrong          share of cells with |m - t| > 0.5 mg/m^3 while s < 0.1
//   iou, f1                    of the estimated super-level set {m >= level}
//                              (identical to {p >= 0.5}: the marginals are
//                              Gaussian) against {t >= level}
//   peak_location_error_m      |peak of the mean - true maximum|
//   volume / inventory errors  relative errors; whether the truth lies in the
//                              90 % volume interval / within 1.65 sd
// s^2 is the latent posterior variance (the truth has no sensor noise),
// floored at 1e-12 sigma^2 so that a cell on a sample stays finite.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "floe/core/json.hpp"
#include "floe/gp/gaussian_process.hpp"
#include "floe/world/box.hpp"
#include "floe/world/chla.hpp"

namespace floe::report {

struct ScienceOptions {
  double level = 1.0;                      // hotspot level (mg/m^3)
  Eigen::Vector3i cells{60, 60, 30};       // grid cells per axis (5 x 5 x 1 m on the paper's box)
  int draws = 1000;                        // joint posterior draws
  std::uint64_t seed = 1;                  // floe::core::Rng seed of the draws
  double interval = 0.90;                  // central interval of volume and peak value
  std::size_t max_joint_cells = 20000;     // cap of |C|
  std::size_t max_rank = 500;              // cap of the factor's rank (memory 8 |C| rank bytes)
  double tail = 1e-6;                      // a cell with min(p, 1-p) below this is not drawn
  double peak_k = 4.5;                     // peak candidates: m + k s >= max (m - k s)
  double pivot_tolerance = 1e-10;          // pivoted Cholesky stop, relative to sigma^2
  double wrong_error = 0.5;                // confidently wrong: |m - t| > this (mg/m^3) ...
  double wrong_sd = 0.1;                   // ... while s < this (mg/m^3)
};

// Throws floe::core::InputError naming the field when an option is out of range.
void validate(const ScienceOptions& options);

struct ScienceGrid {
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  Eigen::Vector3i cells = Eigen::Vector3i::Ones();
  Eigen::Vector3d cell_size() const { return (max - min).cwiseQuotient(cells.cast<double>()); }
  double cell_volume() const { return cell_size().prod(); }
  std::size_t count() const { return static_cast<std::size_t>(cells[0]) * cells[1] * cells[2]; }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(cells[0]) * (j + static_cast<std::size_t>(cells[1]) * k);
  }
  Eigen::Vector3d center(int i, int j, int k) const {
    const Eigen::Vector3d h = cell_size();
    return min + Eigen::Vector3d((i + 0.5) * h[0], (j + 0.5) * h[1], (k + 0.5) * h[2]);
  }
  Eigen::Vector3d center(std::size_t index) const;
};

struct ScienceEstimates {
  // Bloom volume (m^3).
  double volume_mean_m3 = 0;            // E[V] = sum p dV (exact)
  double volume_plugin_m3 = 0;          // volume of {m >= level}
  double volume_draw_mean_m3 = 0;       // mean over the draws (Monte Carlo check of E[V])
  double volume_lo_m3 = 0, volume_hi_m3 = 0;  // central `interval` of the draws
  double volume_truncation_bound_m3 = 0;
  // Inventory (mg) and the column map's total.
  double inventory_mg = 0, inventory_sd_mg = 0;
  // Peak of the posterior mean.
  Eigen::Vector3d peak_position = Eigen::Vector3d::Zero();  // m, NED (z = depth)
  double peak_value = 0, peak_sd = 0;                       // m and s there (mg/m^3)
  // Argmax and maximum over the draws.
  Eigen::Vector3d peak_draw_mean = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d peak_draw_sd = Eigen::Vector3d::Zero();    // m, per axis
  double peak_draw_radius_90_m = 0;      // 90 % of the draws' argmax lie within this of peak_draw_mean
  double peak_value_lo = 0, peak_value_hi = 0;  // central `interval` of the maximum
  double peak_truncation_bound = 0;      // bound on P(argmax outside the drawn cells)
  // The joint draws.
  std::size_t joint_cells = 0;           // |C|
  std::size_t joint_rank = 0;            // rank of the pivoted Cholesky factor
  double residual_variance_max = 0;      // largest residual variance left to independent noise ((mg/m^3)^2)
  double residual_variance_share = 0;    // its sum / the summed posterior variance on C
  std::size_t volume_candidates = 0;     // cells with min(p, 1-p) >= tail (before the cap)
  std::size_t peak_candidates = 0;       // cells that can hold the maximum (before the cap)
};

struct ScienceResult {
  ScienceOptions options;
  floe::gp::Hyperparameters hyper;
  std::size_t samples = 0;
  ScienceGrid grid;
  std::vector<double> mean, sd, p_exceed;  // per cell (grid.index)
  std::vector<double> column, column_sd;   // per water column i + nx j (mg/m^2)
  ScienceEstimates estimates;
};

ScienceResult compute_science(const floe::gp::GaussianProcess& gp, const floe::world::MissionBox& box,
                              const ScienceOptions& options);

// Closed-form box integrals (exact).
// int_box m0 (mg for a Chla prior mean).
double prior_mean_integral(const floe::gp::PriorMean& prior, const floe::world::MissionBox& box);
// int_box of a ChlaField (mg): sum of blob integrals.
double field_integral(const floe::world::ChlaField& field, const floe::world::MissionBox& box);

// The truth on the science grid (simulation only).
struct ScienceTruth {
  std::vector<double> values;         // at the cell centres (grid.index)
  std::vector<double> column;         // int t dz per water column (mg/m^2); may be empty
  double inventory_mg = 0;            // exact integral over the box
  Eigen::Vector3d peak_position = Eigen::Vector3d::Zero();
  double peak_value = 0;
};
ScienceTruth truth_from_field(const floe::world::ChlaField& field, const floe::world::MissionBox& box,
                              const ScienceGrid& grid);

struct TruthMetrics {
  std::size_t cells = 0, hotspot_cells = 0;
  double rmse_box = 0, rmse_hotspot = 0;          // mg/m^3 (NaN without hotspot cells)
  double coverage95_box = 0, coverage95_hotspot = 0;
  double msse = 0, nlpd = 0;
  double confidently_wrong = 0;                   // share of the box
  double iou = 0, f1 = 0;                         // NaN when both sets are empty
  double volume_true_m3 = 0, volume_error_rel = 0;  // (E[V] - V_true) / V_true
  bool volume_truth_in_interval = false;
  double inventory_true_mg = 0, inventory_error_rel = 0, inventory_z = 0;  // z = (E[I] - I_true) / sd
  double peak_location_error_m = 0, peak_depth_error_m = 0, peak_value_error = 0;
};
TruthMetrics compare_with_truth(const ScienceResult& result, const ScienceTruth& truth);

// The `science` object (its key and the braces included):
//   {hyperparameters{signal_std, lengthscales, noise_std}, samples, level, grid{...},
//    volume{...}, inventory{...}, peak{...}, draws{...}, truth{...} (when given)}
void write_science_json(floe::core::JsonWriter& w, const ScienceResult& result, const TruthMetrics* truth);
// science_map.csv    x,y,z,mean,sd,p_exceed[,true]   (cell centres)
// science_column.csv x,y,column_mg_m2,column_sd_mg_m2[,true_column_mg_m2]
// (x, y: column centres)
// into `dir`; truth may be null. Throws std::runtime_error when a file cannot be written.
void write_science_csvs(const std::string& dir, const ScienceResult& result, const ScienceTruth* truth);

}  // namespace floe::report
