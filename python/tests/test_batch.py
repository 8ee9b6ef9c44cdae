"""linedraw.batch.run: the same files as `linedraw batch`, locally, on Ray and on Dask, and a
killed worker's task retried without a trace."""

import json
import os
from pathlib import Path

import pytest

import linedraw
from linedraw import batch
from conftest import model, need, run_cli

OPTIONS = {"views": 2, "format": "png,svg,npz", "size": (320, 200)}
FLAGS = ["--views", "2", "--format", "png,svg,npz", "--size", "320x200"]


def inputs():
    return [str(model("spot.ply")), str(model("stanford-bunny.ply")), "builtin:torus"]


def tree(out):
    """Every file under `out` (relative path → bytes)."""
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(Path(out).rglob("*")) if p.is_file()}


def comparable(row, resumed_ok=False):
    """A row without what differs between two equal runs: the timings (and, after a kill, whether
    a drawing was kept from the killed attempt)."""
    row = dict(row)
    row.pop("timings")
    if resumed_ok:
        assert row.pop("status") in ("ok", "skipped")
        row.pop("resumed")
    return row


def assert_same_as(reference, out, resumed_ok=False):
    ref, got = tree(reference), tree(out)
    assert sorted(got) == sorted(ref), "the same files, and no temporaries"
    assert not [k for k in got if Path(k).name.startswith(".")]
    for name in ref:
        if name.endswith(".json") or name.endswith(".jsonl"):
            a = [comparable(json.loads(l), resumed_ok) for l in ref[name].decode().splitlines()]
            b = [comparable(json.loads(l), resumed_ok) for l in got[name].decode().splitlines()]
            assert a == b, name
        else:
            assert got[name] == ref[name], f"{name} differs"


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli")
    run_cli("batch", *inputs(), "-o", out, *FLAGS)
    files = tree(out)
    # 3 models x 2 views x (png, svg, npz, json) and the index.
    assert len(files) == 3 * 2 * 4 + 1
    return out


def test_local_equals_the_cli(reference, tmp_path):
    rows = batch.run(inputs(), out=tmp_path, engine="local", **OPTIONS)
    assert len(rows) == 6 and all(r["status"] == "ok" for r in rows)
    assert [r["name"] for r in rows] == ["spot", "spot", "stanford-bunny", "stanford-bunny", "torus", "torus"]
    assert_same_as(reference, tmp_path)
    # A rerun keeps every drawing.
    again = batch.run(inputs(), out=tmp_path, engine="local", **OPTIONS)
    assert all(r["status"] == "skipped" and r["resumed"] for r in again)


def test_shards_equal_the_cli(tmp_path):
    shapes = ["builtin:sphere", "builtin:torus", "builtin:blob"]
    opts = {"size": (96, 64), "format": "svg", "azimuths": 3, "elevations": [10]}
    run_cli("batch", *shapes, "-o", tmp_path / "cli", "--shard", "1/2", "--size", "96x64",
            "--format", "svg", "--azimuths", "3", "--elevations", "10")
    rows = batch.run(shapes, out=tmp_path / "py", shard=(1, 2), **opts)
    assert [r["name"] for r in rows] == ["torus"] * 3
    assert (tmp_path / "py" / "index.shard-1-of-2.jsonl").is_file()
    assert_same_as(tmp_path / "cli", tmp_path / "py")


@pytest.fixture(scope="module")
def ray_cluster():
    ray = need("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


@pytest.fixture(scope="module")
def dask_client():
    need("distributed")
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_ray_equals_the_cli(reference, tmp_path, ray_cluster):
    rows = batch.run(inputs(), out=tmp_path, engine="ray", **OPTIONS)
    assert all(r["status"] == "ok" for r in rows)
    assert_same_as(reference, tmp_path)


def test_dask_equals_the_cli(reference, tmp_path, dask_client):
    rows = batch.run(inputs(), out=tmp_path, engine="dask", client=dask_client, **OPTIONS)
    assert all(r["status"] == "ok" for r in rows)
    assert_same_as(reference, tmp_path)


@pytest.mark.parametrize("engine", ["ray", "dask"])
def test_killed_worker_is_retried_and_leaves_the_reference_files(reference, tmp_path, monkeypatch, engine, request):
    client = request.getfixturevalue("dask_client") if engine == "dask" else None
    if engine == "ray":
        request.getfixturevalue("ray_cluster")
    marker = tmp_path / "killed"
    out = tmp_path / "out"
    monkeypatch.setenv(batch.KILL_ONCE_ENV, str(marker))
    rows = batch.run(inputs(), out=out, engine=engine, client=client, **OPTIONS)
    assert marker.exists(), "a worker was killed"
    assert len(rows) == 6 and all(r["status"] in ("ok", "skipped") for r in rows)
    assert_same_as(reference, out, resumed_ok=True)


def test_a_bad_model_is_an_error_row_and_the_batch_goes_on(tmp_path):
    bad = tmp_path / "broken.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    rows = batch.run([str(bad), "builtin:sphere"], out=tmp_path / "out", views=1, size=(64, 48))
    assert [r["status"] for r in rows] == ["error", "ok"]
    assert "broken.obj" in rows[0]["error"]
    index = (tmp_path / "out" / "index.jsonl").read_text().splitlines()
    assert [json.loads(l)["status"] for l in index] == ["error", "ok"]


def test_bad_arguments_raise(tmp_path):
    with pytest.raises(linedraw.ParamError, match="bogus"):
        batch.run(["builtin:sphere"], out=tmp_path, bogus=1)
    with pytest.raises(linedraw.ParamError, match="engine"):
        batch.run(["builtin:sphere"], out=tmp_path, engine="spark")
    with pytest.raises(linedraw.ParamError, match="format"):
        batch.run(["builtin:sphere"], out=tmp_path, format="gif")
    with pytest.raises(linedraw.LoadError):
        batch.run([str(tmp_path / "nothing-*.ply")], out=tmp_path)
    assert not any(tmp_path.iterdir()), "nothing written"


def test_dask_without_a_client_starts_and_stops_its_own_cluster(tmp_path):
    need("distributed")
    opts = {"views": 2, "size": (96, 64), "format": "svg"}
    local = batch.run(["builtin:sphere"], out=tmp_path / "local", **opts)
    rows = batch.run(["builtin:sphere"], out=tmp_path / "dask", engine="dask", **opts)
    assert [r["status"] for r in rows] == ["ok", "ok"] == [r["status"] for r in local]
    assert_same_as(tmp_path / "local", tmp_path / "dask")


def test_npz_reads_with_numpy_and_holds_the_view_lines(reference):
    """NumPy, a real client, reads the batch's hand-written .npz; its lines are the ones
    `Surface.lines` gives from the row's eye, target and up (the lines do not depend on the
    field of view), and its matrices are the row's."""
    import numpy as np

    row = json.loads((Path(reference) / "spot" / "v001.json").read_text())
    z = np.load(Path(reference) / "spot" / "v001.npz")
    cam = row["camera"]
    surf = linedraw.load(str(model("spot.ply"))).prepare()
    lines = surf.lines(eye=cam["eye"], target=cam["target"], up=cam["up"])
    assert len(z["p0"]) == row["segments"] == len(lines["p0"]) > 0
    assert np.array_equal(z["p0"], lines["p0"]) and np.array_equal(z["p1"], lines["p1"])
    assert np.array_equal(z["alpha"], lines["alpha"])
    assert np.array_equal(z["face"], lines["face"]) and np.array_equal(z["edge"], lines["edge"])
    assert [str(z["type_names"][t]) for t in z["type"]] == list(lines["type"])
    assert np.array_equal(z["view_matrix"], np.array(cam["view_matrix"], dtype=np.float32))
    assert np.array_equal(z["projection_matrix"], np.array(cam["projection_matrix"], dtype=np.float32))
    assert list(z["image_size"]) == [cam["width"], cam["height"]]
