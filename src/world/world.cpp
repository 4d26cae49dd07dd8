#include "floe/world/world.hpp"

#include "floe/core/random.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

#include "floe/core/angles.hpp"

namespace floe::world {

namespace {

using core::Check;
using core::ConfigReader;

Check<std::array<double, 2>> ordered_range() {
  return {"a sequence [min, max] of 2 finite numbers with min < max",
          [](const std::array<double, 2>& v) { return v[0] < v[1]; }};
}

Check<Eigen::Vector3d> all_positive3() {
  return {"a sequence of 3 numbers > 0", [](const Eigen::Vector3d& v) { return (v.array() > 0).all(); }};
}

void load_ice(ConfigReader r, WorldConfig& cfg) {
  r.optional_enum<IceSource>("source", cfg.ice_source,
                             {{"fractal", IceSource::Fractal}, {"csv", IceSource::Csv}, {"flat", IceSource::Flat}});
  r.optional("drift", cfg.ice_drift);
  switch (cfg.ice_source) {
    case IceSource::Fractal:
      r.optional("h0", cfg.fractal.h0, core::nonnegative());
      r.optional("r0", cfg.fractal.r0, core::nonnegative());
      r.optional("rr", cfg.fractal.rr, core::nonnegative());
      r.optional("passes", cfg.fractal.passes, core::int_in_range(0, 16));
      r.optional("lateral_unit", cfg.fractal.lateral_unit_m, core::positive());
      r.optional("spacing", cfg.ice_spacing_m, core::in_range(0.1, 1000.0));
      break;
    case IceSource::Flat:
      r.optional("draft", cfg.flat_draft_m, core::nonnegative());
      r.optional("spacing", cfg.ice_spacing_m, core::in_range(0.1, 1000.0));
      break;
    case IceSource::Csv: {
      std::string file;
      r.required("file", file, core::non_empty());
      std::filesystem::path path(file);
      if (path.is_relative()) path = std::filesystem::path(r.file()).parent_path() / path;
      if (!std::ifstream(path)) r.fail("file", "a readable CSV file", "'" + file + "' (" + path.string() + " cannot be read)");
      cfg.ice_file = path.string();
      break;
    }
  }
  r.finish();
}

void load_ridge(ConfigReader& r, Ridge& ridge, std::optional<Eigen::Vector2d>& drift) {
  r.required("center", ridge.center);
  r.required("semi_axes", ridge.semi_axes, all_positive3());
  double yaw_deg = 0.0;
  r.optional("yaw_deg", yaw_deg);
  ridge.yaw = core::deg_to_rad(yaw_deg);
  if (r.has("drift")) {
    Eigen::Vector2d d;
    r.required("drift", d);
    drift = d;
  }
}

void load_blob(ConfigReader& r, ChlaBlob& blob) {
  r.required("center", blob.center);
  r.optional("lengthscales", blob.lengthscales, all_positive3());
  r.optional("amplitude", blob.amplitude);
}

}  // namespace

void load_mission_box(ConfigReader r, MissionBox& box) {
  const char* axes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    std::array<double, 2> range{box.min[i], box.max[i]};
    r.optional(axes[i], range, ordered_range());
    box.min[i] = range[0];
    box.max[i] = range[1];
  }
  r.finish();
}

void load_world_config(ConfigReader r, WorldConfig& cfg) {
  load_mission_box(r.optional_section("box"), cfg.box);
  load_ice(r.optional_section("ice"), cfg);
  r.optional("ridge_drift", cfg.ridge_drift);

  std::vector<std::optional<Eigen::Vector2d>> own_drift(cfg.ridges.size());
  if (r.has("ridges")) {
    std::vector<Ridge> ridges;
    own_drift.clear();
    r.sequence("ridges", [&](ConfigReader& item, std::size_t) {
      ridges.emplace_back();
      own_drift.emplace_back();
      load_ridge(item, ridges.back(), own_drift.back());
    });
    cfg.ridges = std::move(ridges);
  } else {
    r.sequence("ridges", [](ConfigReader&, std::size_t) {});
  }
  for (std::size_t i = 0; i < cfg.ridges.size(); ++i) cfg.ridges[i].drift = own_drift[i].value_or(cfg.ridge_drift);

  ConfigReader chla = r.optional_section("chla");
  if (chla.has("blobs")) {
    std::vector<ChlaBlob> blobs;
    chla.sequence("blobs", [&](ConfigReader& item, std::size_t) {
      blobs.emplace_back();
      load_blob(item, blobs.back());
    });
    cfg.chla_blobs = std::move(blobs);
  } else {
    chla.sequence("blobs", [](ConfigReader&, std::size_t) {});
  }
  chla.finish();
  r.finish();
}

double World::min_ridge_value(const Eigen::Vector3d& p, double t_s, int* index) const {
  double best = std::numeric_limits<double>::infinity();
  int arg = -1;
  for (std::size_t i = 0; i < ridges.size(); ++i) {
    const double v = ridges[i].value(p, t_s);
    if (v < best) {
      best = v;
      arg = static_cast<int>(i);
    }
  }
  if (index) *index = arg;
  return best;
}

World build_world(const WorldConfig& cfg, std::uint64_t seed) {
  World w;
  w.box = cfg.box;
  switch (cfg.ice_source) {
    case IceSource::Fractal:
      w.ice = IceCanopy::generate_fractal(cfg.fractal, cfg.box, cfg.ice_spacing_m, seed);
      break;
    case IceSource::Csv:
      w.ice = IceCanopy::load_csv(cfg.ice_file);
      break;
    case IceSource::Flat:
      w.ice = IceCanopy::flat(cfg.box, cfg.ice_spacing_m, cfg.flat_draft_m);
      break;
  }
  w.ice.drift = cfg.ice_drift;
  w.ridges = cfg.ridges;
  w.chla = ChlaField(cfg.chla_blobs);
  return w;
}

std::uint64_t world_seed(std::uint64_t run_seed) { return floe::core::derive_seed(run_seed, "world.ice"); }

}  // namespace floe::world
