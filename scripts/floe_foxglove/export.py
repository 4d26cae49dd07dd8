"""floe export --mcap: a run folder's run.lcmlog as an MCAP file for
Foxglove (zstd chunks, message index, summary section with statistics),
through the mapping of mapping.py. Message times are mission times (each
message's utime). The run's config.yaml and run.json go in as attachments,
the LCM channel counts as metadata.

usage: python3 -m floe_foxglove.export RUN_DIR --gen-dir DIR [--out F.mcap] [--compression zstd|lz4]
Exit 2 with one line when RUN_DIR is not a run folder."""
import argparse
import os
import sys
import time

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

try:
    import foxglove
    import lcm
    import orjson  # noqa: F401 (used by mapping.py)
    from foxglove.mcap import MCAPCompression, MCAPWriteOptions
except ImportError as e:  # the venv lacks a package
    print(f"floe export: {e} (run scripts/setup)", file=sys.stderr)
    sys.exit(2)

from floe_foxglove.mapping import Mapping, Registry, World  # noqa: E402


def export(run_dir, out, gen_dir, compression="zstd"):
    """Writes OUT from RUN_DIR/run.lcmlog; returns {LCM channel: messages}."""
    log_path = os.path.join(run_dir, "run.lcmlog")
    registry = Registry(gen_dir)
    world = World.from_run_dir(run_dir)
    ctx = foxglove.Context()
    tmp = out + ".part"
    # zstd at level 1: on floe's JSON as small as the default level 3 (the
    # digits of floats are what is left after either) for less than half of
    # its compression time; lz4 is cheaper still but 1.5x larger.
    opts = MCAPWriteOptions(compression=MCAPCompression.Zstd if compression == "zstd" else MCAPCompression.Lz4,
                            compression_level=1 if compression == "zstd" else 0, profile="")
    writer = foxglove.open_mcap(tmp, allow_overwrite=True, context=ctx, writer_options=opts)
    try:
        mapping = Mapping(ctx, registry, world)
        mapping.publish_world(0)
        # lcm's C reader straight: (event number, timestamp, channel, data)
        # tuples, without an lcm.Event object per message.
        read = lcm.EventLog(log_path, "r").c_eventlog.read_next_event
        publish = mapping.publish
        ev = read()
        while ev:
            publish(ev[2], ev[3])
            ev = read()
        for name in ("config.yaml", "run.json"):
            p = os.path.join(run_dir, name)
            if os.path.exists(p):
                with open(p, "rb") as f:
                    data = f.read()
                writer.attach(log_time=0, create_time=int(os.path.getmtime(p) * 1e9), name=name,
                              media_type="application/yaml" if name.endswith(".yaml") else "application/json",
                              data=data)
        writer.write_metadata("floe_lcm_channels", {c: str(n) for c, n in sorted(mapping.counts.items())})
        writer.write_metadata("floe_run", {"run_dir": os.path.abspath(run_dir), "source": "run.lcmlog",
                                           "time": "mission time (1970-01-01T00:00:00Z = mission start)"})
    except BaseException:
        writer.close()
        os.remove(tmp)
        raise
    writer.close()
    os.replace(tmp, out)
    return mapping.counts


def main(argv=None):
    p = argparse.ArgumentParser(prog="floe export --mcap", description=__doc__.split("\n\n")[0])
    p.add_argument("run_dir")
    p.add_argument("--gen-dir", required=True, help="generated LCM types (build/lcmtypes/foxglove)")
    p.add_argument("--out", help="MCAP file (default RUN_DIR/run.mcap)")
    p.add_argument("--compression", choices=("zstd", "lz4"), default="zstd")
    a = p.parse_args(argv)
    if not os.path.isfile(os.path.join(a.run_dir, "run.lcmlog")):
        print(f"floe export: {a.run_dir}: expected a run folder with run.lcmlog, got none", file=sys.stderr)
        return 2
    out = a.out or os.path.join(a.run_dir, "run.mcap")
    t0 = time.monotonic()
    counts = export(a.run_dir, out, a.gen_dir, a.compression)
    print(f"floe export: {out}: {sum(counts.values())} LCM messages on {len(counts)} channels "
          f"({os.path.getsize(out) / 1e6:.1f} MB, {time.monotonic() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
