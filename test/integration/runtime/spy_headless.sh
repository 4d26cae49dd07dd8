#!/usr/bin/env bash
# floe spy starts lcm.spy.Spy on JDK 17 (headless under Xvfb) and decodes floe messages;
# the floe jar holds every type of lcmtypes/ (found by lcm's ClassDiscoverer in a JVM).
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
command -v xvfb-run >/dev/null || fail "xvfb-run missing (scripts/setup installs xvfb)"
# 1. The jar holds every type.
"$FLOE" spy --list-types > "$WORK/types" || fail "floe spy --list-types"
for f in "$SRC"/lcmtypes/*.lcm; do
  t="floe_msgs.$(basename "$f" .lcm)"
  grep -qx "$t" "$WORK/types" || fail "$t not found in the jar by ClassDiscoverer"
done
# 2. Spy decodes live traffic: run the fixtures in the background, dump Spy's table.
cfg="$SRC/test/integration/runtime/three_procs.yaml"
"$FLOE" launch "$cfg" --out "$WORK/run" --no-progress --no-report --set clock.mode=realtime --set clock.time_warp=1 --set clock.end_time=60 \
  >/dev/null 2>&1 &
launcher=$!
wait_for_text "$WORK/run/beta.log" "started pid" 30
xvfb-run -a "$FLOE" spy "$cfg" --dump 6 > "$WORK/spy.txt" 2>"$WORK/spy.err" || fail "spy: $(tail -5 "$WORK/spy.err")"
kill -TERM $launcher 2>/dev/null || true
wait $launcher || true
cat "$WORK/spy.txt"
grep -P '^DEMO\.alpha\.fast\tdemo_payload_t\t.*\t0$' "$WORK/spy.txt" || fail "Spy did not decode DEMO.alpha.fast"
grep -P '^FLOE_STATUS\tprocess_status_t\t.*\t0$' "$WORK/spy.txt" || fail "Spy did not decode FLOE_STATUS"
note "lcm-spy decoded floe messages"
