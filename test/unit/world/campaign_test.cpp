// The campaign sampler: purity, distributions, rejection rules, configs that
// load back to the drawn world, spec errors, and the interval formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "floe/world/campaign.hpp"
#include "test_util.hpp"

namespace floe::world {
namespace {

const std::string kBase = std::string(FLOE_SOURCE_DIR) + "/config/under_ice.yaml";

CampaignSpec spec_from(const std::string& body) {
  return parse_campaign_spec("base: " + kBase + "\n" + body, "test_spec.yaml");
}

const char* kWide = R"(
ice: {h0: {uniform: [1, 3]}, r0: {uniform: [1, 3]}, rr: {choice: [1, 2.5]}}
ridges:
  count: {integer: [0, 4]}
  center: [{uniform: [0, 300]}, {uniform: [0, 300]}, 0]
  yaw_deg: {uniform: [-90, 90]}
  semi_axes: [{uniform: [40, 90]}, {uniform: [5, 10]}, {uniform: [10, 15]}]
chla:
  count: {integer: [1, 5]}
  center: [{uniform: [50, 280]}, {uniform: [50, 280]}, {uniform: [6, 14]}]
  lengthscales: [{uniform: [50, 100]}, {uniform: [50, 100]}, {uniform: [3, 6]}]
  amplitude: {uniform: [0.6, 1.2]}
start:
  position: [{uniform: [10, 40]}, {uniform: [10, 40]}, {uniform: [10, 14]}]
  heading_deg: {uniform: [0, 90]}
sensors: {chla_noise_std: {uniform: [0.001, 0.005]}}
)";

TEST(Campaign, SameSeedAndIndexGiveTheSameWorldAndConfig) {
  const CampaignSpec spec = spec_from(kWide);
  const CampaignBase base = load_campaign_base(spec.base_config, {});
  for (int i : {0, 7, 31}) {
    const CampaignWorld a = sample_world(spec, base, i, 5);
    const CampaignWorld b = sample_world(spec, base, i, 5);
    ASSERT_TRUE(a.accepted);
    EXPECT_EQ(a.run_seed, b.run_seed);
    EXPECT_EQ(campaign_run_config(spec, base, a, "adaptive", {}), campaign_run_config(spec, base, b, "adaptive", {}));
  }
  // Another index or campaign seed draws another world.
  const auto c0 = campaign_run_config(spec, base, sample_world(spec, base, 0, 5), "adaptive", {});
  EXPECT_NE(c0, campaign_run_config(spec, base, sample_world(spec, base, 1, 5), "adaptive", {}));
  EXPECT_NE(c0, campaign_run_config(spec, base, sample_world(spec, base, 0, 6), "adaptive", {}));
}

TEST(Campaign, DrawsStayWithinTheSpecAndCoverIt) {
  const CampaignSpec spec = spec_from(kWide);
  const CampaignBase base = load_campaign_base(spec.base_config, {});
  std::set<std::size_t> ridge_counts, blob_counts;
  std::set<double> rr_values;
  for (int i = 0; i < 150; ++i) {
    const CampaignWorld w = sample_world(spec, base, i, 11);
    if (!w.accepted) continue;
    const auto& f = w.world.fractal;
    EXPECT_GE(f.h0, 1);
    EXPECT_LE(f.h0, 3);
    EXPECT_GE(f.r0, 1);
    EXPECT_LE(f.r0, 3);
    rr_values.insert(f.rr);
    ridge_counts.insert(w.world.ridges.size());
    blob_counts.insert(w.world.chla_blobs.size());
    for (std::size_t k = 0; k < w.world.ridges.size(); ++k) {
      const Ridge& r = w.world.ridges[k];
      EXPECT_GE(r.center.x(), 0);
      EXPECT_LE(r.center.x(), 300);
      EXPECT_EQ(r.center.z(), 0);
      EXPECT_GE(w.ridge_yaw_deg[k], -90);
      EXPECT_LE(w.ridge_yaw_deg[k], 90);
      EXPECT_GE(r.semi_axes.x(), 40);
      EXPECT_LE(r.semi_axes.y(), 10);
    }
    for (const auto& b : w.world.chla_blobs) {
      EXPECT_GE(b.center.z(), 6);
      EXPECT_LE(b.center.z(), 14);
      EXPECT_GE(b.amplitude, 0.6);
      EXPECT_LE(b.amplitude, 1.2);
    }
    EXPECT_GE(w.start_position.x(), 10);
    EXPECT_LE(w.start_position.x(), 40);
    EXPECT_GE(w.start_heading_deg, 0);
    EXPECT_LE(w.start_heading_deg, 90);
    EXPECT_GE(w.sensors.at("sim.sensors.chla.noise_std"), 0.001);
    EXPECT_LE(w.sensors.at("sim.sensors.chla.noise_std"), 0.005);
    EXPECT_LT(w.run_seed, 1ULL << 31);
  }
  EXPECT_EQ(ridge_counts, (std::set<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(blob_counts, (std::set<std::size_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(rr_values, (std::set<double>{1.0, 2.5}));
}

TEST(Campaign, DistributionsHaveTheirMeans) {
  core::Rng rng(3);
  const Distribution u{Distribution::Kind::Uniform, 2.0, 6.0, {}};
  const Distribution k{Distribution::Kind::Integer, 0.0, 4.0, {}};
  std::map<double, int> hist;
  double sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double v = u.draw(rng);
    ASSERT_GE(v, 2.0);
    ASSERT_LE(v, 6.0);
    sum += v;
    ++hist[k.draw(rng)];
  }
  EXPECT_NEAR(sum / n, 4.0, 0.05);  // sd of the mean 0.008
  ASSERT_EQ(hist.size(), 5u);
  for (const auto& [value, count] : hist) EXPECT_NEAR(count, n / 5, 300) << value;  // sd 57
}

TEST(Campaign, RejectionsAreCountedByRuleAndNeverAltered) {
  // Draws run index 0 of a spec whose every draw breaks one rule: all
  // `attempts` draws are rejected, in order, by `rule`; returns the first detail.
  auto rejected_by = [](const std::string& body, int attempts, const std::string& rule,
                        const std::vector<std::string>& sets = {}) {
    const CampaignSpec spec = spec_from(body + "rules: {max_attempts: " + std::to_string(attempts) + "}\n");
    const CampaignWorld w = sample_world(spec, load_campaign_base(spec.base_config, sets), 0, 1);
    EXPECT_FALSE(w.accepted);
    EXPECT_EQ(w.rejections.size(), static_cast<std::size_t>(attempts));
    for (std::size_t i = 0; i < w.rejections.size(); ++i) {
      EXPECT_EQ(w.rejections[i].attempt, static_cast<int>(i));
      EXPECT_EQ(w.rejections[i].rule, rule) << body;
    }
    return w.rejections.empty() ? std::string() : w.rejections[0].detail;
  };
  // The start sits inside the (inflated) ridge.
  rejected_by("ridges: {count: 1, center: [25, 25, 0], semi_axes: [40, 5, 10]}\n", 7, "start_in_ridge_margin");
  // Shallower than the clearance under a 2 m canopy (h0 = 2, r0 = rr = 0: flat at 2 m).
  EXPECT_NE(rejected_by("ice: {h0: 2, r0: 0, rr: 0}\nstart: {position: [20, 20, 7.5]}\n", 3, "start_above_clearance")
                .find("5.5 m below the ice, needs 6"),
            std::string::npos);
  rejected_by("start: {position: [-5, 20, 12]}\n", 2, "start_outside_box");
  // Inside the box, outside the planner bounds (the base's, after --set).
  EXPECT_NE(rejected_by("", 1, "start_outside_box", {"planner.bounds.x=[50, 300]"}).find("outside the planner bounds"),
            std::string::npos);
  // Within the box margin (16.4 m) of a face: outside the planners' bounds.
  const std::vector<std::string> margin{"planner.box_margin=auto"};  // as floe campaign flies
  EXPECT_NE(rejected_by("start: {position: [8, 150, 12]}\n", 1, "start_outside_box", margin).find("outside the planner bounds"),
            std::string::npos);
  // 20 m from the west face heading west: neither 13.3 m turn stays inside
  // the bounds (16.4 m from the face); heading east along it is fine.
  EXPECT_NE(rejected_by("start: {position: [20, 150, 12], heading_deg: 180}\n", 2, "start_cannot_turn", margin)
                .find("both turns of radius 13.3"),
            std::string::npos);
  // Heading at a ridge margin 8 m ahead, with a face close on one side and a
  // second ridge on the other.
  rejected_by("start: {position: [150, 20, 12], heading_deg: 0}\n"
              "ridges: {count: 1, center: [172, 48, 0], semi_axes: [5, 40, 10], yaw_deg: 0}\n", 1,
              "start_cannot_turn", margin);
  {
    const CampaignSpec spec = spec_from("start: {position: [20, 150, 12], heading_deg: 90}\n");
    const CampaignBase base = load_campaign_base(spec.base_config, margin);
    const CampaignWorld w = sample_world(spec, base, 0, 1);
    EXPECT_TRUE(w.accepted);
    EXPECT_TRUE(w.rejections.empty());
  }
  // A ridge wall from the surface to below the box, across the whole box at
  // x = 80: the start's side is under 30 % of the area.
  rejected_by("ridges: {count: 1, center: [80, 150, 0], semi_axes: [5, 400, 40]}\n", 2, "no_safe_path");
  // Mixed: a ridge centre drawn near the start rejects some draws (under a
  // flat 1 m canopy, so that no other rule does); the accepted world is one
  // of the drawn ones, never moved.
  {
    const CampaignSpec spec = spec_from(R"(
ice: {h0: 1, r0: 0, rr: 0}
ridges: {count: 1, center: [{uniform: [0, 120]}, {uniform: [0, 120]}, 0], semi_axes: [30, 5, 10]}
)");
    const CampaignBase base = load_campaign_base(spec.base_config, {});
    int rejected = 0;
    for (int i = 0; i < 40; ++i) {
      const CampaignWorld w = sample_world(spec, base, i, 2);
      ASSERT_TRUE(w.accepted);
      rejected += static_cast<int>(w.rejections.size());
      for (const auto& r : w.rejections) EXPECT_EQ(r.rule, "start_in_ridge_margin");
      // The accepted world passes the rules as drawn.
      EXPECT_TRUE(check_world(spec, base, build_world(w.world, world_seed(w.run_seed)), w.start_position, w.start_heading_deg).rule.empty());
    }
    EXPECT_GT(rejected, 0);
  }
  // The paper's world itself passes.
  {
    const CampaignSpec spec = spec_from("");
    const CampaignBase base = load_campaign_base(spec.base_config, {});
    double fraction = 0;
    EXPECT_TRUE(check_world(spec, base, build_world(base.world, world_seed(6)), base.start_position, base.start_heading_deg, &fraction).rule.empty());
    EXPECT_GT(fraction, 0.9);
  }
}

TEST(Campaign, RunConfigLoadsBackToTheDrawnWorld) {
  const CampaignSpec spec = spec_from(std::string(kWide) + "mission: {end_time: 45, planners: [adaptive, lawnmower]}\n");
  const CampaignBase base = load_campaign_base(spec.base_config, {});
  for (int i = 0; i < 10; ++i) {
    const CampaignWorld w = sample_world(spec, base, i, 3);
    ASSERT_TRUE(w.accepted);
    const std::string text = campaign_run_config(spec, base, w, "lawnmower", {"gp.rate=5"});
    const core::ConfigDocument doc = core::ConfigDocument::from_string(text, "run.yaml");
    WorldConfig back;
    load_world_config(doc.section("world"), back);
    EXPECT_EQ(back.fractal.h0, w.world.fractal.h0);
    EXPECT_EQ(back.fractal.rr, w.world.fractal.rr);
    ASSERT_EQ(back.ridges.size(), w.world.ridges.size());
    for (std::size_t k = 0; k < back.ridges.size(); ++k) {
      EXPECT_EQ(back.ridges[k].center, w.world.ridges[k].center);
      EXPECT_EQ(back.ridges[k].semi_axes, w.world.ridges[k].semi_axes);
      EXPECT_EQ(back.ridges[k].yaw, w.world.ridges[k].yaw);
    }
    ASSERT_EQ(back.chla_blobs.size(), w.world.chla_blobs.size());
    for (std::size_t k = 0; k < back.chla_blobs.size(); ++k) {
      EXPECT_EQ(back.chla_blobs[k].center, w.world.chla_blobs[k].center);
      EXPECT_EQ(back.chla_blobs[k].lengthscales, w.world.chla_blobs[k].lengthscales);
      EXPECT_EQ(back.chla_blobs[k].amplitude, w.world.chla_blobs[k].amplitude);
    }
    const YAML::Node root = doc.root();
    EXPECT_EQ(root["seed"].as<std::uint64_t>(), w.run_seed);
    EXPECT_EQ(root["clock"]["end_time"].as<double>(), 45.0);
    EXPECT_EQ(root["planner"]["kind"].as<std::string>(), "lawnmower");
    EXPECT_EQ(root["vehicle"]["initial"]["position"][2].as<double>(), w.start_position.z());
    EXPECT_EQ(root["vehicle"]["initial"]["attitude_deg"][2].as<double>(), w.start_heading_deg);
    EXPECT_EQ(root["sim"]["sensors"]["chla"]["noise_std"].as<double>(), w.sensors.at("sim.sensors.chla.noise_std"));
    EXPECT_EQ(root["sim"]["sensors"]["chla"]["rate"].as<double>(), 0.2);  // the base's other keys kept
  }
}

TEST(Campaign, BadSpecsGetOneLineNamingTheKey) {
  auto error_of = [](const std::string& body) {
    try {
      spec_from(body);
    } catch (const core::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("ridges: {count: {integer: [0, 7]}}"),
            "test_spec.yaml: ridges.count: expected a whole number or an integer/choice distribution within [0, 4], got a map");
  EXPECT_NE(error_of("ice: {h0: {uniform: [3, 1]}}").find("test_spec.yaml: ice.h0.uniform: expected [lo, hi] with finite lo <= hi"),
            std::string::npos);
  EXPECT_NE(error_of("ice: {h0: {normal: [3, 1]}}").find("ice.h0: expected a number, {uniform"), std::string::npos);
  EXPECT_NE(error_of("chla: {count: 0}").find("chla.count"), std::string::npos);
  EXPECT_NE(error_of("start: {position: [1, 2]}").find("start.position: expected a sequence of 3 distributions"),
            std::string::npos);
  EXPECT_NE(error_of("mission: {planners: [adaptive, spiral]}").find("mission.planners"), std::string::npos);
  EXPECT_NE(error_of("ridgez: {}").find("ridgez"), std::string::npos);
  EXPECT_NE(error_of("ridges: {semi_axes: [1, 0, 1]}").find("ridges.semi_axes"), std::string::npos);
  EXPECT_THROW(parse_campaign_spec("runs: 3\n", "x.yaml"), core::ConfigError);  // base is required
}

TEST(Campaign, IntervalFormulas) {
  EXPECT_NEAR(clopper_pearson_upper95(0, 200), 1 - std::pow(0.05, 1.0 / 200), 1e-12);
  EXPECT_NEAR(clopper_pearson_upper95(0, 400), 0.007461, 1e-6);
  EXPECT_NEAR(clopper_pearson_upper95(1, 10), 0.3942, 1e-4);  // exact binomial tables
  const auto w0 = wilson_interval95(0, 10);
  EXPECT_EQ(w0[0], 0.0);
  EXPECT_NEAR(w0[1], 0.2775, 1e-4);
  const auto w5 = wilson_interval95(5, 10);
  EXPECT_NEAR(w5[0], 0.2366, 1e-4);
  EXPECT_NEAR(w5[1], 0.7634, 1e-4);
}

}  // namespace
}  // namespace floe::world
