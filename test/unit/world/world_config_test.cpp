// YAML loaders of the world, the sensors and the safety monitor.
#include <gtest/gtest.h>

#include "floe/core/angles.hpp"
#include "floe/world/safety.hpp"
#include "floe/world/sensors.hpp"
#include "floe/world/world.hpp"
#include "test_util.hpp"

using floe::core::ConfigDocument;
using floe::core::ConfigError;
using namespace floe::world;

namespace {

WorldConfig world_from(const std::string& yaml, const std::string& name = "run.yaml") {
  const auto doc = ConfigDocument::from_string(yaml, name);
  WorldConfig cfg;
  load_world_config(doc.section("world"), cfg);
  return cfg;
}

template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string world_error(const std::string& yaml) {
  return error_of([&] { world_from(yaml); });
}

std::string sensor_error(const std::string& yaml) {
  return error_of([&] {
    SensorConfig cfg;
    load_sensor_config(ConfigDocument::from_string(yaml, "run.yaml").section("sensors"), cfg);
  });
}

}  // namespace

TEST(WorldConfig, EmptyBlockIsThePaperWorld) {
  const WorldConfig cfg = world_from("world: {}");
  EXPECT_EQ(cfg.box.min, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(cfg.box.max, Eigen::Vector3d(300, 300, 30));
  EXPECT_EQ(cfg.ice_source, IceSource::Fractal);
  EXPECT_EQ(cfg.fractal.h0, 2.0);
  EXPECT_EQ(cfg.fractal.r0, 2.0);
  EXPECT_EQ(cfg.fractal.rr, 2.0);
  EXPECT_EQ(cfg.ice_spacing_m, 2.0);
  EXPECT_EQ(cfg.ice_drift, Eigen::Vector2d::Zero());
  ASSERT_EQ(cfg.ridges.size(), 2u);
  EXPECT_EQ(cfg.ridges[0].center, Eigen::Vector3d(100, 100, 0));
  EXPECT_EQ(cfg.ridges[1].center, Eigen::Vector3d(150, 200, 0));
  EXPECT_EQ(cfg.ridges[1].semi_axes, Eigen::Vector3d(75, 7.5, 15));
  EXPECT_EQ(cfg.ridges[1].yaw, 0.0);
  ASSERT_EQ(cfg.chla_blobs.size(), 3u);
  EXPECT_EQ(cfg.chla_blobs[1].center, Eigen::Vector3d(150, 250, 8));
  EXPECT_EQ(cfg.chla_blobs[1].lengthscales, Eigen::Vector3d(75, 75, 4));

  const World w = build_world(cfg, 17);
  EXPECT_EQ(w.ice.nx(), 151);
  EXPECT_GE(w.ice.min_draft(), 0.0);
  EXPECT_EQ(w.ice.drafts(), IceCanopy::generate_fractal({}, MissionBox{}, 2.0, 17).drafts());
  EXPECT_NEAR(w.chla.value({250, 250, 10}), ChlaField::paper().value({250, 250, 10}), 0.0);
  int which = -2;
  EXPECT_NEAR(w.min_ridge_value({150, 200, 0}, 0.0, &which), 0.0, 0.0);
  EXPECT_EQ(which, 1);
}

TEST(WorldConfig, EveryKey) {
  const WorldConfig cfg = world_from(R"(
world:
  box: {x: [-10, 200], y: [0, 100], z: [0, 40]}
  ice: {source: fractal, h0: 1.0, r0: 0.5, rr: 0.25, passes: 5, lateral_unit: 50, spacing: 4.0, drift: [0.1, -0.2]}
  ridges:
    - {center: [50, 50, 0], semi_axes: [20, 5, 10], yaw_deg: 90}
    - {center: [80, 50, 0], semi_axes: [20, 5, 10], drift: [0, 0.3]}
  ridge_drift: [0.05, 0]
  chla: {blobs: [{center: [10, 20, 5], lengthscales: [30, 30, 3], amplitude: 2.5}]}
)");
  EXPECT_EQ(cfg.box.min.x(), -10.0);
  EXPECT_EQ(cfg.box.max.z(), 40.0);
  EXPECT_EQ(cfg.fractal.h0, 1.0);
  EXPECT_EQ(cfg.fractal.passes, 5);
  EXPECT_EQ(cfg.fractal.lateral_unit_m, 50.0);
  EXPECT_EQ(cfg.ice_spacing_m, 4.0);
  EXPECT_EQ(cfg.ice_drift, Eigen::Vector2d(0.1, -0.2));
  ASSERT_EQ(cfg.ridges.size(), 2u);
  EXPECT_DOUBLE_EQ(cfg.ridges[0].yaw, floe::core::kPi / 2);
  EXPECT_EQ(cfg.ridges[0].drift, Eigen::Vector2d(0.05, 0));  // ridge_drift
  EXPECT_EQ(cfg.ridges[1].drift, Eigen::Vector2d(0, 0.3));   // its own
  ASSERT_EQ(cfg.chla_blobs.size(), 1u);
  EXPECT_EQ(cfg.chla_blobs[0].amplitude, 2.5);
  const World w = build_world(cfg, 1);
  EXPECT_EQ(w.ice.nx(), 54);  // 210 m / 4 m -> 53 cells
  EXPECT_EQ(w.ice.drift, Eigen::Vector2d(0.1, -0.2));
  EXPECT_DOUBLE_EQ(w.chla.value({10, 20, 5}), 2.5);
}

TEST(WorldConfig, EmptyListsAndDefaultDrift) {
  const WorldConfig cfg = world_from("world: {ridges: [], ridge_drift: [1, 2], chla: {blobs: []}}");
  EXPECT_TRUE(cfg.ridges.empty());
  EXPECT_TRUE(cfg.chla_blobs.empty());
  const WorldConfig drifting = world_from("world: {ridge_drift: [1, 2]}");
  ASSERT_EQ(drifting.ridges.size(), 2u);
  EXPECT_EQ(drifting.ridges[1].drift, Eigen::Vector2d(1, 2));
}

TEST(WorldConfig, FlatAndCsvIce) {
  const World flat = build_world(world_from("world: {ice: {source: flat, draft: 1.25, spacing: 5}}"), 0);
  EXPECT_DOUBLE_EQ(flat.ice.draft(77, 33), 1.25);

  // A relative CSV path is relative to the YAML file's folder.
  const auto dir = floe::world::test::temp_dir();
  std::filesystem::create_directories(dir / "maps");
  IceCanopy::flat(MissionBox{}, 50.0, 3.0).save_csv((dir / "maps" / "ice.csv").string());
  floe::world::test::write_file(dir / "run.yaml", "world: {ice: {source: csv, file: maps/ice.csv, drift: [0, 1]}}\n");
  const auto doc = ConfigDocument::load_file((dir / "run.yaml").string());
  WorldConfig cfg;
  load_world_config(doc.section("world"), cfg);
  EXPECT_EQ(cfg.ice_file, (dir / "maps" / "ice.csv").string());
  const World w = build_world(cfg, 0);
  EXPECT_DOUBLE_EQ(w.ice.draft(10, 10), 3.0);
  EXPECT_EQ(w.ice.drift, Eigen::Vector2d(0, 1));

  EXPECT_EQ(world_error("world: {ice: {source: csv, file: nope.csv}}"),
            "run.yaml: world.ice.file: expected a readable CSV file, got 'nope.csv' (nope.csv cannot be read)");
}

TEST(WorldConfig, OneLineErrors) {
  EXPECT_EQ(world_error("world: {boxx: {}}"), "run.yaml: world.boxx: expected a known key here, got an unknown key");
  EXPECT_EQ(world_error("world: {box: {x: [300, 0]}}"),
            "run.yaml: world.box.x: expected a sequence [min, max] of 2 finite numbers with min < max, got a "
            "sequence of 2");
  EXPECT_EQ(world_error("world: {box: {w: [0, 1]}}"), "run.yaml: world.box.w: expected a known key here, got an unknown key");
  EXPECT_EQ(world_error("world: {ice: {source: lidar}}"),
            "run.yaml: world.ice.source: expected one of fractal, csv, flat, got 'lidar'");
  EXPECT_EQ(world_error("world: {ice: {h0: -1}}"), "run.yaml: world.ice.h0: expected a number >= 0, got '-1'");
  EXPECT_EQ(world_error("world: {ice: {spacing: 0}}"),
            "run.yaml: world.ice.spacing: expected a number in [0.1, 1000], got '0'");
  EXPECT_EQ(world_error("world: {ice: {passes: 2.5}}"),
            "run.yaml: world.ice.passes: expected an integer in [0, 16], got '2.5'");
  EXPECT_EQ(world_error("world: {ice: {source: flat, h0: 1}}"),
            "run.yaml: world.ice.h0: expected a known key here, got an unknown key");
  EXPECT_EQ(world_error("world: {ice: {source: csv}}"),
            "run.yaml: world.ice.file: expected a non-empty string, got nothing (the key is missing)");
  EXPECT_EQ(world_error("world: {ridges: [{center: [1, 2, 3], semi_axes: [1, 0, 1]}]}"),
            "run.yaml: world.ridges[0].semi_axes: expected a sequence of 3 numbers > 0, got a sequence of 3");
  EXPECT_EQ(world_error("world: {ridges: [{center: [1, 2, 3], semi_axes: [1, 1, 1], yaw: 1}]}"),
            "run.yaml: world.ridges[0].yaw: expected a known key here, got an unknown key");
  EXPECT_EQ(world_error("world: {ridges: [{semi_axes: [1, 1, 1]}]}"),
            "run.yaml: world.ridges[0].center: expected a sequence of 3 finite numbers, got nothing (the key is missing)");
  EXPECT_EQ(world_error("world: {ridge_drift: [1, 2, 3]}"),
            "run.yaml: world.ridge_drift: expected a sequence of 2 finite numbers, got a sequence of 3");
  EXPECT_EQ(world_error("world: {chla: {blobs: [{center: [1, 2, 3], lengthscales: [1, 1, -1]}]}}"),
            "run.yaml: world.chla.blobs[0].lengthscales: expected a sequence of 3 numbers > 0, got a sequence of 3");
  EXPECT_EQ(world_error("world: {chla: {blob: []}}"),
            "run.yaml: world.chla.blob: expected a known key here, got an unknown key");
}

TEST(SensorConfig, DefaultsAndEveryKey) {
  SensorConfig d;
  load_sensor_config(ConfigDocument::from_string("sensors: {}", "run.yaml").section("sensors"), d);
  EXPECT_EQ(d.chla.rate_hz, 0.2);
  EXPECT_EQ(d.chla.noise_std, 0.001);
  EXPECT_FALSE(d.chla.clamp_nonnegative);
  EXPECT_EQ(d.dvl.rate_hz, 1.0);
  EXPECT_EQ(d.dvl.max_range_m, 100.0);
  EXPECT_EQ(d.dvl.noise_std_m, 0.0);
  EXPECT_EQ(d.ridges.rate_hz, 1.0);
  EXPECT_EQ(d.ridges.range_m, 60.0);
  EXPECT_TRUE(d.ridges.all_known);
  EXPECT_EQ(d.navigation.rate_hz, 20.0);
  EXPECT_EQ(d.navigation.position_noise_std_m, 0.0);

  SensorConfig c;
  load_sensor_config(ConfigDocument::from_string(R"(
sensors:
  chla: {rate: 0.5, noise_std: 0.01, clamp_nonnegative: true}
  dvl: {rate: 2, max_range: 50, noise_std: 0.1}
  ridges: {rate: 0.5, range: 30, all_known: false}
  navigation: {rate: 10, position_noise_std: 0.5, attitude_noise_std_deg: 1, velocity_noise_std: 0.05, rate_noise_std_deg: 0.1}
)", "run.yaml").section("sensors"), c);
  EXPECT_EQ(c.chla.rate_hz, 0.5);
  EXPECT_TRUE(c.chla.clamp_nonnegative);
  EXPECT_EQ(c.dvl.max_range_m, 50.0);
  EXPECT_EQ(c.dvl.noise_std_m, 0.1);
  EXPECT_FALSE(c.ridges.all_known);
  EXPECT_EQ(c.ridges.range_m, 30.0);
  EXPECT_DOUBLE_EQ(c.navigation.attitude_noise_std_rad, floe::core::deg_to_rad(1.0));
  EXPECT_DOUBLE_EQ(c.navigation.rate_noise_std_radps, floe::core::deg_to_rad(0.1));
  EXPECT_EQ(c.navigation.velocity_noise_std_mps, 0.05);
}

TEST(SensorConfig, OneLineErrors) {
  EXPECT_EQ(sensor_error("sensors: {dvl: {range: 5}}"),
            "run.yaml: sensors.dvl.range: expected a known key here, got an unknown key");
  EXPECT_EQ(sensor_error("sensors: {chla: {rate: 0}}"),
            "run.yaml: sensors.chla.rate: expected a rate in (0, 1000] Hz, got '0'");
  EXPECT_EQ(sensor_error("sensors: {chla: {noise_std: -0.1}}"),
            "run.yaml: sensors.chla.noise_std: expected a number >= 0, got '-0.1'");
  EXPECT_EQ(sensor_error("sensors: {ridges: {all_known: maybe}}"),
            "run.yaml: sensors.ridges.all_known: expected true or false, got 'maybe'");
  EXPECT_EQ(sensor_error("sensors: {sonar: {}}"), "run.yaml: sensors.sonar: expected a known key here, got an unknown key");
}

TEST(SafetyConfig, LoadsAndRejects) {
  SafetyConfig c;
  load_safety_config(ConfigDocument::from_string("safety: {min_clearance: 3, report_cleared: false, refine_iterations: 0}",
                                                 "run.yaml")
                         .section("safety"),
                     c);
  EXPECT_EQ(c.min_clearance_m, 3.0);
  EXPECT_FALSE(c.report_cleared);
  EXPECT_EQ(c.refine_iterations, 0);
  EXPECT_EQ(error_of([] {
              SafetyConfig s;
              load_safety_config(ConfigDocument::from_string("safety: {min_clearance: -1}", "run.yaml").section("safety"), s);
            }),
            "run.yaml: safety.min_clearance: expected a number >= 0, got '-1'");
}
