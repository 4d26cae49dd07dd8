#!/usr/bin/python3
"""CF-1.8 NetCDF data products of a floe run folder.

    floe_netcdf.py RUN_DIR [--origin LAT,LON] [--out DIR]

writes into DIR (default RUN_DIR/netcdf):
  samples.nc     the Chla samples (samples.csv), featureType = trajectory
  navigation.nc  the vehicle's navigation (trajectory.csv), featureType = trajectory
  map.nc         the final GP map (science_map.csv, science_column.csv,
                 science.json of `floe science`): posterior mean, standard
                 deviation and exceedance probability on the grid's cell
                 centres, the depth-integrated column map, with coordinates

Positions: floe works in local NED metres (x north, y east, z depth positive
down) from a geographic origin; latitude and longitude follow from the origin
with the WGS84 meridian and prime-vertical radii of curvature at the origin's
latitude (a local tangent plane: < 1 mm off over the 300 m box). Times are
mission seconds since the run's start (run.json "start").

Uses Debian's python3-netcdf4 and python3-numpy.
"""
import argparse
import csv
import json
import math
import os
import sys

import numpy as np

try:
    import netCDF4
except ImportError:  # pragma: no cover - reported to the user
    sys.stderr.write("floe_netcdf: python3-netcdf4 is not installed (sudo scripts/setup)\n")
    sys.exit(1)

CHLA = "mass_concentration_of_chlorophyll_a_in_sea_water"
WGS84_A = 6378137.0
WGS84_E2 = 6.69437999014e-3


class InputError(Exception):
    pass


def parse_origin(text):
    try:
        lat, lon = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError("--origin: expected LAT,LON in decimal degrees, got '%s'" % text)
    if not (-90 < lat < 90 and -180 <= lon <= 180):
        raise InputError("--origin: expected latitude in (-90, 90) and longitude in [-180, 180], got '%s'" % text)
    return lat, lon


def to_geographic(origin, north, east):
    lat0, lon0 = origin
    phi = math.radians(lat0)
    s2 = math.sin(phi) ** 2
    meridian = WGS84_A * (1 - WGS84_E2) / (1 - WGS84_E2 * s2) ** 1.5
    normal = WGS84_A / math.sqrt(1 - WGS84_E2 * s2)
    lat = lat0 + np.degrees(np.asarray(north, dtype=float) / meridian)
    lon = lon0 + np.degrees(np.asarray(east, dtype=float) / (normal * math.cos(phi)))
    return lat, lon


def read_csv(path, required):
    if not os.path.exists(path):
        raise InputError("%s: expected the file, got none" % path)
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:
            raise InputError("%s: expected a header line, got an empty file" % path)
        missing = [c for c in required if c not in header]
        if missing:
            raise InputError("%s: expected columns %s, got %s" % (path, ",".join(missing), ",".join(header)))
        rows = [r for r in reader if r]
    cols = {}
    for i, name in enumerate(header):
        vals = []
        for r in rows:
            v = r[i] if i < len(r) else ""
            vals.append(float(v) if v != "" else math.nan)
        cols[name] = np.array(vals, dtype=float)
    return cols


def run_start(run_dir):
    path = os.path.join(run_dir, "run.json")
    try:
        with open(path) as f:
            start = json.load(f).get("start")
    except (OSError, ValueError):
        start = None
    if not start:
        raise InputError("%s: expected the run's start time (\"start\"), got none" % path)
    return start.replace("T", " ").replace("Z", "")  # "YYYY-MM-DD hh:mm:ss" (UTC)


def common_attributes(ds, run_dir, origin, title):
    ds.Conventions = "CF-1.8"
    ds.title = title
    ds.institution = "floe AUV autonomy stack"
    ds.source = "floe run folder " + os.path.abspath(run_dir)
    ds.history = "written by scripts/floe_netcdf.py"
    ds.geospatial_origin_lat = origin[0]
    ds.geospatial_origin_lon = origin[1]
    ds.comment = ("Local NED frame: north, east (m) from the origin (geospatial_origin_lat/lon), depth positive "
                  "down. Latitude/longitude from the origin on the WGS84 tangent plane.")


def add_time(ds, dim, t, start):
    v = ds.createVariable("time", "f8", (dim,))
    v.standard_name = "time"
    v.long_name = "mission time"
    v.units = "seconds since " + start
    v.calendar = "standard"
    v.axis = "T"
    v[:] = t


def add_depth(ds, dims, long_name, data):
    v = ds.createVariable("depth", "f8", dims)
    v.standard_name = "depth"
    v.long_name = long_name
    v.units = "m"
    v.positive = "down"
    v.axis = "Z"
    v[:] = data


def add_position(ds, dim, origin, north, east, depth):
    lat, lon = to_geographic(origin, north, east)
    for name, std, units, data in (("lat", "latitude", "degrees_north", lat), ("lon", "longitude", "degrees_east", lon)):
        v = ds.createVariable(name, "f8", (dim,))
        v.standard_name = std
        v.long_name = std
        v.units = units
        v[:] = data
    add_depth(ds, (dim,), "depth below the sea surface", depth)
    for name, text, data in (("north", "distance north of the origin", north), ("east", "distance east of the origin", east)):
        v = ds.createVariable(name, "f8", (dim,))
        v.long_name = text
        v.units = "m"
        v.coordinates = "time lat lon depth"
        v[:] = data


def add_trajectory_id(ds, run_dir):
    v = ds.createVariable("trajectory", str, ())
    v.cf_role = "trajectory_id"
    v.long_name = "run folder name"
    v[...] = os.path.basename(os.path.abspath(run_dir))


def trajectory_file(path, run_dir, origin, start, title, table):
    """An open CF trajectory file (one trajectory, dimension obs) with time and position of `table` (t, x, y, z)."""
    ds = netCDF4.Dataset(path, "w", format="NETCDF4")
    common_attributes(ds, run_dir, origin, title)
    ds.featureType = "trajectory"
    ds.createDimension("obs", len(table["t"]))
    add_trajectory_id(ds, run_dir)
    add_time(ds, "obs", table["t"], start)
    add_position(ds, "obs", origin, table["x"], table["y"], table["z"])
    return ds


def write_samples(run_dir, out, origin, start):
    s = read_csv(os.path.join(run_dir, "samples.csv"), ["t", "seq", "x", "y", "z", "value"])
    path = os.path.join(out, "samples.nc")
    with trajectory_file(path, run_dir, origin, start, "floe Chla samples", s) as ds:
        v = ds.createVariable("chla", "f8", ("obs",))
        v.standard_name = CHLA
        v.long_name = "chlorophyll-a concentration measured by the vehicle"
        v.units = "mg m-3"
        v.coordinates = "time lat lon depth"
        v[:] = s["value"]
        if "true_value" in s:
            v = ds.createVariable("chla_true", "f8", ("obs",))
            v.long_name = "chlorophyll-a concentration of the simulated field at the sample (no sensor noise)"
            v.units = "mg m-3"
            v.coordinates = "time lat lon depth"
            v[:] = s["true_value"]
        v = ds.createVariable("seq", "i4", ("obs",))
        v.long_name = "sample sequence number"
        v.coordinates = "time lat lon depth"
        v[:] = s["seq"].astype(np.int32)
    return path


def write_navigation(run_dir, out, origin, start):
    n = read_csv(os.path.join(run_dir, "trajectory.csv"), ["t", "x", "y", "z", "phi", "theta", "psi", "u"])
    path = os.path.join(out, "navigation.nc")
    with trajectory_file(path, run_dir, origin, start, "floe vehicle navigation", n) as ds:
        for name, col, text, units, scale in (
                ("roll", "phi", "vehicle roll angle, starboard down positive", "degree", 180 / math.pi),
                ("pitch", "theta", "vehicle pitch angle, nose up positive", "degree", 180 / math.pi),
                ("heading", "psi", "vehicle heading (yaw) clockwise from true north", "degree", 180 / math.pi),
                ("surge", "u", "vehicle surge speed through the water", "m s-1", 1.0)):
            v = ds.createVariable(name, "f8", ("obs",))
            v.long_name = text
            v.units = units
            v.coordinates = "time lat lon depth"
            v[:] = n[col] * scale
    return path


def axis_of(values):
    return np.unique(np.round(values, 9))


def write_map(run_dir, out, origin):
    sci_path = os.path.join(run_dir, "science.json")
    try:
        with open(sci_path) as f:
            sci = json.load(f)["science"]
    except (OSError, ValueError, KeyError):
        raise InputError("%s: expected the `science` block of `floe science`, got none" % sci_path)
    m = read_csv(os.path.join(run_dir, "science_map.csv"), ["x", "y", "z", "mean", "sd", "p_exceed"])
    c = read_csv(os.path.join(run_dir, "science_column.csv"), ["x", "y", "column_mg_m2", "column_sd_mg_m2"])
    xs, ys, zs = axis_of(m["x"]), axis_of(m["y"]), axis_of(m["z"])
    nx, ny, nz = len(xs), len(ys), len(zs)
    if nx * ny * nz != len(m["x"]) or nx * ny != len(c["x"]):
        raise InputError("%s: expected a full grid of cell centres, got %d rows for %d x %d x %d" %
                         (os.path.join(run_dir, "science_map.csv"), len(m["x"]), nx, ny, nz))

    def cube(values):  # CSV order: floe x (north) fastest, then y (east), then z -> [depth, north (y), east (x)]
        return np.asarray(values, dtype=float).reshape(nz, ny, nx).transpose(0, 2, 1)

    def sheet(values):
        return np.asarray(values, dtype=float).reshape(ny, nx).transpose(1, 0)

    path = os.path.join(out, "map.nc")
    hyper = sci.get("hyperparameters", {})
    level = float(sci.get("level", math.nan))
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        common_attributes(ds, run_dir, origin, "floe final Gaussian-process Chla map")
        ds.hotspot_level_mg_m3 = level
        ds.gp_signal_std = float(hyper.get("signal_std", math.nan))
        ds.gp_lengthscales_m = np.asarray(hyper.get("lengthscales", [math.nan] * 3), dtype=float)
        ds.gp_noise_std = float(hyper.get("noise_std", math.nan))
        ds.gp_samples = int(sci.get("samples", 0))
        ds.createDimension("depth", nz)
        ds.createDimension("y", nx)  # north: floe's x
        ds.createDimension("x", ny)  # east: floe's y
        add_depth(ds, ("depth",), "depth of the cell centre below the sea surface", zs)
        # The NED frame as a CF grid mapping: an azimuthal equidistant projection
        # centred on the origin (on a 300 m box it equals the tangent plane that
        # gives lat/lon to well under a millimetre).
        crs = ds.createVariable("crs", "i4", ())
        crs.grid_mapping_name = "azimuthal_equidistant"
        crs.latitude_of_projection_origin = origin[0]
        crs.longitude_of_projection_origin = origin[1]
        crs.false_easting = 0.0
        crs.false_northing = 0.0
        crs.semi_major_axis = WGS84_A
        crs.inverse_flattening = 298.257223563
        for name, std, text, axis, data in (("y", "projection_y_coordinate", "cell centre: distance north of the origin", "Y", xs),
                                            ("x", "projection_x_coordinate", "cell centre: distance east of the origin", "X", ys)):
            v = ds.createVariable(name, "f8", (name,))
            v.standard_name = std
            v.long_name = text
            v.units = "m"
            v.axis = axis
            v[:] = data
        north2, east2 = np.meshgrid(xs, ys, indexing="ij")
        lat, lon = to_geographic(origin, north2, east2)
        for name, std, units, data in (("lat", "latitude", "degrees_north", lat), ("lon", "longitude", "degrees_east", lon)):
            v = ds.createVariable(name, "f8", ("y", "x"))
            v.standard_name = std
            v.long_name = std
            v.units = units
            v[:] = data

        def field(name, data, units, long_name, standard_name=None, dims=("depth", "y", "x")):
            v = ds.createVariable(name, "f4", dims, zlib=True, complevel=4)
            if standard_name:
                v.standard_name = standard_name
            v.long_name = long_name
            v.units = units
            v.coordinates = "lat lon"
            v.grid_mapping = "crs"
            v[:] = data

        field("chla_mean", cube(m["mean"]), "mg m-3", "posterior mean of the chlorophyll-a concentration", CHLA)
        field("chla_sd", cube(m["sd"]), "mg m-3", "posterior standard deviation of the chlorophyll-a concentration",
              CHLA + " standard_error")
        field("p_exceed", cube(m["p_exceed"]), "1",
              "posterior probability that the chlorophyll-a concentration is >= hotspot_level_mg_m3")
        if "true" in m:
            field("chla_true", cube(m["true"]), "mg m-3", "chlorophyll-a concentration of the simulated field")
        field("chla_column", sheet(c["column_mg_m2"]), "mg m-2",
              "posterior mean of the depth-integrated chlorophyll-a (over the box's depth range)", dims=("y", "x"))
        field("chla_column_sd", sheet(c["column_sd_mg_m2"]), "mg m-2",
              "posterior standard deviation of the depth-integrated chlorophyll-a", dims=("y", "x"))
        if "true_column_mg_m2" in c:
            field("chla_column_true", sheet(c["true_column_mg_m2"]), "mg m-2",
                  "depth-integrated chlorophyll-a of the simulated field", dims=("y", "x"))
    return path


def main(argv):
    p = argparse.ArgumentParser(description="CF-1.8 NetCDF products of a floe run folder.")
    p.add_argument("run_dir")
    p.add_argument("--origin", default="0,0",
                   help="geographic origin of the NED frame, LAT,LON in decimal degrees (default 0,0)")
    p.add_argument("--out", help="output folder (default RUN_DIR/netcdf)")
    p.add_argument("--no-map", action="store_true", help="only the trajectories (no science_map.csv needed)")
    a = p.parse_args(argv)
    try:
        if not os.path.isdir(a.run_dir):
            raise InputError("%s: expected a run folder, got no such directory" % a.run_dir)
        origin = parse_origin(a.origin)
        out = a.out or os.path.join(a.run_dir, "netcdf")
        os.makedirs(out, exist_ok=True)
        start = run_start(a.run_dir)
        written = [write_samples(a.run_dir, out, origin, start), write_navigation(a.run_dir, out, origin, start)]
        if not a.no_map:
            written.append(write_map(a.run_dir, out, origin))
    except InputError as e:
        sys.stderr.write("floe_netcdf: %s\n" % e)
        return 2
    for w in written:
        print("wrote " + w)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
