// CF-1.8 NetCDF data products of a run folder (scripts/floe_netcdf.py):
// samples.nc and navigation.nc (featureType = trajectory) and map.nc (the
// final GP map: mean, sd, exceedance probability, column map, on its grid).
// The map comes from the survey products (science_run.hpp), computed first
// when the folder has none.
//
// export_netcdf() is what `floe export RUN_DIR --netcdf` and the end of
// `floe launch` call.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <utility>

#include "child_process.hpp"
#include "command.hpp"
#include "export_netcdf.hpp"
#include "floe/core/args.hpp"
#include "science_run.hpp"

namespace floe::app {

int export_netcdf(const std::string& run_dir, const std::string& origin, const std::string& out_dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(run_dir))
    throw floe::core::UsageError(run_dir + ": expected a run folder, got no such directory");
  double lat = NAN, lon = NAN;
  char rest = 0;
  if (std::sscanf(origin.c_str(), "%lf,%lf%c", &lat, &lon, &rest) != 2 || !(lat > -90 && lat < 90) ||
      !(lon >= -180 && lon <= 180))
    throw floe::core::UsageError("--origin: expected LAT,LON in decimal degrees (latitude in (-90, 90), longitude in "
                                 "[-180, 180]), got '" + origin + "'");
  for (const char* f : {"samples.csv", "trajectory.csv", "run.json"})
    if (!fs::exists(fs::path(run_dir) / f))
      throw floe::core::InputError(run_dir + ": expected " + f + " (floe report --summary-only writes it), got none");
  if (!fs::exists(fs::path(run_dir) / "science_map.csv") || !fs::exists(fs::path(run_dir) / "science.json"))
    write_science_products(run_dir, floe::report::ScienceOptions{}, std::nullopt, "", true, false);
  std::vector<std::string> argv{FLOE_PYTHON, FLOE_NETCDF_SCRIPT, run_dir, "--origin", origin};
  if (!out_dir.empty()) {
    argv.push_back("--out");
    argv.push_back(out_dir);
  }
  return run_and_wait(std::move(argv), "install python3-netcdf4: sudo scripts/setup");
}

}  // namespace floe::app
