"""floe launch writes run.mcap at the end of a 300 s under-ice mission
(lockstep); read back with the MCAP reader it holds:
  - every LCM message of run.lcmlog exactly once, in log order per channel, at
    its mission time, with JSON that re-encodes to the very bytes of the log
    (every field exact) and matches floe's own (C++) decoding in
    trajectory.csv (VEHICLE_TRUTH) and samples.csv (CHLA_SAMPLE);
  - per channel a valid JSON Schema (the generated one) that its messages satisfy;
  - the scene in Foxglove's published schemas: one pose and transform per
    VEHICLE_STATE, a path per plan, every sample so far at each sample, the
    world (ice, box, ridges) once, a GP slice per GP_MAP, a log line per event;
  - zstd chunks, chunk and message indexes, statistics in the summary.
Also: floe export on a folder without run.lcmlog exits 2 with one line."""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

import lcm
from mcap.reader import make_reader

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import (Failure, Registry, check_json_schema, check_scene_message, expect, run,  # noqa: E402
                    roundtrip_bytes)

BIN = os.environ["FLOE_BIN_DIR"]
SRC = os.environ["FLOE_SOURCE_DIR"]


def close(a, b, rel=1e-8):
    return abs(a - b) <= rel * max(1.0, abs(a), abs(b))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gen-dir", required=True)
    ap.add_argument("--run-dir", help="check this run folder (with run.mcap) instead of launching one")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="floe-fox.")
    try:
        check(a.gen_dir, a.run_dir, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def check(gen, run, work):
    if run is None:
        run = os.path.join(work, "run")
        r = subprocess.run([f"{BIN}/floe", "launch", f"{SRC}/config/under_ice.yaml", "--out", run, "--no-progress",
                            "--no-report", "--set", "clock.end_time=300"], capture_output=True, text=True)
        expect(r.returncode == 0, f"launch exited {r.returncode}: {r.stderr[-500:]}")
    mcap_path = os.path.join(run, "run.mcap")
    expect(os.path.exists(mcap_path), f"{run}: no run.mcap after the launch")
    registry = Registry(gen)

    # The log, per channel in order.
    logged = {}
    for ev in lcm.EventLog(os.path.join(run, "run.lcmlog"), "r"):
        logged.setdefault(ev.channel, []).append(bytes(ev.data))

    with open(mcap_path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        expect(summary is not None and summary.statistics is not None, "no summary section with statistics")
        expect(len(summary.chunk_indexes) > 0, "no chunk index")
        expect(all(c.compression == "zstd" for c in summary.chunk_indexes), "chunks not zstd-compressed")
        expect(all(len(c.message_index_offsets) > 0 for c in summary.chunk_indexes), "chunks without message index")
        by_topic, times = {}, {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            by_topic.setdefault(channel.topic, []).append((schema, channel, message))
        expect(summary.statistics.message_count == sum(len(v) for v in by_topic.values()),
               "statistics: message count differs from the messages read")

    parsed = {}  # LCM channel -> JSON messages
    # 1. Every LCM message once, exact, at its mission time; valid against its schema.
    for ch, payloads in logged.items():
        got = by_topic.get("/" + ch, [])
        expect(len(got) == len(payloads), f"{ch}: {len(got)} messages in the MCAP, {len(payloads)} in the log")
        lt = registry.decode(payloads[0])[0]
        if lt is None:  # an LCM message of no known type: kept as bytes
            expect(all(m.data == p for (_, _, m), p in zip(got, payloads)), f"{ch}: raw bytes differ")
            expect(got[0][1].message_encoding == "lcm", f"{ch}: unknown type not marked 'lcm'")
            expect(got[0][1].metadata.get("lcm_channel") == ch, f"{ch}: channel metadata")
            continue
        schema = got[0][0]
        expect(schema.encoding == "jsonschema" and schema.name == lt.name, f"{ch}: schema {schema.name}")
        expect(json.loads(schema.data) == lt.schema, f"{ch}: the schema is not the generated one")
        validator = check_json_schema(ch, schema.data)
        step = max(1, len(got) // 50)  # validation is slow in Python: every message up to 50, else a spread
        parsed[ch] = []
        for k, ((_, c, m), p) in enumerate(zip(got, payloads)):
            expect(c.message_encoding == "json", f"{ch}: encoding {c.message_encoding}")
            plain = json.loads(m.data)
            parsed[ch].append(plain)
            expect(m.log_time == plain["utime"] * 1000, f"{ch}: log time {m.log_time} is not utime {plain['utime']}")
            if roundtrip_bytes(registry, lt, plain) != p:
                raise Failure(f"{ch}: message {k} does not re-encode to the logged bytes")
            if k % step == 0:
                errors = list(validator.iter_errors(plain))
                expect(not errors, f"{ch}: message {k} violates its schema: {errors[:1]}")

    def plain(topic):
        return parsed.get(topic, [])

    # 2. Against floe's own decoding (the C++ report's CSVs).
    truth = plain("VEHICLE_TRUTH")
    with open(os.path.join(run, "trajectory.csv")) as f:
        rows = list(csv.DictReader(f))
    expect(len(rows) == len(truth), f"trajectory.csv has {len(rows)} rows, VEHICLE_TRUTH {len(truth)}")
    names = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
    for row, m in zip(rows, truth):
        vals = m["eta"] + m["nu"] + [m["rudder_rad"], m["stern_rad"], m["rpm"]]
        for n, v in zip(names + ["rudder", "stern", "rpm"], vals):
            expect(close(float(row[n]), v), f"VEHICLE_TRUTH t {row['t']}: {n} {v} vs trajectory.csv {row[n]}")
        expect(close(float(row["t"]), m["utime"] * 1e-6), "VEHICLE_TRUTH: times differ")
    samples = plain("CHLA_SAMPLE")
    with open(os.path.join(run, "samples.csv")) as f:
        srows = list(csv.DictReader(f))
    expect(len(srows) == len(samples) > 0, f"samples.csv {len(srows)} rows, CHLA_SAMPLE {len(samples)}")
    for row, m in zip(srows, samples):
        expect(int(row["seq"]) == m["seq"] and close(float(row["value"]), m["value"])
               and all(close(float(row[a]), m["position"][i]) for i, a in enumerate("xyz")),
               f"CHLA_SAMPLE seq {m['seq']} differs from samples.csv")

    # 3. The scene, in Foxglove's published schemas.
    scene = {}
    for topic, msgs in by_topic.items():
        if not msgs or msgs[0][0] is None or msgs[0][0].encoding != "protobuf":
            continue
        schema = msgs[0][0]
        scene[topic] = [check_scene_message(topic, schema.name, schema.data, m.data) for _, _, m in msgs]
        scene[topic + ":times"] = [m.log_time for _, _, m in msgs]
    state = plain("VEHICLE_STATE")
    poses = scene.get("/vehicle/pose", [])
    expect(len(poses) == len(state), f"/vehicle/pose: {len(poses)} poses for {len(state)} VEHICLE_STATE")
    for p, m in zip(poses, state):
        pos = p.pose.position
        expect((pos.x, pos.y, pos.z) == tuple(m["eta"][:3]), "/vehicle/pose: position is not eta[0:3]")
        q = p.pose.orientation
        expect(close(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-9), "/vehicle/pose: not a unit quaternion")
    tf = scene.get("/tf", [])
    expect(sum(t.child_frame_id == "vehicle" for t in tf) == len(state), "/tf: one ned->vehicle per VEHICLE_STATE")
    expect(sum(t.child_frame_id == "vehicle_truth" for t in tf) == len(truth), "/tf: one per VEHICLE_TRUTH")
    expect(any(t.parent_frame_id == "world" and t.child_frame_id == "ned" for t in tf), "/tf: no world->ned")
    for planner in ("ltp", "stp"):
        plans = [m for m in plain(planner.upper() + "_PLAN")]
        paths = scene.get(f"/plan/{planner}", [])
        expect(len(paths) == len(plans) > 0, f"/plan/{planner}: {len(paths)} paths for {len(plans)} plans")
        for path, m in zip(paths, plans):
            expect(len(path.poses) == m["num_steps"] + 1, f"/plan/{planner}: {len(path.poses)} poses")
            last = path.poses[-1].position
            expect((last.x, last.y, last.z) == tuple(m["states"][-1][:3]), f"/plan/{planner}: last pose")
    sample_scene = scene.get("/scene/samples", [])
    expect(len(sample_scene) == len(samples), "/scene/samples: one update per sample")
    expect(len(sample_scene[-1].entities[0].spheres) == len(samples), "/scene/samples: not every sample shown")
    world = scene.get("/scene/world", [])
    expect(len(world) == 1, f"/scene/world: {len(world)} messages")
    ids = {e.id: e for e in world[0].entities}
    expect({"ice_underside", "mission_box", "ridges", "vehicle_body"} <= set(ids), f"/scene/world: entities {set(ids)}")
    expect(len(ids["mission_box"].lines[0].points) == 24, "mission box: 12 edges")
    tri = ids["ice_underside"].triangles[0]
    expect(len(tri.indices) > 0 and len(tri.indices) % 3 == 0 and max(tri.indices) < len(tri.points),
           "ice underside: bad triangle list")
    with open(os.path.join(run, "summary.json")) as f:
        expect(len(ids["ridges"].spheres) == len(json.load(f)["world"]["ridges"]), "ridges: not one per ridge")
    gp = scene.get("/scene/gp_map", [])
    expect(len(gp) == len(plain("GP_MAP")) > 0, "/scene/gp_map: one update per GP_MAP")
    expect(any(e.id == "gp_slice" and e.triangles for e in gp[-1].entities), "/scene/gp_map: no slice")
    events = plain("MISSION_EVENT")
    logs = scene.get("/events", [])
    expect(len(logs) == len(events) and all(lg.message == e["text"] for lg, e in zip(logs, events)),
           "/events: one log line per MISSION_EVENT")

    # 4. The layout in the repo (config/foxglove/floe.json) shows what the file has.
    with open(os.path.join(SRC, "config", "foxglove", "floe.json")) as f:
        lay = json.load(f)
    panels = [{"panelType": pid.split("!")[0], "config": cfg} for pid, cfg in lay["configById"].items()]

    def ids(node):
        return [node] if isinstance(node, str) else ids(node["first"]) + ids(node["second"])
    expect(sorted(ids(lay["layout"])) == sorted(lay["configById"]), "layout: the tree and configById differ")
    kinds = {p["panelType"] for p in panels}
    expect({"3D", "Plot", "RosOut"} <= kinds, f"layout panels {kinds}")
    for p in panels:
        for topic, settings in p["config"].get("topics", {}).items():
            if settings.get("visible", True):
                expect(topic in by_topic, f"layout: the 3D panel shows {topic}, which the MCAP lacks")
        for series in p["config"].get("paths", []):
            path = series["value"]
            topic, field = path.split(".", 1)
            expect(topic in by_topic, f"layout: plot {path}: no topic {topic}")
            props = json.loads(by_topic[topic][0][0].data)["properties"]
            name = field.split("[")[0]
            expect(name in props, f"layout: plot {path}: {topic} has no field {name}")
            kind = props[name]
            while kind.get("type") == "array":
                kind = kind["items"]
            expect(kind.get("type") in ("number", "integer", ["number", "null"]), f"layout: plot {path}: not a number")

    # 5. A folder that is not a run: exit 2, one line.
    r = subprocess.run([f"{BIN}/floe", "export", work, "--mcap"], capture_output=True, text=True)
    expect(r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "run.lcmlog" in r.stderr,
           f"floe export on a non-run folder: exit {r.returncode}, {r.stderr!r}")
    n = sum(len(v) for v in logged.values())
    print(f"-- {n} LCM messages on {len(logged)} channels checked; MCAP {os.path.getsize(mcap_path) / 1e6:.1f} MB, "
          f"run.lcmlog {os.path.getsize(os.path.join(run, 'run.lcmlog')) / 1e6:.1f} MB")


if __name__ == "__main__":
    run(main)
