"""Issue 33: a study fanned out over a Dask cluster (``drillsweep.dask``):
one task per shard, merged, identical to the unsharded run; a worker killed
mid-task has its task run again and the merged tables are still identical.
Skipped, visibly, where Dask's ``distributed`` is not installed (the
package's ``dask`` extra; scripts/setup-python.sh installs it)."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest
from polars.testing import assert_frame_equal

import drillsweep

distributed = pytest.importorskip("distributed")
import drillsweep.dask as dd  # noqa: E402

# 18 cases, each settled with a 4-start census: a shard of them takes a
# good part of a second, long enough to be killed in.
KW = dict(rpm=(60, 140, 9), wob_klbf=[6, 10], depth_m=1800, kc_n_per_m=1.09e7, census=4, name="dask")


def cluster():
    return distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                    dashboard_address=None, silence_logs=40)


def same(a, b):
    for t in ("cases", "maxima", "attractors"):
        assert_frame_equal(getattr(a, t).drop("wall_ms", strict=False),
                           getattr(b, t).drop("wall_ms", strict=False))


def test_a_grid_on_a_local_cluster_merges_to_the_unsharded_run(tmp_path):
    whole = drillsweep.grid(progress=False, **KW)
    with cluster() as c, distributed.Client(c) as client:
        r = dd.grid(client, shards=4, out=tmp_path / "map", **KW)
    assert r.manifest["status"] == "complete" and len(r.manifest["shards"]) == 4
    same(r, whole)
    with pytest.raises(ValueError, match="shards"):
        dd.grid(None, shards=0, out=tmp_path / "x", **KW)


def marked_shard(k: int, n: int, folder: str, kwargs: dict, marks: str) -> str:
    """A shard task that says it started (its process id), then runs."""
    Path(marks, f"started-{k}-{os.getpid()}").touch()
    r = drillsweep.grid(shard=(k, n), progress=False, **kwargs)
    r.write(folder, force=True)
    return folder


def test_a_worker_killed_mid_task_is_replaced_and_the_merge_is_unchanged(tmp_path):
    whole = drillsweep.grid(progress=False, **KW)
    marks = tmp_path / "marks"
    marks.mkdir()
    n = 3
    folders = [os.fspath(dd.shard_folder(tmp_path / "map", k, n)) for k in range(n)]
    with cluster() as c, distributed.Client(c) as client:
        futures = [client.submit(marked_shard, k, n, folders[k], KW, os.fspath(marks), pure=False)
                   for k in range(n)]
        # Wait for shard 0 to start (a condition the task creates), then
        # kill the process running it.
        deadline = time.monotonic() + 120
        while not list(marks.glob("started-0-*")):
            assert time.monotonic() < deadline, "shard 0 never started"
            time.sleep(0.005)
        pid = int(next(marks.glob("started-0-*")).name.rsplit("-", 1)[1])
        os.kill(pid, signal.SIGKILL)
        done = client.gather(futures)
    attempts = sorted(marks.glob("started-0-*"))
    assert len(attempts) >= 2, f"shard 0 ran {len(attempts)} time(s)"
    assert str(pid) in attempts[0].name or str(pid) in attempts[-1].name
    same(drillsweep.merge(done, out=tmp_path / "merged"), whole)
