"""Whether two MCAP files of floe hold the same messages, e.g. the exports of
one run.lcmlog by two versions of the exporter (a faster one must not change
what Foxglove shows). Per channel (topic, encoding, schema, metadata): the
same messages in the same order with the same log and publish times; JSON
messages with equal values (the text may differ, e.g. 1e-05 against
0.00001), every other encoding byte for byte; and the same attachments and
metadata records by name. Prints one line per channel and exit 0 when all are
the same, 1 otherwise; exit 2 when a file cannot be read.

usage: python3 scripts/floe_foxglove/mcap_same.py A.mcap B.mcap"""
import argparse
import json
import sys

try:
    from mcap.exceptions import McapError
    from mcap.reader import make_reader
except ImportError as e:  # the venv lacks a package
    print(f"mcap_same: {e} (run scripts/setup)", file=sys.stderr)
    sys.exit(2)


def _channels(path):
    """({channel key: [(log_time, publish_time, data)]}, attachment names, metadata names)."""
    out = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for schema, ch, m in reader.iter_messages(log_time_order=False):
            key = (ch.topic, ch.message_encoding, schema.name if schema else "", schema.encoding if schema else "",
                   schema.data if schema else b"", tuple(sorted(ch.metadata.items())))
            out.setdefault(key, []).append((m.log_time, m.publish_time, m.data))
    attachments = sorted(a.name for a in summary.attachment_indexes) if summary else []
    metadata = sorted(m.name for m in summary.metadata_indexes) if summary else []
    return out, attachments, metadata


def compare(a_path, b_path, out=sys.stdout):
    """True when A and B hold the same messages (see the module text)."""
    a, a_att, a_meta = _channels(a_path)
    b, b_att, b_meta = _channels(b_path)
    same = True
    for key in sorted(set(a) | set(b), key=lambda k: (k[0], k[1:])):
        topic = key[0]
        if key not in a or key not in b:
            print(f"{topic}: only in {'B' if key not in a else 'A'} (or its schema or metadata differ)", file=out)
            same = False
            continue
        x, y = a[key], b[key]
        if key[1] == "json":
            differ = sum(1 for p, q in zip(x, y) if p[:2] != q[:2] or json.loads(p[2]) != json.loads(q[2]))
        else:
            differ = sum(1 for p, q in zip(x, y) if p != q)
        differ += abs(len(x) - len(y))
        same &= differ == 0
        print(f"{topic}: {len(x)} / {len(y)} messages ({key[1]}), {differ} differ", file=out)
    for what, p, q in (("attachments", a_att, b_att), ("metadata", a_meta, b_meta)):
        if p != q:
            print(f"{what}: {p} / {q}", file=out)
            same = False
    return same


def main(argv=None):
    ap = argparse.ArgumentParser(prog="mcap_same.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("a")
    ap.add_argument("b")
    args = ap.parse_args(argv)
    try:
        same = compare(args.a, args.b)
    except (OSError, ValueError, McapError) as e:
        print(f"mcap_same: not a readable MCAP file: {e}", file=sys.stderr)
        return 2
    print("the same messages" if same else "the files differ")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
