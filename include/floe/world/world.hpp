// The simulated world: mission box, ice canopy, ridges and the Chla field,
// and its YAML block. Defaults are the paper's case study
// (shared/spec/case-study.md), so `world: {}` gives the paper's world:
//
//   world:
//     box: {x: [0, 300], y: [0, 300], z: [0, 30]}              # m, NED; min < max
//     ice: {source: fractal, h0: 2.0, r0: 2.0, rr: 2.0, passes: 7, lateral_unit: 100,
//           spacing: 2.0, drift: [0, 0]}
//       # or {source: csv, file: ice.csv, drift: [0, 0]}      file relative to the YAML file's folder
//       # or {source: flat, draft: 1.5, spacing: 2.0}
//     ridges: [{center: [100, 100, 0], semi_axes: [75, 7.5, 15], yaw_deg: 0, drift: [0, 0]}, ...]
//       # absent: the paper's two ridges; [] : none; an item's drift defaults to ridge_drift
//     ridge_drift: [0, 0]                                     # m/s, NED x, y
//     chla: {blobs: [{center: [250, 150, 12], lengthscales: [75, 75, 4], amplitude: 1.0}, ...]}
//       # absent blobs: the paper's three
//
// Keys only valid for one ice source (h0 with csv, file with fractal, ...)
// are rejected as unknown keys.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "floe/core/config.hpp"
#include "floe/world/box.hpp"
#include "floe/world/chla.hpp"
#include "floe/world/ice.hpp"
#include "floe/world/ridge.hpp"

namespace floe::world {

enum class IceSource { Fractal, Csv, Flat };

struct WorldConfig {
  MissionBox box;
  IceSource ice_source = IceSource::Fractal;
  FractalIceParams fractal;                                // source: fractal
  double ice_spacing_m = 2.0;                              // grid spacing (m), fractal and flat
  std::string ice_file;                                    // source: csv; resolved against the YAML folder
  double flat_draft_m = 0.0;                               // source: flat
  Eigen::Vector2d ice_drift = Eigen::Vector2d::Zero();     // canopy velocity (m/s), NED x, y
  std::vector<Ridge> ridges = paper_ridges();              // drift already filled in
  Eigen::Vector2d ridge_drift = Eigen::Vector2d::Zero();   // default drift of the ridges (m/s)
  std::vector<ChlaBlob> chla_blobs = ChlaField::paper().blobs();
};

// Reads the `world` block (r is the reader ON that block) and calls
// r.finish(). Throws floe::core::ConfigError (one line) on bad input.
void load_world_config(floe::core::ConfigReader r, WorldConfig& cfg);

class World {
 public:
  MissionBox box;
  IceCanopy ice;
  std::vector<Ridge> ridges;
  ChlaField chla;

  // Vertical ice clearance a_ice = z - t_ice(x, y, t) (m); < 0 inside the ice.
  double ice_clearance(const Eigen::Vector3d& p, double t_s) const {
    return p.z() - ice.draft_at(p.x(), p.y(), t_s);
  }
  // min over ridges of value(p, t) (+inf without ridges); *index gets the
  // argmin (-1 without ridges) when non-null.
  double min_ridge_value(const Eigen::Vector3d& p, double t_s, int* index = nullptr) const;
};

// Builds the world; the fractal canopy is drawn with `seed` (the caller
// derives it from the run seed, e.g. core::derive_seed(seed, "world.ice")).
// Throws floe::core::InputError when the ice CSV is bad.
World build_world(const WorldConfig& cfg, std::uint64_t seed);

// The seed the processes and the report draw the world with, from the run's
// seed: every process that rebuilds the world gets the same canopy.
std::uint64_t world_seed(std::uint64_t run_seed);

}  // namespace floe::world
