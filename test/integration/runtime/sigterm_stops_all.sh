#!/usr/bin/env bash
# SIGTERM to the launcher stops every child and still writes run.json and the log.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/test/integration/runtime/three_procs.yaml"
"$FLOE" launch "$cfg" --out "$WORK/run" --no-progress --no-report --set clock.mode=realtime --set clock.time_warp=1 \
  --set clock.end_time=600 2>"$WORK/stderr" &
launcher=$!
wait_for_text "$WORK/run/beta.log" "started pid" 30
sleep 1.5
kill -TERM $launcher
set +e; wait $launcher; code=$?; set -e
[ "$code" -ne 0 ] || fail "launcher exited 0 after SIGTERM"
[ -f "$WORK/run/run.json" ] || fail "no run.json"
grep -q '"verdict": "interrupted' "$WORK/run/run.json" || fail "verdict: $(cat "$WORK/run/run.json")"
[ -s "$WORK/run/run.lcmlog" ] || fail "no log"
for name in master alpha beta; do
  pid=$(grep -o 'started pid [0-9]*' "$WORK/run/$name.log" | tail -1 | awk '{print $3}')
  if kill -0 "$pid" 2>/dev/null; then fail "$name (pid $pid) still running"; fi
  [ "$(json "$WORK/run/run.json" "d['processes']['$name']['running']")" = False ] || fail "$name running in run.json"
done
note "launcher exit $code; all children stopped; run.json written"
