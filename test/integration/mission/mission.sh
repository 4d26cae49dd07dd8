#!/usr/bin/env bash
# The under-ice mission (config/under_ice.yaml), shortened to 300 s, in lockstep:
#   adaptive   zero collisions and zero clearance warnings (the simulator's monitor),
#              a sample >= 1.0 mg/m^3 within the run, identical summaries (all but
#              wall-clock fields) across two runs, and every figure from the recorded run;
#   lawnmower  the baseline through the same STP completes with zero collisions.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/config/under_ice.yaml"
case=${1:?adaptive|lawnmower}
launch() {
  local name=$1; shift
  "$FLOE" launch "$cfg" --out "$WORK/$name" --no-progress --set clock.end_time=300 "$@" 2>"$WORK/$name.err" \
    || fail "$name: launch exited $? ($(grep -v '^\[stp\]\|^\[ltp\]' "$WORK/$name.err" | tail -3))"
}
check() {  # check RUN EXPR MESSAGE
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if ($2) else 1)" "$WORK/$1/summary.json" || fail "$3"
}
if [ "$case" = lawnmower ]; then
  launch lawnmower --set planner.kind=lawnmower --no-report
  check lawnmower 'd["safety"]["collisions"] == 0' "lawnmower: collisions"
  check lawnmower 'd["run"]["verdict"] == "completed"' "lawnmower: verdict"
  note "lawnmower: $(json "$WORK/lawnmower/summary.json" '"mean Chla %.3f, min clearance %.2f m, collisions %d" % (d["samples"]["mean_chla"], d["safety"]["min_ice_clearance_m"], d["safety"]["collisions"])')"
  exit 0
fi
launch a          # with the figures (floe launch runs floe report at the end)
launch b --no-report
for r in a b; do
  check $r 'd["safety"]["collisions"] == 0' "run $r: collisions"
  check $r 'd["safety"]["clearance_warnings"] == 0' "run $r: clearance warnings"
  check $r 'd["samples"]["time_to_first_hotspot_sample_s"] is not None and d["samples"]["time_to_first_hotspot_sample_s"] <= 300' \
    "run $r: no sample >= 1.0 mg/m^3 in 300 s"
done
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
note "adaptive: $(json "$WORK/a/summary.json" '"mean Chla %.3f, first >= 1.0 at %.0f s, min clearance %.2f m, min ridge value %.3f, RTF %.1f" % (d["samples"]["mean_chla"], d["samples"]["time_to_first_hotspot_sample_s"], d["safety"]["min_ice_clearance_m"], d["safety"]["min_ridge_value"], d["run"]["real_time_factor"])')"
