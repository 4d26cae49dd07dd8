"""floe foxglove: a live bridge from the LCM bus to the Foxglove SDK's
WebSocket server on 127.0.0.1, through the same mapping as the MCAP export
(mapping.py). Message times are mission times, and the server advertises the
Time capability and broadcasts the mission time, so the live view and the
exported file share one timeline. The static scene (world frame, ice, box,
ridges, the vehicle's body) is built once, sent at start and again whenever a
client subscribes to /tf or /scene/world.

The bridge cannot slow the mission it shows:
  - the whole process (every thread, the SDK's server threads included) runs
    under SCHED_IDLE at niceness 19: it gets a CPU only when no mission
    process wants it;
  - a thin receive thread takes the LCM messages off the socket into a
    bounded buffer (relay.py) and never waits for the converter: when the
    converter falls behind, state-like channels keep only their latest message
    and events, samples and process status keep the newest `max_kept`; the
    drops are counted and printed in a status line every --status-every
    seconds and at the end, with the kernel's drops on the LCM socket;
  - a channel nobody subscribes to is not converted to JSON.

usage: python3 bridge.py --gen-dir DIR --lcm-url URL [--world-dir DIR] [--port 8765]
Prints "floe foxglove: serving ws://127.0.0.1:PORT" once the server listens;
stops on SIGINT/SIGTERM."""
import os
import sys


def _idle_priority():
    """SCHED_IDLE and niceness 19 for this thread, before any other thread
    exists, so that every thread of the process inherits them. Returns the
    policy in force."""
    try:
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
    except (AttributeError, OSError):
        pass
    try:
        os.nice(19 - os.nice(0))
    except OSError:
        pass
    return os.sched_getscheduler(0)


if __name__ == "__main__":
    _idle_priority()

import argparse  # noqa: E402
import resource  # noqa: E402
import signal  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

try:
    import foxglove
    import lcm
    import orjson  # noqa: F401 (used by mapping.py)
    from foxglove.websocket import Capability
except ImportError as e:  # the venv lacks a package
    print(f"floe foxglove: {e} (run scripts/setup)", file=sys.stderr)
    sys.exit(2)

from floe_foxglove.mapping import KEEP_ALL_TYPES, Mapping, Registry, World  # noqa: E402
from floe_foxglove.relay import RelayQueue  # noqa: E402

_STATIC_TOPICS = {"/tf", "/scene/world"}


class _Listener:
    """Asks the converter to resend the static scene when a client subscribes to it."""

    def __init__(self):
        self.resend = threading.Event()

    def on_subscribe(self, client, channel):
        if channel.topic in _STATIC_TOPICS:
            self.resend.set()


def keep_all_for(registry):
    """keep_all(channel, data) of relay.RelayQueue: by the message's LCM type."""
    keep = {fp for fp, lt in registry.by_fingerprint.items() if lt.name in KEEP_ALL_TYPES}
    return lambda channel, data: data[:8] in keep


def threads_not_idle():
    """Threads of this process not under SCHED_IDLE (0 when the policy took)."""
    n = 0
    for tid in os.listdir("/proc/self/task"):
        try:
            n += os.sched_getscheduler(int(tid)) != os.SCHED_IDLE
        except OSError:
            pass
    return n


def kernel_udp_drops():
    """Datagrams the kernel dropped on this process's UDP sockets (receive
    buffer full: the receive thread did not get the CPU in time), from
    /proc/net/udp; None when unknown."""
    inodes = set()
    try:
        for fd in os.listdir("/proc/self/fd"):
            try:
                link = os.readlink(f"/proc/self/fd/{fd}")
            except OSError:
                continue
            if link.startswith("socket:["):
                inodes.add(link[8:-1])
        total = 0
        for table in ("/proc/self/net/udp", "/proc/self/net/udp6"):
            if not os.path.exists(table):
                continue
            with open(table, encoding="ascii") as f:
                next(f)
                for line in f:
                    cols = line.split()
                    if len(cols) >= 13 and cols[9] in inodes:
                        total += int(cols[-1])
        return total
    except OSError:
        return None


class Bridge:
    """LCM bus -> RelayQueue -> Mapping (the Foxglove context of `server`)."""

    def __init__(self, bus, mapping, queue, server=None, listener=None):
        self.bus, self.mapping, self.queue, self.server, self.listener = bus, mapping, queue, server, listener
        self.stop = threading.Event()
        self.shown = 0
        self._last_broadcast = -1
        self._receiver = None

    def start_receiving(self):
        self.bus.subscribe(".*", self.queue.put)
        self._receiver = threading.Thread(target=self._receive, name="lcm-receive", daemon=True)
        self._receiver.start()

    def _receive(self):
        while not self.stop.is_set():
            try:
                self.bus.handle_timeout(200)
            except OSError:  # interrupted by a signal
                if self.stop.is_set():
                    break

    def convert_one(self, timeout=0.2):
        """Converts the next pending message (waiting up to `timeout` s); False when there was none."""
        item = self.queue.get(timeout)
        if self.listener is not None and self.listener.resend.is_set():
            self.listener.resend.clear()
            self.mapping.publish_world(self.mapping.last_utime)
        if item is None:
            return False
        utime = self.mapping.publish(*item)
        self.shown += 1
        if self.server is not None and utime - self._last_broadcast >= 100_000:  # the playhead, 10 Hz mission time
            self.server.broadcast_time(utime * 1000)
            self._last_broadcast = utime
        return True

    def status(self, channels=4):
        """One line: received, shown, dropped (the `channels` channels with the
        most drops; None: all), pending, the kernel's drops, CPU."""
        q = self.queue
        top = ", ".join(f"{c} {n}" for c, n in q.dropped.most_common(channels))
        kd = kernel_udp_drops()
        cpu = resource.getrusage(resource.RUSAGE_SELF)
        return (f"mission time {self.mapping.last_utime / 1e6:.1f} s: {q.received} LCM messages received, "
                f"{self.shown} shown, {q.total_dropped()} dropped" + (f" ({top})" if top else "")
                + f", {q.pending()} pending, kernel drops {'?' if kd is None else kd}, "
                f"{cpu.ru_utime + cpu.ru_stime:.1f} s CPU")

    def join(self):
        self.stop.set()
        self.queue.close()
        if self._receiver is not None:
            self._receiver.join(5)


def main(argv=None):
    p = argparse.ArgumentParser(prog="floe foxglove")
    p.add_argument("--gen-dir", required=True)
    p.add_argument("--lcm-url", required=True)
    p.add_argument("--world-dir", help="a folder with summary.json (world block) and ice.csv")
    p.add_argument("--port", type=int, default=8765, help="0: any free port")
    p.add_argument("--status-every", type=float, default=30.0, metavar="S",
                   help="seconds between status lines (received, shown, dropped); 0: only at the end")
    a = p.parse_args(argv)

    registry = Registry(a.gen_dir)
    world = World.from_run_dir(a.world_dir) if a.world_dir else World()
    ctx = foxglove.Context()
    listener = _Listener()
    try:
        server = foxglove.start_server(name="floe", host="127.0.0.1", port=a.port, context=ctx,
                                       capabilities=[Capability.Time], server_listener=listener)
    except Exception as e:  # e.g. the port is taken
        print(f"floe foxglove: cannot serve on 127.0.0.1:{a.port}: {e}", file=sys.stderr)
        return 1
    try:
        bus = lcm.LCM(a.lcm_url)
    except Exception as e:
        server.stop()
        print(f"floe foxglove: cannot open the LCM bus {a.lcm_url}: {e}", file=sys.stderr)
        return 1
    mapping = Mapping(ctx, registry, world, skip_unsubscribed=True)
    bridge = Bridge(bus, mapping, RelayQueue(keep_all_for(registry)), server, listener)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: bridge.stop.set())
    mapping.publish_world(0)
    bridge.start_receiving()
    idle = os.sched_getscheduler(0) == os.SCHED_IDLE and threads_not_idle() == 0
    print(f"floe foxglove: serving ws://127.0.0.1:{server.port} (LCM {a.lcm_url}; "
          f"{'SCHED_IDLE' if idle else 'normal priority'}, niceness {os.nice(0)})", flush=True)
    next_status = time.monotonic() + a.status_every
    try:
        while not bridge.stop.is_set():
            bridge.convert_one()
            if a.status_every > 0 and time.monotonic() >= next_status:
                print(f"floe foxglove: {bridge.status()}", flush=True)
                next_status = time.monotonic() + a.status_every
    finally:
        bridge.join()
        server.stop()
    print(f"floe foxglove: stopped; {bridge.status(channels=None)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
