#!/usr/bin/env bash
# A 4-mission campaign of 40 s missions on GNU parallel: a second run on the
# busy folder is refused; stopped (SIGTERM) after two missions completed, `floe campaign run` on the same folder runs
# only the rest and keeps the completed ones untouched; the report's rows hold
# each mission's summary.json; a mission's config passes `floe check` and its
# replay gives the same summary; bad input gets exit 2 before anything runs;
# on edited results the report classes failed, unsafe and near-miss missions
# with their replay commands and the right intervals.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
command -v parallel >/dev/null || fail "GNU parallel missing (scripts/setup installs it)"
sed "s|@SRC@|$SRC|" "$SRC/test/integration/campaign/spec.yaml.in" > "$WORK/spec.yaml"
C="$WORK/c"
# Completed as floe campaign counts it: the verdict in run.json, and the
# summary written (the launcher writes run.json first).
completed() {
  local n=0 f
  for f in $(grep -l '"verdict": "completed"' "$C"/runs/*/run.json 2>/dev/null); do
    [ -f "$(dirname "$f")/summary.json" ] && n=$((n + 1))
  done
  echo $n
}

# Bad input: one line, exit 2, nothing created.
printf 'base: %s/config/under_ice.yaml\nridges: {count: {integer: [0, 9]}}\n' "$SRC" > "$WORK/bad.yaml"
set +e; "$FLOE" campaign run "$WORK/bad.yaml" --out "$WORK/bad" 2>"$WORK/bad.err"; code=$?; set -e
[ $code -eq 2 ] || fail "bad spec: exit $code"
[ "$(wc -l < "$WORK/bad.err")" -eq 1 ] && grep -q "bad.yaml: ridges.count: expected" "$WORK/bad.err" || fail "bad spec: $(cat "$WORK/bad.err")"
[ ! -e "$WORK/bad" ] || fail "bad spec: the folder was created"
set +e; "$FLOE" campaign run "$WORK/spec.yaml" --out "$WORK/bad" --set world.ridges=[] 2>"$WORK/bad.err"; code=$?; set -e
[ $code -eq 2 ] && grep -q "does not draw" "$WORK/bad.err" || fail "--set of a drawn key: exit $code, $(cat "$WORK/bad.err")"

# A folder another run holds (its lock taken here with flock(1)) is refused.
mkdir -p "$C"
set +e; flock "$C/campaign.lock" "$FLOE" campaign run "$WORK/spec.yaml" --out "$C" 2>"$WORK/concurrent.err"; code=$?; set -e
[ $code -eq 2 ] && grep -q "got one in use" "$WORK/concurrent.err" || fail "a run on a busy folder: exit $code, $(cat "$WORK/concurrent.err")"

# Run, and stop it once two missions completed.
"$FLOE" campaign run "$WORK/spec.yaml" --out "$C" --jobs 1 2>"$WORK/run1.err" &
pid=$!
wait_completed() {
  local t=0
  while [ "$(completed)" -lt "$1" ]; do
    sleep 0.2; t=$((t + 1))
    [ $t -lt 1500 ] || { kill $pid; fail "$1 missions did not complete within 300 s: $(tail -3 "$WORK/run1.err")"; }
    kill -0 $pid 2>/dev/null || fail "the campaign ended early: $(tail -3 "$WORK/run1.err")"
  done
}
wait_completed 2
kill -TERM $pid
set +e; wait $pid; code=$?; set -e
[ $code -eq 143 ] || fail "stopped campaign: exit $code, expected 143"
done_before=$(completed)
[ "$done_before" -ge 2 ] && [ "$done_before" -lt 4 ] || fail "after the stop: $done_before completed"
for f in $(grep -l '"verdict": "completed"' "$C"/runs/*/run.json); do
  [ -f "$(dirname "$f")/summary.json" ] && md5sum "$f"
done > "$WORK/kept.md5"
note "stopped with $done_before of 4 completed"
grep -q "missions/h" "$WORK/run1.err" || fail "no progress line: $(cat "$WORK/run1.err")"

# Resume: only the rest runs.
"$FLOE" campaign run "$WORK/spec.yaml" --out "$C" --jobs 2 2>"$WORK/run2.err" || fail "resume: $(tail -3 "$WORK/run2.err")"
grep -q "4 missions: $done_before already completed, $((4 - done_before)) to run" "$WORK/run2.err" \
  || fail "resume: $(head -1 "$WORK/run2.err")"
[ "$(wc -l < "$C/jobs.txt")" -eq $((4 - done_before)) ] || fail "resume ran $(wc -l < "$C/jobs.txt") missions"
md5sum -c --quiet "$WORK/kept.md5" || fail "a completed mission was run again"
[ "$(completed)" -eq 4 ] || fail "after the resume: $(completed) completed"
"$FLOE" campaign run "$WORK/spec.yaml" --out "$C" 2>"$WORK/run3.err" || fail "third run"
grep -q "4 already completed, 0 to run" "$WORK/run3.err" || fail "third run: $(cat "$WORK/run3.err")"
# Another seed in the same folder is refused.
set +e; "$FLOE" campaign run "$WORK/spec.yaml" --out "$C" --seed 10 2>"$WORK/run4.err"; code=$?; set -e
[ $code -eq 2 ] || fail "another seed in the same folder: exit $code"
"$FLOE" campaign status "$C" | grep "4 missions: 4 completed, 0 failed" >/dev/null || fail "status: $("$FLOE" campaign status "$C")"

# Report: rows = summaries; figures.
"$FLOE" campaign report "$C" > "$WORK/report.out" || fail "report"
python3 "$SRC/test/integration/campaign/compare_rows.py" "$C" || fail "report rows"
python3 - "$C/campaign.json" <<'PY' || fail "campaign.json"
import json, sys
d = json.load(open(sys.argv[1]))
a = d["all"]
assert a["missions"] == 4 and a["completed"] == 4, a
c = a["rates"]["collision"]
assert c["of"] == 4 and 0 <= c["wilson95"][0] <= c["rate"] <= c["wilson95"][1] <= 1, c
assert c["upper95_clopper_pearson"] >= c["rate"], c
assert d["worlds"]["drawn"] == 4 and set(d["worlds"]["rejected_by_rule"]) == {"start_outside_box", "start_in_ridge_margin", "start_above_clearance", "start_cannot_turn", "no_safe_path"}
assert "samples.mean_chla" in a["science"] and "safety.min_ridge_value" in a["worst"]
PY
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  for f in safety_distributions science_adaptive_vs_lawnmower safety_map; do
    [ -s "$C/figures/$f.png" ] || fail "figure $f missing"
  done
fi

# A mission's config is a normal launch config: floe check, and its replay gives the same summary.
run=$(ls -d "$C"/runs/0002-*)
"$FLOE" check "$run/config.yaml" >/dev/null || fail "floe check $run/config.yaml"
# Every mission flies the box margin auto and the lawnmower's escape rule, which relies on it.
grep -q "box_margin: auto" "$run/config.yaml" && grep -q "escape: true" "$run/config.yaml" \
  || fail "$run/config.yaml: expected planner.box_margin auto and planner.lawnmower.escape true"
"$SRC/scripts/netns-run" "$FLOE" launch "$run/config.yaml" --out "$WORK/replay" --no-progress --no-report 2>/dev/null \
  || fail "replay"
python3 - "$run/summary.json" "$WORK/replay/summary.json" <<'PY' || fail "the replay differs"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
for k in ("safety", "samples", "gp"):
    assert a[k] == b[k], (k, a[k], b[k])
PY
note "replay of $(basename "$run") identical; $(tail -1 "$WORK/report.out")"

# Classes, rates and the replay list, on edited copies of the results: one
# mission with a ridge collision, one near miss (ridge value 1.1 < 1.2), one
# aborted run; the aborted one is what a resume would run again.
python3 - "$C" <<'PY'
import json, sys
c = sys.argv[1]
def edit(mission, f, fn):
    p = "%s/runs/%s/%s" % (c, mission, f)
    d = json.load(open(p)); fn(d); json.dump(d, open(p, "w"))
edit("0000-adaptive", "summary.json", lambda d: d["safety"].update(collisions=1, ridge_collisions=1, min_ridge_value=0.93))
edit("0001-adaptive", "summary.json", lambda d: d["safety"].update(min_ridge_value=1.1))
edit("0003-adaptive", "run.json", lambda d: d.update(verdict="aborted: process 'stp' exited with code 1", exit_code=1))
PY
"$FLOE" campaign report "$C" --no-figures > "$WORK/report2.out" || fail "report of the edited campaign"
grep "4 missions: 1 ok, 1 near_miss, 1 unsafe, 1 failed, 0 pending" "$WORK/report2.out" >/dev/null || fail "classes: $(head -1 "$WORK/report2.out")"
[ "$(grep -c ' launch .*/runs/000[013]-adaptive/config.yaml --out replay-' "$C/failures.txt")" -eq 3 ] || fail "failures.txt: $(cat "$C/failures.txt")"
grep -q "^0000-adaptive  unsafe: 1 collisions" "$C/failures.txt" || fail "failures.txt: $(cat "$C/failures.txt")"
grep -q "^0001-adaptive  near_miss: min ridge value 1.1" "$C/failures.txt" || fail "failures.txt: $(cat "$C/failures.txt")"
python3 - "$C/campaign.json" <<'PY' || fail "campaign.json of the edited campaign"
import json, sys
a = json.load(open(sys.argv[1]))["all"]
c = a["rates"]["collision"]
assert (c["runs"], c["of"]) == (1, 4), c
assert abs(c["wilson95"][0] - 0.04559) < 1e-4 and abs(c["wilson95"][1] - 0.69936) < 1e-4, c   # Wilson, 1 of 4
assert abs(c["upper95_clopper_pearson"] - 0.75140) < 1e-4, c                                   # 1 - (P(X<=1)=0.05)
assert a["rates"]["aborted"]["runs"] == 1 and a["rates"]["near_miss"]["runs"] == 1, a["rates"]
assert a["worst"]["safety.min_ridge_value"] == {"value": 0.93, "mission": "0000-adaptive"}, a["worst"]
PY
"$FLOE" campaign run "$WORK/spec.yaml" --out "$C" --draw-only 2>"$WORK/run5.err"
grep -q "3 already completed, 1 to run" "$WORK/run5.err" || fail "after an abort: $(cat "$WORK/run5.err")"
grep -q "0003-adaptive" "$C/jobs.txt" || fail "the aborted mission is not in jobs.txt"
"$FLOE" campaign status "$C" > "$WORK/status.out"
grep "4 missions: 3 completed, 1 failed" "$WORK/status.out" >/dev/null && grep "failed  0003-adaptive: aborted: process 'stp'" "$WORK/status.out" >/dev/null \
  || fail "status after an abort: $(cat "$WORK/status.out")"
