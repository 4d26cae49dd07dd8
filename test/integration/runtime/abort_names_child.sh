#!/usr/bin/env bash
# A child that dies under on_exit: abort stops the set; the launcher exits
# non-zero naming it, and run.json says why.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/test/integration/runtime/three_procs.yaml"
set +e
"$FLOE" launch "$cfg" --out "$WORK/run" --no-progress --no-report --set alpha.fail_at=3 2>"$WORK/stderr"
code=$?
set -e
[ "$code" -ne 0 ] || fail "launcher exited 0 although alpha died"
grep -q "process 'alpha' exited with code 3" "$WORK/stderr" || fail "stderr does not name alpha: $(tail -3 "$WORK/stderr")"
grep -q "aborted: process 'alpha'" "$WORK/run/run.json" || fail "run.json verdict"
[ -s "$WORK/run/summary.json" ] || fail "no summary.json after the abort"
note "exit $code: $(tail -1 "$WORK/stderr")"
