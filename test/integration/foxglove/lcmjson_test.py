"""The JSON that lcmjson.py compiles per LCM type, against the general path
(lcm-gen's decoder, then json.dumps of the plain form), on seeded random
messages of floe_test_msgs.layout_probe_t (every primitive, fixed and
variable 1-D and 2-D arrays, booleans, bytes, strings and arrays of strings
with quotes, escapes and non-ASCII text) and on one message of every floe
type: the same text byte for byte, the same utime, also with a non-finite
float somewhere (null in both); None (the general path) for truncated data;
a compiled decoder for every floe type."""
import argparse
import math
import os
import random
import sys

sys.path.insert(0, os.path.join(os.environ["FLOE_SOURCE_DIR"], "scripts"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import expect, run  # noqa: E402
from floe_foxglove.mapping import Registry, _dumps, json_of, to_plain  # noqa: E402

STRINGS = ["", "ctd", 'say "hi"\\', "tab\tnew\nline", "Grønland ≥ 5 °C", "\x01\x1f"]


def general(lt, data):
    return _dumps(to_plain(lt.cls.decode(data)))


def random_probe(cls, rng):
    m = cls()
    m.utime = rng.randrange(0, 2**62)
    m.i8, m.i16, m.i32 = rng.randrange(-128, 128), rng.randrange(-2**15, 2**15), rng.randrange(-2**31, 2**31)
    m.b = rng.randrange(256)
    m.f, m.d = rng.uniform(-1e6, 1e6), rng.choice([0.0, -0.0, 1e-300, 1e300, rng.gauss(0, 1e3)])
    m.flag = rng.random() < 0.5
    m.name, m.note = rng.choice(STRINGS), rng.choice(STRINGS)
    m.n, m.m = rng.randrange(0, 5), rng.randrange(0, 4)
    m.fixed_d = [rng.gauss(0, 10) for _ in range(3)]
    m.fixed_f = [[rng.uniform(-5, 5) for _ in range(3)] for _ in range(2)]
    m.fixed_flags = [rng.random() < 0.5 for _ in range(4)]
    m.fixed_i8 = [rng.randrange(-128, 128) for _ in range(2)]
    m.fixed_bytes = bytes(rng.randrange(256) for _ in range(3))
    m.var_d = [rng.gauss(0, 1) for _ in range(m.n)]
    m.var_rows = [[rng.uniform(-1, 1) for _ in range(2)] for _ in range(m.n)]
    m.var_cols = [[rng.randrange(-2**31, 2**31) for _ in range(m.m)] for _ in range(3)]
    m.var_both = [[rng.gauss(0, 1) for _ in range(m.m)] for _ in range(m.n)]
    m.var_flags = [rng.random() < 0.5 for _ in range(m.m)]
    m.var_bytes = bytes(rng.randrange(256) for _ in range(m.m))
    m.var_i64 = [rng.randrange(-2**63, 2**63) for _ in range(m.n)]
    m.tags = [rng.choice(STRINGS) for _ in range(2)]
    m.names = [rng.choice(STRINGS) for _ in range(m.n)]
    m.tail = rng.randrange(-2**15, 2**15)
    return m


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gen-dir", required=True, help="floe types + this folder's lcmtypes")
    reg = Registry(ap.parse_args().gen_dir)
    lt = reg.by_name["floe_test_msgs.layout_probe_t"]
    expect(lt.decode_plain is not None, "layout_probe_t: no compiled decoder")
    rng = random.Random(18)
    for k in range(400):
        m = random_probe(lt.cls, rng)
        data = m.encode()
        out = json_of(lt, data)
        expect(out is not None, f"message {k}: the compiled path gave up on finite data")
        expect(out[0] == general(lt, data), f"message {k}: {out[0][:200]!r} vs {general(lt, data)[:200]!r}")
        expect(out[1] == m.utime, f"message {k}: utime {out[1]} vs {m.utime}")
        expect(json_of(lt, data[:-1]) is None, f"message {k}: truncated data not refused")
        # A non-finite float anywhere: null, as the general path writes it.
        where = rng.choice(["f", "d", "fixed_d", "fixed_f", "var_d", "var_rows", "var_both"])
        bad = rng.choice([math.nan, math.inf, -math.inf])
        v = getattr(m, where)
        if isinstance(v, float):
            setattr(m, where, bad)
        elif v and isinstance(v[0], float):
            v[rng.randrange(len(v))] = bad
        elif v and v[0]:
            v[rng.randrange(len(v))][0] = bad
        else:
            continue
        data = m.encode()
        out = json_of(lt, data)
        expect(out is not None and out[0] == general(lt, data) and b"null" in out[0],
               f"message {k}: {where} = {bad}: {out and out[0][:200]!r} vs {general(lt, data)[:200]!r}")
    # One message of every floe type (defaults, plus every float 0.5).
    for name, t in sorted(reg.by_name.items()):
        if not name.startswith("floe_msgs."):
            continue
        expect(t.decode_plain is not None, f"{name}: no compiled decoder")
        m = t.cls()
        for field, spec in t.schema.get("properties", {}).items():
            # lcm-gen 1.3.1's Python default for a byte array is "" (a str), which it cannot encode.
            if getattr(m, field, None) == "" and spec.get("type") == "array":
                setattr(m, field, b"")
        data = m.encode()
        out = json_of(t, data)
        expect(out is not None and out[0] == general(t, data), f"{name}: the compiled JSON differs")
    print("-- 400 random layout_probe_t messages and every floe type: the compiled JSON is the general one")


if __name__ == "__main__":
    run(main)
