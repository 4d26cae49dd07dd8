#!/usr/bin/env python3
"""Fuzz corpus for floe's input checks (standard library only).

Generates mutated inputs from the files floe ships and is tested against --
the shared planning instances (`floe plan`), GP models cut from them with
query points (`floe gp predict`), the REMUS-100 replay inputs (`floe vehicle
replay`) and the shipped run configs (`floe check`) -- and runs every case
through the real binary with a timeout. Deterministic: the same --seed gives
the same corpus.

Each case has an expectation:
  garbage  exit 2, exactly one line on stderr, nothing on stdout
  any      a legal edge case or a random mutation that may still be valid:
           exit 0, or exit 2 with exactly one line on stderr
  ok       a valid input written differently: exit 0
Whatever the expectation, a signal, a crash (any other exit code, e.g. a
sanitizer report) or a timeout fails the case.

  floe_fuzz.py --bin build/bin --source . --work build/fuzz [--seed 13]
               [--jobs 2] [--timeout 60] [--only REGEX] [--list]
Exit 0 when every case holds, 1 otherwise (the failures are listed).
"""
import argparse
import concurrent.futures
import copy
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time

GARBAGE, ANY, OK = "garbage", "any", "ok"


# ---- JSON trees with duplicate keys and raw text ---------------------------------

class Pairs(list):
    """A JSON object as its (key, value) pairs: keeps order and duplicates."""


class Raw:
    """Text written verbatim where a value goes (NaN, 0x10, YAML syntax...)."""

    def __init__(self, text):
        self.text = text


def load_json(text):
    return json.loads(text, object_pairs_hook=Pairs)


def dump(v):
    if isinstance(v, Raw):
        return v.text
    if isinstance(v, Pairs):
        return "{" + ", ".join(json.dumps(k) + ": " + dump(x) for k, x in v) + "}"
    if isinstance(v, dict):
        return "{" + ", ".join(json.dumps(k) + ": " + dump(x) for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(dump(x) for x in v) + "]"
    return json.dumps(v)


def dump_yaml(v, indent=0):
    """Block-style YAML of a tree (for the valid YAML renderings)."""
    pad = " " * indent
    if isinstance(v, Pairs):
        if not v:
            return "{}"
        lines = []
        for k, x in v:
            if isinstance(x, Pairs) and x:
                lines.append(pad + k + ":\n" + dump_yaml(x, indent + 2))
            else:
                lines.append(pad + k + ": " + dump(x))
        return "\n".join(lines)
    return pad + dump(v)


def nodes(tree, path=()):
    """Every (path, value) of a tree; a path step is a key index or a list index."""
    yield path, tree
    if isinstance(tree, Pairs):
        for i, (_, x) in enumerate(tree):
            yield from nodes(x, path + (i,))
    elif isinstance(tree, list):
        for i, x in enumerate(tree):
            yield from nodes(x, path + (i,))


def get(tree, path):
    for step in path:
        tree = tree[step][1] if isinstance(tree, Pairs) else tree[step]
    return tree


def replaced(tree, path, value):
    t = copy.deepcopy(tree)
    parent = get(t, path[:-1])
    if isinstance(parent, Pairs):
        parent[path[-1]] = (parent[path[-1]][0], value)
    else:
        parent[path[-1]] = value
    return t


def key_path(tree, path):
    names, node = [], tree
    for step in path:
        if isinstance(node, Pairs):
            names.append(node[step][0])
            node = node[step][1]
        else:
            names.append("[%d]" % step)
            node = node[step]
    return ".".join(names).replace(".[", "[") or "(top)"


def find(tree, dotted):
    """Path of a dotted key ("bounds.u"); None when absent."""
    path, node = (), tree
    for name in dotted.split("."):
        if not isinstance(node, Pairs):
            return None
        for i, (k, x) in enumerate(node):
            if k == name:
                path, node = path + (i,), x
                break
        else:
            return None
    return path


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


# ---- the corpus ------------------------------------------------------------------

class Corpus:
    def __init__(self, work, rng):
        self.work = work
        self.rng = rng
        self.cases = []

    def file(self, name, data):
        path = os.path.join(self.work, name)
        with open(path, "wb") as f:
            f.write(data.encode("utf-8", "surrogateescape") if isinstance(data, str) else data)
        return path

    def sparse(self, name, head, size):
        """A file of `size` bytes that starts with `head` (the rest is a hole)."""
        path = self.file(name, head)
        with open(path, "r+b") as f:
            f.truncate(size)
        return path

    def add(self, name, argv, expect, note):
        self.cases.append({"name": name, "argv": argv, "expect": expect, "note": note})


NON_FINITE = ["NaN", "nan", "Infinity", "-Infinity", "inf", ".inf", "-.inf", ".nan", ".NaN", "1e400", "-1e400"]
NOT_DECIMAL = ["0x10", "0X1F", "0o17", "017", "-01.5", "0b101", "1_000", "0x1p3", "\"2.0\"", "'2.0'", "2.0.1", "1e",
               "--1", ".", "e5", "+", "1e5e5", "\u0661", "１", "2,5"]
WRONG_TYPES = {
    "number": ["\"abc\"", "true", "[1.0]", "[]", "{}", "{\"a\": 1}", "[[1, 2]]", "yes", "!!binary aGVsbG8="],
    "list": ["5", "\"abc\"", "{}", "{\"a\": [1, 2, 3]}", "true", "[[]]", "[\"a\", \"b\", \"c\"]"],
    "object": ["[]", "5", "\"abc\"", "[1, 2, 3]", "true"],
    "string": ["5", "[\"ltp\"]", "{}", "true", "\"\"", "\"LTP\"", "\" ltp\""],
}
NULLS = ["null", "~", "Null", "NULL", ""]


def kind_of(v):
    if isinstance(v, Pairs):
        return "object"
    if isinstance(v, list):
        return "list"
    if isinstance(v, str):
        return "string"
    return "number"


def json_mutations(c, tag, tree, run, rich, optional=()):
    """Garbage and edge cases of one JSON document. `run(name, text, expect,
    note)` writes and registers a case; `rich` adds the slower classes."""
    rng = c.rng
    all_nodes = list(nodes(tree))
    leaves = [(p, v) for p, v in all_nodes if p and is_number(v)]
    inner = [(p, v) for p, v in all_nodes if p]
    objects = [(p, v) for p, v in all_nodes if isinstance(v, Pairs) and v]
    text = dump(tree)

    def some(items, k):
        """All of `items` for a rich source, else k of them (keeps the corpus fast)."""
        items = list(items)
        return items if rich else rng.sample(items, min(k, len(items)))

    run("valid", text, OK, "the file as parsed and written again")
    run("valid_yaml", dump_yaml(tree) + "\n", OK, "the same document in block-style YAML")
    # Legal spellings of the same numbers.
    def respell(v):
        if isinstance(v, int):  # integer fields (steps) take integer literals only
            return Raw(rng.choice(["%d" % v, "+%d" % v if v >= 0 else "%d" % v]))
        return Raw(rng.choice(["%.17g" % v, "%.17e" % v, "%.17E" % v]))
    t = copy.deepcopy(tree)
    for p, v in leaves:
        t = replaced(t, p, respell(v))
    run("respelled_numbers", dump(t), OK, "every number in another legal decimal spelling")
    run("pretty", json.dumps(json.loads(text), indent=2), OK, "pretty-printed")

    for i, s in enumerate(some(NON_FINITE, 3)):
        p, _ = rng.choice(leaves)
        run("nonfinite_%d" % i, dump(replaced(tree, p, Raw(s))), GARBAGE, "%s = %s" % (key_path(tree, p), s))
    for i, s in enumerate(some(NOT_DECIMAL, 4)):
        p, v = rng.choice(leaves)
        run("notdecimal_%d" % i, dump(replaced(tree, p, Raw(s))), GARBAGE, "%s = %s" % (key_path(tree, p), s))
    for i in range(12 if rich else 6):
        p, v = rng.choice(inner)
        s = rng.choice(WRONG_TYPES[kind_of(v)])
        if key_path(tree, p).split(".")[-1] in optional and s in ("[]",):
            continue
        run("wrongtype_%d" % i, dump(replaced(tree, p, Raw(s))), GARBAGE, "%s = %s" % (key_path(tree, p), s))
    for i, s in enumerate(some(NULLS, 2)):
        p, _ = rng.choice(inner)
        run("null_%d" % i, dump(replaced(tree, p, Raw(s))), GARBAGE, "%s = %r" % (key_path(tree, p), s))
    for i in range(6 if rich else 3):
        p, v = rng.choice(leaves)
        s = rng.choice(["1e300", "-1e300", "1e12", "-1e12", "1.7976931348623157e308"])
        run("huge_%d" % i, dump(replaced(tree, p, Raw(s))), GARBAGE, "%s = %s" % (key_path(tree, p), s))
    # Duplicate keys, at every depth, same or different value.
    for i in range(6 if rich else 3):
        p, obj = rng.choice(objects)
        k, v = rng.choice(obj)
        dup = Pairs(obj)
        dup.insert(rng.randrange(len(dup) + 1), (k, v if i % 2 == 0 else copy.deepcopy(rng.choice(obj)[1])))
        t = copy.deepcopy(tree) if p else dup
        if p:
            t = replaced(tree, p, dup)
        run("duplicate_%d" % i, dump(t), GARBAGE, "key %s twice in %s" % (k, key_path(tree, p)))
    # Unknown, odd and missing keys.
    for i, k in enumerate(some(["colour", "", "a\nb", "k" * 5000, "kind ", "\u00e9t\u00e9", "\x01"], 2)):
        p, obj = rng.choice(objects)
        extra = Pairs(obj + [(k, 1)])
        run("unknownkey_%d" % i, dump(replaced(tree, p, extra) if p else extra), GARBAGE,
            "unknown key %r in %s" % (k[:20], key_path(tree, p)))
    for i in range(6 if rich else 3):
        p, obj = rng.choice(objects)
        j = rng.randrange(len(obj))
        less = Pairs(obj[:j] + obj[j + 1:])
        expect = ANY if obj[j][0] in optional else GARBAGE
        run("missing_%d" % i, dump(replaced(tree, p, less) if p else less), expect,
            "without %s" % key_path(tree, p + (j,)))
    # Nesting.
    for i, depth in enumerate(some([65, 500, 100000], 1)):
        p, _ = rng.choice(inner)
        run("nested_list_%d" % i, dump(replaced(tree, p, Raw("[" * depth + "1" + "]" * depth))), GARBAGE,
            "%s nested %d deep" % (key_path(tree, p), depth))
        run("nested_map_%d" % i, dump(replaced(tree, p, Raw("{\"a\": " * depth + "1" + "}" * depth))), GARBAGE,
            "%s nested %d deep" % (key_path(tree, p), depth))
    run("nested_unclosed", "[" * 200000, GARBAGE, "200000 unclosed [")
    # Anchors and aliases (the reader is YAML: JSON files may carry them).
    bomb = "\n".join(["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"] +
                     ["a%d: &a%d [%s]" % (i, i, ", ".join(["*a%d" % (i - 1)] * 10)) for i in range(1, 10)])
    run("alias_bomb", bomb + "\nkind: ltp\n", GARBAGE, "10^10 nodes from 10 lines")
    p, v = rng.choice(objects[1:] if len(objects) > 1 else objects)
    run("alias_recursive", dump(replaced(tree, p, Raw("&r [*r]"))), GARBAGE, "recursive alias")
    run("alias_unknown", dump(replaced(tree, rng.choice(leaves)[0], Raw("*nowhere"))), GARBAGE, "unknown anchor")
    run("alias_key", "{&k \"kind\": \"ltp\", *k : \"stp\"}", GARBAGE, "an alias as a key")
    # Whole-document garbage.
    for i, s in enumerate(some(["", "[]", "5", "\"ltp\"", "null", "~", "---", "\x00", "{", "}", "\ufeff", "%YAML 1.2\n---\n[]",
                           "{\"kind\": \"ltp\"} trailing", "? [a, b]\n: c\n", "{[1, 2]: 3}", "!!binary aGVsbG8=",
                           "\t{\"kind\": \"ltp\"}\n"], 3)):
        run("document_%d" % i, s, GARBAGE, "document %r" % s[:30])
    run("second_document", text + "\n---\n" + text + "\n", GARBAGE, "two YAML documents")
    run("document_end_marker", text + "\n...\n", ANY, "explicit end of document")
    for i in range(5 if rich else 2):
        cut = rng.randrange(0, max(1, text.rfind("}")))
        run("truncated_%d" % i, text[:cut], GARBAGE, "first %d of %d bytes" % (cut, len(text)))
    for i in range(8 if rich else 4):
        b = bytearray(text.encode())
        for _ in range(rng.randint(1, 3)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        run("bytes_%d" % i, bytes(b), ANY, "1-3 random bytes")
    run("binary", bytes(rng.randrange(256) for _ in range(4096)), GARBAGE, "4 KiB of random bytes")
    run("utf16", ("\ufeff" + text).encode("utf-16-le"), ANY, "UTF-16 with a BOM")
    first = json.dumps(tree[0][0])
    run("latin1_in_key", text.replace(first, first[:-1] + "\xe9\"", 1).encode("latin-1", "replace"), GARBAGE,
        "a Latin-1 byte in a key")


def plan_cases(c, bin_floe, source):
    rng = c.rng
    inst = os.path.join(source, "test", "data", "shared", "reference", "planning", "instances")
    for stem, rich in [("ltp_n0000_s1", True), ("stp_s01", False), ("ltp_n0100_s1", False)]:
        with open(os.path.join(inst, stem + ".json")) as f:
            tree = load_json(f.read())

        def run(name, text, expect, note, stem=stem):
            path = c.file("plan_%s_%s.json" % (stem, name), text)
            c.add("plan/%s/%s" % (stem, name), [bin_floe, "plan", path], expect, note)

        json_mutations(c, stem, tree, run, rich, optional=("initial_inputs", "ridges", "amplitude"))
        kind = dict(tree)["kind"]
        # Out of physical range, one field at a time.
        ranges = [("bounds.u", [0, 0]), ("bounds.u", [-2, -1]), ("bounds.u", [0, 2]), ("bounds.u", [2, 1e6]),
                  ("bounds.u", [3, 2]), ("bounds.theta", [-1.6, 1.6]), ("bounds.theta", [-1.56, 1.56]),
                  ("bounds.q", [-100, 100]), ("bounds.x", [-1e300, 1e300]), ("bounds.z", [0, 1e5]),
                  ("state", [1e308, 0, 10, 0, 0]), ("state", [0, 0, 10, 1.6, 0]), ("state", [0, 0, 10, 0, 1e6]),
                  ("horizon.dt", 1e300), ("horizon.dt", 0), ("horizon.dt", -2), ("horizon.dt", 1e-9),
                  ("horizon.steps", 0), ("horizon.steps", -3), ("horizon.steps", 1001), ("horizon.steps", 2.5),
                  ("horizon.steps", 10 ** 12), ("ice.draft", -1), ("ice.draft", 1e300), ("ice.min_clearance", -5),
                  ("gp.signal_std", 0), ("gp.signal_std", -1), ("gp.signal_std", 1e300), ("gp.noise_std", -0.1),
                  ("gp.lengthscales", [0, 1, 1]), ("gp.lengthscales", [1e-9, 1, 1]), ("gp.lengthscales", [1, 1]),
                  ("gp.prior_mean.lengthscales", [-1, 1, 1]), ("gp.prior_mean.center", [1e300, 0, 0])]
        if kind == "ltp":
            ranges += [("weights.variance", -1), ("weights.mean", 1e300), ("weights.input", [1, -1, 1])]
        else:
            ranges += [("reference.dt", 0), ("reference.dt", 1e300), ("reference.offset", -1),
                       ("reference.offset", 1e300), ("reference.inputs", [[1e300, 0, 0]]),
                       ("reference.inputs", [[2, 0, 0]] * 1001), ("weights.tracking", [1, 1, -1])]
        for i, (key, value) in enumerate(ranges):
            p = find(tree, key)
            if p is None:
                continue
            run("range_%d" % i, dump(replaced(tree, p, value)), GARBAGE, "%s = %s" % (key, json.dumps(value)[:40]))
        steps = dict(dict(tree)["horizon"])["steps"]
        ii = Pairs(list(tree) + [("initial_inputs", [[2.0, 0.0, 0.0]] * steps)])
        run("initial_inputs", dump(ii), OK, "a valid warm start")
        ii = Pairs(list(tree) + [("initial_inputs", [[2.0, 0.0, 1e300]] * steps)])
        run("initial_inputs_huge", dump(ii), GARBAGE, "a warm start at r = 1e300")
        ii = Pairs(list(tree) + [("initial_inputs", [[2.0, 0.0, 0.0]] * (steps + 1))])
        run("initial_inputs_rows", dump(ii), GARBAGE, "a warm start one row too long")
        ii = Pairs(list(tree) + [("initial_inputs", Raw("null"))])
        run("initial_inputs_null", dump(ii), GARBAGE, "initial_inputs: null")
        # Ridges: none (legal), too many, degenerate.
        p = find(tree, "ridges")
        if p is not None:
            run("no_ridges", dump(replaced(tree, p, [])), OK, "ridges: []")
            ridge = Pairs([("center", [100, 100, 0]), ("semi_axes", [75, 7.5, 15])])
            run("ridges_many", dump(replaced(tree, p, [ridge] * 1001)), GARBAGE, "1001 ridges")
            flat = Pairs([("center", [100, 100, 0]), ("semi_axes", [75, 0, 15])])
            run("ridge_flat", dump(replaced(tree, p, [flat])), GARBAGE, "a ridge with a zero semi-axis")
        # GP sizes: the 20000-point file that once grew to 3.2 GB, and one past the limit.
        gp = find(tree, "gp")
        for n in (5001, 20000) if stem == "ltp_n0100_s1" else (5001,):
            g = Pairs(get(tree, gp))
            g = Pairs([(k, v) for k, v in g if k not in ("X", "y")] +
                      [("X", [[rng.uniform(0, 300), rng.uniform(0, 300), rng.uniform(0, 30)] for _ in range(n)]),
                       ("y", [rng.uniform(0, 1) for _ in range(n)])])
            run("gp_points_%d" % n, dump(replaced(tree, gp, g)), GARBAGE, "%d GP samples" % n)
        g = Pairs(get(tree, gp))
        g = Pairs([(k, v) for k, v in g if k not in ("X", "y")] +
                  [("X", Raw("[&p [150, 150, 10], *p, *p]")), ("y", [0.5, 0.5, 0.5])])
        run("gp_alias_rows", dump(replaced(tree, gp, g)), ANY, "three X rows through one alias")
        if kind == "stp":
            run("stp_without_gp", dump(Pairs([(k, v) for k, v in tree if k != "gp"])), GARBAGE, "an STP without gp")
        run("kind_swapped", dump(replaced(tree, find(tree, "kind"), "stp" if kind == "ltp" else "ltp")), GARBAGE,
            "the other kind's fields")
        c.sparse("plan_%s_huge.json" % stem, dump(tree), (16 << 20) + 1)
        c.add("plan/%s/file_16MiB" % stem, [bin_floe, "plan", os.path.join(c.work, "plan_%s_huge.json" % stem)],
              GARBAGE, "a file one byte over 16 MiB")
    # Paths that are not files.
    c.add("plan/path/missing", [bin_floe, "plan", os.path.join(c.work, "no_such_file.json")], GARBAGE, "no such file")
    c.add("plan/path/directory", [bin_floe, "plan", c.work], GARBAGE, "a directory")
    c.add("plan/path/dev_null", [bin_floe, "plan", "/dev/null"], GARBAGE, "an empty device")


def points_csv(rng, n):
    rows = ["x,y,z"] + ["%.6f,%.6f,%.6f" % (rng.uniform(0, 300), rng.uniform(0, 300), rng.uniform(0, 30))
                        for _ in range(n)]
    return "\n".join(rows) + "\n"


def csv_mutations(c, text, run, numeric_cells=True):
    """Garbage and edge cases shared by the CSV readers."""
    rng = c.rng
    lines = text.splitlines()
    data = list(range(1, len(lines)))
    run("valid", text, OK, "as shipped")
    run("crlf", text.replace("\n", "\r\n"), OK, "CRLF line ends")
    run("comments_blank", lines[0] + "\n# a comment\n\n" + "\n".join(lines[1:]) + "\n", OK, "comment and blank lines")
    for i, s in enumerate(NON_FINITE + ["0x10", "0X1p3", "1_0", "\"1\"", "abc", "", " ", "1 2", "\x00", "1e", "--1"]):
        r = rng.choice(data)
        cells = lines[r].split(",")
        j = rng.randrange(len(cells))
        cells[j] = s
        t = "\n".join(lines[:r] + [",".join(cells)] + lines[r + 1:]) + "\n"
        run("cell_%d" % i, t, GARBAGE, "line %d cell %d = %r" % (r + 1, j + 1, s))
    r = rng.choice(data)
    run("extra_cell", "\n".join(lines[:r] + [lines[r] + ",1"] + lines[r + 1:]) + "\n", GARBAGE, "a row too wide")
    run("short_row", "\n".join(lines[:r] + [lines[r].rsplit(",", 1)[0]] + lines[r + 1:]) + "\n", GARBAGE,
        "a row too narrow")
    header = lines[0].split(",")
    run("dup_column", ",".join(header[:-1] + [header[0]]) + "\n" + "\n".join(lines[1:]) + "\n", GARBAGE,
        "a column named twice")
    run("no_header", "\n".join(lines[1:]) + "\n", GARBAGE, "no header")
    run("empty", "", GARBAGE, "an empty file")
    run("header_only", lines[0] + "\n", ANY, "no data rows")
    for i in range(4):
        cut = rng.randrange(len(text))
        run("truncated_%d" % i, text[:cut], ANY, "first %d bytes" % cut)
    for i in range(4):
        b = bytearray(text.encode())
        for _ in range(rng.randint(1, 3)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        run("bytes_%d" % i, bytes(b), ANY, "1-3 random bytes")
    run("binary", bytes(rng.randrange(256) for _ in range(4096)), GARBAGE, "4 KiB of random bytes")
    run("bom", "\ufeff" + text, ANY, "a UTF-8 byte order mark")
    run("long_cell", lines[0] + "\n" + "1" * 100000 + "," + ",".join(lines[1].split(",")[1:]) + "\n", GARBAGE,
        "a 100000-digit number")


def gp_cases(c, bin_floe, source):
    rng = c.rng
    inst = os.path.join(source, "test", "data", "shared", "reference", "planning", "instances")
    with open(os.path.join(inst, "ltp_n0100_s1.json")) as f:
        problem = load_json(f.read())
    model = dict(problem)["gp"]
    points = points_csv(rng, 40)
    good_points = c.file("gp_points.csv", points)
    good_model = c.file("gp_model.json", dump(model))

    def run_model(name, text, expect, note):
        path = c.file("gp_model_%s.json" % name, text)
        c.add("gp/model/%s" % name, [bin_floe, "gp", "predict", path, good_points], expect, note)

    json_mutations(c, "gp", model, run_model, True, optional=("amplitude",))
    run_model("whole_problem", dump(problem), OK, "a whole problem file (the gp key)")
    for n in (5001, 20000):
        g = Pairs([(k, v) for k, v in model if k not in ("X", "y")] +
                  [("X", [[rng.uniform(0, 300), rng.uniform(0, 300), rng.uniform(0, 30)] for _ in range(n)]),
                   ("y", [rng.uniform(0, 1) for _ in range(n)])])
        run_model("points_%d" % n, dump(g), GARBAGE, "%d samples" % n)
    for i, (key, value) in enumerate([("y", [0.5]), ("X", [[1, 2]]), ("X", [[1e300, 0, 0]]), ("noise_std", -1),
                                      ("prior_mean.type", "linear"), ("prior_mean.amplitude", "1")]):
        p = find(model, key)
        run_model("field_%d" % i, dump(replaced(model, p, value)), GARBAGE, "%s = %s" % (key, json.dumps(value)))
    c.sparse("gp_model_huge.json", dump(model), (16 << 20) + 1)
    c.add("gp/model/file_16MiB", [bin_floe, "gp", "predict", os.path.join(c.work, "gp_model_huge.json"),
                                  good_points], GARBAGE, "a model one byte over 16 MiB")

    def run_points(name, text, expect, note):
        path = c.file("gp_points_%s.csv" % name, text)
        c.add("gp/points/%s" % name, [bin_floe, "gp", "predict", good_model, path], expect, note)

    csv_mutations(c, points, run_points)
    lines = points.splitlines()
    run_points("extra_column", "x,y,z,label\n" + "\n".join(l + ",7" for l in lines[1:]) + "\n", OK,
               "a column floe ignores")
    run_points("far_point", lines[0] + "\n1e300,0,0\n", GARBAGE, "a point at x = 1e300")
    run_points("deep_point", lines[0] + "\n0,0,1e5\n", GARBAGE, "a point at z = 100 km")
    run_points("missing_column", "x,y\n1,2\n", GARBAGE, "no z column")
    big = c.file("gp_points_rows.csv", "x,y,z\n" + "1,2,3\n" * 1000001)
    c.add("gp/points/rows_1000001", [bin_floe, "gp", "predict", good_model, big], GARBAGE, "1000001 rows")
    c.sparse("gp_points_huge.csv", "x,y,z\n", (64 << 20) + 1)
    c.add("gp/points/file_64MiB", [bin_floe, "gp", "predict", good_model, os.path.join(c.work, "gp_points_huge.csv")],
          GARBAGE, "a file one byte over 64 MiB")


def replay_cases(c, bin_floe, source):
    rng = c.rng
    ref = os.path.join(source, "test", "data", "shared", "reference", "remus100")
    with open(os.path.join(ref, "scenario_a_inputs.csv")) as f:
        full = f.read()
    lines = full.splitlines()
    # The first 10 s of scenario A (100 rows) keeps each replay short.
    text = "\n".join(lines[:101]) + "\n"
    lines = text.splitlines()

    def run(name, t, expect, note, extra=()):
        path = c.file("replay_%s.csv" % name, t)
        c.add("replay/%s" % name, [bin_floe, "vehicle", "replay", path] + list(extra), expect, note)

    csv_mutations(c, text, run)
    head = lines[0]
    body = lines[1:]

    def with_t(r, t):
        cells = body[r].split(",")
        cells[0] = t
        rows = list(body)
        rows[r] = ",".join(cells)
        return head + "\n" + "\n".join(rows) + "\n"

    run("t_negative", head + "\n-5,0,0,1000\n" + "\n".join(body) + "\n", GARBAGE, "a first row at t = -5")
    run("t_huge", with_t(len(body) - 1, "1e300"), GARBAGE, "a last row at t = 1e300")
    run("t_past_limit", with_t(len(body) - 1, "172801"), GARBAGE, "a last row past two days")
    run("t_equal", with_t(5, body[4].split(",")[0]), GARBAGE, "two rows at the same t")
    run("t_back", with_t(5, "0.1"), GARBAGE, "t going back")
    run("t_too_close", head + "\n0,0,0,1000\n1e-300,5,0,1200\n", GARBAGE, "rows 1e-300 s apart")
    run("t_close", head + "\n0,0,0,1000\n1e-6,5,0,1200\n", OK, "rows 1e-6 s apart")
    run("rows_swapped", head + "\n" + "\n".join([body[1], body[0]] + body[2:]) + "\n", GARBAGE, "rows swapped")
    run("rudder_huge", head + "\n0,1e6,0,1000\n", GARBAGE, "rudder 1e6 deg")
    run("stern_huge", head + "\n0,0,-1e300,1000\n", GARBAGE, "stern -1e300 deg")
    run("rpm_huge", head + "\n0,0,0,1e9\n", GARBAGE, "rpm 1e9")
    run("columns_reordered", "rpm,t,rudder_deg,stern_deg\n1000,0,0,0\n", GARBAGE, "columns in another order")
    run("extra_column", head + ",x\n" + "\n".join(l + ",1" for l in body) + "\n", GARBAGE, "an extra column")
    run("one_row", head + "\n0,0,0,1000\n", OK, "a single row")
    run("late_start", head + "\n0.5,0,0,1000\n1.5,5,0,1200\n", OK, "the first row at t = 0.5")
    run("clamped", head + "\n0,30,-30,3000\n1,0,0,1000\n", OK, "commands beyond the actuator limits (clamped)")
    run("zero_padded", head + "\n000.0,00,0,01000\n0001.0,0,0,1000\n", OK, "zero-padded decimals")
    rows = c.file("replay_rows.csv", head + "\n" + "".join("%d,0,0,0\n" % i for i in range(1000001)))
    c.add("replay/rows_1000001", [bin_floe, "vehicle", "replay", rows], GARBAGE, "1000001 rows")
    c.sparse("replay_huge.csv", head + "\n", (64 << 20) + 1)
    c.add("replay/file_64MiB", [bin_floe, "vehicle", "replay", os.path.join(c.work, "replay_huge.csv")], GARBAGE,
          "a file one byte over 64 MiB")
    good = c.file("replay_good.csv", text)
    init = ["0", "0", "10", "0", "0", "0", "1", "0", "0", "0", "0", "0"]
    for i, (j, s) in enumerate([(0, "1e300"), (2, "nan"), (4, "2"), (6, "1e5"), (9, "inf"), (3, "0x1"), (0, "")]):
        v = list(init)
        v[j] = s
        c.add("replay/initial_%d" % i, [bin_floe, "vehicle", "replay", good, "--initial", ",".join(v)], GARBAGE,
              "--initial value %d = %r" % (j, s))
    c.add("replay/initial_short", [bin_floe, "vehicle", "replay", good, "--initial", "0,0,10"], GARBAGE,
          "--initial with 3 values")
    c.add("replay/initial_ok", [bin_floe, "vehicle", "replay", good, "--initial", ",".join(init)], OK,
          "--initial at 1 m/s")


SCALAR_LINE = re.compile(r"^(\s*)([A-Za-z_][\w]*):[ \t]+([^\s\[{#'\"][^#]*?)\s*(#.*)?$")
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def config_cases(c, bin_floe, source):
    rng = c.rng
    for stem, count in [("under_ice", 2), ("vehicle_loop", 1), ("demo", 1)]:
        with open(os.path.join(source, "config", stem + ".yaml")) as f:
            text = f.read()
        lines = text.splitlines()

        def run(name, t, expect, note, sets=(), stem=stem):
            path = c.file("check_%s_%s.yaml" % (stem, name), t)
            argv = [bin_floe, "check", path]
            for s in sets:
                argv += ["--set", s]
            c.add("check/%s/%s" % (stem, name), argv, expect, note)

        def at(i, new):
            return "\n".join(lines[:i] + new + lines[i + 1:]) + "\n"

        scalars = [(i, m) for i, m in ((i, SCALAR_LINE.match(l)) for i, l in enumerate(lines))
                   if m and m.group(2) != "exec"]
        # `report` is read after a run by floe report, not by floe check: its
        # values are not type-checked here (duplicates and nulls still are).
        section, checked = None, set()
        for i, l in enumerate(lines):
            top = re.match(r"^([A-Za-z_]\w*):", l)
            if top:
                section = top.group(1)
            if section != "report":
                checked.add(i)
        numbers = [(i, m) for i, m in scalars if NUMBER.match(m.group(3)) and i in checked]
        bools = [(i, m) for i, m in scalars if m.group(3) in ("true", "false") and i in checked]

        def value(i, m, v):
            return at(i, ["%s%s: %s" % (m.group(1), m.group(2), v)])

        run("valid", text, OK, "as shipped")
        for k in range(3 * count):
            i, m = rng.choice(scalars)
            run("duplicate_%d" % k, at(i, [lines[i], "%s%s: %s" % (m.group(1), m.group(2), m.group(3))]), GARBAGE,
                "%s twice (line %d)" % (m.group(2), i + 1))
        for k, s in enumerate(NULLS):
            i, m = rng.choice(scalars)
            run("null_%d" % k, value(i, m, s), GARBAGE, "%s: %r" % (m.group(2), s))
        for k, s in enumerate(NON_FINITE + ["0x10", "0o7", "010", "\"%s\"", "'%s'", "[1, 2]", "{a: 1}", "abc",
                                            "1_000", "!!str 5"]):
            i, m = rng.choice(numbers)
            run("number_%d" % k, value(i, m, s.replace("%s", m.group(3))), GARBAGE, "%s: %s" % (m.group(2), s))
        for k, s in enumerate(["yes", "on", "1", "\"true\"", "True False"]):
            if bools:
                i, m = rng.choice(bools)
                run("bool_%d" % k, value(i, m, s), GARBAGE, "%s: %s" % (m.group(2), s))
        for k in range(2 * count):
            i, m = rng.choice(numbers)
            run("huge_%d" % k, value(i, m, rng.choice(["1e300", "-1e300", "1e12"])), ANY, "%s huge" % m.group(2))
        for k, depth in enumerate([65, 5000]):
            i, m = rng.choice(scalars)
            run("nested_%d" % k, value(i, m, "[" * depth + "1" + "]" * depth), GARBAGE, "nesting %d" % depth)
        # Duplicates inside flow maps and of whole blocks.
        flows = [i for i, l in enumerate(lines) if re.search(r"\{\s*[A-Za-z_]\w*:", l) and l.rstrip().endswith("}")]
        for k in range(min(2, len(flows))):
            i = rng.choice(flows)
            mm = re.search(r"\{\s*([A-Za-z_]\w*):\s*([^,}]+)", lines[i])
            dup = lines[i].replace("{", "{%s: %s, " % (mm.group(1), mm.group(2).strip()), 1)
            run("flow_duplicate_%d" % k, at(i, [dup]), GARBAGE, "%s twice in a flow map" % mm.group(1))
        tops = [i for i, l in enumerate(lines) if re.match(r"^[A-Za-z_]\w*:", l)]
        i = rng.choice(tops)
        j = next((t for t in tops if t > i), len(lines))
        run("block_duplicate", text + "\n" + "\n".join(lines[i:j]) + "\n", GARBAGE, "block at line %d twice" % (i + 1))
        run("top_null", text + "\nseed:\n" if "seed:" not in text else text.replace("\nseed:", "\nseedx:", 0) +
            "\nclock: ~\n", GARBAGE, "a top-level key set to null")
        # Aliases, documents, syntax.
        bomb = "\n".join(["b0: &b0 [x, x, x, x, x, x, x, x, x, x]"] +
                         ["b%d: &b%d [%s]" % (n, n, ", ".join(["*b%d" % (n - 1)] * 10)) for n in range(1, 10)])
        run("alias_bomb", text + "\n" + bomb + "\n", GARBAGE, "an alias bomb appended")
        run("alias_recursive", text + "\nloop: &l [*l]\n", GARBAGE, "a recursive alias")
        run("alias_key", text + "\n&k seedy: 1\n*k : 2\n", GARBAGE, "an alias as a key")
        run("second_document", text + "\n---\nseed: 1\n", GARBAGE, "a second document")
        run("tab_indent", re.sub(r"\n  ", "\n\t", text, count=1), ANY, "a tab as indentation")
        run("complex_key", text + "\n? [a, b]\n: 1\n", GARBAGE, "a sequence as a key")
        run("unknown_top", text + "\nbogus_section: {a: 1}\n", GARBAGE, "an unknown top-level key")
        for k in range(2 * count):
            cut = rng.randrange(len(text))
            run("truncated_%d" % k, text[:cut], ANY, "first %d bytes" % cut)
        for k in range(2 * count):
            b = bytearray(text.encode())
            for _ in range(rng.randint(1, 3)):
                b[rng.randrange(len(b))] = rng.randrange(256)
            run("bytes_%d" % k, bytes(b), ANY, "1-3 random bytes")
        run("binary", bytes(rng.randrange(256) for _ in range(4096)), GARBAGE, "4 KiB of random bytes")
        for k, s in enumerate(["seed=~", "seed=", "seed=0x10", "seed=.nan", "clock={tick: 1, tick: 2}", "=5", "seed",
                               "clock..tick=1", "seed=[1, 2"]):
            run("set_%d" % k, text, GARBAGE, "--set %s" % s, sets=[s])
        c.sparse("check_%s_huge.yaml" % stem, text, (16 << 20) + 1)
        c.add("check/%s/file_16MiB" % stem, [bin_floe, "check", os.path.join(c.work, "check_%s_huge.yaml" % stem)],
              GARBAGE, "a config one byte over 16 MiB")
    # The cases that once slipped through.
    ui = os.path.join(source, "config", "vehicle_loop.yaml")
    with open(ui) as f:
        text = f.read()
    c.add("check/issue/seed_twice", [bin_floe, "check", c.file("check_seed_twice.yaml",
                                                                text.replace("seed: 6", "seed: 6\nseed: 7", 1))],
          GARBAGE, "seed: 6 then seed: 7")
    c.add("check/issue/tick_null", [bin_floe, "check", c.file("check_tick_null.yaml",
                                                               text.replace("tick: 0.05", "tick: ~", 1))],
          GARBAGE, "tick: ~")


# ---- running -----------------------------------------------------------------------

def run_case(case, timeout, env):
    start = time.monotonic()
    try:
        p = subprocess.Popen(case["argv"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                             start_new_session=True, env=env)
    except OSError as e:
        return case, "cannot start: %s" % e, 0.0, ""
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        return case, "no answer after %.0f s (hang)" % timeout, time.monotonic() - start, ""
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)  # any child left behind
        except ProcessLookupError:
            pass
    elapsed = time.monotonic() - start
    rc = p.returncode
    err_text = err.decode("utf-8", "replace")
    lines = err_text.count("\n")
    one_line = lines == 1 and err_text.endswith("\n") and err_text.strip() != ""
    problem = None
    if rc < 0:
        problem = "killed by signal %d" % -rc
    elif case["expect"] == OK and rc != 0:
        problem = "exit %d on a valid input" % rc
    elif case["expect"] == GARBAGE and rc != 2:
        problem = "exit %d on garbage (expected 2)" % rc
    elif rc not in (0, 2):
        problem = "exit %d (expected 0 or 2)" % rc
    elif rc == 2 and not one_line:
        problem = "exit 2 with %d lines on stderr (expected exactly one)" % lines
    elif case["expect"] == GARBAGE and out:
        problem = "garbage answered on stdout"
    return case, problem, elapsed, err_text


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True, help="folder holding the floe binaries")
    ap.add_argument("--source", required=True, help="the floe source tree")
    ap.add_argument("--work", required=True, help="folder for the generated corpus (emptied first)")
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=float(os.environ.get("FLOE_FUZZ_TIMEOUT", "60")),
                    help="seconds per case (env FLOE_FUZZ_TIMEOUT)")
    ap.add_argument("--only", help="run the cases whose name matches this regex")
    ap.add_argument("--list", action="store_true", help="list the cases, run nothing")
    args = ap.parse_args()

    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    c = Corpus(args.work, random.Random(args.seed))
    floe = os.path.join(args.bin, "floe")
    plan_cases(c, floe, args.source)
    gp_cases(c, floe, args.source)
    replay_cases(c, floe, args.source)
    config_cases(c, floe, args.source)
    cases = [k for k in c.cases if not args.only or re.search(args.only, k["name"])]
    if args.list:
        for k in cases:
            print("%-8s %-45s %s" % (k["expect"], k["name"], k["note"]))
        return 0

    env = dict(os.environ)
    start = time.monotonic()
    failures, slowest = [], []
    counts = {GARBAGE: 0, ANY: 0, OK: 0}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for case, problem, elapsed, err in pool.map(lambda k: run_case(k, args.timeout, env), cases):
            counts[case["expect"]] += 1
            slowest.append((elapsed, case["name"]))
            if problem:
                failures.append((case, problem, err))
    total = time.monotonic() - start
    slowest.sort(reverse=True)
    print("floe fuzz: %d cases (%d garbage, %d edge, %d valid), seed %d, %.1f s; slowest: %s" %
          (len(cases), counts[GARBAGE], counts[ANY], counts[OK], args.seed, total,
           ", ".join("%s %.1f s" % (n, t) for t, n in slowest[:3])))
    for case, problem, err in failures:
        print("FAIL %s (%s): %s" % (case["name"], case["note"], problem))
        print("     %s" % " ".join(case["argv"]))
        for line in err.splitlines()[:6]:
            print("     | %s" % line[:300])
    if failures:
        print("floe fuzz: %d of %d cases failed" % (len(failures), len(cases)))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
