#include "floe/planning/generator.hpp"

#include <algorithm>
#include <cmath>

#include "floe/core/angles.hpp"
#include "floe/core/random.hpp"
#include "floe/planning/fallback.hpp"
#include "floe/planning/ltp_session.hpp"
#include "floe/planning/multistart.hpp"

namespace floe::planning {

double paper_chla(const Eigen::Vector3d& p) {
  // Paper Section 4.4. The simulated world has its own copy (floe_world); the
  // planning library must not depend on the truth it is planning against.
  static const double kCenters[3][3] = {{250, 150, 12}, {150, 250, 8}, {250, 250, 10}};
  double v = 0.0;
  for (const auto& c : kCenters) {
    const double dx = (p.x() - c[0]) / 75.0, dy = (p.y() - c[1]) / 75.0, dz = (p.z() - c[2]) / 4.0;
    v += std::exp(-dx * dx - dy * dy - dz * dz);
  }
  return v;
}

namespace {

struct World {
  Constraints constraints;
  GpData gp;
  State state;
};

Constraints paper_constraints(floe::core::Rng& rng) {
  Constraints c;  // Table 1 bounds (the struct's defaults)
  c.ice_draft = 1.0 + 2.0 * rng.uniform();
  c.min_clearance = 5.0;
  c.ridges = {Ridge{{100.0, 100.0, 0.0}, {75.0, 7.5, 15.0}}, Ridge{{150.0, 200.0, 0.0}, {75.0, 7.5, 15.0}}};
  return c;
}

bool admissible(const State& s, const Constraints& c) {
  return c.max_state_violation(s) <= 0.0 && s[2] >= c.z_min() + 0.5 && clearance(s.head<3>(), c) > 1.0;
}

World make_world(int samples, floe::core::Rng& rng) {
  World w;
  w.constraints = paper_constraints(rng);
  const Constraints& c = w.constraints;
  const Bounds& b = c.bounds;
  w.gp.hyper = floe::gp::Hyperparameters{};
  w.gp.prior.kind = floe::gp::PriorMean::Kind::Gaussian;
  w.gp.prior.amplitude = 1.0;
  w.gp.prior.center = Eigen::Vector3d(150.0, 150.0, 10.0);
  w.gp.prior.lengthscales = Eigen::Vector3d(125.0, 125.0, 6.3);

  const double z_lo = c.z_min() + 1.0, z_hi = b.z.hi - 1.0;
  State s;
  do {
    s << 30.0 + 240.0 * rng.uniform(), 30.0 + 240.0 * rng.uniform(), z_lo + (std::min(z_hi, 25.0) - z_lo) * rng.uniform(),
        0.0, floe::core::kPi * (2.0 * rng.uniform() - 1.0);
  } while (!admissible(s, c));

  const double dt = 1.0;                 // s, path integration step
  const int sample_every = 5;            // s (paper: a sample every 5 s)
  const int min_steps = 20 + static_cast<int>(40 * rng.uniform());
  const int steps = std::max(min_steps, sample_every * samples);
  std::vector<Eigen::Vector3d> xs;
  std::vector<double> ys;
  double r_cmd = 0.0, z_target = s[2];
  int segment_left = 0;
  FallbackSettings avoid;
  avoid.clearance_margin = 10.0;
  avoid.lookahead_time = 15.0;
  for (int k = 1; k <= steps || !admissible(s, c); ++k) {
    if (segment_left-- <= 0) {
      segment_left = 5 + static_cast<int>(15 * rng.uniform());
      r_cmd = rng.uniform() < 0.4 ? 0.0 : b.r.lo + (b.r.hi - b.r.lo) * rng.uniform();
      z_target = z_lo + (z_hi - z_lo) * rng.uniform();
    }
    Input nu;
    const InputMatrix escape = safe_fallback_inputs(s, c, 1, dt, avoid);
    if (escape(2, 0) != 0.0) {
      nu = escape.col(0);  // turning away from a ridge or the box edge
      // Depth still follows the target (the escape would also dive).
      nu[1] = b.q.clamp((b.theta.clamp(-0.05 * (z_target - s[2])) - s[3]) / dt);
    } else {
      const double theta_target = b.theta.clamp(-0.05 * (z_target - s[2]));  // z' = -u sin(theta)
      nu = Input(b.u.lo, b.q.clamp((theta_target - s[3]) / dt), r_cmd);
    }
    s = rk4_step(s, nu, dt);
    s[2] = std::clamp(s[2], z_lo - 0.5, z_hi + 0.5);
    if (k % sample_every == 0 && static_cast<int>(xs.size()) < samples) {
      xs.push_back(s.head<3>());
      ys.push_back(paper_chla(s.head<3>()) + rng.normal(0.0, 0.001));
    }
    if (k > steps + 1000) break;  // pathological: give up steering, fixed below
  }
  s[4] = floe::core::wrap_pi(s[4]);
  s = c.clamp_state(s);
  w.state = s;
  w.gp.X.resize(3, static_cast<Eigen::Index>(xs.size()));
  w.gp.y.resize(static_cast<Eigen::Index>(ys.size()));
  for (std::size_t i = 0; i < xs.size(); ++i) {
    w.gp.X.col(static_cast<Eigen::Index>(i)) = xs[i];
    w.gp.y[static_cast<Eigen::Index>(i)] = ys[i];
  }
  return w;
}

}  // namespace

GeneratedLtp generate_ltp(int samples, std::uint64_t seed) {
  floe::core::Rng rng(floe::core::derive_seed(seed, "planning.generate_ltp"));
  World w = make_world(samples, rng);
  GeneratedLtp g;
  g.gp = w.gp;
  g.problem.gp = w.gp.build();
  g.problem.state = w.state;
  g.problem.constraints = w.constraints;
  g.problem.horizon = Horizon{20, 2.0};
  g.problem.weights = LtpWeightSchedule{}.at(static_cast<std::size_t>(samples));  // the mission's Q and R
  return g;
}

GeneratedStp generate_stp(int samples, std::uint64_t seed) {
  floe::core::Rng rng(floe::core::derive_seed(seed, "planning.generate_stp"));
  World w = make_world(samples, rng);
  GeneratedStp g;
  g.gp = w.gp;
  g.problem.state = w.state;
  g.problem.constraints = w.constraints;
  g.problem.horizon = Horizon{10, 0.2};
  g.problem.reference.inputs = random_smooth_inputs(w.constraints, Horizon{20, 2.0}, rng.next());
  g.problem.reference.dt = 2.0;
  g.problem.reference.offset = 2.0 * rng.uniform();
  g.problem.tracking = Eigen::Vector3d(1.0, 1.0, 1.0);
  return g;
}

}  // namespace floe::planning
