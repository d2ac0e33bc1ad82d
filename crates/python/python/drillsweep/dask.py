"""A study fanned out over a Dask cluster: one task per shard, merged.

``pip install ./crates/python[dask]`` installs ``distributed``; the core
package never imports it. The same code runs on a ``LocalCluster`` and on a
scheduler's address::

    from dask.distributed import Client, LocalCluster
    import drillsweep.dask as dd

    with LocalCluster(n_workers=4, threads_per_worker=1) as cluster, Client(cluster) as client:
        r = dd.grid(client, shards=8, out="results/map", rpm=(40, 200, 17), wob_klbf=(2, 20, 10),
                    depth_m=1800, kc_n_per_m=1.09e7, census=16)

Each task runs :func:`drillsweep.grid` (or :func:`drillsweep.run`) with
``shard=(k, n)`` and writes its shard's folder under ``out`` (replacing what
a killed attempt left); the folders are then merged into ``out`` with
:func:`drillsweep.merge`, which refuses a missing shard or a case twice.
A task lost with its worker is run again by Dask on another (the
scheduler's ``allowed-failures``); ``retries`` re-runs one that raised.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable, List, Optional, Union

import drillsweep

__all__ = ["grid", "run", "shard_folder"]


def shard_folder(out: Union[str, os.PathLike], k: int, n: int) -> Path:
    """Where shard ``k`` of ``n`` is written: ``out/shards/shard-K-of-N``."""
    return Path(out) / "shards" / f"shard-{k}-of-{n}"


def _grid_shard(k: int, n: int, folder: str, kwargs: dict) -> str:
    r = drillsweep.grid(shard=(k, n), progress=False, **kwargs)
    r.write(folder, force=True)
    return folder


def _run_shard(k: int, n: int, folder: str, spec: str, kwargs: dict) -> str:
    r = drillsweep.run(spec, shard=(k, n), progress=False, **kwargs)
    r.write(folder, force=True)
    return folder


def _fan_out(client: Any, shards: int, out: Union[str, os.PathLike], task: Callable[..., str],
             args: tuple, retries: int, force: bool) -> "drillsweep.Result":
    if not (isinstance(shards, int) and not isinstance(shards, bool) and shards >= 1):
        raise ValueError(f"shards={shards!r}: expected a whole number >= 1")
    futures = [
        client.submit(task, k, shards, os.fspath(shard_folder(out, k, shards)), *args,
                      key=f"drillsweep-shard-{k}-of-{shards}-{os.fspath(out)}", retries=retries, pure=False)
        for k in range(shards)
    ]
    folders: List[str] = client.gather(futures)
    return drillsweep.merge(folders, out=out, force=force)


def grid(client: Any, *, shards: int, out: Union[str, os.PathLike], retries: int = 2,
         force: bool = False, **kwargs: Any) -> "drillsweep.Result":
    """:func:`drillsweep.grid` in ``shards`` tasks on ``client`` (a
    ``dask.distributed.Client``), merged into the folder ``out``; the keyword
    arguments are the grid's."""
    return _fan_out(client, shards, out, _grid_shard, (kwargs,), retries, force)


def run(client: Any, spec: Union[str, os.PathLike], *, shards: int, out: Union[str, os.PathLike],
        retries: int = 2, force: bool = False, **kwargs: Any) -> "drillsweep.Result":
    """:func:`drillsweep.run` of a sweep spec in ``shards`` tasks, merged
    into ``out`` (a shard takes no ``[envelope]``)."""
    return _fan_out(client, shards, out, _run_shard, (os.fspath(spec), kwargs), retries, force)
