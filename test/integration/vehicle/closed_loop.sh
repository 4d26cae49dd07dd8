#!/usr/bin/env bash
# Closed loop in lockstep through `floe launch`: floe-sim (REMUS-100 on CVODE,
# paper's ice and ridges) + floe-control following scripted references.
# Checks the tracking numbers of issue 3 from each run's summary.json.
#   closed_loop.sh line|turn|depth|dive|ridge
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/config/vehicle_loop.yaml"
case=${1:?case}
run() {  # run NAME overrides...
  local name=$1; shift
  "$FLOE" launch "$cfg" --out "$WORK/$name" --no-progress --no-report "$@" 2>"$WORK/$name.err" \
    || fail "$name: launch exited $? ($(tail -2 "$WORK/$name.err"))"
}
s() { json "$WORK/$case/summary.json" "$1"; }
check() {  # check EXPR MESSAGE: a Python expression over the summary `d`
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if ($1) else 1)" "$WORK/$case/summary.json" \
    || fail "$2"
}
ref=control.reference.scripted
case $case in
  line)   # straight line at 2 m/s, 20 m deep (below the ridges), from the case-study start
    run line --set clock.end_time=120 --set "$ref={kind: line, start: [20, 20, 20], heading_deg: 45, speed: 2.0}" \
      --set "vehicle.initial={position: [20, 20, 20], attitude_deg: [0, 0, 45], velocity: [2, 0, 0, 0, 0, 0], actuators: {rpm: 1200}}"
    check 'd["tracking"]["settled_rms_m"] <= 1.0' "line: settled RMS $(s 'd["tracking"]["settled_rms_m"]') m > 1 m" ;;
  turn)   # the default config: a 100 m radius circle at 2 m/s
    run turn --set clock.end_time=300
    check 'd["tracking"]["settled_rms_m"] <= 3.0' "turn: settled RMS $(s 'd["tracking"]["settled_rms_m"]') m > 3 m" ;;
  depth)  # hold 20 m after starting 5 m shallower
    run depth --set clock.end_time=120 --set "$ref={kind: line, start: [20, 20, 20], heading_deg: 45, speed: 2.0}" \
      --set "vehicle.initial={position: [20, 20, 15], attitude_deg: [0, 0, 45], velocity: [2, 0, 0, 0, 0, 0], actuators: {rpm: 1200}}"
    check 'd["tracking"]["settled_max_depth_m"] <= 0.5' "depth: settled max depth error $(s 'd["tracking"]["settled_max_depth_m"]') m > 0.5 m" ;;
  dive)   # yo-yo between 10 and 25 m at 10 degrees pitch: no fin chattering
    run dive --set clock.end_time=240 \
      --set "$ref={kind: dive, start: [40, 40, 10], heading_deg: 45, speed: 2.0, pitch_deg: -10, depth_min: 10, depth_max: 25, yoyo: true}" \
      --set "vehicle.initial={position: [40, 40, 10], attitude_deg: [0, 0, 45], velocity: [2, 0, 0, 0, 0, 0], actuators: {rpm: 1200}}"
    check 'd["actuators"]["stern_sign_changes_per_min"] <= 4.0' "dive: stern sign changes $(s 'd["actuators"]["stern_sign_changes_per_min"]')/min > 4/min"
    check 'd["tracking"]["settled_rms_m"] <= 2.0' "dive: settled RMS $(s 'd["tracking"]["settled_rms_m"]') m > 2 m" ;;
  ridge)  # a straight run at 8 m depth into ridge 0: exactly one collision, at the right time
    run ridge --set clock.end_time=90 --set sim.safety.min_clearance=0.5 \
      --set "$ref={kind: line, start: [20, 20, 8], heading_deg: 45, speed: 2.0}" \
      --set "vehicle.initial={position: [20, 20, 8], attitude_deg: [0, 0, 45], velocity: [2, 0, 0, 0, 0, 0], actuators: {rpm: 1200}}"
    n=$(s 'sum(1 for e in d["events"] if e["kind"] == "collision_ridge" and not e["text"].startswith("out of"))')
    [ "$n" = 1 ] || fail "ridge: $n collision events, expected exactly 1"
    # Analytic entry of the reference line x = y = u, z = 8 into ((u-100)/75)^2 + ((u-100)/7.5)^2 + (8/15)^2 = 1:
    # u = 93.687 m, i.e. 104.21 m along the line, t = 52.1 s at 2 m/s. The vehicle tracks within a metre.
    t=$(s '[e["t"] for e in d["events"] if e["kind"] == "collision_ridge"][0]')
    python3 -c "import sys; sys.exit(0 if abs(float(sys.argv[1]) - 52.1) <= 1.0 else 1)" "$t" \
      || fail "ridge: collision at t = $t s, expected 52.1 +- 1 s"
    [ "$(s 'd["safety"]["ridge_collisions"]')" = 1 ] || fail "ridge: monitor count" ;;
  *) fail "unknown case $case" ;;
esac
note "$case: $(python3 -c "import json,sys; d=json.load(open(sys.argv[1])); t=d.get('tracking',{}); a=d.get('actuators',{}); print('settled RMS %.3f m, max %.3f m, depth max %.3f m, stern sign changes %.2f/min, RTF %.0f' % (t.get('settled_rms_m',0), t.get('settled_max_m',0), t.get('settled_max_depth_m',0), a.get('stern_sign_changes_per_min',0), d['run']['real_time_factor']))" "$WORK/$case/summary.json")"
