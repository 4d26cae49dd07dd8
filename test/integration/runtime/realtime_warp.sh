#!/usr/bin/env bash
# Realtime mode with time_warp 10: 20 s of mission time take about 2 s of wall time.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/test/integration/runtime/three_procs.yaml"
"$FLOE" launch "$cfg" --out "$WORK/rt" --no-progress --no-report --set clock.mode=realtime --set clock.time_warp=10 \
  || fail "realtime run exited $?"
wall=$(json "$WORK/rt/summary.json" 'd["run"]["wall_time_s"]')
mission=$(json "$WORK/rt/summary.json" 'd["run"]["mission_time_s"]')
note "mission ${mission} s in ${wall} s wall"
# It cannot be faster than the warp allows; the upper bound only catches a clock that does not warp.
python3 -c "import sys; w=float(sys.argv[1]); m=float(sys.argv[2]); sys.exit(0 if m >= 19.0 and 1.8 <= w <= 8.0 else 1)" \
  "$wall" "$mission" || fail "wall time $wall s for $mission s of mission time at warp 10"
