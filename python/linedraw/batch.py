"""Many models from many views, as ``linedraw batch`` draws them: locally, on Ray or on Dask.

>>> from linedraw import batch
>>> rows = batch.run(["models/", "builtin:torus"], views=8, format="png,svg", out="drawings")
>>> rows = batch.run(inputs, out="drawings", engine="ray")            # ray.init() if needed
>>> rows = batch.run(inputs, out="drawings", engine="dask", client=c) # a distributed.Client

The plan (inputs → models, each with its views) is made once in the driver by the same code
as the command line's; a unit of work is one model with all its views (loaded and prepared
once), and its result is that model's index rows. Every output file is written atomically and
a drawing's row file ``MODEL/vNNN.json`` last, so a task that is retried after its worker
died, or that runs twice, leaves whole files only, identical to those of ``linedraw batch``;
finished drawings are kept (a rerun is a resume). ``OUT/index.jsonl`` is written at the end by
the command line's writer.
"""

from __future__ import annotations

import json
import os
import threading
import time
from pathlib import Path
from typing import Any, Iterable, Sequence

from . import _linedraw
from ._errors import ParamError

__all__ = ["run", "ENGINES"]

#: The engines :func:`run` knows.
ENGINES = ("local", "ray", "dask")

#: Test hook: a file path. The first task to find it missing creates it and kills its own
#: worker process part way through the work (``os._exit``), to show that a retried task
#: leaves exactly the files of an undisturbed run.
KILL_ONCE_ENV = "LINEDRAW_TEST_KILL_ONCE"


def run(
    inputs: str | os.PathLike | Iterable[str | os.PathLike],
    views: int | None = None,
    format: str | Sequence[str] = "png",
    out: str | os.PathLike = "linedraw-out",
    engine: str = "local",
    client: Any = None,
    address: str | None = None,
    shard: tuple[int, int] | None = None,
    retries: int = 3,
    threads_per_task: int = 1,
    **options: Any,
) -> list[dict]:
    """Draws every model of ``inputs`` from every view into ``out``; returns the index rows.

    ``inputs``: mesh files, ``builtin:NAME``, folders (every mesh file in them), globs, or
    JSONL/CSV manifests, as ``linedraw batch`` takes them. ``views``: the number of views on a
    Fibonacci sphere (default 8; or give ``azimuths=`` and ``elevations=`` for a grid, and
    ``distance=`` in bounding radii). ``format``: some of ``png``, ``svg``, ``pdf``, ``npz``
    (comma separated or a list). ``options``: every other ``linedraw batch`` flag by name
    (``size=(800, 600)``, ``lines="c,sc"``, ``sug_thresh=0.02``, ``hidden="dashed"``,
    ``force=True``, ...). ``shard=(k, n)`` draws the k-th of n deterministic shares and writes
    ``index.shard-K-of-N.jsonl``.

    ``engine``: ``"local"`` (this process, every core: the command line's own loop), ``"ray"``
    (one Ray task per model with ``max_retries=retries``; ``ray.init(address=address)`` unless
    Ray is already initialised) or ``"dask"`` (one ``distributed`` future per model with
    ``retries``, on ``client``, else a ``Client(address)``, else a new ``LocalCluster``).
    ``threads_per_task``: threads each Ray or Dask task draws with (0: every core).

    Raises ``ParamError`` for a bad option, ``LoadError`` when the inputs give no model;
    a model that cannot be drawn is an error row (``status == "error"``) and the others go on.
    """
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    inputs = [os.fspath(i) for i in inputs]
    opts = dict(options)
    if views is not None:
        opts["views"] = views
    opts["format"] = format
    pairs = _linedraw.batch_settings(opts)
    out = os.fspath(out)
    items = _linedraw.batch_plan(inputs)
    if shard is not None:
        items = _linedraw.batch_shard(items, int(shard[0]), int(shard[1]))
    if engine == "local":
        rows = _linedraw.batch_local(items, pairs, out, shard)
    elif engine in ("ray", "dask"):
        kill = os.environ.get(KILL_ONCE_ENV)
        runner = _run_ray if engine == "ray" else _run_dask
        per_item = runner(items, pairs, out, kill, client, address, retries, threads_per_task)
        rows = [r for item_rows in per_item for r in item_rows]
        _remove_temporaries(out, items)
        _linedraw.batch_index(out, rows, shard)
    else:
        raise ParamError(
            f"engine must be one of {', '.join(ENGINES)}, got {engine!r}"
        )
    return [json.loads(r) for r in rows]


def _task(item: str, pairs, out: str, kill: str | None, threads: int) -> list[str]:
    """One model's views on a worker: the index rows as JSON text."""
    if kill is not None:
        try:
            fd = os.open(kill, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            pass
        else:
            os.close(fd)
            # Die part way through: the work runs (GIL released) while this thread waits.
            t = threading.Thread(
                target=_linedraw.batch_item, args=(item, pairs, out, threads), daemon=True
            )
            t.start()
            time.sleep(0.3)
            os._exit(17)
    return _linedraw.batch_item(item, pairs, out, threads)


def _run_ray(items, pairs, out, kill, client, address, retries, threads):
    import ray

    if not ray.is_initialized():
        ray.init(address=address)
    remote = ray.remote(num_cpus=max(threads, 1), max_retries=retries)(_task)
    refs = [remote.remote(it, pairs, out, kill, threads) for it in items]
    return ray.get(refs)


def _run_dask(items, pairs, out, kill, client, address, retries, threads):
    from distributed import Client, LocalCluster

    cluster = None
    own = client is None
    if own:
        if address is not None:
            client = Client(address)
        else:
            cluster = LocalCluster(
                n_workers=max(1, (os.cpu_count() or 1) // max(threads, 1)),
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",
            )
            client = Client(cluster)
    try:
        futures = [
            client.submit(_task, it, pairs, out, kill, threads, retries=retries, pure=False)
            for it in items
        ]
        return client.gather(futures)
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()


def _remove_temporaries(out: str, items) -> None:
    """Removes what a killed worker left half written in the model folders of this batch, once
    all its tasks are done: the atomic writer's temporaries whose process has died (the core's
    rule, ``linedraw_core::output::remove_stale_temporaries``). They never count as outputs;
    this only tidies."""
    for it in items:
        d = Path(out) / json.loads(it)["name"]
        if d.is_dir():
            _linedraw.remove_stale_temporaries(str(d))
