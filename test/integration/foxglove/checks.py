"""What the Foxglove tests check, shared by export_test.py, bridge_test.py and
new_type_test.py: JSON channels against their generated schemas and against
the LCM bytes they came from, Foxglove scene messages against Foxglove's
published protobuf schemas (PyPI foxglove-schemas-protobuf)."""
import importlib
import json
import math
import os
import sys

import jsonschema
from google.protobuf import descriptor_pb2, descriptor_pool, unknown_fields

SRC = os.environ.get("FLOE_SOURCE_DIR") or os.path.abspath(os.path.join(os.path.dirname(__file__), "../../.."))
sys.path.insert(0, os.path.join(SRC, "scripts"))
from floe_foxglove.mapping import Registry  # noqa: E402

FRAMES = {"world", "ned", "vehicle", "vehicle_truth"}


class Failure(Exception):
    pass


def expect(cond, what):
    if not cond:
        raise Failure(what)


def run(main):
    """A test's entry point: a Failure is one FAIL line and exit 1."""
    try:
        main()
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr)
        sys.exit(1)


def check_json_schema(name, schema_bytes):
    """A valid JSON Schema (2020-12 meta-schema); returns a validator for it."""
    schema = json.loads(schema_bytes)
    try:
        jsonschema.Draft202012Validator.check_schema(schema)
    except jsonschema.SchemaError as e:
        raise Failure(f"{name}: not a valid JSON Schema: {e.message}")
    expect(schema.get("type") == "object", f"{name}: the schema is not an object schema (Foxglove needs one)")
    return jsonschema.Draft202012Validator(schema)


def _from_plain(cls_or_obj, plain, lcm_type_schema, registry):
    """An lcm-gen object rebuilt from the JSON form (the inverse of mapping.to_plain)."""
    obj = cls_or_obj()
    for field, fs in lcm_type_schema["properties"].items():
        setattr(obj, field, _value(plain[field], fs, lcm_type_schema, registry))
    return obj


def _value(v, fs, root, registry):
    if "$ref" in fs:
        name = fs["$ref"].split("/")[-1]
        return _from_plain(registry.by_name[name].cls, v, root["$defs"][name] | {"$defs": root.get("$defs", {})},
                           registry)
    if fs.get("type") == "array":
        items = [_value(x, fs["items"], root, registry) for x in v]
        byte_array = fs["items"].get("minimum") == 0 and fs["items"].get("maximum") == 255
        return bytes(items) if byte_array else items
    if fs.get("type") == ["number", "null"]:
        return float("nan") if v is None else float(v)
    return v


def roundtrip_bytes(registry, lcm_type, plain):
    """LCM bytes re-encoded from a JSON message: equal to the logged bytes when
    the JSON holds every field exactly (non-finite floats aside)."""
    return _from_plain(lcm_type.cls, plain, lcm_type.schema, registry).encode()


_PUBLISHED = {}


def _fields(desc_proto):
    """A message's structure without json_name: (name, number, label, type, type_name) per field, recursively."""
    return (desc_proto.name,
            tuple((f.name, f.number, f.label, f.type, f.type_name) for f in desc_proto.field),
            tuple(_fields(n) for n in desc_proto.nested_type),
            tuple((e.name, tuple((v.name, v.number) for v in e.value)) for e in desc_proto.enum_type))


def published_class(schema_name, schema_data):
    """The published class of a foxglove.* protobuf schema, after checking that
    the schema the file carries has the published structure."""
    if schema_name in _PUBLISHED:
        return _PUBLISHED[schema_name]
    expect(schema_name.startswith("foxglove."), f"{schema_name}: not a Foxglove schema")
    short = schema_name.split(".", 1)[1]
    mod = importlib.import_module(f"foxglove_schemas_protobuf.{short}_pb2")
    pool = descriptor_pool.Default()
    fds = descriptor_pb2.FileDescriptorSet.FromString(schema_data)
    for f in fds.file:
        if f.name.startswith("google/"):
            continue
        pub = descriptor_pb2.FileDescriptorProto()
        pool.FindFileByName(f.name).CopyToProto(pub)
        expect([_fields(m) for m in f.message_type] == [_fields(m) for m in pub.message_type]
               and [_fields(e) for e in f.enum_type] == [_fields(e) for e in pub.enum_type],
               f"{schema_name}: {f.name} differs from Foxglove's published schema")
    cls = getattr(mod, short)
    _PUBLISHED[schema_name] = cls
    return cls


def _no_unknown_fields(msg, what):
    expect(len(unknown_fields.UnknownFieldSet(msg)) == 0, what)
    for fd, value in msg.ListFields():
        if fd.type == fd.TYPE_MESSAGE:
            for v in (value if fd.is_repeated else [value]):
                _no_unknown_fields(v, what)


def _finite_floats(msg, where):
    for fd, value in msg.ListFields():
        values = value if fd.is_repeated else [value]
        for v in values:
            if fd.type == fd.TYPE_MESSAGE:
                _finite_floats(v, where)
            elif fd.type in (fd.TYPE_DOUBLE, fd.TYPE_FLOAT):
                expect(math.isfinite(v), f"{where}: {fd.full_name} is {v}")


def check_scene_message(topic, schema_name, schema_data, data):
    """Parses with the published class; finite numbers, known frames, colours in [0, 1]."""
    cls = published_class(schema_name, schema_data)
    msg = cls.FromString(data)
    _no_unknown_fields(msg, f"{topic}: the message has fields the published {schema_name} lacks")
    _finite_floats(msg, topic)
    for fd, value in msg.ListFields():
        if fd.name in ("frame_id", "parent_frame_id", "child_frame_id"):
            expect(value in FRAMES, f"{topic}: unknown frame '{value}'")
    if schema_name == "foxglove.SceneUpdate":
        for e in msg.entities:
            expect(e.frame_id in FRAMES and e.id, f"{topic}: entity without frame or id")
            for prims in (e.spheres, e.cubes, e.arrows, e.lines, e.triangles, e.texts):
                for p in prims:
                    cols = [p.color] if p.HasField("color") else []
                    cols += list(getattr(p, "colors", []))
                    for c in cols:
                        expect(all(0.0 <= x <= 1.0 for x in (c.r, c.g, c.b, c.a)), f"{topic}: colour out of [0, 1]")
    return msg
