"""floe export --netcdf on a synthetic run folder (no mission needed).

  netcdf_test.py products   files opened back (netCDF4, xarray): CF attributes,
                            coordinates, values equal to the run's CSVs
  netcdf_test.py cf         the IOOS compliance checker (cf:1.8) reports no
                            error and no warning; exit 77 (skip) when the
                            project venv has no checker
"""
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

BIN = os.environ["FLOE_BIN_DIR"] + "/floe"
SRC = os.environ["FLOE_SOURCE_DIR"]
ORIGIN = (71.25, -156.5)

CONFIG = os.path.join(SRC, "test", "data", "science_run", "config.yaml")  # shared with science_cli_test


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def bump(x, y, z):
    return 1.5 * math.exp(-((x - 30) / 15) ** 2 - ((y - 20) / 15) ** 2 - ((z - 5) / 3) ** 2)


def make_run(d):
    shutil.copy(CONFIG, os.path.join(d, "config.yaml"))
    with open(os.path.join(d, "run.json"), "w") as f:
        f.write('{"start": "2026-03-01T12:00:00Z", "seed": 3}\n')
    # A lawnmower at 2 m/s: navigation at 1 Hz, a sample every 5 s.
    nav = []
    t = 0.0
    for leg in range(5):
        x = 6 + 12 * leg
        ys = np.arange(4, 37, 2.0) if leg % 2 == 0 else np.arange(36, 3, -2.0)
        for y in ys:
            z = 5 + 3 * math.sin(t / 20)
            nav.append((t, x, y, z, 0.01, -0.02, 0 if leg % 2 == 0 else math.pi, 2.0))
            t += 1.0
    with open(os.path.join(d, "trajectory.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "x", "y", "z", "phi", "theta", "psi", "u"])
        w.writerows(nav)
    with open(os.path.join(d, "samples.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "seq", "x", "y", "z", "value", "true_value"])
        for i, r in enumerate(nav[::5]):
            v = bump(r[1], r[2], r[3])
            w.writerow([r[0], i, r[1], r[2], r[3], v + 0.001 * math.sin(i), v])
    return nav


def run(args):
    p = subprocess.run([BIN] + args, capture_output=True, text=True)
    if p.returncode != 0:
        fail("floe %s: exit %d\n%s%s" % (" ".join(args), p.returncode, p.stdout, p.stderr))
    return p


def products(d):
    run(["science", d, "--grid", "12,8,5", "--draws", "100"])
    run(["export", d, "--netcdf", "--origin", "%g,%g" % ORIGIN])
    out = os.path.join(d, "netcdf")
    import netCDF4
    import xarray as xr

    with netCDF4.Dataset(os.path.join(out, "samples.nc")) as s:
        check(s.Conventions == "CF-1.8" and s.featureType == "trajectory", "samples.nc: Conventions/featureType")
        check(s["chla"].standard_name == "mass_concentration_of_chlorophyll_a_in_sea_water", "chla standard_name")
        check(s["chla"].units == "mg m-3", "chla units")
        check(s["depth"].positive == "down" and s["depth"].units == "m", "depth positive down, m")
        check(s["trajectory"].cf_role == "trajectory_id", "trajectory_id")
        check(s["time"].units == "seconds since 2026-03-01 12:00:00", "time units: " + s["time"].units)
        rows = list(csv.DictReader(open(os.path.join(d, "samples.csv"))))
        check(len(s.dimensions["obs"]) == len(rows), "one obs per sample")
        check(np.allclose(s["chla"][:], [float(r["value"]) for r in rows]), "chla values")
        check(np.allclose(s["depth"][:], [float(r["z"]) for r in rows]), "depth = z")
        # WGS84 radii of curvature at 71.25 N: meridian 6.3929e6 m, prime vertical 6.3974e6 m
        north = np.array([float(r["x"]) for r in rows])
        east = np.array([float(r["y"]) for r in rows])
        dlat = (s["lat"][:] - ORIGIN[0]) * math.pi / 180 * 6.3929e6
        dlon = (s["lon"][:] - ORIGIN[1]) * math.pi / 180 * 6.3974e6 * math.cos(math.radians(ORIGIN[0]))
        check(np.allclose(dlat, north, rtol=2e-3, atol=1e-3), "lat from the origin and north")
        check(np.allclose(dlon, east, rtol=2e-3, atol=1e-3), "lon from the origin and east")

    s = xr.open_dataset(os.path.join(out, "samples.nc"))
    for c in ("time", "lat", "lon", "depth"):
        check(c in s["chla"].coords, "xarray: chla has coordinate " + c)
    check(str(s["time"].values[0]).startswith("2026-03-01T12:00:00"), "xarray decodes time: %s" % s["time"].values[0])
    nav = xr.open_dataset(os.path.join(out, "navigation.nc"))
    check(nav.attrs["featureType"] == "trajectory", "navigation featureType")
    check(nav.sizes["obs"] == len(list(csv.DictReader(open(os.path.join(d, "trajectory.csv"))))), "navigation rows")
    check(abs(float(nav["heading"].max()) - 180.0) < 1e-9, "heading in degrees (pi rad on the return legs)")

    m = xr.open_dataset(os.path.join(out, "map.nc"))
    check(dict(m["chla_mean"].sizes) == {"depth": 5, "y": 12, "x": 8}, "map dims %s" % dict(m["chla_mean"].sizes))
    for c in ("lat", "lon", "depth", "y", "x"):
        check(c in m["chla_mean"].coords, "xarray: chla_mean has coordinate " + c)
    check(m["chla_mean"].attrs["standard_name"] == "mass_concentration_of_chlorophyll_a_in_sea_water", "map standard_name")
    check(m["y"].attrs["standard_name"] == "projection_y_coordinate", "y is the northing")
    # Every cell of the map equals the CSV at the same (north, east, depth).
    grid = list(csv.DictReader(open(os.path.join(d, "science_map.csv"))))
    for r in grid[::7]:
        cell = m.sel(depth=float(r["z"]), y=float(r["x"]), x=float(r["y"]))
        for var, col in (("chla_mean", "mean"), ("chla_sd", "sd"), ("p_exceed", "p_exceed"), ("chla_true", "true")):
            check(abs(float(cell[var]) - float(r[col])) <= 1e-6 * max(1.0, abs(float(r[col]))),
                  "%s at %s,%s,%s: %g vs %s" % (var, r["x"], r["y"], r["z"], float(cell[var]), r[col]))
    cols = list(csv.DictReader(open(os.path.join(d, "science_column.csv"))))
    for r in cols[::5]:
        cell = m.sel(y=float(r["x"]), x=float(r["y"]))
        check(abs(float(cell["chla_column"]) - float(r["column_mg_m2"])) <= 1e-5 * abs(float(r["column_mg_m2"])) + 1e-9,
              "column map at %s,%s" % (r["x"], r["y"]))
    check(abs(float(m.attrs["hotspot_level_mg_m3"]) - 0.8) < 1e-12, "hotspot level recorded")
    check(abs(float(m.attrs["gp_signal_std"]) - 0.5) < 1e-12, "signal_std recorded")
    # The hotspot is where it is: the mean's maximum lies near the bump's centre.
    peak = m["chla_mean"].where(m["chla_mean"] == m["chla_mean"].max(), drop=True)
    check(abs(float(peak["y"][0]) - 30) <= 5 and abs(float(peak["x"][0]) - 20) <= 5, "map peak near (30, 20)")

    # Bad input: one line, exit 2.
    p = subprocess.run([BIN, "export", d, "--netcdf", "--origin", "north"], capture_output=True, text=True)
    check(p.returncode == 2 and "--origin" in p.stderr and p.stderr.count("\n") == 1, "bad --origin: " + p.stderr)
    print("netcdf products: ok")


def cf(d):
    checker = os.path.join(SRC, ".venv", "bin", "compliance-checker")
    if not os.path.exists(checker):
        print("SKIP: %s is not installed (scripts/setup installs it from scripts/requirements.txt)" % checker)
        sys.exit(77)
    run(["science", d, "--grid", "12,8,5", "--draws", "100"])
    run(["export", d, "--netcdf", "--origin", "%g,%g" % ORIGIN])
    for name in ("samples.nc", "navigation.nc", "map.nc"):
        path = os.path.join(d, "netcdf", name)
        p = subprocess.run([checker, "--test=cf:1.8", "--criteria=normal", path], capture_output=True, text=True)
        if p.returncode != 0 or "All tests passed!" not in p.stdout:
            fail("%s: compliance-checker cf:1.8 (exit %d)\n%s%s" % (name, p.returncode, p.stdout, p.stderr))
        print("%s: compliance-checker cf:1.8: all tests passed" % name)


def main():
    mode = sys.argv[1] if len(sys.argv) > 1 else ""
    if mode not in ("products", "cf"):
        fail("usage: netcdf_test.py products|cf")
    d = tempfile.mkdtemp(prefix="floe-netcdf.")
    try:
        make_run(d)
        products(d) if mode == "products" else cf(d)
    finally:
        shutil.rmtree(d, ignore_errors=True)


if __name__ == "__main__":
    main()
