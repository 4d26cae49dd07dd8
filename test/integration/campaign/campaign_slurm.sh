#!/usr/bin/env bash
# The Slurm engine on a one-node cluster brought up inside the test (root,
# no systemd): munged as user munge and slurmctld + slurmd as root, every
# socket, key, state, spool, pid and log file in the test's temp folder, on
# ports of their own; the daemons are always stopped on exit. A 2-mission
# campaign through job arrays (MaxArraySize 1: one chunk per mission) gives
# the same rows (all but the wall-clock columns) as the same campaign on GNU
# parallel; held tasks show in `floe campaign status` and block a second
# `run` on the folder. Exit 77 (skipped) when not
# root or the packages are missing.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
[ "$(id -u)" -eq 0 ] || { echo "skipped: needs root to start munged and slurmd"; exit 77; }
for p in munged slurmctld slurmd sbatch squeue parallel; do
  command -v $p >/dev/null || { echo "skipped: $p missing (scripts/setup installs munge, slurm-wlm, parallel)"; exit 77; }
done
chmod 711 "$WORK"   # munged runs as user munge and must reach its socket folder below
trap '"$SRC/scripts/campaign-slurm-cluster" stop "$WORK/cluster"; rm -rf "$WORK"' EXIT
trap 'exit 143' TERM INT
# Should this script be killed outright (ctest's timeout), a watchdog stops the daemons.
( while kill -0 $$ 2>/dev/null; do sleep 1; done; "$SRC/scripts/campaign-slurm-cluster" stop "$WORK/cluster"; rm -rf "$WORK" ) \
  </dev/null >/dev/null 2>&1 &
# MaxArraySize=1 (array index 0 only): each mission is its own chunk, so the chunk offsets are exercised.
FLOE_SLURM_MAX_ARRAY_SIZE=1 "$SRC/scripts/campaign-slurm-cluster" start "$WORK/cluster" || fail "the cluster did not come up: $(tail -5 "$WORK/cluster"/*.log 2>/dev/null)"
export SLURM_CONF="$WORK/cluster/slurm.conf"

sed "s|@SRC@|$SRC|; s|^runs: 4|runs: 2|" "$SRC/test/integration/campaign/spec.yaml.in" > "$WORK/spec.yaml"

# Submitted held (--no-wait): status shows the queued tasks, and a second run on the folder is refused.
"$FLOE" campaign run "$WORK/spec.yaml" --out "$WORK/held" --engine slurm --no-wait --slurm-arg=--hold 2>"$WORK/held.err" \
  || fail "held submission: $(cat "$WORK/held.err")"
"$FLOE" campaign status "$WORK/held" > "$WORK/held.status"
grep "PENDING" "$WORK/held.status" >/dev/null || fail "status of held tasks: $(cat "$WORK/held.status")"
set +e; "$FLOE" campaign run "$WORK/spec.yaml" --out "$WORK/held" --engine slurm 2>"$WORK/held2.err"; code=$?; set -e
[ $code -eq 2 ] && grep -q "expected no queued Slurm task" "$WORK/held2.err" || fail "run over queued tasks: exit $code, $(cat "$WORK/held2.err")"
scancel $(cat "$WORK/held/slurm/job_ids")
"$FLOE" campaign run "$WORK/spec.yaml" --out "$WORK/slurm" --engine slurm --jobs 2 2>"$WORK/slurm.err" \
  || fail "slurm campaign: $(tail -5 "$WORK/slurm.err")"
[ "$(grep -c "submitted Slurm job array" "$WORK/slurm.err")" -eq 2 ] || fail "expected 2 chunks: $(cat "$WORK/slurm.err")"
[ "$(ls "$WORK"/slurm/slurm/*_0.out | wc -l)" -eq 2 ] || fail "expected the outputs of two arrays' task 0"
"$FLOE" campaign status "$WORK/slurm" | grep "2 missions: 2 completed" >/dev/null || fail "status: $("$FLOE" campaign status "$WORK/slurm")"
"$FLOE" campaign run "$WORK/spec.yaml" --out "$WORK/parallel" --engine parallel --jobs 2 2>"$WORK/parallel.err" \
  || fail "parallel campaign: $(tail -5 "$WORK/parallel.err")"
"$FLOE" campaign report "$WORK/slurm" --no-figures >/dev/null
"$FLOE" campaign report "$WORK/parallel" --no-figures >/dev/null
python3 "$SRC/test/integration/campaign/compare_rows.py" "$WORK/slurm" || fail "slurm rows vs summaries"
python3 "$SRC/test/integration/campaign/compare_rows.py" "$WORK/slurm" "$WORK/parallel" || fail "slurm rows differ from parallel rows"
