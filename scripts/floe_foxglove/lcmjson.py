"""LCM bytes straight to the JSON text of mapping.py, compiled per type from
its members (types.json, written by gen_schemas.py at build time): one
straight-line function per type reads the wire format (big-endian, after the
8-byte fingerprint) with a few precompiled struct unpacks and formats the JSON
with one %-format, with no message object in between. The export and the
bridge spend most of their time on the JSON of small, frequent messages
(ticks, states, actuator commands); this path is several times cheaper than
lcm-gen's decoder followed by an encoder of the object.

The text is exactly what json.dumps(to_plain(lcm_gen_decode(data))) writes
with separators (",", ":"): floats as repr(), integers as decimal, booleans
as true/false, strings JSON-escaped (ASCII), byte arrays as lists of integers.

compile_decoder(name, members) returns a function data -> (text, utime), or
None for a layout it does not handle (a nested struct, a 2-D array of
strings, more than two dimensions). The function returns None when the message holds
a non-finite float (its JSON form has null there: the caller takes lcm-gen's
path), and raises struct.error or ValueError on truncated or malformed data
(the caller then takes lcm-gen's path too, which reports the error). utime is
the value of an int64 member `utime`, None without one."""
import json
import struct

_FMT = {"int8_t": "b", "int16_t": "h", "int32_t": "i", "int64_t": "q", "byte": "B",
        "float": "f", "double": "d", "boolean": "b"}
_SIZE = {"b": 1, "B": 1, "h": 2, "i": 4, "q": 8, "f": 4, "d": 8}
_FLOAT = ("float", "double")


def _b(v):
    return "true" if v else "false"


def compile_decoder(name, members):
    """See the module text; `members` is [[name, type, [dims]], ...] in wire order."""
    if any(t not in _FMT and t != "string" for _, t, _ in members):
        return None
    body = ["def decode(data):", "    o = 8"]
    template, args = [], []   # the JSON template and the expressions of its %s / %r fields
    value_of = {}             # member name -> expression of its (scalar) value, for dimensions
    group, gfmt = [], ""      # pending fixed-size members (one unpack), and their struct format
    checks = []               # group tuples whose sum must be finite
    ng = [0]

    def flush():
        nonlocal group, gfmt
        if not group:
            return
        k = ng[0]
        ng[0] += 1
        g = f"g{k}"
        body.append(f"    {g} = _S{k}.unpack_from(data, o)")
        body.append(f"    o += {struct.calcsize('>' + gfmt)}")
        env[f"_S{k}"] = struct.Struct(">" + gfmt)
        idx = 0
        has_float = False
        for mname, t, dims in group:
            n = 1
            for d in dims:
                n *= int(d)
            has_float |= t in _FLOAT
            if not dims:
                value_of[mname] = f"{g}[{idx}]"
            conv = (lambda e: f"_b({e})") if t == "boolean" else None
            elems = [f"{g}[{idx + i}]" for i in range(n)]
            _emit_key(template, mname)
            if not dims:
                _emit_value(template, args, elems[0], conv)
            elif len(dims) == 1:
                template.append("[")
                for i, e in enumerate(elems):
                    if i:
                        template.append(",")
                    _emit_value(template, args, e, conv)
                template.append("]")
            else:
                rows, cols = int(dims[0]), int(dims[1])
                template.append("[")
                for r in range(rows):
                    template.append("[" if r == 0 else ",[")
                    for c in range(cols):
                        if c:
                            template.append(",")
                        _emit_value(template, args, elems[r * cols + c], conv)
                    template.append("]")
                template.append("]")
            idx += n
        if has_float:
            checks.append(g)
        group, gfmt = [], ""

    env = {"_b": _b, "_q": json.encoder.encode_basestring_ascii, "_unpack": struct.unpack_from,
           "_u32": struct.Struct(">I").unpack_from, "_r": float.__repr__}
    nv = 0
    for mname, t, dims in members:
        if len(dims) > 2:
            return None
        if t == "string" and dims:  # an array of strings: one length-prefixed string after another
            if len(dims) > 1:
                return None
            flush()
            d = dims[0]
            if d.isdigit():
                count = d
            elif d in value_of:
                count = value_of[d]
            else:
                return None
            body.append("    parts = []")
            body.append(f"    for _ in range({count}):")
            body.append("        n = _u32(data, o)[0]")
            body.append("        parts.append(_q(data[o + 4:o + 3 + n].decode('utf-8', 'replace')))")
            body.append("        o += 4 + n")
            body.append(f"    v{nv} = '[' + ','.join(parts) + ']'")
            _emit_key(template, mname)
            template.append("%s")
            args.append(f"v{nv}")
            nv += 1
            continue
        if t == "string":
            flush()
            body.append(f"    n = _u32(data, o)[0]")
            body.append(f"    s{nv} = _q(data[o + 4:o + 3 + n].decode('utf-8', 'replace'))")
            body.append("    o += 4 + n")
            _emit_key(template, mname)
            template.append("%s")
            args.append(f"s{nv}")
            nv += 1
            continue
        if all(d.isdigit() for d in dims):
            group.append((mname, t, dims))
            n = 1
            for d in dims:
                n *= int(d)
            gfmt += (f"{n}" if n != 1 else "") + _FMT[t] if n > 0 else ""
            continue
        # A variable dimension: the count comes from earlier members.
        flush()
        sizes = []
        for d in dims:
            if d.isdigit():
                sizes.append(d)
            elif d in value_of:
                sizes.append(value_of[d])
            else:
                return None
        f = _FMT[t]
        count = " * ".join(f"({s})" for s in sizes)
        body.append(f"    n = {count}")
        body.append(f"    if n < 0:")
        body.append(f"        raise ValueError('negative array size')")
        body.append(f"    a = _unpack('>%d{f}' % n, data, o)")
        body.append(f"    o += {_SIZE[f]} * n")
        leaf = "_b" if t == "boolean" else "_r" if t in _FLOAT else "str"
        if len(dims) == 1:
            body.append(f"    v{nv} = '[' + ','.join(map({leaf}, a)) + ']'")
        else:
            body.append(f"    c = {sizes[1]}")
            body.append(f"    v{nv} = '[' + ','.join(['[' + ','.join(map({leaf}, a[k:k + c])) + ']' "
                        f"for k in range(0, n, c)]) + ']' if c else '[' + ','.join(['[]'] * ({sizes[0]})) + ']'")
        if t in _FLOAT:  # repr() of a finite float has no 'n'; of nan and inf it has
            body.append(f"    if 'n' in v{nv}:")
            body.append("        return None")
        _emit_key(template, mname)
        template.append("%s")
        args.append(f"v{nv}")
        nv += 1
    flush()
    for g in checks:
        body.append(f"    t = sum({g})")
        body.append("    if t - t:")  # nan or inf somewhere (or an overflowing sum: the general path)
        body.append("        return None")
    text = "{" + "".join(template)[1:] + "}" if template else "{}"
    env["_T"] = text
    utime = value_of.get("utime", "None") if any(m[0] == "utime" and m[1] == "int64_t" and not m[2]
                                                  for m in members) else "None"
    body.append(f"    return _T % ({', '.join(args)}{',' if len(args) == 1 else ''}), {utime}"
                if args else f"    return _T, {utime}")
    src = "\n".join(body) + "\n"
    exec(compile(src, f"<lcm json decoder {name}>", "exec"), env)
    return env["decode"]


def _emit_key(template, name):
    # Each member starts with ",": the first comma is cut off when the template is joined.
    template.append("," + json.dumps(name).replace("%", "%%") + ":")


def _emit_value(template, args, expr, conv):
    if conv is None:
        template.append("%r")
        args.append(expr)
    else:
        template.append("%s")
        args.append(conv(expr))
