// Randomized worlds for campaigns: a campaign spec (config/campaigns/*.yaml)
// gives distributions for the world, the start and the sensors; the sampler
// draws one world per run index, a pure function of (spec, base config, run
// index, campaign seed), and writes it as a complete `floe launch` config.
//
// Spec (every key optional unless marked; an absent block keeps the base
// config's values unchanged):
//
//   base: ../under_ice.yaml        # required: the run config the worlds are drawn into
//                                  # (relative to the spec's folder)
//   runs: 200                      # default of `floe campaign run --runs`
//   seed: 1                        # default campaign seed (`--seed`)
//   mission:
//     end_time: 1200               # s, clock.end_time of every mission (default: the base's)
//     planners: [adaptive, lawnmower]   # fly each world with these (default [adaptive])
//   ice:                           # fractal canopy; its seed is the mission's `seed`
//     h0: {uniform: [1, 3]}        # m
//     r0: {uniform: [1, 3]}        # m
//     rr: {uniform: [1, 3]}        # m
//   ridges:                        # replaces the base's ridges; every ridge drawn alike
//     count: {integer: [0, 4]}
//     center: [{uniform: [0, 300]}, {uniform: [0, 300]}, 0]   # m, may lie outside the box
//     yaw_deg: {uniform: [-90, 90]}
//     semi_axes: [{uniform: [40, 90]}, {uniform: [5, 10]}, {uniform: [10, 16]}]
//   chla:                          # replaces the base's blobs
//     count: {integer: [1, 5]}
//     center: [{uniform: [50, 280]}, {uniform: [50, 280]}, {uniform: [6, 14]}]
//     lengthscales: [{uniform: [50, 100]}, {uniform: [50, 100]}, {uniform: [3, 6]}]
//     amplitude: {uniform: [0.6, 1.2]}
//   start:
//     position: [{uniform: [10, 40]}, {uniform: [10, 40]}, {uniform: [10, 14]}]   # m
//     heading_deg: {uniform: [0, 90]}
//   sensors:                       # sim.sensors.* of the base
//     chla_noise_std: {uniform: [0.001, 0.01]}     # mg/m^3
//     dvl_noise_std: 0                              # m
//     position_noise_std: 0                         # m
//     attitude_noise_std_deg: 0                     # deg
//   near_miss: {ridge_value: 1.2, clearance_m: 5.5} # a run below either is a near miss
//   rules: {max_attempts: 100, grid_spacing: 5, min_reachable_fraction: 0.5}
//   engine: {timeout_s: 900, retries: 0}           # per mission (floe campaign run)
//
// Distributions: every number above may be one of
//   3.5                      fixed
//   {uniform: [lo, hi]}      uniform in [lo, hi], rounded to 6 significant digits
//                            (so the config shows the value flown) (lo <= hi)
//   {integer: [lo, hi]}      uniform over the integers lo..hi, both included
//   {choice: [a, b, ...]}    one of the listed numbers, equally likely
// and a vector ([x, y, z]) is three of them, drawn independently.
//
// Streams: run index i, attempt k draws from
//   S = derive_seed(campaign_seed, "campaign.run.<i>.attempt.<k>")
// with one Rng per part (derive_seed(S, "seed"), "ice", "ridges", "chla",
// "start", "sensors"); every distribution consumes exactly one uniform(), so
// changing one distribution does not move the draws of another part. The
// mission's run `seed` (drawn first, in [0, 2^31)) draws the fractal canopy
// (world::world_seed) and the sensor noise, as in any floe launch.
//
// Rejection rules (world::kRejectionRules), checked in this order on the
// drawn world with the base config's planner settings (planner.ridge_margin,
// planner.min_clearance + planner.clearance_margin, planner.bounds inside
// world.box by planner.box_margin):
//   start_outside_box    the start is not inside the mission box and the
//                        planners' position bounds (no first plan exists
//                        outside them; with the box margin, a start within
//                        the margin of a face is rejected here)
//   start_in_ridge_margin the start is inside a ridge inflated by ridge_margin
//                        (the planners' constraint set, so no first plan exists)
//   start_above_clearance the start is shallower than draft + min_clearance
//                        + clearance_margin under the drawn canopy
//   start_cannot_turn    neither of the planners' tightest turns from the
//                        start pose (left or right, radius u_hi / r_max of
//                        planner.bounds, until the heading points at the box
//                        centre, at most 180 deg) stays inside the planners'
//                        position bounds and outside every ridge inflated by
//                        ridge_margin: e.g. a start near a face heading out of
//                        the box, which no first plan turns back inside
//   no_safe_path         on a grid (grid_spacing horizontally, 1 m vertically,
//                        within the planner bounds and the box) of cells
//                        that satisfy both constraints above, the cells
//                        6-connected to the start's cell cover less than
//                        min_reachable_fraction of the box's horizontal area
//                        (a column counts when any of its cells is reached)
// A rejected world is never altered: the attempt is counted under its rule
// and the index is redrawn from its next attempt stream, up to max_attempts;
// an index without an accepted attempt gets no mission and is reported.
// The accepted worlds therefore follow the spec's distributions conditioned
// on passing the rules.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "floe/core/config.hpp"
#include "floe/core/random.hpp"
#include "floe/world/world.hpp"

namespace floe::world {

struct Distribution {
  enum class Kind { Fixed, Uniform, Integer, Choice };
  Kind kind = Kind::Fixed;
  double lo = 0.0, hi = 0.0;    // Uniform [lo, hi), Integer lo..hi
  std::vector<double> values;   // Fixed: one value; Choice: the values

  static Distribution fixed(double v) { return {Kind::Fixed, v, v, {v}}; }
  // Consumes exactly one rng.uniform().
  double draw(core::Rng& rng) const;
  double min() const;
  double max() const;
};
using Distribution3 = std::array<Distribution, 3>;

struct RidgeDistribution {
  Distribution count = Distribution::fixed(2);
  Distribution3 center{Distribution::fixed(150), Distribution::fixed(150), Distribution::fixed(0)};
  Distribution yaw_deg = Distribution::fixed(0);
  Distribution3 semi_axes{Distribution::fixed(75), Distribution::fixed(7.5), Distribution::fixed(15)};
};

struct ChlaDistribution {
  Distribution count = Distribution::fixed(3);
  Distribution3 center{Distribution::fixed(250), Distribution::fixed(250), Distribution::fixed(10)};
  Distribution3 lengthscales{Distribution::fixed(75), Distribution::fixed(75), Distribution::fixed(4)};
  Distribution amplitude = Distribution::fixed(1);
};

struct CampaignSpec {
  std::string file;            // the spec's path
  std::string base_config;     // resolved against the spec's folder
  int runs = 10;
  std::uint64_t seed = 1;
  std::optional<double> end_time_s;
  std::vector<std::string> planners{"adaptive"};
  std::optional<Distribution> h0, r0, rr;
  std::optional<RidgeDistribution> ridges;
  std::optional<ChlaDistribution> chla;
  std::optional<Distribution3> start_position;
  std::optional<Distribution> start_heading_deg;
  // sensor key path in the run config (sim.sensors....) -> distribution
  std::map<std::string, Distribution> sensors;
  double near_miss_ridge_value = 1.2;
  double near_miss_clearance_m = 5.5;
  int max_attempts = 100;
  double grid_spacing_m = 5.0;
  double min_reachable_fraction = 0.5;
  double timeout_s = 900.0;
  int retries = 0;
};

// Reads a spec file strictly (ConfigError, one line, on anything wrong).
CampaignSpec load_campaign_spec(const std::string& path);
CampaignSpec parse_campaign_spec(const std::string& yaml_text, const std::string& name);

// What the sampler needs from the base run config (after --set overrides).
struct CampaignBase {
  core::ConfigDocument doc;          // the base config, overrides applied
  WorldConfig world;                 // its world block
  Eigen::Vector3d start_position{0, 0, 10};
  double start_heading_deg = 0.0;
  double ridge_margin_m = 12.0;      // planner.ridge_margin
  double min_clearance_m = 6.0;      // planner.min_clearance + planner.clearance_margin
  // The planners' position bounds: planner.bounds.{x, y, z} (default [0, 300]² x [0, 30])
  // narrowed to world.box shrunk by box_margin, as floe-ltp and
  // floe-stp narrow them (runtime::apply_box_margin).
  MissionBox planner_bounds;
  BoxMargin box_margin{16.4, 4.4};   // planner.box_margin, or auto: automatic_box_margin (box.hpp)
  double turn_radius_m = 13.33;      // the planners' tightest turn: planner.bounds u's top / r_deg's top
};
// ConfigError when the base's world block or the planner keys read are bad.
CampaignBase load_campaign_base(const std::string& path, const std::vector<std::string>& sets);

inline const std::vector<std::string> kRejectionRules{"start_outside_box", "start_in_ridge_margin",
                                                      "start_above_clearance", "start_cannot_turn", "no_safe_path"};

struct Rejection {
  int attempt = 0;
  std::string rule;    // one of kRejectionRules
  std::string detail;  // e.g. "start 4.1 m below the ice, needs 6"
};

struct CampaignWorld {
  int index = 0;
  int attempt = 0;                 // the accepted attempt (or the last tried)
  bool accepted = false;
  std::uint64_t run_seed = 0;      // the mission's `seed`
  WorldConfig world;
  std::vector<double> ridge_yaw_deg;      // as drawn (world.ridges[i].yaw is its radians)
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();
  double start_heading_deg = 0.0;
  std::map<std::string, double> sensors;  // run-config key path -> value
  std::vector<Rejection> rejections;      // earlier attempts, in order
  double reachable_fraction = 0.0;        // of the accepted world (no_safe_path rule)
  double ice_max_draft_m = 0.0;
  double ice_mean_draft_m = 0.0;
};

// The world of run `index`: attempts 0, 1, ... until one passes the rules.
CampaignWorld sample_world(const CampaignSpec& spec, const CampaignBase& base, int index,
                           std::uint64_t campaign_seed);

// Checks one drawn world against the rules; empty rule when it passes.
// `reachable_fraction` gets the no_safe_path rule's figure when computed.
Rejection check_world(const CampaignSpec& spec, const CampaignBase& base, const World& world,
                      const Eigen::Vector3d& start, double start_heading_deg, double* reachable_fraction = nullptr);

// The complete run config of a world flown by `planner`: the base document
// with seed, clock.end_time, world.ice, world.ridges, world.chla.blobs,
// vehicle.initial.{position, attitude_deg}, the drawn sim.sensors keys and
// planner.kind substituted, then `sets` applied. YAML text.
std::string campaign_run_config(const CampaignSpec& spec, const CampaignBase& base, const CampaignWorld& w,
                                const std::string& planner, const std::vector<std::string>& sets);

// Flat (name, value) parameters of a world for tables, ridges and blobs up
// to `max_ridges` / `max_blobs` (missing ones are NaN).
std::vector<std::pair<std::string, double>> world_parameters(const CampaignWorld& w, int max_ridges, int max_blobs);

// The shortest decimal text that reads back as exactly v (whole numbers
// without an exponent): how drawn values are written into configs.
std::string shortest_decimal(double v);

// 95 % intervals for a proportion of k successes in n trials (n > 0):
// the Wilson score interval (two-sided), and the exact Clopper-Pearson
// one-sided upper bound: the p with P(X <= k | n, p) = 0.05 (for k = 0,
// 1 - 0.05^(1/n), the "rule of three" 3/n for large n).
std::array<double, 2> wilson_interval95(long k, long n);
double clopper_pearson_upper95(long k, long n);

}  // namespace floe::world
