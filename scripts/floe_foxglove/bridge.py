"""floe foxglove: a live bridge from the LCM bus to the Foxglove SDK's
WebSocket server on 127.0.0.1, through the same mapping as the MCAP export
(mapping.py). Message times are mission times, and the server advertises the
Time capability and broadcasts the mission time, so the live view and the
exported file share one timeline. The static scene (world frame, ice, box,
ridges, the vehicle's body) is sent at start and again whenever a client
subscribes to /tf or /scene/world.

usage: python3 bridge.py --gen-dir DIR --lcm-url URL [--world-dir DIR] [--port 8765]
Prints "floe foxglove: serving ws://127.0.0.1:PORT" once the server listens;
stops on SIGINT/SIGTERM."""
import argparse
import os
import resource
import signal
import sys
import threading

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

try:
    import foxglove
    import lcm
    from foxglove.websocket import Capability
except ImportError as e:  # the venv lacks a package
    print(f"floe foxglove: {e} (run scripts/setup)", file=sys.stderr)
    sys.exit(2)

from floe_foxglove.mapping import Mapping, Registry, World  # noqa: E402

_STATIC_TOPICS = {"/tf", "/scene/world"}


class _Listener:
    """Asks the main loop to resend the static scene when a client subscribes to it."""

    def __init__(self):
        self.resend = threading.Event()

    def on_subscribe(self, client, channel):
        if channel.topic in _STATIC_TOPICS:
            self.resend.set()


def main(argv=None):
    p = argparse.ArgumentParser(prog="floe foxglove")
    p.add_argument("--gen-dir", required=True)
    p.add_argument("--lcm-url", required=True)
    p.add_argument("--world-dir", help="a folder with summary.json (world block) and ice.csv")
    p.add_argument("--port", type=int, default=8765, help="0: any free port")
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
    mapping = Mapping(ctx, registry, world)
    state = {"last_broadcast": -1}

    def on_message(channel, data):
        utime = mapping.publish(channel, data)
        if utime - state["last_broadcast"] >= 100_000:  # the playhead at 10 Hz of mission time
            server.broadcast_time(utime * 1000)
            state["last_broadcast"] = utime

    bus.subscribe(".*", on_message)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    mapping.publish_world(0)
    print(f"floe foxglove: serving ws://127.0.0.1:{server.port} (LCM {a.lcm_url})", flush=True)
    try:
        while not stop.is_set():
            try:
                bus.handle_timeout(100)
            except OSError:  # interrupted by the signal that stops us
                if stop.is_set():
                    break
                raise
            if listener.resend.is_set():
                listener.resend.clear()
                mapping.publish_world(mapping.last_utime)
    finally:
        server.stop()
    n = sum(mapping.counts.values())
    cpu = resource.getrusage(resource.RUSAGE_SELF)
    print(f"floe foxglove: stopped after {n} LCM messages on {len(mapping.counts)} channels "
          f"({cpu.ru_utime + cpu.ru_stime:.1f} s CPU)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
