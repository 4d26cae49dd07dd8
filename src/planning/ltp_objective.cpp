#include "floe/planning/ltp_objective.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "floe/core/task_team.hpp"

namespace floe::planning {

GpRewardCost::GpRewardCost(const floe::gp::GaussianProcess& gp, double w_variance, double w_mean, int threads)
    : gp_(gp), w_variance_(w_variance), w_mean_(w_mean), threads_(std::max(1, threads)) {}

GpRewardCost::GpRewardCost(const floe::gp::GaussianProcess& gp, const LtpWeights& weights, int threads)
    : GpRewardCost(gp, weights.variance, weights.mean, threads) {
  if (weights.objective == LtpObjective::Bloom) {
    w_level_ = weights.level_set;
    level_ = weights.level;
    const double sn = gp.hyperparameters().noise_std;
    noise_var_ = sn * sn;
  }
}

LevelSetReward level_set_reward(const floe::gp::PointPrediction& p, double level, double noise_var, int order) {
  // s = sqrt(V + sigma_n^2), z = (m - h) / s, g(z) = 4 Phi(z) Phi(-z), L = s g(z):
  //   ds = dV / (2 s),  d2s = d2V / (2 s) - ds ds^T / s
  //   z s = m - h  =>  dz = (dm - z ds) / s,  d2z = (d2m - dz ds^T - ds dz^T - z d2s) / s
  //   g' = 4 phi(z) (Phi(-z) - Phi(z)),  g'' = -z g' - 8 phi(z)^2
  //   dL = g ds + s g' dz,  d2L = g d2s + g' (ds dz^T + dz ds^T) + s (g'' dz dz^T + g' d2z)
  constexpr double kInvSqrt2 = 0.70710678118654752440;
  constexpr double kInvSqrt2Pi = 0.39894228040143267794;
  LevelSetReward r;
  const double s = std::sqrt(std::max(p.variance, 0.0) + std::max(noise_var, 1e-12));
  const double z = (p.mean - level) / s;
  const double upper = 0.5 * std::erfc(-z * kInvSqrt2);  // Phi(z)
  const double lower = 0.5 * std::erfc(z * kInvSqrt2);   // Phi(-z), accurate in the tail
  const double g = 4.0 * upper * lower;
  r.value = s * g;
  if (order < 1) return r;
  const double phi = kInvSqrt2Pi * std::exp(-0.5 * z * z);
  const double g1 = 4.0 * phi * (lower - upper);
  const Eigen::Vector3d ds = p.variance_gradient / (2.0 * s);
  const Eigen::Vector3d dz = (p.mean_gradient - z * ds) / s;
  r.gradient = g * ds + s * g1 * dz;
  if (order < 2) return r;
  const double g2 = -z * g1 - 8.0 * phi * phi;
  const Eigen::Matrix3d d2s = p.variance_hessian / (2.0 * s) - ds * ds.transpose() / s;
  const Eigen::Matrix3d cross = ds * dz.transpose() + dz * ds.transpose();
  const Eigen::Matrix3d d2z = (p.mean_hessian - cross - z * d2s) / s;
  r.hessian = g * d2s + g1 * cross + s * (g2 * dz * dz.transpose() + g1 * d2z);
  return r;
}

int GpRewardCost::parts_for(std::size_t samples, std::size_t points, int order) const {
  const std::size_t size = part_points(samples, points, order);
  return static_cast<int>((points + size - 1) / size);
}

std::size_t GpRewardCost::part_points(std::size_t samples, std::size_t points, int order) const {
  const std::size_t all = std::max<std::size_t>(points, 1);
  if (threads_ == 1 || samples < kParallelMinSamples) return all;
  // Values only: the forward solve of 8 right-hand sides runs ~1.4x slower
  // per point than of 20 or 32 (planning_bench BM_GpRewardParts), so these
  // calls split only at the GP's own 32-point chunks, at no extra cost.
  if (order == 0) return std::min(all, kChunkPoints);
  // With derivatives (4 right-hand sides a point) 8-point parts cost 4-10 %
  // more than one call: about two parts per thread (a descheduled helper's
  // part is small), in whole SIMD blocks of kPartAlign points (no padding
  // beyond the unsplit call's), at most one GP chunk.
  const std::size_t threads = static_cast<std::size_t>(threads_);
  const std::size_t wanted = (all + 2 * threads - 1) / (2 * threads);
  return std::clamp<std::size_t>((wanted + kPartAlign - 1) / kPartAlign * kPartAlign, kPartAlign, kChunkPoints);
}

namespace {

// One GP evaluation's parts for a TaskTeam: the job owns its points and a
// share of the model (a helper may still run an overtaken part after the
// call), and every thread predicts into its own buffer.
struct PredictionJob final : floe::core::TaskTeam::Job {
  floe::gp::GaussianProcess gp;
  floe::gp::Derivatives level = floe::gp::Derivatives::None;
  std::vector<double> xyz;
  std::size_t count = 0, size = 0;
  std::vector<std::vector<floe::gp::PointPrediction>> out;  // per thread

  void run_part(int part, int thread) override {
    const std::size_t begin = size * static_cast<std::size_t>(part);
    const std::size_t end = std::min(count, begin + size);
    gp.predict_points(xyz.data() + 3 * begin, end - begin, level, out[static_cast<std::size_t>(thread)].data() + begin);
  }
};

}  // namespace

void GpRewardCost::evaluate(const Eigen::Matrix3Xd& positions, int order, Eigen::VectorXd& values,
                            Eigen::Matrix3Xd& gradients, std::vector<Eigen::Matrix3d>& hessians) const {
  using floe::gp::Derivatives;
  const Derivatives level = order >= 2 ? Derivatives::Hessian : (order == 1 ? Derivatives::Gradient : Derivatives::None);
  // Per-thread buffers: one cost object is shared by the starts solved in parallel.
  thread_local std::vector<floe::gp::PointPrediction> predictions;
  thread_local std::shared_ptr<PredictionJob> job;
  const Eigen::Index n = positions.cols();
  const std::size_t count = static_cast<std::size_t>(n);
  const std::size_t size = part_points(gp_.size(), count, order);
  const int parts = static_cast<int>((count + size - 1) / size);
  const floe::gp::PointPrediction* const* from = nullptr;  // per point, when split
  thread_local std::vector<const floe::gp::PointPrediction*> split;
  floe::core::TaskTeam* team = parts > 1 ? &floe::core::TaskTeam::for_this_thread(threads_ - 1) : nullptr;
  if (!team || !team->helpers_available()) {  // one piece: no split, or no helper likely to take part
    predictions.resize(count);
    gp_.predict_points(positions.data(), count, level, predictions.data());
  } else {
    // Parts of `size` points, run by whichever thread is free; every point's
    // prediction is independent of the others and of the part and thread it
    // is computed on, so the split never changes a bit.
    if (!job || job.use_count() > 1) job = std::make_shared<PredictionJob>();  // in use: a helper still runs it
    job->gp = gp_;
    job->level = level;
    job->xyz.assign(positions.data(), positions.data() + 3 * count);
    job->count = count;
    job->size = size;
    job->out.resize(static_cast<std::size_t>(team->helpers() + 1));
    for (auto& o : job->out) o.resize(count);
    team->run(parts, job);
    split.resize(count);
    for (std::size_t k = 0; k < count; ++k)
      split[k] = &job->out[static_cast<std::size_t>(job->winner(static_cast<int>(k / size)))][k];
    from = split.data();
  }
  values.resize(n);
  if (order >= 1) gradients.resize(3, n);
  if (order >= 2) hessians.resize(static_cast<std::size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& p = from ? *from[k] : predictions[static_cast<std::size_t>(k)];
    const double v = p.variance, m = p.mean;
    values[k] = -(w_variance_ * v * v + w_mean_ * m * m);
    if (order >= 1)
      gradients.col(k) = -2.0 * (w_variance_ * v * p.variance_gradient + w_mean_ * m * p.mean_gradient);
    if (order >= 2)
      hessians[static_cast<std::size_t>(k)] =
          -2.0 * (w_variance_ * (p.variance_gradient * p.variance_gradient.transpose() + v * p.variance_hessian) +
                  w_mean_ * (p.mean_gradient * p.mean_gradient.transpose() + m * p.mean_hessian));
    if (w_level_ != 0.0) {
      const LevelSetReward l = level_set_reward(p, level_, noise_var_, order);
      values[k] -= w_level_ * l.value;
      if (order >= 1) gradients.col(k) -= w_level_ * l.gradient;
      if (order >= 2) hessians[static_cast<std::size_t>(k)] -= w_level_ * l.hessian;
    }
  }
}

}  // namespace floe::planning
