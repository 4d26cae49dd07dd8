#!/usr/bin/env bash
# The paper mission (config/paper.yaml) under injected faults (faults: block), each case asserting
# what the fault table of the README says must hold: no collision, no
# clearance warning, the fault named in run.json and summary.json, and a
# verdict that is never a plain "completed" (exit 3: completed with faults).
#   stp_stopped   realtime (time warp 4): floe-stp stopped 15 s of wall time
#                 (60 s of mission time); floe-control flies the failsafe and
#                 hands back when the STP continues.
#   ltp_stopped   realtime (time warp 4): floe-ltp stopped 15 s; the STP tracks
#                 the safe fallback once the plan in force is past its age.
#   control_stopped realtime (time warp 4): floe-control stopped 15 s; floe-sim's
#                 actuator watchdog centres the fins and stops the propeller.
#   gp_stopped    realtime (time warp 4): floe-gp stopped 15 s; the planners keep
#                 planning on the model they have, and after it continues
#                 floe-gp catches up on the samples it did not take in.
#   realtime_loss realtime (time warp 4): 30 % receive loss on every process
#                 and channel: safe and inside the box without the failsafe
#                 (floe-control follows the STP's plan through lost
#                 references); every LTP plan on a model floe-gp published,
#                 on the prior for at most one plan; every sample taken
#                 before the last 10 s in floe-gp's model (CHLA_INDEX reveals a
#                 lost last sample).
#   control_killed  lockstep: floe-control killed at 60 s, on_exit restart.
#   gp_killed     lockstep: floe-gp killed at 100 s, on_exit restart: the
#                 restarted floe-gp asks floe-sim for every sample again and
#                 ends with every sample accounted for.
#   lockstep_loss lockstep: 30 % receive loss on every process and channel, and
#                 in the launcher's recording: the lost messages are
#                 re-requested and sent again before their tick (the recording
#                 repairs itself the same way), so every payload equals a
#                 loss-free run's (floe log diff; MISSION_EVENT differs only by
#                 the faults it names).
#   dvl_nan       lockstep: the DVL returns NaN for 30 s.
#   dvl_frozen    lockstep: the DVL repeats its last reading for 30 s.
#   chla_frozen   lockstep: the Chla sensor repeats its last value for 30 s;
#                 floe-gp refuses the repeats (runtime::FrozenSampleCheck) and counts them.
#   loss_named    lockstep: 2 % receive loss on every process: the run completes
#                 and names the injected fault (exit 3).
#   chla_nan      lockstep: the Chla sensor returns NaN for 30 s; the samples
#                 are refused by the GP and counted.
source "$FLOE_SOURCE_DIR/test/integration/lib.sh"
cfg="$SRC/config/paper.yaml"
case=${1:?stp_stopped|ltp_stopped|control_stopped|gp_stopped|control_killed|gp_killed|loss_named|lockstep_loss|realtime_loss|dvl_nan|dvl_frozen|chla_nan|chla_frozen}
launch() {  # launch NAME ARGS...: expects exit 3 (completed with faults)
  local name=$1; shift
  local code=0
  "$FLOE" launch "$cfg" --out "$WORK/$name" --no-progress --no-mcap --no-netcdf "$@" 2>"$WORK/$name.err" || code=$?
  [ "$code" = 3 ] || fail "$name: launch exited $code, expected 3 ($(grep '^\[launch\]' "$WORK/$name.err" | tail -3))"
}
check() {  # check RUN EXPR MESSAGE
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if ($2) else 1)" "$WORK/$1/summary.json" \
    || fail "$1: $3"
}
safe() {  # the monitor's safety figures
  check "$1" 'd["safety"]["collisions"] == 0' "collisions $(json "$WORK/$1/summary.json" 'd["safety"]')"
  check "$1" 'd["safety"]["clearance_warnings"] == 0' "clearance warnings $(json "$WORK/$1/summary.json" 'd["safety"]')"
  check "$1" 'd["safety"]["max_outside_box_m"] < 1.0' "left the box by $(json "$WORK/$1/summary.json" 'd["safety"]["max_outside_box_m"]') m"
  json "$WORK/$1/run.json" 'd["verdict"]' | grep -q "^completed with" || fail "$1: verdict $(json "$WORK/$1/run.json" 'd["verdict"]')"
}
has_event() {  # has_event RUN TEXT
  check "$1" "any('$2' in e['text'] for e in d['events'])" "no event with '$2'"
}
samples_kept() {  # samples_kept RUN SECONDS: every sample taken SECONDS or more before the end is in floe-gp's model
  python3 - "$WORK/$1" "$2" >"$WORK/$1.samples" <<'PY' || fail "$1: samples lost: $(cat "$WORK/$1.samples")"
import csv, json, sys
d, tail = sys.argv[1], float(sys.argv[2])
s = json.load(open(d + "/summary.json"))
rows = list(csv.DictReader(open(d + "/samples.csv")))
end = max(float(r["t"]) for r in rows)
early = sum(1 for r in rows if float(r["t"]) <= end - tail)
have = s["gp"]["samples_in_model"]
print(f"{have} in the model, {early} taken before t = {end - tail:.0f} s")
sys.exit(0 if have >= early else 1)
PY
}
plans_on_published_models() {  # plans_on_published_models RUN: floe log gp-sync, on the prior for at most one plan
  "$FLOE" log gp-sync "$WORK/$1/run.lcmlog" >"$WORK/$1.sync" || fail "$1: gp-sync: $(tail -3 "$WORK/$1.sync")"
  local waiting
  waiting=$(sed -n 's/.*waiting for a snapshot \([0-9]*\) .*/\1/p' "$WORK/$1.sync" | tail -1)
  [ "${waiting:-0}" -le 1 ] || fail "$1: plans on the prior: $(tail -1 "$WORK/$1.sync")"
}
realtime=(--set clock.mode=realtime --set clock.time_warp=4 --set clock.end_time=200)
case $case in
  stp_stopped)
    launch stp "${realtime[@]}" --set processes.stp.heartbeat_timeout=60 \
      --set 'faults.stop=[{process: stp, at: 40, duration: 15}]'
    safe stp
    check stp 'd["faults"]["failsafe_engagements"] >= 1' "the failsafe never engaged: $(json "$WORK/stp/summary.json" 'd["faults"]')"
    check stp 'd["faults"]["time_in_failsafe_s"] > 20' "time in failsafe $(json "$WORK/stp/summary.json" 'd["faults"]["time_in_failsafe_s"]') s"
    has_event stp "hand-back complete"
    has_event stp "injected: stopped"
    note "stp stopped: $(json "$WORK/stp/summary.json" '"failsafe %.1f s, min clearance %.2f m, min ridge %.2f" % (d["faults"]["time_in_failsafe_s"], d["safety"]["min_ice_clearance_m"], d["safety"]["min_ridge_value"])')"
    ;;
  ltp_stopped)
    launch ltp "${realtime[@]}" --set processes.ltp.heartbeat_timeout=60 \
      --set 'faults.stop=[{process: ltp, at: 40, duration: 15}]'
    safe ltp
    has_event ltp "tracking the safe fallback"
    has_event ltp "a fresh LTP plan is in force again"
    note "ltp stopped: $(json "$WORK/ltp/summary.json" '"min clearance %.2f m, min ridge %.2f, box exits %d" % (d["safety"]["min_ice_clearance_m"], d["safety"]["min_ridge_value"], d["safety"]["box_exits"])')"
    ;;
  control_stopped)
    launch control "${realtime[@]}" --set processes.control.heartbeat_timeout=60 \
      --set 'faults.stop=[{process: control, at: 40, duration: 15}]'
    safe control
    has_event control "actuator watchdog engaged"
    has_event control "actuator watchdog released"
    ;;
  gp_stopped)
    launch gp "${realtime[@]}" --set processes.gp.heartbeat_timeout=60 \
      --set 'faults.stop=[{process: gp, at: 40, duration: 15}]'
    safe gp
    has_event gp "injected: stopped"
    plans_on_published_models gp
    samples_kept gp 10
    note "gp stopped: $(cat "$WORK/gp.samples"); $(tail -1 "$WORK/gp.sync" | cut -c1-100)"
    ;;
  realtime_loss)
    launch rtloss "${realtime[@]}" --set 'faults.receive_loss=[{probability: 0.3}]'
    safe rtloss
    check rtloss 'd["faults"]["failsafe_engagements"] == 0' "the failsafe engaged: $(json "$WORK/rtloss/summary.json" 'd["faults"]["time_in_failsafe_s"]') s"
    plans_on_published_models rtloss
    samples_kept rtloss 10
    note "30 % loss, realtime: $(cat "$WORK/rtloss.samples"); $(tail -1 "$WORK/rtloss.sync" | cut -c1-100)"
    ;;
  control_killed)
    launch control --set clock.end_time=150 --set processes.control.on_exit=restart \
      --set 'faults.kill=[{process: control, at: 60}]'
    safe control
    [ "$(json "$WORK/control/run.json" 'd["processes"]["control"]["restarts"]')" = 1 ] || fail "control was not restarted"
    check control 'any(f["source"] == "launch" and "control" in f["text"] for f in d["faults"]["list"])' "the kill is not named"
    ;;
  gp_killed)
    launch gp --set clock.end_time=200 --set processes.gp.on_exit=restart --set 'faults.kill=[{process: gp, at: 100}]'
    safe gp
    [ "$(json "$WORK/gp/run.json" 'd["processes"]["gp"]["restarts"]')" = 1 ] || fail "gp was not restarted"
    # The restarted model holds the samples from before the kill too (without them: about half).
    check gp 'd["gp"]["samples_in_model"] >= 0.95 * d["samples"]["count"]' \
      "samples lost: $(json "$WORK/gp/summary.json" '(d["gp"]["samples_in_model"], d["samples"]["count"])')"
    grep -q "asked floe-sim for them again" "$WORK/gp/gp.log" || fail "the restarted floe-gp did not ask for the samples"
    # Every plan used the model floe-gp published, before and after the restart.
    "$FLOE" log gp-sync "$WORK/gp/run.lcmlog" >"$WORK/gp-sync.txt" || fail "gp-sync: $(tail -3 "$WORK/gp-sync.txt")"
    grep -q "restarted 1 time" "$WORK/gp-sync.txt" || fail "gp-sync did not see the restart: $(tail -1 "$WORK/gp-sync.txt")"
    ;;
  loss_named)
    launch loss --set clock.end_time=100 --set 'faults.receive_loss=[{probability: 0.02}]'
    safe loss
    json "$WORK/loss/run.json" '" | ".join(f["what"] for f in d["faults"])' | grep -q "receive loss 0.02" \
      || fail "the injected loss is not named: $(json "$WORK/loss/run.json" 'd["faults"]')"
    ;;
  lockstep_loss)
    short=(--set clock.end_time=120 --no-report)
    "$FLOE" launch "$cfg" --out "$WORK/clean" --no-progress --no-mcap --no-netcdf "${short[@]}" 2>"$WORK/clean.err" \
      || fail "the loss-free run failed: $(tail -3 "$WORK/clean.err")"
    launch lossy "${short[@]}" --set 'faults.receive_loss=[{probability: 0.3}, {process: recording, probability: 0.3}]'
    resent=$("$FLOE" log info "$WORK/lossy/run.lcmlog" | awk '$1 == "FLOE_RESEND" {print $2}')
    [ "${resent:-0}" -gt 100 ] || fail "only ${resent:-0} messages were sent again at 30 % loss"
    grep -q "lost message(s) recorded from resends" "$WORK/lossy.err" || fail "the recording repaired nothing"
    grep -q "never received by the recorder" "$WORK/lossy.err" && fail "the recording lacks messages"
    "$FLOE" log diff "$WORK/clean/run.lcmlog" "$WORK/lossy/run.lcmlog" --ignore MISSION_EVENT >"$WORK/diff.txt" \
      || fail "payloads differ from the loss-free run: $(head -5 "$WORK/diff.txt")"
    # MISSION_EVENT: the same events, plus the launcher's naming the injected fault.
    diff <(grep -v '^[0-9.]*,launch,fault,' "$WORK/lossy/events.csv") "$WORK/clean/events.csv" >/dev/null \
      || fail "events differ: $(diff <(grep -v ',launch,fault,' "$WORK/lossy/events.csv") "$WORK/clean/events.csv" | head -5)"
    grep -q "receive loss 0.3" "$WORK/lossy/events.csv" || fail "the injected loss is not named in the events"
    note "30 % loss: $resent messages sent again; payloads identical to the loss-free run"
    ;;
  dvl_nan)
    launch dvl --set clock.end_time=150 --set 'faults.sensor=[{sensor: dvl, at: 60, duration: 30, mode: nan}]'
    safe dvl
    has_event dvl "dvl returns NaN"
    ;;
  dvl_frozen)
    launch dvlf --set clock.end_time=150 --set 'faults.sensor=[{sensor: dvl, at: 60, duration: 30, mode: freeze}]'
    safe dvlf
    has_event dvlf "dvl frozen at its last value"
    ;;
  chla_frozen)
    launch chlaf --set clock.end_time=150 --set 'faults.sensor=[{sensor: chla, at: 60, duration: 30, mode: freeze}]'
    safe chlaf
    has_event chlaf "chla frozen at its last value"
    n=$(grep -c "sample [0-9]*: rejected_frozen" "$WORK/chlaf/gp.log" || true)
    [ "$n" -ge 3 ] || fail "chla frozen: $n repeated samples refused by floe-gp and counted, expected >= 3"
    ;;
  chla_nan)
    launch chla --set clock.end_time=150 --set 'faults.sensor=[{sensor: chla, at: 60, duration: 30, mode: nan}]'
    safe chla
    n=$(grep -c "sample [0-9]*: rejected_nonfinite" "$WORK/chla/gp.log" || true)
    [ "$n" -ge 5 ] || fail "chla: $n NaN samples refused and counted by floe-gp, expected >= 5"
    ;;
  *) fail "unknown case $case" ;;
esac
