"""compare_rows.py DIR: every campaign.csv row holds its mission's summary.json
scalars exactly (and the plan's world seed); exit 1 with the first mismatch.
compare_rows.py A B: the rows of two campaigns agree on every column that does
not depend on the wall clock."""
import csv, json, math, os, sys

def flat(d, prefix=""):
    for k, v in d.items():
        if not prefix and k in ("world", "events"):
            continue
        key = prefix + k
        if isinstance(v, dict):
            yield from flat(v, key + ".")
        elif not isinstance(v, list):
            yield key, v

def rows(folder):
    with open(os.path.join(folder, "campaign.csv"), newline="") as f:
        return list(csv.DictReader(f))

def same(text, value):
    if value is None:
        return text == ""
    if isinstance(value, bool):
        return text == ("true" if value else "false")
    if isinstance(value, (int, float)):
        return float(text) == float(value)
    return text == value

if len(sys.argv) == 2:
    folder = sys.argv[1]
    plan = json.load(open(os.path.join(folder, "plan.json")))
    seeds = {w["index"]: w["seed"] for w in plan["worlds"]}
    rs = rows(folder)
    if len(rs) != len(plan["missions"]):
        sys.exit("rows %d, missions %d" % (len(rs), len(plan["missions"])))
    for r in rs:
        if int(r["seed"]) != seeds[int(r["index"])]:
            sys.exit("%s: seed %s, plan %s" % (r["mission"], r["seed"], seeds[int(r["index"])]))
        s = json.load(open(os.path.join(folder, "runs", r["mission"], "summary.json")))
        n = 0
        for k, v in flat(s):
            if not same(r[k], v):
                sys.exit("%s: %s = %r in the csv, %r in summary.json" % (r["mission"], k, r[k], v))
            n += 1
        if n < 50:
            sys.exit("%s: only %d summary columns" % (r["mission"], n))
        cfg = open(os.path.join(folder, "runs", r["mission"], "config.yaml")).read()
        if ("seed: %s\n" % r["seed"]) not in cfg:
            sys.exit("%s: config.yaml lacks seed %s" % (r["mission"], r["seed"]))
    print("rows match the summaries: %d rows" % len(rs))
else:
    wall = ("wall", "real_time_factor", "solve_time", "duration", "processes.", "time_s.", "ticks_per")
    a, b = rows(sys.argv[1]), rows(sys.argv[2])
    if [r["mission"] for r in a] != [r["mission"] for r in b]:
        sys.exit("different missions")
    compared = 0
    for ra, rb in zip(a, b):
        for k in ra:
            if any(w in k for w in wall):
                continue
            if ra[k] != rb.get(k):
                sys.exit("%s: %s differs: %r vs %r" % (ra["mission"], k, ra[k], rb.get(k)))
            compared += 1
    print("identical rows: %d rows, %d values compared" % (len(a), compared))
