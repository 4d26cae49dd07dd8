#!/usr/bin/env bash
# A planner's GP replica in another process (floe-ltp) equals floe-gp's model
# bit for bit: every LTP plan carries the checksum of the model it used, and
# after GP messages are dropped (fault injection) the replica waits for the
# next snapshot and is identical again.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
"$FLOE" launch "$SRC/config/under_ice.yaml" --out "$WORK/run" --no-progress --no-report \
  --set clock.end_time=80 --set gp.snapshot_period=30 --set "ltp.faults={drop_gp_messages: [3, 4]}" \
  2>"$WORK/err" || fail "launch exited $? ($(tail -3 "$WORK/err"))"
grep -q "GP_MODEL message 3 dropped" "$WORK/err" || fail "the fault was not injected"
"$FLOE" log gp-sync "$WORK/run/run.lcmlog" | tee "$WORK/sync" || fail "a plan used a model that differs from the master's"
python3 - "$WORK/sync" <<'PY' || fail "expected plans waiting after the drop, then back on the master's model after the 30 s snapshot"
import re, sys
s = open(sys.argv[1]).read()
n = {k: int(v) for k, v in re.findall(r"(master|snapshot|from the master) (\d+)", s.replace("on the master's model", "master").replace("waiting for a snapshot", "snapshot").replace("different from the master", "from the master"))}
last_wait = float(re.search(r"last at t ([-\d.]+) s", s).group(1))
# The LTP at t = 30 s cannot see the snapshot of t = 30 s yet (it is visible from the next tick).
ok = n["master"] > 0 and n["snapshot"] > 0 and n["from the master"] == 0 and 10 <= last_wait <= 30
sys.exit(0 if ok else 1)
PY
note "replica: $(tail -1 "$WORK/sync")"
