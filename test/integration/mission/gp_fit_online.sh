#!/usr/bin/env bash
# floe-gp relearns its hyperparameters in the background (gp.fit) without
# blocking its updates; in lockstep the new values take effect at a fixed
# mission time, so two runs agree, and the planners' replicas follow them.
# On the paper's mission (config/paper.yaml), whose hyperparameters are fixed
# unless the fit is switched on.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
for r in a b; do
  "$FLOE" launch "$SRC/config/paper.yaml" --out "$WORK/$r" --no-progress --no-report --set clock.end_time=100 \
    --set "gp.fit={enabled: true, period_s: 40, starts: 2, seed: 3}" --set gp.fit_apply_delay=5 \
    2>"$WORK/$r.err" || fail "run $r exited $? ($(tail -2 "$WORK/$r.err"))"
done
ev() { json "$WORK/$1/summary.json" '[(e["t"], e["text"]) for e in d["events"] if e["text"].startswith("gp: new hyperparameters")]'; }
ev a > "$WORK/ev.a"; ev b > "$WORK/ev.b"
# The fit at 40 s is skipped (8 samples < 10); the one at 80 s is applied at 85 s.
grep -q "^\[(85" "$WORK/ev.a" || fail "no fit applied at 85 s (started at 80 s + 5 s): $(cat "$WORK/ev.a")"
cmp -s "$WORK/ev.a" "$WORK/ev.b" || fail "the two runs learned different hyperparameters: $(cat "$WORK/ev.a") vs $(cat "$WORK/ev.b")"
"$FLOE" log gp-sync "$WORK/a/run.lcmlog" >"$WORK/sync" || fail "planners used a model that differs from floe-gp's: $(cat "$WORK/sync")"
[ "$(json "$WORK/a/summary.json" 'd["gp"]["hyperparameters_lengthscales"] != [125.0, 125.0, 6.3]')" = True ] \
  || fail "the final model still has the configured lengthscales"
note "$(head -c 300 "$WORK/ev.a"); $(tail -1 "$WORK/sync")"
