// The LTP's objective as the NLP's PositionCost: the GP reward of
// exploration (posterior variance V) and exploitation (posterior mean m) at
// each planned position (paper eq. 5), and for the Bloom objective a
// level-set term, with exact first and second derivatives. The input term
// nu^T R nu is the NLP's own (shooting_nlp.hpp); the weights and the
// exploitation schedule w_mean(n) are LtpWeights / LtpWeightSchedule
// (problem.hpp, ltp_session.hpp).
//
// The level-set term (LtpObjective::Bloom). With s = sqrt(V + sigma_n^2) the
// standard deviation of a measurement at p and z = (m - h) / s for the
// hotspot level h,
//   L(p) = s * 4 Phi(z) Phi(-z).
// Phi(z) is the posterior probability that a measurement at p exceeds h, so
// 4 Phi(z) Phi(-z) in [0, 1] is its Bernoulli variance (scaled to 1 on the
// contour): the integrand of Fossum et al.'s (2019) integrated Bernoulli
// variance, and what a noise-free sample at p removes from it there. The
// Bernoulli variance alone stays 1/4 on the estimated contour however well
// it is mapped (it only narrows the band); multiplying by s makes the
// reward, like Gotovos et al.'s (2013) straddle 1.96 s - |m - h| = s (1.96 - |z|),
// the width of the uncertain band: largest where the contour is both near
// and uncertain, and vanishing as it is mapped. Unlike the straddle it is
// smooth (C-infinity in m and V, positive everywhere), so Ipopt gets exact
// Hessians. Units: mg/m^3.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "floe/gp/gaussian_process.hpp"
#include "floe/planning/problem.hpp"
#include "floe/planning/shooting_nlp.hpp"

namespace floe::planning {

// L(p) of one prediction (mean, variance and, to `order`, their derivatives),
// with its gradient (order >= 1) and Hessian (order >= 2) in p; `noise_var`
// is sigma_n^2 (a floor of 1e-12 keeps s > 0 when it is 0).
struct LevelSetReward {
  double value = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
};
LevelSetReward level_set_reward(const floe::gp::PointPrediction& p, double level, double noise_var, int order);

// The LTP's reward as a cost: c(p) = -(w_var V(p)^2 + w_mean m(p)^2);
//   dc  = -(2 w_var V dV + 2 w_mean m dm)
//   d2c = -(2 w_var (dV dV^T + V d2V) + 2 w_mean (dm dm^T + m d2m)),
// and for the Bloom objective also -w_level L(p) (level_set_reward).
// With threads > 1 the predictions of one call are cut into parts (see
// part_points) claimed by the threads of the calling thread's TaskTeam
// (bit-identical to threads = 1); below kParallelMinSamples samples a call
// is too short to gain from it.
class GpRewardCost : public PositionCost {
 public:
  static constexpr std::size_t kParallelMinSamples = 64;
  static constexpr std::size_t kPartAlign = 8;     // points per SIMD block (AVX-512 lanes, two AVX2 ones)
  static constexpr std::size_t kChunkPoints = 32;  // points the GP solves at once
  GpRewardCost(const floe::gp::GaussianProcess& gp, double w_variance, double w_mean, int threads = 1);
  // The objective and weights of `weights` (its input weights are the NLP's).
  GpRewardCost(const floe::gp::GaussianProcess& gp, const LtpWeights& weights, int threads = 1);
  void evaluate(const Eigen::Matrix3Xd& positions, int order, Eigen::VectorXd& values,
                Eigen::Matrix3Xd& gradients, std::vector<Eigen::Matrix3d>& hessians) const override;
  // How many parts a call of `order` with `points` positions on `samples`
  // samples uses, and the points per part (the last part may have fewer).
  int parts_for(std::size_t samples, std::size_t points, int order) const;
  std::size_t part_points(std::size_t samples, std::size_t points, int order) const;

 private:
  floe::gp::GaussianProcess gp_;  // shared, copy-on-write
  double w_variance_;
  double w_mean_;
  double w_level_ = 0.0;   // 0: the paper's reward, bit for bit
  double level_ = 1.0;
  double noise_var_ = 0.0;
  int threads_;
};

}  // namespace floe::planning
