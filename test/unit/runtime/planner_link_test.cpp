#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "floe/runtime/planner_link.hpp"
#include "floe/world/campaign.hpp"

using floe::runtime::PlannerSettings;

TEST(PlannerLink, IceDraftFromTheDvl) {
  PlannerSettings s;
  s.default_draft = 1.5;
  EXPECT_EQ(floe::runtime::ice_draft(s, std::nullopt), 1.5);
  floe_msgs::ice_altitude_t m{};
  m.valid = true;
  m.vehicle_depth = 12.0;
  m.altitude = 9.5;
  m.max_range = 100;
  EXPECT_DOUBLE_EQ(floe::runtime::ice_draft(s, m), 2.5);  // t_ice = z - a_ice
  m.valid = false;
  EXPECT_DOUBLE_EQ(floe::runtime::ice_draft(s, m), 0.0);  // ice beyond range: above the surface here
  const auto c = floe::runtime::make_constraints(s, std::nullopt, std::nullopt);
  EXPECT_DOUBLE_EQ(c.min_clearance, s.min_clearance + s.clearance_margin);
}

TEST(PlannerLink, YawedRidgeIsTheDetectedEllipsoidInflatedByTheMargin) {
  PlannerSettings s;
  s.ridge_margin = 2.0;
  floe_msgs::ridge_detections_t r{};
  r.num_ridges = 1;
  r.id = {0};
  r.center = {{100, 100, 0}};
  r.semi_axes = {{75, 7.5, 15}};
  r.yaw = {0.6};
  const auto c = floe::runtime::make_constraints(s, std::nullopt, r);
  ASSERT_EQ(c.ridges.size(), 1u);
  EXPECT_EQ(c.ridges[0].yaw, 0.6);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d u(n(rng), n(rng), n(rng));
    u.normalize();
    const Eigen::Vector3d local(77 * u.x(), 9.5 * u.y(), 17 * u.z());  // on the inflated ridge's surface
    const double cy = std::cos(0.6), sy = std::sin(0.6);
    const Eigen::Vector3d p(100 + cy * local.x() - sy * local.y(), 100 + sy * local.x() + cy * local.y(), local.z());
    ASSERT_NEAR(c.ridges[0].level(p), 1.0, 1e-12);
  }
  // Across the ridge (its minor axis), 9.5 m from the centre is the surface;
  // along the box axes the yawed ridge is not the axis-aligned one.
  const Eigen::Vector3d across(100 - std::sin(0.6) * 9.5, 100 + std::cos(0.6) * 9.5, 0);
  EXPECT_NEAR(c.ridges[0].level(across), 1.0, 1e-12);
  EXPECT_LT(c.ridges[0].level(Eigen::Vector3d(100, 109.5, 0)), 1.0);
}

TEST(PlannerLink, PlanMessagesRoundTrip) {
  floe::planning::Plan p;
  p.t0 = 12.5;
  p.dt = 2.0;
  p.initial_state << 1, 2, 3, 0.1, 0.2;
  p.inputs = floe::planning::InputMatrix::Random(3, 4);
  p.states = floe::planning::StateMatrix::Random(5, 4);
  const auto q = floe::runtime::from_message(floe::runtime::to_message(p, "ltp"));
  EXPECT_EQ(q.t0, p.t0);
  EXPECT_EQ(q.initial_state, p.initial_state);
  EXPECT_TRUE(q.inputs == p.inputs);
  EXPECT_TRUE(q.states == p.states);
}

TEST(PlannerLink, PlannerBlockErrors) {
  auto doc = floe::core::ConfigDocument::from_string("planner: {bounds: {u: [3, 2]}}", "p.yaml");
  PlannerSettings s;
  try {
    floe::runtime::load_planner_settings(doc.section("planner"), s);
    FAIL();
  } catch (const floe::core::ConfigError& e) {
    EXPECT_STREQ(e.what(), "p.yaml: planner.bounds.u: expected [lo, hi] with lo <= hi, got a sequence of 2");
  }
  auto lm = floe::core::ConfigDocument::from_string("planner: {kind: lawnmower, lawnmower: {depths: []}}", "p.yaml");
  EXPECT_THROW(floe::runtime::load_planner_settings(lm.section("planner"), s), floe::core::ConfigError);
}

namespace {
PlannerSettings settings_of(const floe::core::ConfigDocument& doc) {
  PlannerSettings s;
  floe::runtime::load_planner_settings(doc.optional_section("planner"), s);
  return s;
}
std::string box_margin_error(const std::string& yaml) {
  const auto doc = floe::core::ConfigDocument::from_string(yaml, "b.yaml");
  try {
    PlannerSettings s = settings_of(doc);
    floe::runtime::apply_box_margin(doc, s);
  } catch (const floe::core::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(PlannerLink, BoxMarginKeepsThePositionBoundsInsideTheMissionBox) {
  // auto: L = stp.max_lead + u_max / stp.rate = 4 + 2 * 0.2 m on the z faces,
  // ridge_margin + L = 16.4 m on the x, y faces.
  auto doc = floe::core::ConfigDocument::from_string(
      "world: {box: {x: [0, 300], y: [0, 300], z: [0, 30]}}\nstp: {max_lead: 4, rate: 5}\n"
      "planner: {bounds: {x: [0, 300], y: [0, 300], z: [0, 30], u: [2, 2]}, ridge_margin: 12}",
      "b.yaml");
  PlannerSettings s = settings_of(doc);
  EXPECT_FALSE(s.box_margin.has_value());
  auto m = floe::runtime::apply_box_margin(doc, s);
  EXPECT_DOUBLE_EQ(m.horizontal, 16.4);
  EXPECT_DOUBLE_EQ(m.vertical, 4.4);
  EXPECT_DOUBLE_EQ(s.bounds.x.lo, 16.4);
  EXPECT_DOUBLE_EQ(s.bounds.x.hi, 283.6);
  EXPECT_DOUBLE_EQ(s.bounds.y.lo, 16.4);
  EXPECT_DOUBLE_EQ(s.bounds.y.hi, 283.6);
  EXPECT_DOUBLE_EQ(s.bounds.z.lo, 4.4);
  EXPECT_DOUBLE_EQ(s.bounds.z.hi, 25.6);

  // The rule follows the STP's lead sphere, its period, the top speed and
  // (horizontally) the ridge margin.
  doc = floe::core::ConfigDocument::from_string(
      "stp: {max_lead: 6, rate: 2}\nplanner: {bounds: {u: [1, 3]}, box_margin: auto, ridge_margin: 3}", "b.yaml");
  s = settings_of(doc);
  m = floe::runtime::apply_box_margin(doc, s);
  EXPECT_DOUBLE_EQ(m.horizontal, 10.5);
  EXPECT_DOUBLE_EQ(m.vertical, 7.5);
  EXPECT_DOUBLE_EQ(s.bounds.x.hi, 289.5);

  // A fixed margin on every face; planner.bounds tighter than the box stay
  // as they are, and a box smaller than planner.bounds narrows them.
  doc = floe::core::ConfigDocument::from_string(
      "world: {box: {x: [50, 250]}}\nplanner: {bounds: {y: [20, 200]}, box_margin: 10}", "b.yaml");
  s = settings_of(doc);
  m = floe::runtime::apply_box_margin(doc, s);
  EXPECT_DOUBLE_EQ(m.horizontal, 10.0);
  EXPECT_DOUBLE_EQ(m.vertical, 10.0);
  EXPECT_DOUBLE_EQ(s.bounds.x.lo, 60.0);
  EXPECT_DOUBLE_EQ(s.bounds.x.hi, 240.0);
  EXPECT_DOUBLE_EQ(s.bounds.y.lo, 20.0);
  EXPECT_DOUBLE_EQ(s.bounds.y.hi, 200.0);
  EXPECT_DOUBLE_EQ(s.bounds.z.lo, 10.0);
  EXPECT_DOUBLE_EQ(s.bounds.z.hi, 20.0);
}

TEST(PlannerLink, BoxMarginErrors) {
  EXPECT_EQ(box_margin_error("planner: {box_margin: 20}"),
            "b.yaml: planner.box_margin: expected position bounds left on z (planner.bounds inside world.box by the "
            "box margin 20 m, 20 m vertically), got none: [20, 10]");
  EXPECT_NE(box_margin_error("planner: {box_margin: -1}").find("planner.box_margin: expected auto or a margin in metres"),
            std::string::npos);
  EXPECT_NE(box_margin_error("planner: {box_margin: wide}").find("planner.box_margin"), std::string::npos);
  // The lawnmower's survey must lie inside the narrowed bounds.
  EXPECT_EQ(box_margin_error("planner: {kind: lawnmower, lawnmower: {box_min: [10, 30], box_max: [270, 270]}}"),
            "b.yaml: planner.lawnmower: expected a survey inside the planners' x bounds [16.4, 283.6] (planner.bounds "
            "inside world.box by the box margin 16.4 m, 4.4 m vertically), got [10, 270]");
  EXPECT_NE(box_margin_error("planner: {kind: lawnmower, lawnmower: {depths: [28]}}").find("planner.lawnmower.depths"),
            std::string::npos);
  EXPECT_EQ(box_margin_error("planner: {kind: lawnmower}"), "");
}

TEST(PlannerLink, CampaignRulesUseThePlannersPositionBounds) {
  // The campaign's rejection rules (world/campaign.hpp) check starts against
  // the same bounds floe-ltp and floe-stp fly with, for the paper's config
  // and for one that leaves every key at its default.
  const std::string paper = std::string(FLOE_SOURCE_DIR) + "/config/under_ice.yaml";
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{}, std::vector<std::string>{"stp.max_lead=2.5", "planner.bounds.u=[1.5, 2.5]"},
        std::vector<std::string>{"planner.ridge_margin=2"}, std::vector<std::string>{"planner.box_margin=7"}}) {
    const auto base = floe::world::load_campaign_base(paper, sets);
    PlannerSettings s = settings_of(base.doc);
    const auto m = floe::runtime::apply_box_margin(base.doc, s);
    EXPECT_DOUBLE_EQ(base.box_margin.horizontal, m.horizontal);
    EXPECT_DOUBLE_EQ(base.box_margin.vertical, m.vertical);
    EXPECT_DOUBLE_EQ(base.planner_bounds.min.x(), s.bounds.x.lo);
    EXPECT_DOUBLE_EQ(base.planner_bounds.max.x(), s.bounds.x.hi);
    EXPECT_DOUBLE_EQ(base.planner_bounds.min.y(), s.bounds.y.lo);
    EXPECT_DOUBLE_EQ(base.planner_bounds.max.y(), s.bounds.y.hi);
    EXPECT_DOUBLE_EQ(base.planner_bounds.min.z(), s.bounds.z.lo);
    EXPECT_DOUBLE_EQ(base.planner_bounds.max.z(), s.bounds.z.hi);
  }
  const auto bare = floe::core::ConfigDocument::from_string("seed: 1", "bare.yaml");
  PlannerSettings s = settings_of(bare);
  const auto m = floe::runtime::apply_box_margin(bare, s);  // StpConfig's, Bounds' and PlannerSettings' defaults
  EXPECT_DOUBLE_EQ(m.horizontal, 16.4);
  EXPECT_DOUBLE_EQ(m.vertical, 4.4);
}
