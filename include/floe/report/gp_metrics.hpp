// How well the GP map matches the true Chla field: RMSE of the posterior
// mean against the truth on a regular grid over the mission box, and over
// its hotspot part (true Chla >= hotspot level), replaying the run's GP_MODEL
// messages through a replica (runtime/gp_link.hpp) - the planners' view.
//   series: at every snapshot, on a coarse grid (10 m x 10 m x 2 m)
//   end:    the final model, on a fine grid (5 m x 5 m x 1 m)
#pragma once

#include <floe_msgs/gp_model_t.hpp>

#include <string>
#include <vector>

#include "floe/core/json.hpp"
#include "floe/gp/config.hpp"
#include "floe/world/box.hpp"
#include "floe/world/chla.hpp"

namespace floe::report {

struct GridError {
  double rmse_box = 0.0;      // mg/m^3, over every grid point
  double rmse_hotspot = 0.0;  // mg/m^3, over the points with true Chla >= level (NaN when none)
  std::size_t points = 0, hotspot_points = 0;
};

GridError map_error(const floe::gp::GaussianProcess& gp, const floe::world::ChlaField& truth,
                    const floe::world::MissionBox& box, const Eigen::Vector3d& spacing, double hotspot_level);

// Appends "gp": {...} to the summary and writes gp_rmse.csv (t, samples, rmse_box, rmse_hotspot).
void write_gp_metrics(floe::core::JsonWriter& w, const std::vector<floe_msgs::gp_model_t>& messages,
                      const floe::gp::GpOptions& options, const floe::world::ChlaField& truth,
                      const floe::world::MissionBox& box, double hotspot_level, const std::string& run_dir);

}  // namespace floe::report
