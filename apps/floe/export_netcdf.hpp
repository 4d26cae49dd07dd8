// CF NetCDF export of a run folder (cmd_export_netcdf.cpp).
#pragma once

#include <string>

namespace floe::app {

// Writes samples.nc, navigation.nc and map.nc of RUN_DIR into out_dir
// (default RUN_DIR/netcdf) with scripts/floe_netcdf.py; origin "LAT,LON".
// Computes the survey products first when science_map.csv is missing.
// Returns the script's exit code (2: bad input, one line on stderr).
int export_netcdf(const std::string& run_dir, const std::string& origin, const std::string& out_dir);

}  // namespace floe::app
