"""floe foxglove, live: a WebSocket client written here (Foxglove WebSocket
protocol, subprotocol foxglove.websocket.v1, which the SDK's server
accepts as foxglove.sdk.v1: serverInfo, advertise,
subscribe, binary message data = opcode 0x01, u32 subscription id, u64
timestamp, payload; Time = opcode 0x02, u64) connects to the bridge, subscribes to every channel as it
is advertised during a 40 s realtime mission at time warp 4, and receives
vehicle states (JSON, valid against the advertised schema, which is the
generated one), vehicle poses (foxglove.PoseInFrame, parsed with Foxglove's
published schema) and Chla samples, each stamped with its mission time.
Runs inside a network namespace (the mission's LCM bus is udpm)."""
import argparse
import asyncio
import base64
import json
import os
import re
import shutil
import signal
import struct
import sys
import tempfile

import websockets

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import Failure, Registry, check_json_schema, check_scene_message, expect, run  # noqa: E402

BIN = os.environ["FLOE_BIN_DIR"]
SRC = os.environ["FLOE_SOURCE_DIR"]
CFG = os.path.join(SRC, "config", "under_ice.yaml")
# The protocol's documented name and the one the Foxglove SDK 0.30 server
# accepts (the same v1 messages under the SDK's name).
SUBPROTOCOLS = ["foxglove.websocket.v1", "foxglove.sdk.v1"]
MISSION = ["--set", "clock.mode=realtime", "--set", "clock.time_warp=4", "--set", "clock.end_time=40"]
END_NS = 40 * 10**9


async def wait_for_port(proc, timeout=60):
    async def read():
        while True:
            line = await proc.stdout.readline()
            if not line:
                raise Failure("floe foxglove exited before serving: " + (await proc.stderr.read()).decode()[-800:])
            m = re.search(rb"serving ws://127\.0\.0\.1:(\d+)", line)
            if m:
                return int(m.group(1))
    return await asyncio.wait_for(read(), timeout)


async def session(work):
    bridge = await asyncio.create_subprocess_exec(f"{BIN}/floe", "foxglove", CFG, "--port", "0",
                                                  stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.PIPE)
    launch = None
    try:
        port = await wait_for_port(bridge)
        async with websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=SUBPROTOCOLS,
                                      max_size=None, open_timeout=30) as ws:
            expect(ws.subprotocol in SUBPROTOCOLS, f"subprotocol {ws.subprotocol}")
            info = json.loads(await asyncio.wait_for(ws.recv(), 30))
            expect(info.get("op") == "serverInfo", f"first message: {info.get('op')}")
            launch = await asyncio.create_subprocess_exec(
                f"{BIN}/floe", "launch", CFG, "--out", os.path.join(work, "rt"), "--no-progress", "--no-report",
                "--no-mcap", *MISSION, stdout=asyncio.subprocess.DEVNULL, stderr=asyncio.subprocess.PIPE)
            channels, subs, received, times = {}, {}, {}, []

            async def receive():
                async for frame in ws:
                    if isinstance(frame, bytes) and frame[0] == 0x02:  # Time: the server's clock
                        times.append(struct.unpack_from("<Q", frame, 1)[0])
                        continue
                    if isinstance(frame, bytes):
                        expect(frame[0] == 0x01, f"binary opcode {frame[0]}")
                        sub, t = struct.unpack_from("<IQ", frame, 1)
                        received.setdefault(subs[sub]["topic"], []).append((t, frame[13:]))
                        continue
                    msg = json.loads(frame)
                    if msg.get("op") == "advertise":
                        new = []
                        for c in msg["channels"]:
                            channels[c["id"]] = c
                            sid = len(subs) + 1
                            subs[sid] = c
                            new.append({"id": sid, "channelId": c["id"]})
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))

            receiver = asyncio.ensure_future(receive())
            _, err = await asyncio.wait_for(launch.communicate(), 240)
            # 0: completed; 3: completed with faults (a realtime mission on a loaded
            # machine can log a refused reference, with or without a viewer).
            expect(launch.returncode in (0, 3), f"launch exited {launch.returncode}: {err.decode()[-600:]}")
            # The bridge runs niced and may lag on a loaded machine: wait (bounded)
            # until it has forwarded the mission's last vehicle state.
            async def caught_up():
                while not any(t >= END_NS - 100_000_000 for t, _ in received.get("/VEHICLE_STATE", [])):
                    expect(not receiver.done(), "the WebSocket connection ended early")
                    await asyncio.sleep(0.2)
            await asyncio.wait_for(caught_up(), 120)
            receiver.cancel()
            try:
                await receiver
            except asyncio.CancelledError:
                pass
    finally:
        for p in (launch, bridge):
            if p is not None and p.returncode is None:
                p.send_signal(signal.SIGTERM)
        out, err = await asyncio.wait_for(bridge.communicate(), 60)
        if bridge.returncode != 0 and sys.exc_info()[0] is None:
            raise Failure(f"floe foxglove exited {bridge.returncode}: {err.decode()[-600:]}")
    # The bridge's last line counts what it dropped (it runs under SCHED_IDLE
    # and keeps only the latest state when it falls behind).
    last = out.decode().strip().splitlines()[-1] if out.strip() else ""
    expect("stopped" in last and "dropped" in last, f"floe foxglove's last line: {last!r}")
    m = re.search(r"\bVEHICLE_STATE (\d+)", last)
    return channels, received, times, int(m.group(1)) if m else 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gen-dir", required=True)
    reg = Registry(ap.parse_args().gen_dir)
    work = tempfile.mkdtemp(prefix="floe-fox-live.")
    try:
        channels, received, times, state_drops = asyncio.run(session(work))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    by_topic = {c["topic"]: c for c in channels.values()}
    counts = {t: len(v) for t, v in received.items()}

    state = by_topic.get("/VEHICLE_STATE")
    expect(state is not None, f"VEHICLE_STATE not advertised (advertised: {sorted(by_topic)})")
    lt = reg.by_name["floe_msgs.vehicle_state_t"]
    expect(state["encoding"] == "json" and state["schemaName"] == lt.name and state["schemaEncoding"] == "jsonschema",
           f"VEHICLE_STATE advertised as {state['encoding']}/{state['schemaName']}")
    expect(json.loads(state["schema"]) == lt.schema, "VEHICLE_STATE: the advertised schema is not the generated one")
    validator = check_json_schema("/VEHICLE_STATE", state["schema"].encode())
    states = received.get("/VEHICLE_STATE", [])
    # 40 s at 20 Hz = 800; the bus runs while the client subscribes, so allow
    # for the start, and for the states the bridge reports it dropped: it runs
    # under SCHED_IDLE and keeps only the latest state, so on a machine with no
    # idle time it shows few of them (30 of 433 at load average 20).
    expect(len(states) >= 10 and len(states) + state_drops >= 400,
           f"VEHICLE_STATE: {len(states)} messages received, {state_drops} dropped by the bridge ({counts})")
    for t, data in states:
        m = json.loads(data)
        errors = list(validator.iter_errors(m))
        expect(not errors, f"VEHICLE_STATE violates its advertised schema: {errors[:1]}")
        expect(t == m["utime"] * 1000, "VEHICLE_STATE: timestamp is not the mission time")

    pose = by_topic.get("/vehicle/pose")
    expect(pose is not None and pose["schemaName"] == "foxglove.PoseInFrame" and pose["encoding"] == "protobuf",
           "/vehicle/pose not advertised as foxglove.PoseInFrame")
    desc = base64.b64decode(pose["schema"])
    poses = [check_scene_message("/vehicle/pose", pose["schemaName"], desc, d) for _, d in received.get("/vehicle/pose", [])]
    # One pose per VEHICLE_STATE shown (latest-wins drops under load apply to both).
    expect(len(poses) >= 50, f"/vehicle/pose: {len(poses)} received")
    expect(all(p.frame_id == "ned" for p in poses), "/vehicle/pose: frame is not ned")
    expect(abs(len(poses) - len(states)) <= 5, f"/vehicle/pose {len(poses)} vs VEHICLE_STATE {len(states)}")

    samples = received.get("/CHLA_SAMPLE", [])
    expect(len(samples) >= 2, f"CHLA_SAMPLE: {len(samples)} received (a sample every 5 s of 40 s)")
    sv = check_json_schema("/CHLA_SAMPLE", by_topic["/CHLA_SAMPLE"]["schema"].encode())
    expect(all(not list(sv.iter_errors(json.loads(d))) for _, d in samples), "CHLA_SAMPLE violates its schema")
    scene = by_topic.get("/scene/samples")
    expect(scene is not None and scene["schemaName"] == "foxglove.SceneUpdate", "/scene/samples not advertised")
    ups = [check_scene_message("/scene/samples", scene["schemaName"], base64.b64decode(scene["schema"]), d)
           for _, d in received.get("/scene/samples", [])]
    expect(len(ups) >= 2 and len(ups[-1].entities[0].spheres) >= len(samples), "/scene/samples: samples missing")
    world = by_topic.get("/scene/world")
    expect(world is not None and received.get("/scene/world"), "/scene/world not received by a client that subscribed")
    # The Time capability: the server's clock is the mission time, never ahead of the data.
    expect(len(times) >= 10 and times == sorted(times) and times[-1] <= 40 * 10**9,
           f"time broadcasts: {len(times)}, last {times[-1] if times else None}")
    print(f"-- received {counts}; {len(times)} time broadcasts, last {times[-1] / 1e9:.1f} s; "
          f"VEHICLE_STATE dropped by the bridge: {state_drops}")


if __name__ == "__main__":
    run(main)
