#!/usr/bin/env bash
# A planner's GP replica in another process (floe-ltp) equals floe-gp's model
# bit for bit: every LTP plan carries the checksum of the model it used, and
# after GP messages are dropped (fault injection) the replica asks floe-gp for
# a snapshot at once (GP_REQUEST), so no plan is made on a stale or missing
# model, and every plan used the master's model.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
"$FLOE" launch "$SRC/config/under_ice.yaml" --out "$WORK/run" --no-progress --no-report \
  --set clock.end_time=80 --set gp.snapshot_period=30 --set "ltp.faults={drop_gp_messages: [3, 4]}" \
  2>"$WORK/err" || fail "launch exited $? ($(tail -3 "$WORK/err"))"
grep -q "GP_MODEL message 3 dropped" "$WORK/err" || fail "the fault was not injected"
"$FLOE" log gp-sync "$WORK/run/run.lcmlog" | tee "$WORK/sync" || fail "a plan used a model that differs from the master's"
python3 - "$WORK/sync" <<'PY' || fail "expected every plan on the master's model, none waiting for a snapshot"
import re, sys
s = open(sys.argv[1]).read()
n = {k: int(v) for k, v in re.findall(r"(master|snapshot|from the master) (\d+)", s.replace("on the master's model", "master").replace("waiting for a snapshot", "snapshot").replace("different from the master", "from the master"))}
sys.exit(0 if n["master"] > 0 and n["snapshot"] == 0 and n["from the master"] == 0 else 1)
PY
"$FLOE" log info "$WORK/run/run.lcmlog" | grep -q "^GP_REQUEST" || fail "the replica did not ask for a snapshot"
grep -q "asking floe-gp for a snapshot" "$WORK/err" || fail "the replica did not say it missed a message"
note "replica: $(tail -1 "$WORK/sync")"
