#!/usr/bin/env bash
# A child stopped by an injected fault (faults.stop: SIGSTOP) stops its
# FLOE_STATUS heartbeat: the launcher names it hung, kills it and, under
# on_exit: restart, brings it back; the lockstep run goes on to its end and
# the verdict names the faults (exit 3). Under on_exit: abort the run aborts
# naming it, with run.json written.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/test/integration/runtime/three_procs.yaml"
code=0
"$FLOE" launch "$cfg" --out "$WORK/restart" --no-progress --no-report --set processes.alpha.on_exit=restart \
  --set processes.alpha.heartbeat_timeout=1 --set 'faults.stop=[{process: alpha, at: 5, duration: 10}]' \
  2>"$WORK/restart.err" || code=$?
[ "$code" = 3 ] || fail "restart: launcher exited $code, expected 3 ($(tail -3 "$WORK/restart.err"))"
json "$WORK/restart/run.json" 'd["verdict"]' | grep -q "^completed with" || fail "restart: verdict $(json "$WORK/restart/run.json" 'd["verdict"]')"
[ "$(json "$WORK/restart/run.json" 'd["mission_time_reached_s"]')" = 20 ] || fail "restart: the mission did not reach its end"
[ "$(json "$WORK/restart/run.json" 'd["processes"]["alpha"]["restarts"]')" = 1 ] || fail "restart: alpha was not restarted once"
json "$WORK/restart/run.json" '" | ".join(f["what"] for f in d["faults"])' | grep -q "hung: no FLOE_STATUS" \
  || fail "restart: no hung fault in run.json: $(json "$WORK/restart/run.json" 'd["faults"]')"
code=0
"$FLOE" launch "$cfg" --out "$WORK/abort" --no-progress --no-report --set processes.alpha.heartbeat_timeout=1 \
  --set 'faults.stop=[{process: alpha, at: 5, duration: 10}]' 2>"$WORK/abort.err" || code=$?
[ "$code" = 1 ] || fail "abort: launcher exited $code, expected 1"
json "$WORK/abort/run.json" 'd["verdict"]' | grep -q "aborted: process 'alpha'.*hung" || fail "abort: verdict $(json "$WORK/abort/run.json" 'd["verdict"]')"
[ -s "$WORK/abort/summary.json" ] || [ -s "$WORK/abort/run.json" ] || fail "abort: nothing written"
note "restart: $(json "$WORK/restart/run.json" 'd["verdict"]'); abort: $(json "$WORK/abort/run.json" 'd["verdict"]')"
