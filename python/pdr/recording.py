"""Recordings as numpy arrays.

Inside pdr every unit is SI and fixed per sensor: accelerometer m/s² (with gravity),
gyroscope rad/s, magnetometer µT, pressure hPa, rotation vector a unit quaternion
(w, x, y, z; body → East-North-Up). Times are seconds on the recording's own clock. Body
axes are the phone's: x right, y to the top edge, z out of the screen.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _pdr

PathLike = Union[str, "os.PathLike[str]"]


class Stream:
    """One sensor's samples: ``t`` (N,) seconds and ``values`` (N, k) in ``unit``."""

    def __init__(self, kind: str, unit: str, columns: List[str], t: np.ndarray, values: np.ndarray):
        self.kind = kind
        self.unit = unit
        self.columns = columns
        self.t = t
        self.values = values

    def __len__(self) -> int:
        return len(self.t)

    @property
    def rate_hz(self) -> float:
        """The median sample rate (NaN with fewer than two samples)."""
        if len(self.t) < 2:
            return float("nan")
        dt = np.diff(self.t)
        dt = dt[dt > 0]
        return float(1.0 / np.median(dt)) if len(dt) else float("nan")

    def to_pandas(self):
        """A DataFrame indexed by ``t`` with one column per value (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.values, index=pd.Index(self.t, name="t"), columns=self.columns)

    def __repr__(self) -> str:
        return f"<Stream {self.kind}: {len(self)} samples × {len(self.columns)} ({self.unit}), {self.rate_hz:.0f} Hz>"


class Device:
    """A phone or a watch and its streams by kind (``device.streams["gyroscope"]``)."""

    def __init__(self, name: str, model: Optional[str], streams: Dict[str, Stream]):
        self.name = name
        self.model = model
        self.streams = streams

    def __repr__(self) -> str:
        return f"<Device {self.name}: {', '.join(self.streams)}>"


class Truth:
    """Ground truth where the recording has it (None otherwise): ``steps`` (N,) instants,
    ``waypoints`` (N, 3) rows of t, x, y (m, the map's frame) and ``waypoint_floors`` (N,)
    (NaN where the recording does not say), ``orientation`` (t (N,),
    q (N, 4) w, x, y, z body → ENU), ``distance_m``, ``events`` [(t, kind, confidence,
    device)]."""

    def __init__(self, d: Mapping[str, Any]):
        self.steps: Optional[np.ndarray] = d["steps"]
        self.waypoints: Optional[np.ndarray] = d["waypoints"]
        self.waypoint_floors: Optional[np.ndarray] = d["waypoint_floors"]
        self.orientation: Optional[Tuple[np.ndarray, np.ndarray]] = d["orientation"]
        self.distance_m: Optional[float] = d["distance_m"]
        self.events: Optional[List[Tuple[float, str, float, Optional[str]]]] = d["events"]

    def __repr__(self) -> str:
        have = [k for k in ("steps", "waypoints", "orientation", "distance_m", "events") if getattr(self, k) is not None]
        return f"<Truth: {', '.join(have) or 'none'}>"


class Recording:
    """A recording read by ``pdr.read`` or built by ``Recording.from_arrays``.

    ``streams`` maps each sensor kind to its first stream (the phone's before the watch's);
    ``devices`` has every device's streams. ``truth``, ``meta`` (walker height, carrying
    mode, reader keys such as the floor) and ``notes`` (what the reader assumed) as read.
    """

    def __init__(self, native: "_pdr.Recording"):
        self._native = native
        self.name: str = native.name
        self.source: str = native.source
        self.format: str = native.format
        self.notes: List[str] = native.notes
        self.meta: Dict[str, Any] = native.meta()
        self.truth = Truth(native.truth())
        self.devices: List[Device] = []
        for i, (name, model) in enumerate(native.devices()):
            streams = {}
            for kind, unit, columns, t, values in native.streams(i):
                streams.setdefault(kind, Stream(kind, unit, columns, t, values))
            self.devices.append(Device(name, model, streams))
        self.streams: Dict[str, Stream] = {}
        for d in self.devices:
            for k, s in d.streams.items():
                self.streams.setdefault(k, s)

    @classmethod
    def from_arrays(
        cls,
        accelerometer: Optional[Tuple[Any, Any]] = None,
        gyroscope: Optional[Tuple[Any, Any]] = None,
        magnetometer: Optional[Tuple[Any, Any]] = None,
        *,
        streams: Optional[Mapping[str, Tuple[Any, Any]]] = None,
        watch: Optional[Mapping[str, Tuple[Any, Any]]] = None,
        name: str = "arrays",
        steps: Any = None,
        waypoints: Any = None,
        distance_m: Optional[float] = None,
        height_m: Optional[float] = None,
        carrying_mode: Optional[str] = None,
    ) -> "Recording":
        """A recording from your own arrays, each sensor a ``(t, values)`` pair: t (N,)
        seconds, values (N, 3) in SI units (m/s² with gravity, rad/s, µT). ``streams``
        adds other kinds by name (``rotation_vector`` (N, 4), ``pressure`` (N, 1), ...),
        ``watch`` a second device. Ground truth: ``steps`` (N,) instants, ``waypoints``
        (N, 3) rows of t, x, y in metres. Raises ``InvalidArray`` for a wrong shape, a NaN
        or time going backwards."""
        phone: Dict[str, Tuple[Any, Any]] = {}
        for kind, pair in (("accelerometer", accelerometer), ("gyroscope", gyroscope), ("magnetometer", magnetometer)):
            if pair is not None:
                phone[kind] = pair
        phone.update(streams or {})
        devices = [("phone", _stream_list(phone))]
        if watch:
            devices.append(("watch", _stream_list(watch)))
        return cls(
            _pdr.from_arrays(
                name,
                devices,
                steps=None if steps is None else _vector(steps, "steps"),
                waypoints=None if waypoints is None else _matrix(waypoints, "waypoints"),
                distance_m=distance_m,
                height_m=height_m,
                carrying_mode=carrying_mode,
            )
        )

    def to_pandas(self, kind: Optional[str] = None):
        """One stream as a DataFrame (``kind``), or a dict of every stream's (needs pandas)."""
        if kind is not None:
            return self.streams[kind].to_pandas()
        return {k: s.to_pandas() for k, s in self.streams.items()}

    def __repr__(self) -> str:
        parts = [f"{k} {len(s)} @ {s.rate_hz:.0f} Hz" for k, s in self.streams.items()]
        return f"<pdr.Recording {self.name!r} ({self.format}): {', '.join(parts)}; {self.truth!r}>"


def _vector(a: Any, what: str) -> np.ndarray:
    from .errors import InvalidArray

    v = np.ascontiguousarray(a, dtype=np.float64)
    if v.ndim != 1:
        raise InvalidArray(f"{what}: expected a 1-D array, got shape {v.shape}")
    return v


def _matrix(a: Any, what: str, width: Optional[int] = None) -> np.ndarray:
    from .errors import InvalidArray

    v = np.ascontiguousarray(a, dtype=np.float64)
    if v.ndim == 1 and width == 1:
        v = v.reshape(-1, 1)
    if v.ndim != 2 or (width is not None and v.shape[1] != width):
        want = f"(N, {width})" if width else "(N, k)"
        raise InvalidArray(f"{what}: expected an array of shape {want}, got shape {v.shape}")
    return v


def _stream_list(streams: Mapping[str, Tuple[Any, Any]]):
    from .errors import InvalidArray

    out = []
    for kind, pair in streams.items():
        try:
            t, values = pair
        except (TypeError, ValueError):
            raise InvalidArray(f"{kind}: expected a (t, values) pair") from None
        width = 1 if kind in ("pressure", "step_counter") else None
        out.append((kind, _vector(t, f"{kind} t"), _matrix(values, kind, width)))
    return out


def read(path: PathLike, format: Optional[str] = None) -> Recording:
    """Reads a recording (file or folder) with pdr's readers. ``format`` None sniffs it
    (oxford, sle, senslogs, ilc, ipin, csv, folder, sensorlog, phyphox, sensorlogger). Raises
    ``ReadError`` (cannot open), ``BadInput`` (with ``path`` and ``line``)."""
    return Recording(_pdr.read(os.fspath(path), format))


def find_recordings(paths: Union[PathLike, Sequence[PathLike]]) -> List[str]:
    """The recordings under ``paths`` (files as given, folders searched), as the batch
    commands find them."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    return _pdr.find_recordings([os.fspath(p) for p in paths])


def simulate(out: PathLike, minutes: Optional[float] = None, seed: Optional[int] = None) -> str:
    """Simulates a walk on pdr's bundled office floor (phone + watch at 100/50 Hz, exact
    truth: steps, waypoints, door events) into the folder ``out`` with its map; read it
    with ``pdr.read(out)`` and track it with ``map="auto"``. Returns the folder."""
    return _pdr.simulate(os.fspath(out), minutes, seed)
