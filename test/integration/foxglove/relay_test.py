"""floe foxglove drops instead of queueing without bound when its converter
is slow: the bridge's receive thread (bridge.Bridge, LCM memq:// bus) keeps
taking messages while the converter is paused; what waits is at most one
message per state-like channel plus the newest `max_kept` of the keep-all
ones (events), every other message is counted as dropped, and once the
converter resumes it shows the latest state of each channel and the newest
events in order."""
import argparse
import os
import sys
import time

import foxglove
import lcm

sys.path.insert(0, os.path.join(os.environ["FLOE_SOURCE_DIR"], "scripts"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import expect, run  # noqa: E402
from floe_foxglove.bridge import Bridge, keep_all_for  # noqa: E402
from floe_foxglove.mapping import Mapping, Registry, World  # noqa: E402
from floe_foxglove.relay import RelayQueue  # noqa: E402

STATES, KEPT = 5000, 50


class Recorder(Mapping):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.shown = []

    def publish(self, channel, data, utime_fallback=None):
        self.shown.append((channel, bytes(data)))
        return super().publish(channel, data, utime_fallback)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gen-dir", required=True)
    reg = Registry(ap.parse_args().gen_dir)
    state_t = reg.by_name["floe_msgs.vehicle_state_t"].cls
    ref_t = reg.by_name["floe_msgs.planner_reference_t"].cls
    event_t = reg.by_name["floe_msgs.mission_event_t"].cls

    bus = lcm.LCM("memq://")
    mapping = Recorder(foxglove.Context(), reg, World(), skip_unsubscribed=True)
    queue = RelayQueue(keep_all_for(reg), max_kept=KEPT)
    bridge = Bridge(bus, mapping, queue)
    bridge.start_receiving()
    try:
        # The converter is paused (nobody calls convert_one) while the bus delivers.
        sent, refs = [], 0
        for k in range(STATES):
            m = state_t()
            m.utime = k * 50_000
            m.eta = [float(k), 0.0, 10.0, 0.0, 0.0, 0.1]
            bus.publish("VEHICLE_STATE", m.encode())
            if k % 20 == 0:
                refs += 1
                r = ref_t()
                r.utime = k * 50_000
                bus.publish("PLANNER_REFERENCE", r.encode())
            if k % 25 == 0:
                e = event_t()
                e.utime, e.seq, e.text, e.source = k * 50_000, len(sent), f"event {len(sent)}", "test"
                data = e.encode()
                sent.append(data)
                bus.publish("MISSION_EVENT", data)
        last_state = m.encode()
        total = STATES + refs + len(sent)
        deadline = time.monotonic() + 120
        while queue.received < total and time.monotonic() < deadline:
            time.sleep(0.05)  # polls the receive thread's progress, bounded
        expect(queue.received == total, f"the receive thread took {queue.received} of {total} messages "
                                        "while the converter was paused")
        expect(queue.pending() == 2 + KEPT, f"{queue.pending()} messages wait, expected {2 + KEPT} "
                                            "(one per state-like channel and the newest events)")
        expect(queue.dropped == {"VEHICLE_STATE": STATES - 1, "PLANNER_REFERENCE": refs - 1,
                                 "MISSION_EVENT": len(sent) - KEPT}, f"drops counted {dict(queue.dropped)}")
        expect("dropped" in bridge.status() and str(queue.total_dropped()) in bridge.status(),
               f"status line without the drops: {bridge.status()}")

        # The converter resumes: it shows what waited, events first and in order.
        while bridge.convert_one(timeout=0):
            pass
        shown = mapping.shown
        expect(len(shown) == 2 + KEPT, f"{len(shown)} messages shown")
        expect([d for c, d in shown if c == "MISSION_EVENT"] == sent[-KEPT:], "not the newest events, in order")
        expect([d for c, d in shown if c == "VEHICLE_STATE"] == [last_state], "VEHICLE_STATE: not the latest one")
        expect(mapping.last_utime == (STATES - 1) * 50_000, f"mission time {mapping.last_utime}")
        expect(queue.pending() == 0, "messages left after the drain")
    finally:
        bridge.join()
    print(f"-- {total} messages while paused: {dict(queue.dropped)} dropped, {len(shown)} shown")


if __name__ == "__main__":
    run(main)
