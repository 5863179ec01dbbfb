"""Batch evaluation on local threads or a Dask cluster.

With no client the recordings run on this machine's threads (the library's, the GIL
released). With a ``dask.distributed.Client`` each recording is one task: the workers read
their own files (the paths must be valid on them) and get the settings pickled; the
scores come back and are pooled here into the statistics ``pdr eval track --json`` prints,
to the last bit::

    from dask.distributed import Client
    client = Client("tcp://scheduler:8786")          # or Client(LocalCluster(...))
    result = pdr.batch.evaluate(["site1/"], map="auto", client=client)
    result["pooled"]["filter"]["all"]["p75"]

    # a setting over a grid: one task per (value, recording), pooled per value
    sweep = pdr.batch.sweep(["site1/"], {"filter.heading_sd_deg": [2, 4, 8]}, map="auto", client=client)
"""

from __future__ import annotations

import itertools
import json
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _pdr
from .evaluate import _paths, evaluate_track
from .recording import PathLike
from .settings import Settings, native


def score_one(
    path: str,
    map: Optional[str],
    settings: Optional[Settings],
    start: str = "first-waypoint",
    events: Optional[str] = None,
    height_m: Optional[float] = None,
    format: Optional[str] = None,
) -> Tuple[str, str]:
    """One recording's score (a task): ``("ok", score)``, or ``("failed" | "skipped",
    message)``. Pool them with ``pool``."""
    pre, over = native(settings)
    return _pdr.score_track(path, map, start, pre, over, events, height_m, format)


def pool(paths: Sequence[str], results: Sequence[Tuple[str, str]]) -> Dict[str, Any]:
    """``score_one`` results, in the order of ``paths``, as ``pdr eval track --json``."""
    return json.loads(_pdr.pool_track(list(paths), list(results)))


def evaluate(
    paths: Union[PathLike, Sequence[PathLike]],
    map: Optional[PathLike] = None,
    settings: Optional[Settings] = None,
    client: Any = None,
    *,
    start: str = "first-waypoint",
    events: Optional[str] = None,
    height_m: Optional[float] = None,
    format: Optional[str] = None,
) -> Dict[str, Any]:
    """``pdr eval track --json`` over ``paths``: on local threads, or one Dask task per
    recording when ``client`` is a ``dask.distributed.Client``."""
    if client is None:
        return evaluate_track(paths, map, start=start, settings=settings, events=events, height_m=height_m, format=format)
    files = _pdr.find_recordings(_paths(paths))
    m = None if map is None else os.fspath(map)
    futures = client.map(
        score_one, files, map=m, settings=settings, start=start, events=events, height_m=height_m, format=format, pure=False
    )
    return pool(files, client.gather(futures))


def _grid(grid: Mapping[str, Sequence[Any]]) -> List[Dict[str, Dict[str, Any]]]:
    from .errors import SettingsError

    keys = list(grid)
    for k in keys:
        if k.count(".") != 1:
            raise SettingsError(f"grid keys are table.key (e.g. filter.particles), got {k!r}")
    out = []
    for values in itertools.product(*(grid[k] for k in keys)):
        over: Dict[str, Dict[str, Any]] = {}
        for k, v in zip(keys, values):
            table, key = k.split(".")
            over.setdefault(table, {})[key] = v
        out.append(over)
    return out


def sweep(
    paths: Union[PathLike, Sequence[PathLike]],
    grid: Mapping[str, Sequence[Any]],
    map: Optional[PathLike] = None,
    settings: Optional[Settings] = None,
    client: Any = None,
    **kw: Any,
) -> List[Tuple[Settings, Dict[str, Any]]]:
    """Every combination of ``grid`` ({"table.key": [values]}) on top of ``settings``,
    evaluated over ``paths``: [(settings, result)] in grid order. With a client, all
    (combination, recording) tasks are submitted at once."""
    base = settings if settings is not None else Settings()
    combos = [base.replace(**over) for over in _grid(grid)]
    if client is None:
        return [(s, evaluate(paths, map, s, **kw)) for s in combos]
    files = _pdr.find_recordings(_paths(paths))
    m = None if map is None else os.fspath(map)
    futures = [client.map(score_one, files, map=m, settings=s, pure=False, **kw) for s in combos]
    return [(s, pool(files, client.gather(f))) for s, f in zip(combos, futures)]
