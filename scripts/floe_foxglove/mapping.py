"""The one mapping from floe's LCM message set to Foxglove, used by the MCAP
export (export.py) and the live bridge (bridge.py); they differ only in where
the messages come from (run.lcmlog or the LCM bus) and which sink the Foxglove
context feeds (an MCAP writer or the WebSocket server).

Every LCM message becomes, on topic "/" + its LCM channel (e.g.
/VEHICLE_STATE; the channel metadata lcm_channel names it exactly), a JSON
message whose schema (encoding jsonschema) was generated at build time from
lcmtypes/*.lcm (gen_schemas.py). A message is decoded to its plain form (a
dict) by a decoder compiled from the same definitions (lcmjson.py; lcm-gen's
Python classes, generated at the same time, for what that leaves), which
orjson writes as the JSON and the scene builders read. The type of a message is found by its LCM
fingerprint, so a type added to lcmtypes/ appears without a change here. A
message whose fingerprint no generated type has is kept as raw bytes
(message encoding "lcm", no schema).

On top, the 3-D scene in Foxglove's well-known schemas (protobuf, written by
the Foxglove SDK). Positions stay in floe's NED frame "ned" (x north, y east,
z down); the root frame "world" is ENU-like with z up, so the ice is above the
vehicle in Foxglove's 3D panel:

  /tf                 foxglove.FrameTransform  world->ned (once), ned->vehicle (VEHICLE_STATE),
                                               ned->vehicle_truth (VEHICLE_TRUTH)
  /vehicle/pose       foxglove.PoseInFrame     the navigation pose (VEHICLE_STATE)
  /reference/pose     foxglove.PoseInFrame     the planner state the vehicle tracks (PLANNER_REFERENCE)
  /plan/ltp, /plan/stp  foxglove.PosesInFrame  eta_0 and the planned states of each plan
  /scene/world        foxglove.SceneUpdate     ice underside (triangles), mission box (lines),
                                               ridges (ellipsoids), the vehicle's body (once, t = 0)
  /scene/ridges       foxglove.SceneUpdate     the detected ridges (RIDGE_DETECTIONS)
  /scene/samples      foxglove.SceneUpdate     every Chla sample so far, spheres coloured by value
  /scene/gp_map       foxglove.SceneUpdate     at each GP_MAP: the posterior mean on the grid layer
                                               nearest the vehicle's depth, coloured, and the cells
                                               on the boundary of {mean >= hotspot level}
  /scene/events       foxglove.SceneUpdate     a labelled marker at every safety event
  /events             foxglove.Log             every MISSION_EVENT (level from its severity)

Message times: the mission time of each message (its utime field), so the
MCAP timeline reads 0 .. end of mission (shown as 1970-01-01 + mission time).
"""
import bisect
import csv
import importlib
import json
import math
import os
import struct
import sys

import foxglove
import orjson
from foxglove import channels as fch
from foxglove import messages as fm

from floe_foxglove.lcmjson import compile_decoder

# Chla colour scale (mg/m^3) of samples and GP slices: value / hotspot level,
# clipped to [0, 1.5], through a blue-green-yellow-red ramp.
_RAMP = [(0.0, (0.15, 0.25, 0.75)), (0.35, (0.1, 0.65, 0.65)), (0.7, (0.3, 0.8, 0.2)),
         (1.0, (1.0, 0.85, 0.1)), (1.5, (0.85, 0.1, 0.1))]

# ENU-like display frame from NED: x' = y, y' = x, z' = -z (180 deg about (1, 1, 0)/sqrt 2).
_NED_IN_WORLD = fm.Quaternion(x=math.sqrt(0.5), y=math.sqrt(0.5), z=0.0, w=0.0)

_SEVERITY = {0: fm.LogLevel.Info, 1: fm.LogLevel.Warning, 2: fm.LogLevel.Error}

# LCM types of which a live viewer must see every message (relay.py keeps all
# of them, in order); every other type is state-like: when the bridge falls
# behind, only the latest message of its channel is shown.
KEEP_ALL_TYPES = {"floe_msgs.mission_event_t", "floe_msgs.chla_sample_t", "floe_msgs.process_status_t"}

def chla_color(value, level, alpha=1.0):
    s = 0.0 if not math.isfinite(value) else max(0.0, min(1.5, value / level if level > 0 else value))
    for (s0, c0), (s1, c1) in zip(_RAMP, _RAMP[1:]):
        if s <= s1:
            f = (s - s0) / (s1 - s0)
            return fm.Color(r=c0[0] + f * (c1[0] - c0[0]), g=c0[1] + f * (c1[1] - c0[1]),
                            b=c0[2] + f * (c1[2] - c0[2]), a=alpha)
    c = _RAMP[-1][1]
    return fm.Color(r=c[0], g=c[1], b=c[2], a=alpha)

def quat_zyx(phi, theta, psi):
    """Quaternion of zyx Euler angles (roll phi, pitch theta, yaw psi), body in NED."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    # Python multiplies left to right: (sr * cp) * cy is sr * cp * cy, bit for bit.
    srcp, crsp, crcp, srsp = sr * cp, cr * sp, cr * cp, sr * sp
    return fm.Quaternion(x=srcp * cy - crsp * sy, y=crsp * cy + srcp * sy,
                         z=crcp * sy - srsp * cy, w=crcp * cy + srsp * sy)

def quat_yz(theta, psi):
    """quat_zyx(0, theta, psi): pitch and yaw alone (the planners' states),
    with quat_zyx's arithmetic at sin 0 = 0, cos 0 = 1, so the same bits
    (signed zeros included)."""
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return fm.Quaternion(x=0.0 * cp * cy - sp * sy, y=sp * cy + 0.0 * cp * sy,
                         z=cp * sy - 0.0 * sp * cy, w=cp * cy + 0.0 * sp * sy)

def _pose(x, y, z, q=None):
    return fm.Pose(position=fm.Vector3(x=x, y=y, z=z), orientation=q or fm.Quaternion(w=1.0))

def _stamp(utime):
    return fm.Timestamp(utime // 1_000_000, (utime % 1_000_000) * 1000)

# ---------------------------------------------------------------------------
# LCM types (generated at build time)

class LcmType:
    __slots__ = ("name", "cls", "schema", "schema_bytes", "decode_plain", "utime_first")

    def __init__(self, name, cls, schema, members=None):
        self.name, self.cls, self.schema = name, cls, schema
        self.schema_bytes = json.dumps(schema).encode("utf-8")
        # bytes -> (plain dict, utime) without an lcm-gen object (lcmjson.py), when
        # types.json has the members' layout and the layout is a flat one.
        self.decode_plain = compile_decoder(name, members) if members is not None else None
        # utime is the first member (int64): readable without decoding the message.
        self.utime_first = bool(members) and members[0] == ["utime", "int64_t", []]

class Registry:
    """The generated LCM types of GEN_DIR (types.json, jsonschema/, python/),
    by fingerprint."""

    def __init__(self, gen_dir):
        index_path = os.path.join(gen_dir, "types.json")
        if not os.path.exists(index_path):
            raise FileNotFoundError(f"{index_path}: no generated LCM types (build floe first)")
        with open(index_path, encoding="utf-8") as f:
            index = json.load(f)["types"]
        py_dir = os.path.join(gen_dir, "python")
        if py_dir not in sys.path:
            sys.path.insert(0, py_dir)
        self.by_fingerprint, self.by_name = {}, {}
        for t in index:
            cls = getattr(importlib.import_module(f"{t['package']}.{t['struct']}"), t["struct"])
            with open(os.path.join(gen_dir, t["schema"]), encoding="utf-8") as f:
                lt = LcmType(t["name"], cls, json.load(f), t.get("members"))
            self.by_fingerprint[cls._get_packed_fingerprint()] = lt
            self.by_name[t["name"]] = lt

    def decode(self, data):
        """(LcmType, message) or (None, None) for an unknown fingerprint."""
        lt = self.by_fingerprint.get(bytes(data[:8]))
        if lt is None:
            return None, None
        return lt, lt.cls.decode(data)

def to_plain(v):
    """The JSON form of a decoded lcm-gen message (see gen_schemas.py)."""
    if isinstance(v, map):  # lcm-gen's Python decodes a boolean array as map(bool, ...)
        v = list(v)
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, (tuple, list)):
        if v and isinstance(v[0], float):
            return [x if math.isfinite(x) else None for x in v]
        return [to_plain(x) for x in v]
    if isinstance(v, (bytes, bytearray)):
        return list(v)
    if hasattr(v, "_get_packed_fingerprint"):
        return {k: to_plain(getattr(v, k)) for k in v.__slots__}
    return v

_I64 = struct.Struct(">q")

# The JSON writer of every JSON channel: orjson, compact, non-finite floats as
# null (the schemas' ["number", "null"]), strings as UTF-8.
_dumps = orjson.dumps


def plain_of(lt, data):
    """(plain dict, utime) of an LCM message of type `lt` through its compiled
    decoder (lcmjson.py), or None where lcm-gen's path must take it: no
    compiled decoder, malformed data, no utime >= 0."""
    if lt.decode_plain is None:
        return None
    try:
        out = lt.decode_plain(data)
    except (struct.error, ValueError, IndexError):
        return None
    if out[1] is None or out[1] < 0:
        return None
    return out


def json_of(lt, data):
    """(JSON bytes, utime) of an LCM message of type `lt` through its compiled
    decoder, or None where lcm-gen's path must take it (see plain_of)."""
    out = plain_of(lt, data)
    return None if out is None else (_dumps(out[0]), out[1])

# ---------------------------------------------------------------------------
# The world of a run (static scene)

class World:
    """Mission box, ridges and ice canopy of a run: `world` is the summary.json
    `world` block (box_min, box_max, ridges), `ice_csv` the canopy grid
    (x, y, draft), both optional."""

    def __init__(self, world=None, ice_csv=None, hotspot_level=1.0, max_ice_nodes=120):
        self.box_min = world.get("box_min") if world else None
        self.box_max = world.get("box_max") if world else None
        self.ridges = list(world.get("ridges", [])) if world else []
        self.hotspot_level = hotspot_level
        self.ice = None  # (xs, ys, drafts[j][i])
        if ice_csv and os.path.exists(ice_csv):
            self.ice = _load_ice(ice_csv, max_ice_nodes)

    @classmethod
    def from_run_dir(cls, run_dir):
        summary, level = {}, 1.0
        p = os.path.join(run_dir, "summary.json")
        if os.path.exists(p):
            with open(p, encoding="utf-8") as f:
                summary = json.load(f)
            level = summary.get("samples", {}).get("hotspot_level", 1.0) or 1.0
        return cls(summary.get("world"), os.path.join(run_dir, "ice.csv"), level)

def _load_ice(path, max_nodes):
    with open(path, encoding="utf-8") as f:
        rows = [(float(r["x"]), float(r["y"]), float(r["draft"])) for r in csv.DictReader(f)]
    xs = sorted({r[0] for r in rows})
    ys = sorted({r[1] for r in rows})
    grid = [[0.0] * len(xs) for _ in ys]
    for x, y, d in rows:
        grid[bisect.bisect_left(ys, y)][bisect.bisect_left(xs, x)] = d
    # At most max_nodes per side: every k-th node (and the last).
    def pick(n):
        k = max(1, math.ceil(n / max_nodes))
        idx = list(range(0, n, k))
        if idx[-1] != n - 1:
            idx.append(n - 1)
        return idx
    ix, iy = pick(len(xs)), pick(len(ys))
    return [xs[i] for i in ix], [ys[j] for j in iy], [[grid[j][i] for i in ix] for j in iy]

# ---------------------------------------------------------------------------

class Mapping:
    """Feeds `context` (a foxglove.Context) with the Foxglove form of every LCM
    message given to publish(). Channels are created on first use."""

    def __init__(self, context, registry, world, skip_unsubscribed=False):
        """skip_unsubscribed (the live bridge): a channel without a sink (no
        client subscribed) gets nothing, and its conversion is skipped."""
        self.ctx, self.reg, self.world = context, registry, world
        self.lazy = skip_unsubscribed
        self._json, self._raw, self._typed, self._routes = {}, {}, {}, {}
        self._world_parts = None        # the static scene's primitives, built once
        self.samples = []               # (x, y, z, value)
        self._sample_spheres = []       # their spheres, one built per sample
        self._detected = (None, None)   # the last detected ridges and their spheres
        self.vehicle_depth = None
        self.last_utime = 0

    # channels ------------------------------------------------------------
    def _typed_channel(self, topic, cls):
        ch = self._typed.get(topic)
        if ch is None:
            ch = self._typed[topic] = cls(topic, context=self.ctx)
        return ch

    def _want(self, topic, cls):
        """The channel of `topic` (created, hence advertised, on first use), or
        None when skip_unsubscribed and no client has subscribed to it."""
        ch = self._typed_channel(topic, cls)
        return ch if not self.lazy or ch.has_sinks() else None

    def _json_channel(self, topic, lt):
        ch = self._json.get(topic)
        if ch is None:
            schema = foxglove.Schema(name=lt.name, encoding="jsonschema", data=lt.schema_bytes)
            ch = self._json[topic] = foxglove.Channel("/" + topic, schema=schema, message_encoding="json",
                                                      context=self.ctx,
                                                      metadata={"lcm_channel": topic, "lcm_type": lt.name})
        return ch

    def _raw_channel(self, topic):
        ch = self._raw.get(topic)
        if ch is None:
            # No schema: the SDK's base channel (foxglove.Channel wants one for a non-JSON encoding).
            ch = self._raw[topic] = self.ctx._create_channel("/" + topic, message_encoding="lcm", schema=None,
                                                             metadata={"lcm_channel": topic, "lcm_type": "unknown"})
        return ch

    # the static scene ----------------------------------------------------
    def publish_world(self, utime=0):
        t = utime * 1000
        self._typed_channel("/tf", fch.FrameTransformChannel).log(
            fm.FrameTransform(timestamp=_stamp(utime), parent_frame_id="world", child_frame_id="ned",
                              translation=fm.Vector3(), rotation=_NED_IN_WORLD), log_time=t)
        if self._world_parts is None:  # the ice mesh is the costly part: built once, resent as is
            w = self._world_parts = []
            w.append(("vehicle", "vehicle_body", True, {"arrows": [self._vehicle_body()]}))
            if self.world.box_min and self.world.box_max:
                w.append(("ned", "mission_box", False, {"lines": [self._box(self.world.box_min, self.world.box_max)]}))
            if self.world.ridges:
                w.append(("ned", "ridges", False, {"spheres": self._ridges(
                    [(r["center"], r["semi_axes"], r.get("yaw", 0.0)) for r in self.world.ridges],
                    (0.55, 0.55, 0.6, 0.45))}))
            if self.world.ice is not None:
                w.append(("ned", "ice_underside", False, {"triangles": [self._ice()]}))
        entities = [fm.SceneEntity(timestamp=_stamp(utime), frame_id=frame, id=eid, frame_locked=locked, **parts)
                    for frame, eid, locked, parts in self._world_parts]
        self._typed_channel("/scene/world", fch.SceneUpdateChannel).log(fm.SceneUpdate(entities=entities), log_time=t)
        # The safety markers' topic exists from the start (a run without events has it empty).
        self._typed_channel("/scene/events", fch.SceneUpdateChannel).log(fm.SceneUpdate(), log_time=t)

    @staticmethod
    def _vehicle_body():
        # REMUS 100: 1.6 m long, 0.19 m in diameter; body x forward.
        return fm.ArrowPrimitive(pose=_pose(-0.8, 0, 0), shaft_length=1.3, shaft_diameter=0.19, head_length=0.3,
                                 head_diameter=0.25, color=fm.Color(r=1.0, g=0.55, b=0.0, a=1.0))

    @staticmethod
    def _box(lo, hi):
        c = [(x, y, z) for z in (lo[2], hi[2]) for y in (lo[1], hi[1]) for x in (lo[0], hi[0])]
        edges = [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7)]
        pts = [fm.Point3(x=c[i][0], y=c[i][1], z=c[i][2]) for e in edges for i in e]
        return fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineList, pose=_pose(0, 0, 0), thickness=0.5,
                                points=pts, color=fm.Color(r=0.9, g=0.9, b=0.9, a=0.8))

    @staticmethod
    def _ridges(ridges, rgba):
        return [fm.SpherePrimitive(pose=_pose(c[0], c[1], c[2], quat_zyx(0.0, 0.0, yaw)),
                                   size=fm.Vector3(x=2 * s[0], y=2 * s[1], z=2 * s[2]),
                                   color=fm.Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3]))
                for c, s, yaw in ridges]

    def _ice(self):
        xs, ys, d = self.world.ice
        lo = min(min(r) for r in d)
        hi = max(max(r) for r in d)
        span = hi - lo if hi > lo else 1.0
        pts, cols = [], []
        for j in range(len(ys)):
            for i in range(len(xs)):
                pts.append(fm.Point3(x=xs[i], y=ys[j], z=d[j][i]))
                s = (d[j][i] - lo) / span  # deeper keel: darker
                cols.append(fm.Color(r=0.85 - 0.45 * s, g=0.9 - 0.35 * s, b=0.97 - 0.2 * s, a=0.85))
        nx = len(xs)
        idx = []
        for j in range(len(ys) - 1):
            for i in range(nx - 1):
                a, b, c, e = j * nx + i, j * nx + i + 1, (j + 1) * nx + i, (j + 1) * nx + i + 1
                idx += [a, b, e, a, e, c]
        return fm.TriangleListPrimitive(pose=_pose(0, 0, 0), points=pts, colors=cols, indices=idx)

    # messages ------------------------------------------------------------
    def publish(self, channel, data, utime_fallback=None):
        """Maps one LCM message; returns the message's mission time (us)."""
        route = self._routes.get((channel, data[:8]))  # one lookup per message: channel and fingerprint
        if route is None:
            route = self._route(channel, data)
        lt, sink, scene, decode, n = route
        route[4] = n + 1
        m = None
        if decode is not None and not (self.lazy and not sink.has_sinks()):
            # The common case: the plain form straight from the bytes (lcmjson.py).
            try:
                m, utime = decode(data)
            except (struct.error, ValueError, IndexError):
                m = None
            if m is not None and (utime is None or utime < 0):
                m = None
        if m is None:
            if lt is None:
                utime = self.last_utime if utime_fallback is None else utime_fallback
                if not self.lazy or sink.has_sinks():
                    sink.log(bytes(data), utime * 1000)
                return utime
            if self.lazy and not sink.has_sinks():  # nobody sees the JSON: the scene alone, and the time
                return self._publish_unseen(channel, data, lt, scene, utime_fallback)
            m, utime = self._plain(lt, data, utime_fallback)
        if utime > self.last_utime:
            self.last_utime = utime
        sink.log(_dumps(m), utime * 1000)
        if scene is not None:
            scene(self, channel, m, utime)
        return utime

    def _route(self, channel, data):
        """[LCM type or None, sink, scene builder, compiled decoder, messages] of
        a channel and fingerprint, made on its first message."""
        lt = self.reg.by_fingerprint.get(bytes(data[:8]))
        if lt is None:
            route = [None, self._raw_channel(channel), None, None, 0]
        else:
            route = [lt, self._json_channel(channel, lt).base, _SCENE.get(lt.name), lt.decode_plain, 0]
        self._routes[(channel, bytes(data[:8]))] = route
        return route

    @property
    def counts(self):
        """LCM channel -> messages published."""
        out = {}
        for (channel, _), route in self._routes.items():
            out[channel] = out.get(channel, 0) + route[4]
        return out

    def _plain(self, lt, data, utime_fallback):
        """(plain dict, mission time) of a message: straight from the bytes
        (lcmjson.py), or through lcm-gen's decoder for what that path leaves
        (nested types, malformed data, a utime that is not a mission time)."""
        out = plain_of(lt, data)
        if out is not None:
            return out
        m = to_plain(lt.cls.decode(data))
        utime = m.get("utime")
        if not isinstance(utime, int) or utime < 0:
            utime = self.last_utime if utime_fallback is None else utime_fallback
        return m, utime

    def _publish_unseen(self, channel, data, lt, scene, utime_fallback):
        if scene is not None or not lt.utime_first or len(data) < 16:
            m, utime = self._plain(lt, data, utime_fallback)
        else:
            m, utime = None, _I64.unpack_from(data, 8)[0]
            if utime < 0:
                utime = self.last_utime if utime_fallback is None else utime_fallback
        if utime > self.last_utime:
            self.last_utime = utime
        if scene is not None:
            scene(self, channel, m, utime)
        return utime

    def _vehicle(self, channel, m, utime):
        truth = channel == "VEHICLE_TRUTH"
        eta = m["eta"]
        if not truth or self.vehicle_depth is None:
            self.vehicle_depth = eta[2]
        tf = self._want("/tf", fch.FrameTransformChannel)
        pose = None if truth else self._want("/vehicle/pose", fch.PoseInFrameChannel)
        if tf is None and pose is None:
            return
        q = quat_zyx(eta[3], eta[4], eta[5])
        p = fm.Vector3(x=eta[0], y=eta[1], z=eta[2])
        stamp = _stamp(utime)
        t = utime * 1000
        if tf is not None:
            tf.log(fm.FrameTransform(timestamp=stamp, parent_frame_id="ned",
                                     child_frame_id="vehicle_truth" if truth else "vehicle", translation=p,
                                     rotation=q), log_time=t)
        if pose is not None:
            pose.log(fm.PoseInFrame(timestamp=stamp, frame_id="ned", pose=fm.Pose(position=p, orientation=q)),
                     log_time=t)

    def _reference(self, channel, m, utime):
        ch = self._want("/reference/pose", fch.PoseInFrameChannel)
        if ch is None:
            return
        s = m["state"]
        ch.log(fm.PoseInFrame(timestamp=_stamp(utime), frame_id="ned",
                              pose=_pose(s[0], s[1], s[2], quat_yz(s[3], s[4]))), log_time=utime * 1000)

    def _plan(self, channel, m, utime):
        planner = m["planner"] if m["planner"] in ("ltp", "stp") else channel.lower()
        ch = self._want(f"/plan/{planner}", fch.PosesInFrameChannel)
        if ch is None:
            return
        states = [m["initial_state"]] + list(m["states"])
        poses = [_pose(s[0], s[1], s[2], quat_yz(s[3], s[4])) for s in states]
        ch.log(fm.PosesInFrame(timestamp=_stamp(utime), frame_id="ned", poses=poses), log_time=utime * 1000)

    def _sample(self, channel, m, utime):
        x, y, z, v = m["position"][0], m["position"][1], m["position"][2], m["value"]
        self.samples.append((x, y, z, v))
        self._sample_spheres.append(fm.SpherePrimitive(pose=_pose(x, y, z), size=fm.Vector3(x=2.0, y=2.0, z=2.0),
                                                       color=chla_color(v, self.world.hotspot_level)))
        ch = self._want("/scene/samples", fch.SceneUpdateChannel)
        if ch is None:
            return
        ch.log(fm.SceneUpdate(entities=[fm.SceneEntity(timestamp=_stamp(utime), frame_id="ned", id="chla_samples",
                                                       spheres=self._sample_spheres)]), log_time=utime * 1000)

    def _ridge_detections(self, channel, m, utime):
        ch = self._want("/scene/ridges", fch.SceneUpdateChannel)
        if ch is None:
            return
        ridges = [(m["center"][k], m["semi_axes"][k], m["yaw"][k]) for k in range(m["num_ridges"])]
        if ridges != self._detected[0]:  # most detections repeat the last one: its spheres are reused
            self._detected = (ridges, self._ridges(ridges, (0.95, 0.6, 0.2, 0.25)))
        ch.log(fm.SceneUpdate(entities=[fm.SceneEntity(timestamp=_stamp(utime), frame_id="ned", id="ridges_detected",
                                                       spheres=self._detected[1])]),
               log_time=utime * 1000)

    def _gp_map(self, channel, m, utime):
        nx, ny, nz = m["nx"], m["ny"], m["nz"]
        if nx < 1 or ny < 1 or nz < 1 or len(m["mean"]) != nx * ny * nz:
            return
        out = self._want("/scene/gp_map", fch.SceneUpdateChannel)
        if out is None:
            return
        ox, oy, oz = m["origin"]
        dx, dy, dz = m["spacing"]
        level = self.world.hotspot_level
        depth = self.vehicle_depth if self.vehicle_depth is not None else oz
        k = min(nz - 1, max(0, round((depth - oz) / dz))) if dz > 0 else 0
        z = oz + k * dz
        mean = m["mean"]
        layer = k * nx * ny
        entities = []
        if nx > 1 and ny > 1:
            pts = [fm.Point3(x=ox + i * dx, y=oy + j * dy, z=z) for j in range(ny) for i in range(nx)]
            cols = [chla_color(mean[layer + j * nx + i], level, 0.8) for j in range(ny) for i in range(nx)]
            idx = []
            for j in range(ny - 1):
                for i in range(nx - 1):
                    a, b, c, e = j * nx + i, j * nx + i + 1, (j + 1) * nx + i, (j + 1) * nx + i + 1
                    idx += [a, b, e, a, e, c]
            entities.append(fm.SceneEntity(
                timestamp=_stamp(utime), frame_id="ned", id="gp_slice",
                triangles=[fm.TriangleListPrimitive(pose=_pose(0, 0, 0), points=pts, colors=cols, indices=idx)],
                texts=[fm.TextPrimitive(pose=_pose(ox, oy, z), billboard=True, font_size=14, scale_invariant=True,
                                        color=fm.Color(r=1, g=1, b=1, a=1),
                                        text=f"GP mean at {z:.1f} m (model v{m['version']})")]))
        # Cells at or above the hotspot level with a neighbour below it: the
        # boundary of the hotspot region on the grid.
        cubes = []
        color = fm.Color(r=0.9, g=0.15, b=0.1, a=0.35)
        size = fm.Vector3(x=dx or 1.0, y=dy or 1.0, z=dz or 1.0)
        for kk in range(nz):
            for j in range(ny):
                base = (kk * ny + j) * nx
                for i in range(nx):
                    if mean[base + i] < level:
                        continue
                    inner = (0 < i < nx - 1 and 0 < j < ny - 1 and 0 < kk < nz - 1
                             and mean[base + i - 1] >= level and mean[base + i + 1] >= level
                             and mean[base + i - nx] >= level and mean[base + i + nx] >= level
                             and mean[base + i - nx * ny] >= level and mean[base + i + nx * ny] >= level)
                    if not inner:
                        cubes.append(fm.CubePrimitive(pose=_pose(ox + i * dx, oy + j * dy, oz + kk * dz),
                                                      size=size, color=color))
        entities.append(fm.SceneEntity(timestamp=_stamp(utime), frame_id="ned", id="gp_hotspot", cubes=cubes))
        out.log(fm.SceneUpdate(entities=entities), log_time=utime * 1000)

    def _event(self, channel, m, utime):
        t = utime * 1000
        log = self._want("/events", fch.LogChannel)
        if log is not None:
            log.log(fm.Log(timestamp=_stamp(utime), level=_SEVERITY.get(m["severity"], fm.LogLevel.Unknown),
                           message=m["text"], name=m["source"], file=channel, line=int(m["kind"])), log_time=t)
        markers = self._want("/scene/events", fch.SceneUpdateChannel)
        if m["severity"] == 0 or markers is None:
            return
        rgba = fm.Color(r=1.0, g=0.8, b=0.0, a=0.9) if m["severity"] == 1 else fm.Color(r=1.0, g=0.1, b=0.1, a=0.9)
        p = m["position"]
        markers.log(fm.SceneUpdate(entities=[fm.SceneEntity(
            timestamp=_stamp(utime), frame_id="ned", id=f"event_{m['source']}_{m['seq']}",
            spheres=[fm.SpherePrimitive(pose=_pose(p[0], p[1], p[2]), size=fm.Vector3(x=3, y=3, z=3), color=rgba)],
            texts=[fm.TextPrimitive(pose=_pose(p[0], p[1], p[2] - 3), billboard=True, font_size=12,
                                    scale_invariant=True, color=rgba, text=m["text"])])]), log_time=t)

# Scene builders by LCM type (the JSON channel is written for every type).
_SCENE = {
    "floe_msgs.vehicle_state_t": Mapping._vehicle,
    "floe_msgs.planner_reference_t": Mapping._reference,
    "floe_msgs.plan_t": Mapping._plan,
    "floe_msgs.chla_sample_t": Mapping._sample,
    "floe_msgs.ridge_detections_t": Mapping._ridge_detections,
    "floe_msgs.gp_map_t": Mapping._gp_map,
    "floe_msgs.mission_event_t": Mapping._event,
}
