"""LCM bytes straight to the plain JSON form of mapping.py, compiled per type
from its members (types.json, written by gen_schemas.py at build time): one
straight-line function per type reads the wire format (big-endian, after the
8-byte fingerprint) with a few precompiled struct unpacks and returns the
message as a dict of plain values (numbers, booleans, strings, tuples for
arrays), with no lcm-gen object in between. orjson writes the JSON of that
dict (mapping.json_of), and the scene builders read their fields from it.
The export and the bridge spend most of their time on the JSON of small,
frequent messages (ticks, states, actuator commands); this path is several
times cheaper than lcm-gen's decoder followed by the stdlib json encoder,
most of all because orjson formats floats far faster than repr().

The dict is what to_plain(lcm_gen_decode(data)) gives, with tuples where that
has lists: members in wire order, arrays as (nested) sequences, byte arrays
as integers, booleans as bool, strings decoded as lcm-gen does (UTF-8,
undecodable bytes replaced). Non-finite floats stay as they are (orjson
writes them as null, as the general path does).

compile_decoder(name, members) returns a function data -> (plain, utime), or
None for a layout it does not handle (a nested struct, a 2-D array of
strings, more than two dimensions). The function raises struct.error or
ValueError on truncated or malformed data (the caller then takes lcm-gen's
path, which reports the error). utime is the value of an int64 member
`utime`, None without one."""
import json
import struct

# Booleans unpack as "?" (any non-zero byte is true, as lcm-gen reads them).
_FMT = {"int8_t": "b", "int16_t": "h", "int32_t": "i", "int64_t": "q", "byte": "B",
        "float": "f", "double": "d", "boolean": "?"}
_SIZE = {"b": 1, "B": 1, "h": 2, "i": 4, "q": 8, "f": 4, "d": 8, "?": 1}


def compile_decoder(name, members):
    """See the module text; `members` is [[name, type, [dims]], ...] in wire order."""
    if any(t not in _FMT and t != "string" for _, t, _ in members):
        return None
    if any(len(dims) > 2 or (t == "string" and len(dims) > 1) for _, t, dims in members):
        return None
    body = ["def decode(data):", "    o = 8"]
    fields = []             # (member name, expression of its plain value)
    value_of = {}           # member name -> expression of its (scalar) value, for dimensions
    group, gfmt = [], ""    # pending fixed-size members (one unpack), and their struct format
    env = {"_unpack": struct.unpack_from, "_u32": struct.Struct(">I").unpack_from}
    counter = [0]

    def new_name(prefix):
        counter[0] += 1
        return f"{prefix}{counter[0]}"

    def flush():
        nonlocal group, gfmt
        if not group:
            return
        g, s = new_name("g"), new_name("_S")
        env[s] = struct.Struct(">" + gfmt)
        body.append(f"    {g} = {s}.unpack_from(data, o)")
        body.append(f"    o += {env[s].size}")
        idx = 0
        for mname, dims in group:
            sizes = [int(d) for d in dims]
            n = 1
            for d in sizes:
                n *= d
            if not dims:
                value_of[mname] = f"{g}[{idx}]"
                fields.append((mname, f"{g}[{idx}]"))
            elif len(dims) == 1:
                fields.append((mname, f"{g}[{idx}:{idx + n}]"))
            else:
                rows = [f"{g}[{idx + r * sizes[1]}:{idx + (r + 1) * sizes[1]}]" for r in range(sizes[0])]
                fields.append((mname, "(" + "".join(e + "," for e in rows) + ")"))
            idx += n
        group, gfmt = [], ""

    def dim_expr(d):
        if d.isdigit():
            return d
        if d in value_of:
            return value_of[d]
        raise KeyError(d)

    try:
        for mname, t, dims in members:
            if t == "string":
                flush()
                v = new_name("v")
                if not dims:
                    body.append("    n = _u32(data, o)[0]")
                    body.append(f"    {v} = data[o + 4:o + 3 + n].decode('utf-8', 'replace')")
                    body.append("    o += 4 + n")
                else:  # an array of strings: one length-prefixed string after another
                    body.append(f"    {v} = []")
                    body.append(f"    for _ in range({dim_expr(dims[0])}):")
                    body.append("        n = _u32(data, o)[0]")
                    body.append(f"        {v}.append(data[o + 4:o + 3 + n].decode('utf-8', 'replace'))")
                    body.append("        o += 4 + n")
                fields.append((mname, v))
                continue
            if all(d.isdigit() for d in dims):
                n = 1
                for d in dims:
                    n *= int(d)
                group.append((mname, dims))
                gfmt += (f"{n}" if n != 1 else "") + _FMT[t] if n > 0 else ""
                continue
            # A variable dimension: the count comes from earlier members.
            flush()
            sizes = [dim_expr(d) for d in dims]
            f = _FMT[t]
            v = new_name("v")
            body.append(f"    n = {' * '.join(f'({s})' for s in sizes)}")
            body.append("    if n < 0:")
            body.append("        raise ValueError('negative array size')")
            body.append(f"    a = _unpack('>%d{f}' % n, data, o)")
            body.append(f"    o += {_SIZE[f]} * n")
            if len(dims) == 1:
                body.append(f"    {v} = a")
            else:
                body.append(f"    c = {sizes[1]}")
                body.append(f"    {v} = [a[k:k + c] for k in range(0, n, c)] if c else [()] * ({sizes[0]})")
            fields.append((mname, v))
    except KeyError:  # a dimension that is neither a number nor an earlier scalar member
        return None
    flush()
    if members and members[-1][1] == "string":  # a cut-off last string would go unnoticed
        body.append("    if o > len(data):")
        body.append("        raise ValueError('truncated message')")
    plain = "{" + ", ".join(f"{json.dumps(m)}: {e}" for m, e in fields) + "}"
    has_utime = any(m[0] == "utime" and m[1] == "int64_t" and not m[2] for m in members)
    body.append(f"    return {plain}, {value_of['utime'] if has_utime else 'None'}")
    src = "\n".join(body) + "\n"
    exec(compile(src, f"<lcm plain decoder {name}>", "exec"), env)
    return env["decode"]
