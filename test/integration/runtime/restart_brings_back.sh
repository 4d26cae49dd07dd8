#!/usr/bin/env bash
# A child under on_exit: restart comes back after dying and the run goes on to the end.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/test/integration/runtime/three_procs.yaml"
code=0
"$FLOE" launch "$cfg" --out "$WORK/run" --no-progress --no-report --set alpha.fail_at=3 \
  --set processes.alpha.on_exit=restart 2>"$WORK/stderr" || code=$?
[ "$code" = 3 ] || fail "launcher exited $code, expected 3 (completed with faults) (stderr: $(tail -3 "$WORK/stderr"))"
[ "$(json "$WORK/run/run.json" "d['processes']['alpha']['restarts']")" = 1 ] || fail "alpha restarts"
[ "$(json "$WORK/run/run.json" 'd["verdict"]')" = "completed with 1 fault" ] || fail "verdict $(json "$WORK/run/run.json" 'd["verdict"]')"
[ "$(json "$WORK/run/run.json" 'd["faults"][0]["process"]')" = alpha ] || fail "the fault does not name alpha"
grep -q "restarting 'alpha'" "$WORK/stderr" || fail "no restart message"
[ "$(json "$WORK/run/run.json" 'd["mission_time_reached_s"]')" = 20 ] || fail "mission did not reach its end"
note "alpha restarted once; run completed"
