"""Build-time generator (run by CMake, cmake/FloeFoxglove.cmake): one JSON
Schema per LCM struct of the given .lcm files, written as
OUT/jsonschema/<package>.<struct>.json, and OUT/types.json listing every type
(full name, package, struct, schema file, source, and its members' names,
types and dimensions in wire order, from which lcmjson.py compiles the
decoder of the export and the bridge). The schema describes the
JSON form mapping.py gives a decoded message: members in declaration order,
arrays as nested lists, int64 as integers, non-finite floats as null, units
and constant names (from the .lcm comments) in the descriptions.

usage: python3 -m floe_foxglove.gen_schemas --out DIR FILE.lcm ...
Exit 2 with one line naming the file and line on a malformed definition."""
import argparse
import json
import os
import sys

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    from floe_foxglove import lcmdef  # noqa: E402
else:
    from . import lcmdef

JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"

_INT_RANGE = {
    "int8_t": (-(2**7), 2**7 - 1),
    "int16_t": (-(2**15), 2**15 - 1),
    "int32_t": (-(2**31), 2**31 - 1),
    "int64_t": (-(2**63), 2**63 - 1),
    "byte": (0, 255),
}


def _scalar_schema(t, structs):
    if t in _INT_RANGE:
        lo, hi = _INT_RANGE[t]
        return {"type": "integer", "minimum": lo, "maximum": hi}
    if t in ("float", "double"):
        return {"type": ["number", "null"]}
    if t == "string":
        return {"type": "string"}
    if t == "boolean":
        return {"type": "boolean"}
    if t in structs:
        return {"$ref": "#/$defs/" + t}
    raise lcmdef.ParseError(f"unknown type '{t}' (not a primitive and not a struct of the given files)")


def _member_schema(m, structs):
    s = _scalar_schema(m.type, structs)
    for d in reversed(m.dims):
        arr = {"type": "array", "items": s}
        if d.isdigit():
            arr["minItems"] = arr["maxItems"] = int(d)
        else:
            arr["description"] = f"{d} entries"
        s = arr
    doc = m.doc
    if m.constants:
        doc = (doc + "; " if doc else "") + "values: " + ", ".join(f"{n} = {v}" for n, v in m.constants)
    if m.type in ("float", "double") and not m.dims:
        doc = (doc + "; " if doc else "") + "null when not finite"
    lcm_type = m.type + "".join(f"[{d}]" for d in m.dims)
    s = dict(s)
    s["description"] = (doc + " " if doc else "") + f"[LCM {lcm_type}]"
    if m.type in ("float", "double") and m.dims:
        s["description"] += " (entries null when not finite)"
    return s


def _object_schema(st, structs):
    props = {m.name: _member_schema(m, structs) for m in st.members}
    doc = st.doc
    if st.constants:
        doc = (doc + " " if doc else "") + "Constants: " + ", ".join(f"{n} = {v}" for n, v in st.constants) + "."
    return {
        "type": "object",
        "title": st.full_name,
        "description": (doc + " " if doc else "") + f"(LCM struct {st.full_name}, {os.path.basename(st.source)})",
        "properties": props,
        "required": [m.name for m in st.members],
        "additionalProperties": False,
    }


def schema_for(st, structs):
    """The JSON Schema document of struct `st`; `structs` maps full names to Structs."""
    s = {"$schema": JSON_SCHEMA_DIALECT}
    s.update(_object_schema(st, structs))
    # Nested struct members: their schemas under $defs (transitively).
    defs, todo = {}, [m.type for m in st.members if m.type in structs]
    while todo:
        t = todo.pop()
        if t in defs:
            continue
        defs[t] = _object_schema(structs[t], structs)
        todo.extend(m.type for m in structs[t].members if m.type in structs)
    if defs:
        s["$defs"] = defs
    return s


def generate(files, out):
    structs = {}
    for f in files:
        for st in lcmdef.parse_file(f):
            if st.full_name in structs:
                raise lcmdef.ParseError(f"{f}: struct {st.full_name} again (first in {structs[st.full_name].source})")
            structs[st.full_name] = st
    os.makedirs(os.path.join(out, "jsonschema"), exist_ok=True)
    index = []
    for name in sorted(structs):
        st = structs[name]
        rel = os.path.join("jsonschema", name + ".json")
        text = json.dumps(schema_for(st, structs), indent=1) + "\n"
        path = os.path.join(out, rel)
        # Unchanged files keep their time stamps (no needless rebuilds downstream).
        if not os.path.exists(path) or open(path, encoding="utf-8").read() != text:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
        index.append({"name": name, "package": st.package, "struct": st.name, "schema": rel,
                      "source": os.path.abspath(st.source),
                      "members": [[m.name, m.type, list(m.dims)] for m in st.members]})
    with open(os.path.join(out, "types.json"), "w", encoding="utf-8") as f:
        json.dump({"types": index}, f, indent=1)
        f.write("\n")
    return index


def main(argv=None):
    p = argparse.ArgumentParser(description="JSON Schemas of LCM types, for Foxglove")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("files", nargs="+", help=".lcm files")
    a = p.parse_args(argv)
    try:
        generate(a.files, a.out)
    except (lcmdef.ParseError, OSError) as e:
        print(f"gen_schemas: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
