#!/usr/bin/env bash
# A lockstep participant silent past barrier_timeout fails the run, and the run names it.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/test/integration/runtime/three_procs.yaml"
set +e
# beta's task burns 3 s of wall time per run; the barrier allows 1 s.
"$FLOE" launch "$cfg" --out "$WORK/run" --no-progress --no-report --set clock.barrier_timeout=1 \
  --set beta.work_us=3000000 2>"$WORK/stderr"
code=$?
set -e
[ "$code" -ne 0 ] || fail "launcher exited 0"
grep -q "silent for 1.000000 s at tick [0-9]*: beta" "$WORK/stderr" || fail "the participant is not named: $(tail -3 "$WORK/stderr")"
grep -q "aborted: process 'master'" "$WORK/run/run.json" || fail "run.json verdict: $(grep verdict "$WORK/run/run.json")"
note "exit $code: $(grep -o 'lockstep participant.*beta' "$WORK/stderr" | head -1)"
