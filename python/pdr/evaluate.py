"""Evaluation over many recordings: the same statistics, as the same JSON, as the CLI's
``pdr eval track --json`` and ``pdr eval steps --json``."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Optional, Sequence, Union

from . import _pdr
from .recording import PathLike
from .settings import Settings, native


def _paths(paths: Union[PathLike, Sequence[PathLike]]):
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    return [os.fspath(p) for p in paths]


def evaluate_track(
    paths: Union[PathLike, Sequence[PathLike]],
    map: Optional[PathLike] = None,
    *,
    start: str = "first-waypoint",
    settings: Optional[Settings] = None,
    events: Optional[str] = None,
    height_m: Optional[float] = None,
    format: Optional[str] = None,
    threads: int = 0,
) -> Dict[str, Any]:
    """``pdr eval track --json`` (``--map MAP``, or ``--no-map`` with ``map=None``) over
    files or folders, on ``threads`` threads (0: every core) with the GIL released. The
    default smoothing is the whole walk, as the CLI's. Returns ``recordings`` (per
    recording), ``pooled`` ({method: {group: stats}}), ``failed``, ``skipped``."""
    pre, over = native(settings)
    text = _pdr.evaluate_track(
        _paths(paths), None if map is None else os.fspath(map), start, pre, over, events, height_m, format, threads
    )
    return json.loads(text)


def evaluate_steps(
    paths: Union[PathLike, Sequence[PathLike]],
    *,
    settings: Optional[Settings] = None,
    tolerance_s: float = 0.2,
    truth_debounce_s: float = 0.0,
    format: Optional[str] = None,
    threads: int = 0,
) -> Dict[str, Any]:
    """``pdr eval steps --json``: detected against true steps, matched within
    ``tolerance_s``; per recording, a summary and per carrying mode."""
    pre, over = native(settings)
    return json.loads(_pdr.evaluate_steps(_paths(paths), pre, over, tolerance_s, truth_debounce_s, format, threads))


def fit_steps(
    paths: Union[PathLike, Sequence[PathLike]],
    *,
    model: str = "tian",
    height_m: Optional[float] = None,
    per_person: bool = False,
    settings: Optional[Settings] = None,
    format: Optional[str] = None,
    threads: int = 0,
) -> Dict[str, Any]:
    """``pdr fit-steps --json``: a step-length model (``constant``, ``tian``, ``power`` or
    ``weinberg``) fitted by least squares on walks of known length: the distance a recording
    states, else the straight lines between its consecutive waypoints on one floor (an IPIN
    logfile's POSI, an ILC trace) over the steps between them. ``height_m`` is for walks
    that state no height. Returns the profile (``model``, ``k``, ``alpha``, ``walks``,
    ``residual_rms_m``, ``mean_abs_error_pct``, ``per_person``) with ``failed`` and
    ``skipped``; use it with ``Settings(length={"model": p["model"], "k": p["k"],
    "alpha": p["alpha"]})``."""
    pre, over = native(settings)
    out = json.loads(_pdr.fit_steps(_paths(paths), model, pre, over, per_person, height_m, format, threads))
    out.setdefault("alpha", 0.5)  # the CLI's JSON leaves out Tian's exponent
    return out
