// The survey products of a run folder (floe science), for the commands that
// need them (floe science, floe export --netcdf; summary.json computes the same
// products in report/gp_metrics.cpp).
#pragma once

#include <optional>
#include <string>

#include "floe/report/science.hpp"

namespace floe::app {

// Rebuilds the run's final GP (GP_MODEL replay of run.lcmlog, else
// samples.csv + config.yaml gp), computes the science products with
// `options` (level: the given one, else the config's report.hotspot_level)
// and writes out_json (default RUN_DIR/science.json) with science_map.csv and
// science_column.csv next to it; the truth block when the config has the
// world and with_truth. `print`: a few summary lines on stdout.
// InputError (exit 2) on bad input, before any computation.
void write_science_products(const std::string& run_dir, floe::report::ScienceOptions options,
                            const std::optional<double>& level, const std::string& out_json, bool with_truth,
                            bool print);

}  // namespace floe::app
