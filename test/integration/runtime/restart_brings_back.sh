#!/usr/bin/env bash
# A child under on_exit: restart comes back after dying and the run goes on to the end.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/test/integration/runtime/three_procs.yaml"
"$FLOE" launch "$cfg" --out "$WORK/run" --no-progress --no-report --set alpha.fail_at=3 \
  --set processes.alpha.on_exit=restart 2>"$WORK/stderr" || fail "launcher exited $? (stderr: $(tail -3 "$WORK/stderr"))"
[ "$(json "$WORK/run/run.json" "d['processes']['alpha']['restarts']")" = 1 ] || fail "alpha restarts"
[ "$(json "$WORK/run/run.json" 'd["verdict"]')" = completed ] || fail "verdict"
grep -q "restarting 'alpha'" "$WORK/stderr" || fail "no restart message"
[ "$(json "$WORK/run/run.json" 'd["mission_time_reached_s"]')" = 20 ] || fail "mission did not reach its end"
note "alpha restarted once; run completed"
