"""A type added to the message set reaches the export without a change to the
mapping: lcmtypes/probe_reading_t.lcm of this folder (a test-only package with
a string, a variable-size 2-D float array, a byte array and a nested floe
type) is generated with the floe types by the same CMake function as
lcmtypes/. A log with its messages, exported with those generated types, has
a PROBE channel with the new schema (units from the .lcm comments), JSON that
re-encodes to the logged bytes and satisfies the schema. With the floe types
alone the same channel is kept as raw LCM bytes, message for message. A NaN
in a floe message becomes null (the schema allows it)."""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import lcm
from mcap.reader import make_reader

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import SRC, Registry, check_json_schema, expect, roundtrip_bytes, run  # noqa: E402

EXPORT = os.path.join(SRC, "scripts", "floe_foxglove", "export.py")


def export(run, gen, out):
    r = subprocess.run([sys.executable, EXPORT, run, "--gen-dir", gen, "--out", out], capture_output=True, text=True)
    expect(r.returncode == 0, f"export exited {r.returncode}: {r.stderr[-800:]}")
    with open(out, "rb") as f:
        reader = make_reader(f)
        return [(s, c, m) for s, c, m in reader.iter_messages()]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gen-dir", required=True, help="floe types + this folder's lcmtypes")
    ap.add_argument("--floe-gen-dir", required=True, help="floe types alone (the build's lcmtypes/foxglove)")
    a = ap.parse_args()
    floe_gen = a.floe_gen_dir
    # The mapping's code knows nothing of the new type.
    for name in os.listdir(os.path.join(SRC, "scripts", "floe_foxglove")):
        if name.endswith(".py"):
            with open(os.path.join(SRC, "scripts", "floe_foxglove", name)) as f:
                expect("probe_reading" not in f.read(), f"scripts/floe_foxglove/{name} names the test type")
    reg = Registry(a.gen_dir)
    lt = reg.by_name.get("floe_test_msgs.probe_reading_t")
    expect(lt is not None, "the generated types lack floe_test_msgs.probe_reading_t")
    props = lt.schema["properties"]
    expect("(degC)" in props["temperature"]["description"], "temperature: the unit is not in the description")
    expect(props["levels"]["items"]["maxItems"] == 2 and props["levels"]["type"] == "array", "levels: not [n][2]")
    expect(props["nearest"].get("$ref") == "#/$defs/floe_msgs.chla_sample_t", "nearest: not a nested schema")
    expect(props["raw"]["items"]["maximum"] == 255, "raw: not a byte array")

    work = tempfile.mkdtemp(prefix="floe-fox-type.")
    try:
        run = os.path.join(work, "run")
        os.makedirs(run)
        log = lcm.EventLog(os.path.join(run, "run.lcmlog"), "w", overwrite=True)
        sent = []
        for k in range(5):
            m = lt.cls()
            m.utime = 1_000_000 * (k + 1)
            m.probe = f"ctd-{k}"
            m.temperature = -1.5 + 0.1 * k
            m.num_levels = k
            m.levels = [[2.0 * i + 0.5, 34.0 + 0.25 * i] for i in range(k)]
            m.raw = bytes([k, 255, 0, 7])
            m.nearest = reg.by_name["floe_msgs.chla_sample_t"].cls()
            m.nearest.utime, m.nearest.seq, m.nearest.position, m.nearest.value = m.utime, k, [1.0, 2.0, 3.0], 0.25
            data = m.encode()
            sent.append(data)
            log.write_event(m.utime, "PROBE", data)
        # A floe type whose encoder is compiled, with a non-finite value: null in the JSON.
        nan_sample = reg.by_name["floe_msgs.chla_sample_t"].cls()
        nan_sample.utime, nan_sample.seq, nan_sample.position, nan_sample.value = 7_000_000, 3, [4.0, 5.0, 6.0], math.nan
        log.write_event(nan_sample.utime, "CHLA_SAMPLE", nan_sample.encode())
        log.close()

        got = [x for x in export(run, a.gen_dir, os.path.join(work, "with.mcap")) if x[1].topic == "/PROBE"]
        expect(len(got) == len(sent), f"PROBE: {len(got)} messages exported, {len(sent)} logged")
        validator = check_json_schema("PROBE", got[0][0].data)
        expect(got[0][0].name == "floe_test_msgs.probe_reading_t", f"PROBE: schema {got[0][0].name}")
        for (s, c, m), data in zip(got, sent):
            plain = json.loads(m.data)
            errors = list(validator.iter_errors(plain))
            expect(not errors, f"PROBE: violates its schema: {errors[:1]}")
            expect(roundtrip_bytes(reg, lt, plain) == data, "PROBE: JSON does not re-encode to the logged bytes")
            expect(m.log_time == plain["utime"] * 1000, "PROBE: log time is not the mission time")
        expect(json.loads(got[3][2].data)["levels"][2] == [4.5, 34.5], "PROBE: levels not as sent")

        chla = [x for x in export(run, a.gen_dir, os.path.join(work, "nan.mcap")) if x[1].topic == "/CHLA_SAMPLE"]
        expect(len(chla) == 1, "CHLA_SAMPLE: not exported")
        plain = json.loads(chla[0][2].data)
        expect(plain["value"] is None and plain["position"] == [4.0, 5.0, 6.0] and plain["seq"] == 3,
               f"CHLA_SAMPLE with a NaN value exported as {plain}")
        errors = list(check_json_schema("CHLA_SAMPLE", chla[0][0].data).iter_errors(plain))
        expect(not errors, f"CHLA_SAMPLE with a NaN value violates its schema: {errors[:1]}")

        raw = [x for x in export(run, floe_gen, os.path.join(work, "without.mcap")) if x[1].topic == "/PROBE"]
        expect([m.data for _, _, m in raw] == sent and raw[0][1].message_encoding == "lcm",
               "without the type: PROBE not kept as raw LCM bytes")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("-- PROBE exported with its generated schema; raw bytes without it")


if __name__ == "__main__":
    run(main)
