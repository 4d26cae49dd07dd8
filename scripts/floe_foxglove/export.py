"""floe export --mcap: a run folder's run.lcmlog as an MCAP file for
Foxglove (zstd chunks, message index, summary section with statistics),
through the mapping of mapping.py. Message times are mission times (each
message's utime). The run's config.yaml and run.json go in as attachments,
the LCM channel counts as metadata.

The JSON of the messages, most of the work, is written by --jobs - 1 worker
processes (default: one per CPU this process may use, less this one) on
contiguous slices of the log while this process builds the scene and feeds
the MCAP writer, in log order; the file is the same for every --jobs.

usage: python3 -m floe_foxglove.export RUN_DIR --gen-dir DIR [--out F.mcap] [--compression zstd|lz4] [--jobs N]
Exit 2 with one line when RUN_DIR is not a run folder."""
import argparse
import multiprocessing
import os
import sys
import time

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

try:
    import foxglove
    import lcm
    from foxglove.mcap import MCAPCompression, MCAPWriteOptions
except ImportError as e:  # the venv lacks a package
    print(f"floe export: {e} (run scripts/setup)", file=sys.stderr)
    sys.exit(2)

from floe_foxglove.mapping import Mapping, Registry, World, json_of  # noqa: E402

_BATCH = 5000        # messages per worker task
_MIN_PARALLEL = 20000  # a smaller log is converted in this process alone
_WORK = {}           # the log and the types, inherited by the forked workers


def _convert(bounds):
    """Worker: json_of() of the messages events[lo:hi] (None where the
    exporting process takes lcm-gen's path)."""
    lo, hi = bounds
    events, get = _WORK["events"], _WORK["registry"].by_fingerprint.get
    out = []
    for _, data in events[lo:hi]:
        lt = get(data[:8])
        out.append(json_of(lt, data) if lt is not None else None)
    return out


def default_jobs():
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def export(run_dir, out, gen_dir, compression="zstd", jobs=1):
    """Writes OUT from RUN_DIR/run.lcmlog; returns {LCM channel: messages}."""
    log_path = os.path.join(run_dir, "run.lcmlog")
    registry = Registry(gen_dir)
    world = World.from_run_dir(run_dir)
    events = [(ev.channel, ev.data) for ev in lcm.EventLog(log_path, "r")]
    batches = [(lo, min(lo + _BATCH, len(events))) for lo in range(0, len(events), _BATCH)]
    pool = None
    if jobs > 1 and len(events) >= _MIN_PARALLEL:
        # Forked before the MCAP writer starts its threads.
        _WORK.update(events=events, registry=registry)
        pool = multiprocessing.get_context("fork").Pool(min(jobs - 1, len(batches)))
    ctx = foxglove.Context()
    tmp = out + ".part"
    opts = MCAPWriteOptions(compression=MCAPCompression.Zstd if compression == "zstd" else MCAPCompression.Lz4,
                            profile="")
    writer = foxglove.open_mcap(tmp, allow_overwrite=True, context=ctx, writer_options=opts)
    try:
        mapping = Mapping(ctx, registry, world)
        mapping.publish_world(0)
        if pool is not None:
            for (lo, hi), prepared in zip(batches, pool.imap(_convert, batches)):
                for (channel, data), p in zip(events[lo:hi], prepared):
                    mapping.publish(channel, data, prepared=p)
            pool.close()
        else:
            for channel, data in events:
                mapping.publish(channel, data)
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
    finally:
        if pool is not None:
            pool.terminate()
            pool.join()
        _WORK.clear()
    writer.close()
    os.replace(tmp, out)
    return mapping.counts


def main(argv=None):
    p = argparse.ArgumentParser(prog="floe export --mcap", description=__doc__.split("\n\n")[0])
    p.add_argument("run_dir")
    p.add_argument("--gen-dir", required=True, help="generated LCM types (build/lcmtypes/foxglove)")
    p.add_argument("--out", help="MCAP file (default RUN_DIR/run.mcap)")
    p.add_argument("--compression", choices=("zstd", "lz4"), default="zstd")
    p.add_argument("--jobs", type=int, default=default_jobs(),
                   help="processes writing the messages' JSON (default: the CPUs this process may use)")
    a = p.parse_args(argv)
    if a.jobs < 1:
        print(f"floe export: --jobs: expected >= 1, got {a.jobs}", file=sys.stderr)
        return 2
    if not os.path.isfile(os.path.join(a.run_dir, "run.lcmlog")):
        print(f"floe export: {a.run_dir}: expected a run folder with run.lcmlog, got none", file=sys.stderr)
        return 2
    out = a.out or os.path.join(a.run_dir, "run.mcap")
    t0 = time.monotonic()
    counts = export(a.run_dir, out, a.gen_dir, a.compression, a.jobs)
    print(f"floe export: {out}: {sum(counts.values())} LCM messages on {len(counts)} channels "
          f"({os.path.getsize(out) / 1e6:.1f} MB, {time.monotonic() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
