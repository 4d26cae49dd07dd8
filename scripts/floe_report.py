#!/usr/bin/python3
"""Figures of floe runs (run by `floe report`, which first writes the CSVs
and summary.json this script reads from each run folder).

One run  -> RUN/figures/: fig2_trajectory_3d.png (the paper's Fig. 2),
            fig3_north_east_depth.png (Fig. 3), gp_slices.png, gp_rmse.png,
            solve_times.png, samples.png
Several  -> the above for each, plus OUT/comparison.md, OUT/comparison.png
            (table) and overlays: OUT/overlay_xy.png, OUT/overlay_samples.png,
            OUT/overlay_rmse.png

Frames: NED metres (x north, y east, z depth down); Chla in mg/m^3.
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load_csv(path):
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return None
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8", invalid_raise=False)
    if data.size == 0:
        return None
    return np.atleast_1d(data)


def save(fig, out, name, dpi=110):
    path = os.path.join(out, name + ".png")
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return path


def chla_field(blobs, x, y, z):
    f = np.zeros(np.broadcast(x, y, z).shape)
    for b in blobs:
        c, l, a = b["center"], b["lengthscales"], b["amplitude"]
        f += a * np.exp(-((x - c[0]) / l[0]) ** 2 - ((y - c[1]) / l[1]) ** 2 - ((z - c[2]) / l[2]) ** 2)
    return f


def ellipsoid(ax, center, semi, yaw, color="0.45"):
    u, v = np.mgrid[0 : 2 * np.pi : 30j, 0 : np.pi : 15j]
    ex, ey, ez = semi[0] * np.cos(u) * np.sin(v), semi[1] * np.sin(u) * np.sin(v), semi[2] * np.cos(v)
    c, s = np.cos(yaw), np.sin(yaw)
    x, y = center[0] + c * ex - s * ey, center[1] + s * ex + c * ey
    z = center[2] + ez
    z = np.where(z < 0, np.nan, z)  # only the part below the surface matters
    ax.plot_surface(x, y, z, color=color, alpha=0.35, linewidth=0)


def fig_trajectory_3d(run, summary, out):
    traj = load_csv(os.path.join(run, "trajectory.csv"))
    if traj is None:
        return None
    world = summary.get("world", {})
    fig = plt.figure(figsize=(10, 8))
    ax = fig.add_subplot(111, projection="3d")
    ice = load_csv(os.path.join(run, "ice.csv"))
    if ice is not None:
        xs, ys = np.unique(ice["x"]), np.unique(ice["y"])
        grid = np.full((len(ys), len(xs)), np.nan)
        ix, iy = np.searchsorted(xs, ice["x"]), np.searchsorted(ys, ice["y"])
        grid[iy, ix] = ice["draft"]
        step = max(1, len(xs) // 40)
        X, Y = np.meshgrid(xs[::step], ys[::step])
        ax.plot_surface(X, Y, grid[::step, ::step], cmap="Blues_r", alpha=0.35, linewidth=0)
    for r in world.get("ridges", []):
        ellipsoid(ax, r["center"], r["semi_axes"], r.get("yaw", 0.0))
    blobs = world.get("chla_blobs", [])
    level = summary.get("samples", {}).get("hotspot_level", 1.0)
    if blobs:
        bmin, bmax = world.get("box_min", [0, 0, 0]), world.get("box_max", [300, 300, 30])
        X, Y = np.meshgrid(np.linspace(bmin[0], bmax[0], 121), np.linspace(bmin[1], bmax[1], 121))
        for z in np.arange(4.0, 16.1, 1.0):
            F = chla_field(blobs, X, Y, z)
            if F.max() >= level:
                ax.contour(X, Y, F, levels=[level], zdir="z", offset=z, colors="green", linewidths=1.0)
    active = traj["active"] > 0
    ax.plot(traj["x"], traj["y"], traj["z"], color="k", lw=1.2, label="vehicle")
    if active.any():
        ax.plot(traj["ref_x"][active], traj["ref_y"][active], traj["ref_z"][active], "--", color="tab:red", lw=0.8,
                label="planner")
    ax.scatter([traj["x"][0]], [traj["y"][0]], [traj["z"][0]], marker="*", s=200, color="k", label="start")
    ax.set_xlabel("north x (m)")
    ax.set_ylabel("east y (m)")
    ax.set_zlabel("depth z (m)")
    ax.invert_zaxis()
    ax.set_title(f"Trajectory under the ice; green: true Chla = {level:g} mg/m$^3$, grey: ridges")
    ax.legend(loc="upper left")
    return save(fig, out, "fig2_trajectory_3d", dpi=110)


def fig_ned(run, out):
    traj = load_csv(os.path.join(run, "trajectory.csv"))
    if traj is None:
        return None
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for ax, key, label in zip(axes, ["x", "y", "z"], ["north x (m)", "east y (m)", "depth z (m)"]):
        ax.plot(traj["t"], traj[key], "k", lw=1.0, label="vehicle")
        ax.plot(traj["t"], traj["ref_" + key], "--", color="tab:red", lw=0.8, label="planner")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[2].invert_yaxis()
    axes[0].legend(loc="best")
    axes[2].set_xlabel("mission time (s)")
    fig.suptitle("North, east and depth of the vehicle and the planner")
    return save(fig, out, "fig3_north_east_depth", dpi=110)


def fig_gp_slices(run, out):
    m = load_csv(os.path.join(run, "gp_map_final.csv"))
    if m is None:
        return None
    samples = load_csv(os.path.join(run, "samples.csv"))
    depths = [d for d in (8.0, 10.0, 12.0) if np.any(m["z"] == d)]
    fig, axes = plt.subplots(len(depths), 3, figsize=(13, 4 * len(depths)), squeeze=False)
    for row, d in enumerate(depths):
        sel = m[m["z"] == d]
        xs, ys = np.unique(sel["x"]), np.unique(sel["y"])
        shape = (len(ys), len(xs))
        for col, (key, title, cmap) in enumerate(
            [("mean", "GP mean", "viridis"), ("variance", "GP variance", "magma"), ("true", "true Chla", "viridis")]
        ):
            ax = axes[row][col]
            # CSV rows run x fastest: reshape to (y, x), transpose so that north x is vertical.
            img = ax.imshow(sel[key].reshape(shape).T, origin="lower", extent=[ys[0], ys[-1], xs[0], xs[-1]], cmap=cmap,
                            aspect="equal", vmin=0 if key != "variance" else None)
            fig.colorbar(img, ax=ax, shrink=0.8)
            if samples is not None and key != "true":
                near = np.abs(samples["z"] - d) < 1.5
                ax.plot(samples["y"][near], samples["x"][near], ".", color="w", ms=3)
            ax.set_title(f"{title} at {d:g} m")
            ax.set_xlabel("east y (m)")
            ax.set_ylabel("north x (m)")
    fig.suptitle("GP map at the end of the mission (dots: samples within 1.5 m of the slice)")
    return save(fig, out, "gp_slices", dpi=100)


def fig_rmse(run, out):
    r = load_csv(os.path.join(run, "gp_rmse.csv"))
    if r is None:
        return None
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(r["t"], r["rmse_box"], "o-", label="whole box")
    ax.plot(r["t"], r["rmse_hotspot"], "s-", label="hotspot (true Chla >= 1)")
    ax.set_xlabel("mission time (s)")
    ax.set_ylabel("RMSE of the GP mean (mg/m$^3$)")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("GP map error against the true field")
    return save(fig, out, "gp_rmse", dpi=110)


def fig_solve_times(run, out):
    p = load_csv(os.path.join(run, "planner_timing.csv"))
    if p is None:
        return None
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for name, marker in (("ltp", "o"), ("stp", ".")):
        sel = (p["planner"] == name) & (p["fresh"] > 0)
        if sel.any():
            ax.semilogy(p["gp_samples"][sel], np.maximum(p["solve_time_s"][sel], 1e-6), marker, ms=3, label=name)
    ax.set_xlabel("samples in the GP model")
    ax.set_ylabel("solve time (s, all starts)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax.set_title("Planner solve time against the number of samples")
    return save(fig, out, "solve_times", dpi=110)


def fig_samples(run, out):
    s = load_csv(os.path.join(run, "samples.csv"))
    if s is None:
        return None
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(s["t"], s["value"], ".", label="sample")
    ax.plot(s["t"], np.cumsum(s["value"]) / np.arange(1, len(s) + 1), "-", label="running mean")
    ax.axhline(1.0, color="0.5", ls=":", label="hotspot level")
    ax.set_xlabel("mission time (s)")
    ax.set_ylabel("Chla (mg/m$^3$)")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Chla samples")
    return save(fig, out, "samples", dpi=110)


ROWS = [
    ("planner kind", lambda s, c: c.get("planner_kind", "")),
    ("mission time (s)", lambda s, c: s["run"]["mission_time_s"]),
    ("real-time factor", lambda s, c: s["run"]["real_time_factor"]),
    ("samples", lambda s, c: s["samples"]["count"]),
    ("mean sampled Chla (mg/m3)", lambda s, c: s["samples"]["mean_chla"]),
    ("fraction of samples >= 1.0", lambda s, c: s["samples"]["fraction_at_or_above_hotspot"]),
    ("time to first sample >= 1.0 (s)", lambda s, c: s["samples"]["time_to_first_hotspot_sample_s"]),
    ("GP RMSE, box (mg/m3)", lambda s, c: s.get("gp", {}).get("rmse_box_end")),
    ("GP RMSE, hotspot (mg/m3)", lambda s, c: s.get("gp", {}).get("rmse_hotspot_end")),
    ("min ice clearance (m)", lambda s, c: s.get("safety", {}).get("min_ice_clearance_m")),
    ("min ridge value", lambda s, c: s.get("safety", {}).get("min_ridge_value")),
    ("clearance warnings", lambda s, c: s.get("safety", {}).get("clearance_warnings")),
    ("collisions", lambda s, c: s.get("safety", {}).get("collisions")),
    ("tracking RMS (m)", lambda s, c: s.get("tracking", {}).get("rms_m")),
    ("LTP solve median (s)", lambda s, c: s.get("planners", {}).get("ltp", {}).get("solve_time_s", {}).get("median")),
    ("STP solve median (s)", lambda s, c: s.get("planners", {}).get("stp", {}).get("solve_time_s", {}).get("median")),
]


def fmt(v):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def planner_kind(run):
    path = os.path.join(run, "config.yaml")
    if not os.path.exists(path):
        return ""
    in_planner = False
    for line in open(path):
        if line.startswith("planner:"):
            in_planner = True
        elif in_planner and not line.startswith(" "):
            in_planner = False
        elif in_planner and line.strip().startswith("kind:"):
            return line.split(":", 1)[1].strip()
    return "adaptive" if in_planner else ""


def compare(runs, summaries, out):
    os.makedirs(out, exist_ok=True)
    names = [os.path.basename(os.path.normpath(r)) for r in runs]
    ctx = [{"planner_kind": planner_kind(r)} for r in runs]
    table = [[label] + [fmt(get(s, c)) for s, c in zip(summaries, ctx)] for label, get in ROWS]
    with open(os.path.join(out, "comparison.md"), "w") as f:
        f.write("| metric | " + " | ".join(names) + " |\n|---|" + "---|" * len(names) + "\n")
        for row in table:
            f.write("| " + " | ".join(row) + " |\n")
    fig, ax = plt.subplots(figsize=(3 + 2.2 * len(names), 0.45 * len(table) + 1))
    ax.axis("off")
    t = ax.table(cellText=[r[1:] for r in table], rowLabels=[r[0] for r in table], colLabels=names, loc="center")
    t.auto_set_font_size(False)
    t.set_fontsize(9)
    t.scale(1, 1.3)
    fig.savefig(os.path.join(out, "comparison.png"), dpi=110, bbox_inches="tight")
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 7))
    for r, n in zip(runs, names):
        traj = load_csv(os.path.join(r, "trajectory.csv"))
        if traj is not None:
            ax.plot(traj["y"], traj["x"], lw=1, label=n)
    ax.set_xlabel("east y (m)")
    ax.set_ylabel("north x (m)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Horizontal tracks")
    fig.savefig(os.path.join(out, "overlay_xy.png"), dpi=110, bbox_inches="tight")
    plt.close(fig)
    for csv_name, ycol, ylabel, fname, cum in (
        ("samples.csv", "value", "running mean of sampled Chla (mg/m$^3$)", "overlay_samples.png", True),
        ("gp_rmse.csv", "rmse_hotspot", "GP RMSE over the hotspot (mg/m$^3$)", "overlay_rmse.png", False),
    ):
        fig, ax = plt.subplots(figsize=(9, 4.5))
        for r, n in zip(runs, names):
            d = load_csv(os.path.join(r, csv_name))
            if d is None:
                continue
            y = np.cumsum(d[ycol]) / np.arange(1, len(d) + 1) if cum else d[ycol]
            ax.plot(d["t"], y, label=n)
        ax.set_xlabel("mission time (s)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend()
        fig.savefig(os.path.join(out, fname), dpi=110, bbox_inches="tight")
        plt.close(fig)
    return os.path.join(out, "comparison.md")


def main():
    ap = argparse.ArgumentParser(description="Figures of floe run folders.")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", help="comparison folder (several runs)")
    a = ap.parse_args()
    summaries = []
    for run in a.runs:
        with open(os.path.join(run, "summary.json")) as f:
            summary = json.load(f)
        summaries.append(summary)
        out = os.path.join(run, "figures")
        os.makedirs(out, exist_ok=True)
        made = [p for p in (fig_trajectory_3d(run, summary, out), fig_ned(run, out), fig_gp_slices(run, out),
                            fig_rmse(run, out), fig_solve_times(run, out), fig_samples(run, out)) if p]
        print(f"{run}: {len(made)} figures in {out}")
    if len(a.runs) > 1:
        out = a.out or os.path.join(a.runs[0], "comparison")
        print("comparison:", compare(a.runs, summaries, out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
