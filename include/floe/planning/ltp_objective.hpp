// The LTP's objective (paper eq. 5) as the NLP's PositionCost: the GP reward
// of exploration (posterior variance V) and exploitation (posterior mean m)
// at each planned position, with its exact first and second derivatives. The
// input term nu^T R nu is the NLP's own (shooting_nlp.hpp); the weights and
// the exploitation schedule w_mean(n) are LtpWeights / LtpWeightSchedule
// (problem.hpp, ltp_session.hpp).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "floe/gp/gaussian_process.hpp"
#include "floe/planning/shooting_nlp.hpp"

namespace floe::planning {

// The LTP's reward as a cost: c(p) = -(w_var V(p)^2 + w_mean m(p)^2);
//   dc  = -(2 w_var V dV + 2 w_mean m dm)
//   d2c = -(2 w_var (dV dV^T + V d2V) + 2 w_mean (dm dm^T + m d2m)).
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
  int threads_;
};

}  // namespace floe::planning
