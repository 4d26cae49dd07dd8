// What a run folder holds besides the log, all computed from run.lcmlog
// (and run.json / config.yaml) after the run, also after an abort:
//
//   trajectory.csv  t, true vehicle state (VEHICLE_TRUTH: x y z phi theta psi u v w p q r,
//                   actual rudder stern rpm), the command and the reference the
//                   controller tracked at the same mission time, and the error
//                   e = p_true - p_ref (m, NED)
//   samples.csv     t, seq, x, y, z, value, true_value (Chla, mg/m^3)
//   events.csv      t, source, kind, severity, ridge, x, y, z, value, text
//   summary.json    run (mission/wall time, real-time factor, verdict), safety
//                   (the simulator's monitor), tracking (RMS/max of |e| and of the
//                   depth error, all and after settling), actuators (fin sign
//                   changes per minute), samples, planners, gp, processes, events
//
// The log alone decides every number: a summary can be recomputed any time
// with `floe report --summary-only RUN_DIR`.
#pragma once

#include <string>

#include "floe/core/json.hpp"
#include "floe/world/world.hpp"

namespace floe::report {

struct ProductOptions {
  double settle_time_s = 30.0;  // tracking.settled starts this long after the controller became active
  double hotspot_level = 1.0;   // mg/m^3: Chla level of the "hotspot" metrics (case-study.md)
};

// Writes trajectory.csv, samples.csv, events.csv and summary.json into
// run_dir. Options come from the run's `report:` block when present
// (config.yaml in the folder); throws std::runtime_error when there is no log.
void write_run_products(const std::string& run_dir);
void write_run_products(const std::string& run_dir, const ProductOptions& options);

// The summary's "world" object (its key included): box, ridges and Chla
// blobs as the figures and viewers draw them.
void write_world_json(floe::core::JsonWriter& w, const floe::world::WorldConfig& world);

}  // namespace floe::report
