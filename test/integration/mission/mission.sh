#!/usr/bin/env bash
# The under-ice mission (config/under_ice.yaml), shortened to 300 s, in lockstep:
#   adaptive   floe's mission (hyperparameters learned online, the bloom objective):
#              zero collisions and zero clearance warnings (the simulator's monitor),
#              no STP failure, the vehicle never above its reference by the clearance margin,
#              hyperparameters fitted, every science field reported (finite), identical
#              summaries (all but wall-clock fields) across two runs, and every figure
#              from the recorded run;
#   lawnmower  the baseline through the same STP completes with zero collisions;
#   ridge_seeds  two canopies that route the paper's mission (config/paper.yaml)
#              along a ridge: zero collisions.
#   box_face   a start heading at a box face: the vehicle turns back inside the box.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/config/under_ice.yaml"
case=${1:?adaptive|lawnmower|ridge_seeds|box_face}
[ "$case" = ridge_seeds ] && cfg="$SRC/config/paper.yaml"
launch() {
  local name=$1; shift
  "$FLOE" launch "$cfg" --out "$WORK/$name" --no-progress --set clock.end_time=300 "$@" 2>"$WORK/$name.err" \
    || fail "$name: launch exited $? ($(grep -v '^\[stp\]\|^\[ltp\]' "$WORK/$name.err" | tail -3))"
}
check() {  # check RUN EXPR MESSAGE
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if ($2) else 1)" "$WORK/$1/summary.json" || fail "$3"
}
if [ "$case" = ridge_seeds ]; then
  # Seeds 7 and 8 draw canopies under which the paper's planners route along ridge 2
  # at t = 130-150 s and the vehicle, turning wider than the planner, ran into
  # it with an 8 m ridge margin (min ridge values 0.95, 0.95).
  for seed in 7 8; do
    launch seed$seed --set seed=$seed --no-report
    check seed$seed 'd["safety"]["ridge_collisions"] == 0' "seed $seed: ridge collision (min value $(json "$WORK/seed$seed/summary.json" 'd["safety"]["min_ridge_value"]'))"
    check seed$seed 'd["safety"]["collisions"] == 0 and d["safety"]["clearance_warnings"] == 0' "seed $seed: collisions or clearance warnings"
    note "seed $seed: $(json "$WORK/seed$seed/summary.json" '"min ridge value %.3f, min clearance %.2f m, STP failures %d" % (d["safety"]["min_ridge_value"], d["safety"]["min_ice_clearance_m"], d["planners"]["stp"]["failures"])')"
  done
  exit 0
fi
if [ "$case" = box_face ]; then
  # 45 m from the west face, heading at it at 2 m/s, no ridges: the planners
  # turn back at their bound (planner.box_margin auto, as floe campaign
  # flies: 16.4 m inside the face) and the vehicle, turning wider, stays in the box.
  launch face --set clock.end_time=90 --set 'world.ridges=[]' --set 'vehicle.initial.position=[45, 150, 12]' \
    --set 'vehicle.initial.attitude_deg=[0, 0, 180]' --set planner.box_margin=auto --no-netcdf
  check face 'd["safety"]["box_exits"] == 0' "face: the vehicle left the box (max $(json "$WORK/face/summary.json" 'd["safety"]["max_outside_box_m"]') m)"
  python3 - "$WORK/face/trajectory.csv" <<'PY' || fail "face: the vehicle did not come near the face or left the box"
import csv, sys
xs = [float(r["x"]) for r in csv.DictReader(open(sys.argv[1]))]
print("closest to the west face: x = %.2f m" % min(xs))
sys.exit(0 if 0.0 < min(xs) < 25.0 else 1)  # it came within 25 m (the bound is 16.4 m), inside the box
PY
  exit 0
fi
if [ "$case" = lawnmower ]; then
  launch lawnmower --set planner.kind=lawnmower --no-report
  check lawnmower 'd["safety"]["collisions"] == 0' "lawnmower: collisions"
  check lawnmower 'd["run"]["verdict"] == "completed"' "lawnmower: verdict"
  note "lawnmower: $(json "$WORK/lawnmower/summary.json" '"mean Chla %.3f, min clearance %.2f m, collisions %d" % (d["samples"]["mean_chla"], d["safety"]["min_ice_clearance_m"], d["safety"]["collisions"])')"
  check lawnmower '"product_errors" not in d' "lawnmower: product errors $(json "$WORK/lawnmower/summary.json" 'd.get("product_errors")')"
  # A broken config.yaml in the folder: the summary is still written, and says what it could not read.
  cp -r "$WORK/lawnmower" "$WORK/broken"
  echo "report: [unclosed" >> "$WORK/broken/config.yaml"
  "$FLOE" report --summary-only "$WORK/broken" >/dev/null 2>&1 || fail "report on a folder with a broken config.yaml failed"
  check broken 'any("config.yaml" in p for p in d.get("product_errors", []))' "a broken config.yaml is not named in summary.json"
  check broken 'd["safety"]["collisions"] == 0' "the summary of the broken folder lacks its safety block"
  exit 0
fi
launch a          # with the figures (floe launch runs floe report at the end)
launch b --no-report
for r in a b; do
  check $r 'd["safety"]["collisions"] == 0' "run $r: collisions"
  check $r 'd["safety"]["clearance_warnings"] == 0' "run $r: clearance warnings"
  # The lead rule keeps the STP feasible where the vehicle lags into ridge 2's margin (t = 134-142 s).
  check $r 'd["planners"]["stp"]["failures"] == 0' "run $r: STP failures $(json "$WORK/$r/summary.json" 'd["planners"]["stp"]["statuses"]')"
  check $r 'd["tracking"]["max_shallower_m"] < 1.0' "run $r: the vehicle ran 1 m (planner.clearance_margin) above its reference"
  check $r 'd["science"]["hyperparameters"]["lengthscales"] != [125.0, 125.0, 6.3]' "run $r: the hyperparameters were not fitted"
done
# Every survey product and truth metric the science block promises, finite.
python3 - "$WORK/a/summary.json" <<'PY' || fail "science block incomplete"
import json, math, sys
s = json.load(open(sys.argv[1]))["science"]
want = {
    "hyperparameters": ["signal_std", "lengthscales", "noise_std"],
    "volume": ["mean_m3", "lo_m3", "hi_m3", "interval"],
    "inventory": ["mean_mg", "sd_mg", "column_map"],
    "peak": ["position_m", "depth_m", "value", "sd", "draw_argmax_radius90_m", "draw_max_lo", "draw_max_hi"],
    "truth": ["rmse_box", "rmse_hotspot", "coverage95_box", "coverage95_hotspot", "msse", "nlpd", "confidently_wrong",
              "iou", "f1", "volume_true_m3", "volume_error_rel", "volume_truth_in_interval", "inventory_true_mg",
              "inventory_error_rel", "inventory_z", "peak_location_error_m", "peak_depth_error_m", "peak_value_error"],
}
bad = []
def finite(v):
    if isinstance(v, list): return all(finite(x) for x in v)
    return isinstance(v, str) or isinstance(v, bool) or (isinstance(v, (int, float)) and math.isfinite(v))
for block, keys in want.items():
    for k in keys:
        if k not in s.get(block, {}) or not finite(s[block][k]):
            bad.append(block + "." + k)
if "exceedance_map" not in s: bad.append("exceedance_map")
if bad:
    print("missing or not finite:", ", ".join(bad)); sys.exit(1)
PY
python3 - "$WORK/a/summary.json" "$WORK/b/summary.json" <<'PY' || fail "the two summaries differ (beyond wall-clock fields)"
import json, sys
WALL = {"wall_time_s", "real_time_factor", "ticks_per_wall_second", "solve_time_s", "processes"}
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in WALL}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
a, b = (strip(json.load(open(p))) for p in sys.argv[1:])
if a != b:
    for k in sorted(set(a) | set(b)):
        if a.get(k) != b.get(k):
            print("differs:", k, json.dumps(a.get(k))[:300], "|", json.dumps(b.get(k))[:300])
    sys.exit(1)
PY
"$FLOE" log diff "$WORK/a/run.lcmlog" "$WORK/b/run.lcmlog" || fail "payload logs differ"
for f in fig2_trajectory_3d fig3_north_east_depth gp_slices gp_rmse solve_times samples; do
  [ -s "$WORK/a/figures/$f.png" ] || fail "figure $f.png missing"
done
note "adaptive: $(json "$WORK/a/summary.json" '"mean Chla %.3f, first >= 1.0 at %s s, min clearance %.2f m, min ridge value %.3f, RTF %.1f, sigma %.3f" % (d["samples"]["mean_chla"], d["samples"]["time_to_first_hotspot_sample_s"], d["safety"]["min_ice_clearance_m"], d["safety"]["min_ridge_value"], d["run"]["real_time_factor"], d["science"]["hyperparameters"]["signal_std"])')"
