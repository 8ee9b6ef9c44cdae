"""Throughput of linedraw.batch.run: drawings per second, local vs Ray vs Dask.

    python python/bench.py [--models DIR] [--views 8] [--size 1440x900] [--format png]
                           [--engines local,ray,dask] [--names dragon,armadillo,...]

Draws every named shared model (default: the five ~100k-face ones) from --views views with
each engine into a fresh folder and prints drawings per second. Cluster start-up (ray.init,
LocalCluster) is timed apart and left out of the rate. On a machine shared with other jobs
the wall-clock rate depends on their load; drawings per CPU-second (the CPU time of this
process and all below it, Ray's and Dask's workers and daemons included, by psutil) does
much less. Ray runs with num_cpus = the cores,
Dask with one single-threaded worker process per core; each task draws one model on one
thread. The local engine is `linedraw batch`'s own loop on every core.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

from linedraw import batch

FIVE = ["stanford-dragon", "armadillo", "max-planck", "horse", "lucy"]


def models_dir(arg):
    if arg:
        return Path(arg)
    env = os.environ.get("LINEDRAW_MODELS")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "models"


def cpu_seconds():
    """CPU time (user + system) of this process and every process below it (Ray's and Dask's
    workers and daemons), or None without psutil."""
    try:
        import psutil
    except ImportError:
        return None
    me = psutil.Process()
    total = 0.0
    for p in [me, *me.children(recursive=True)]:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.Error:
            pass
    return total


def timed(engine, inputs, options, **kw):
    out = Path(tempfile.mkdtemp(prefix=f"linedraw-bench-{engine}-"))
    try:
        c0, t0 = cpu_seconds(), time.perf_counter()
        rows = batch.run(inputs, out=out, engine=engine, **kw, **options)
        dt, c1 = time.perf_counter() - t0, cpu_seconds()
    finally:
        shutil.rmtree(out, ignore_errors=True)
    bad = [r for r in rows if r["status"] != "ok"]
    if bad:
        raise SystemExit(f"{engine}: {len(bad)} drawings failed: {bad[0].get('error')}")
    return len(rows), dt, (c1 - c0 if c0 is not None else None)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models")
    ap.add_argument("--names", default=",".join(FIVE))
    ap.add_argument("--views", type=int, default=8)
    ap.add_argument("--size", default="1440x900")
    ap.add_argument("--format", default="png")
    ap.add_argument("--engines", default="local,ray,dask")
    a = ap.parse_args()
    d = models_dir(a.models)
    inputs = [str(d / f"{n}.ply") for n in a.names.split(",")]
    missing = [p for p in inputs if not Path(p).is_file()]
    if missing:
        raise SystemExit(f"missing models: {', '.join(missing)} (set --models or LINEDRAW_MODELS)")
    cores = os.cpu_count() or 1
    options = {"views": a.views, "format": a.format, "size": a.size}
    print(f"{len(inputs)} models x {a.views} views, {a.format} at {a.size}, {cores} cores")
    for engine in a.engines.split(","):
        kw = {}
        t0 = time.perf_counter()
        if engine == "ray":
            import ray

            ray.init(num_cpus=cores, include_dashboard=False, log_to_driver=False)
        elif engine == "dask":
            from distributed import Client, LocalCluster

            cluster = LocalCluster(n_workers=cores, threads_per_worker=1, dashboard_address=":0")
            kw["client"] = Client(cluster)
        startup = time.perf_counter() - t0
        n, dt, cpu = timed(engine, inputs, options, **kw)
        per_cpu = f"{n / cpu:5.2f} per CPU-second" if cpu else "CPU time unknown"
        print(
            f"{engine:>5}: {n} drawings in {dt:6.2f} s = {n / dt:5.2f} drawings/s"
            f" ({n / dt / cores:5.2f} per core; {per_cpu}; start-up {startup:.1f} s)",
            flush=True,
        )
        if engine == "ray":
            ray.shutdown()
        elif engine == "dask":
            kw["client"].close()
            cluster.close()


if __name__ == "__main__":
    main()
