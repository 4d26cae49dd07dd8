#!/usr/bin/env bash
# Two lockstep runs of the same config and seed give identical payload logs;
# a different seed gives different payloads.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/test/integration/runtime/three_procs.yaml"
for run in a b; do
  "$FLOE" launch "$cfg" --out "$WORK/$run" --no-progress --no-report || fail "run $run exited $?"
  [ "$(json "$WORK/$run/run.json" 'd["verdict"]')" = completed ] || fail "run $run verdict"
  # The recording is complete: it holds the mission's end and the launcher's end marker.
  "$FLOE" log info "$WORK/$run/run.lcmlog" | grep -q '^MISSION_EVENT' || fail "run $run: log lacks MISSION_EVENT"
  "$FLOE" log info "$WORK/$run/run.lcmlog" | grep -q '^FLOE_LOGGER_END' || fail "run $run: log lacks FLOE_LOGGER_END"
done
"$FLOE" log diff "$WORK/a/run.lcmlog" "$WORK/b/run.lcmlog" || fail "payload logs differ"
# Every task ran the expected number of times: 50 Hz over 20 s = 1001 messages.
[ "$("$FLOE" log info "$WORK/a/run.lcmlog" | awk '$1=="DEMO.alpha.fast"{print $2}')" = 1001 ] || fail "DEMO.alpha.fast count"
"$FLOE" launch "$cfg" --out "$WORK/c" --no-progress --no-report --set seed=12 || fail "run c"
if "$FLOE" log diff "$WORK/a/run.lcmlog" "$WORK/c/run.lcmlog" >/dev/null; then fail "another seed gave the same payloads"; fi
note "identical payloads across runs; seed changes them"
