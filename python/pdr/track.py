"""Tracking: the step-and-heading path and the particle filter on a floor plan.

Positions are metres in the map's frame (x east, y north for a plan with north up);
headings are azimuths in radians, clockwise from the map's north.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from . import _pdr
from .recording import PathLike, Recording
from .settings import Settings, native


class Map:
    """A floor plan (``pdr.load_map``): walls, free space and landmarks, in metres."""

    def __init__(self, native_map: "_pdr.Map"):
        self._native = native_map

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def bounds(self) -> Tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max), m."""
        return self._native.bounds

    def landmarks(self) -> List[Tuple[float, float, str]]:
        """(x, y, kind) of each landmark (doors, stairs, ...)."""
        return self._native.landmarks()

    def is_free(self, x: float, y: float) -> bool:
        """Whether (x, y) is walkable."""
        return self._native.is_free(float(x), float(y))

    def __repr__(self) -> str:
        x0, y0, x1, y1 = self.bounds
        return f"<pdr.Map {self.name!r}: {x1 - x0:.0f} × {y1 - y0:.0f} m, {len(self.landmarks())} landmarks>"


def load_map(spec: PathLike) -> Map:
    """A map spec (TOML: a floor-plan image scaled to metres, or vector polygons), a
    GeoJSON plan, or an ILC floor folder."""
    return Map(_pdr.load_map(os.fspath(spec)))


class Trajectory:
    """Poses as arrays: ``t`` (s), ``x``, ``y`` (m), ``heading`` (rad, clockwise from
    north), ``std`` (N, 2) the cloud's spread in x and y (NaN for dead reckoning),
    ``floor`` (NaN where unknown)."""

    def __init__(self, d: Dict[str, np.ndarray]):
        self.t = d["t"]
        self.x = d["x"]
        self.y = d["y"]
        self.heading = d["heading"]
        self.std = d["std"]
        self.floor = d["floor"]

    @property
    def xy(self) -> np.ndarray:
        """(N, 2) positions."""
        return np.column_stack([self.x, self.y])

    def position_at(self, t: Any) -> np.ndarray:
        """Positions interpolated linearly at times ``t`` (as the evaluation does)."""
        t = np.asarray(t, dtype=float)
        return np.stack([np.interp(t, self.t, self.x), np.interp(t, self.t, self.y)], axis=-1)

    def __len__(self) -> int:
        return len(self.t)

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame(
            {"x": self.x, "y": self.y, "heading": self.heading, "std_x": self.std[:, 0], "std_y": self.std[:, 1], "floor": self.floor},
            index=pd.Index(self.t, name="t"),
        )

    def __repr__(self) -> str:
        if not len(self):
            return "<Trajectory: empty>"
        return f"<Trajectory: {len(self)} poses, t {self.t[0]:.1f}–{self.t[-1]:.1f} s, ends at ({self.x[-1]:.1f}, {self.y[-1]:.1f}) m>"


class TrackResult:
    """What ``track`` produced: ``steps`` (t, length_m, heading arrays), ``shs`` the
    step-and-heading path, ``filter`` the particle filter's (with a map), ``smoothed``
    (with smoothing), ``best`` the one to report, ``events`` used, ``notes``, ``warnings``."""

    def __init__(self, d: Dict[str, Any]):
        self.steps_t: np.ndarray = d["steps_t"]
        self.steps_length: np.ndarray = d["steps_length"]
        self.steps_heading: np.ndarray = d["steps_heading"]
        self.shs = Trajectory(d["shs"])
        self.filter = None if d["filter"] is None else Trajectory(d["filter"])
        self.smoothed = None if d["smoothed"] is None else Trajectory(d["smoothed"])
        self.events: List[Tuple[float, str, float, Optional[str]]] = d["events"]
        self.notes: List[str] = d["notes"]
        self.warnings: List[str] = d["warnings"]

    @property
    def best(self) -> Trajectory:
        return self.smoothed or self.filter or self.shs

    def __repr__(self) -> str:
        return f"<TrackResult: {len(self.steps_t)} steps; best {self.best!r}>"


def _start_arg(start: Any) -> Optional[str]:
    """A start as the library parses it: a string, or (x, y) / (x, y, heading_deg)."""
    if start is None or isinstance(start, str):
        return start
    from .errors import SettingsError

    try:
        values = [float(v) for v in start]
    except (TypeError, ValueError):
        raise SettingsError(f"a start is a string or (x, y[, heading_deg]), got {start!r}") from None
    if len(values) not in (2, 3):
        raise SettingsError(f"a start is (x, y) or (x, y, heading_deg), got {len(values)} values")
    return ",".join(repr(v) for v in values)


def _map_arg(map: Union[None, str, "os.PathLike[str]", Map]):
    if map is None or isinstance(map, str):
        return map
    if isinstance(map, Map):
        return map._native
    return os.fspath(map)


def track(
    recording: Recording,
    map: Union[None, PathLike, Map] = None,
    *,
    start: Union[str, Sequence[float]] = "first-waypoint",
    settings: Optional[Settings] = None,
    seed: Optional[int] = None,
    particles: Optional[int] = None,
    smoothing: Optional[Union[str, int]] = None,
    events: Union[None, str, Sequence[Tuple[Any, ...]]] = None,
    height_m: Optional[float] = None,
    landmarks: Optional[PathLike] = None,
) -> TrackResult:
    """The whole chain on a recording, as ``pdr track`` runs it: steps, lengths, headings,
    the step-and-heading path, and on ``map`` (a ``Map``, a spec path, or ``"auto"`` for an
    ILC trace's own floor) the particle filter. ``start``: ``first-waypoint``, ``(x, y)``,
    ``(x, y, heading_deg)`` (or as a string ``"x,y"``) or ``anywhere``. ``seed``, ``particles`` and ``smoothing``
    (``"off"``, ``"all"`` or a lag in steps) set those ``[filter]`` keys; ``events``:
    ``"detect"``, ``"truth"``, a CSV log, or your own list of ``(t, kind)`` or
    ``(t, kind, confidence)`` (e.g. ``[(12.3, "door")]``, t on the recording's clock). The GIL is released while it runs."""
    if isinstance(smoothing, int):
        smoothing = {"lag": smoothing}
    pre, over = native(settings, seed=seed, particles=particles, smoothing=smoothing)
    event_list = None
    if events is not None and not isinstance(events, (str, os.PathLike)):
        event_list = [(float(e[0]), str(e[1]), float(e[2]) if len(e) > 2 else 1.0) for e in events]
        events = None
    d = _pdr.track(
        recording._native,
        _map_arg(map),
        _start_arg(start),
        pre,
        over,
        events=None if events is None else os.fspath(events),
        event_list=event_list,
        height_m=height_m,
        landmarks=None if landmarks is None else os.fspath(landmarks),
    )
    return TrackResult(d)


class PoseUpdate(NamedTuple):
    """A new pose: ``kind`` is dead_reckoned, filtered or smoothed."""

    kind: str
    t: float
    x: float
    y: float
    heading: float
    std: Optional[Tuple[float, float]]
    floor: Optional[int]


class StepUpdate(NamedTuple):
    """A new step with its length (m) and heading (rad), None where not known."""

    t: float
    length_m: Optional[float]
    heading: Optional[float]


class AttitudeUpdate(NamedTuple):
    t: float
    q: Tuple[float, float, float, float]


class ParticlesUpdate(NamedTuple):
    xy: np.ndarray


class FloorChangeUpdate(NamedTuple):
    """A floor change from the barometer: at ``t`` (the middle of the climb), ``floors``
    up (negative: down), the height change in metres, ``via`` "stairs" or "lift"."""

    t: float
    floors: int
    height_m: float
    via: Optional[str]


Update = Union[PoseUpdate, StepUpdate, AttitudeUpdate, ParticlesUpdate, FloorChangeUpdate]


def _updates(raw) -> List[Update]:
    out: List[Update] = []
    for u in raw:
        kind = u[0]
        if kind == "step":
            out.append(StepUpdate(*u[1:]))
        elif kind == "attitude":
            out.append(AttitudeUpdate(*u[1:]))
        elif kind == "particles":
            out.append(ParticlesUpdate(u[1]))
        elif kind == "floor_change":
            out.append(FloorChangeUpdate(*u[1:]))
        else:
            out.append(PoseUpdate(*u))
    return out


class Tracker:
    """The library's streaming tracker: push each sensor's samples in time order (any
    order across sensors, any rates); each push returns the updates now known (steps,
    dead-reckoned and, with a map, filtered poses). Memory stays bounded.

    ``start``: None (the origin), ``(x, y)``, ``(x, y, heading_deg)`` or ``"anywhere"``, at
    time ``t0`` (default: the first sample's time). ``six_axis=True``: no magnetometer
    will be pushed; the heading is relative to the start (with a map the filter learns the
    offset from the walls) and nothing waits for magnetometer samples. ``start_floor``:
    every pose carries a floor (with pressure samples and no start floor, from 0).
    ``building``: a building spec (TOML path): the particles walk on their floors' plans
    and change floor at its connectors when ``push_pressure`` shows a climb; ``map``
    defaults to the start floor's plan."""

    def __init__(
        self,
        settings: Optional[Settings] = None,
        map: Optional[Map] = None,
        *,
        start: Union[None, str, Sequence[float]] = None,
        t0: Optional[float] = None,
        height_m: Optional[float] = None,
        person: Optional[str] = None,
        carrying_mode: Optional[str] = None,
        attitude_updates: bool = False,
        snapshot: int = 0,
        six_axis: bool = False,
        start_floor: Optional[int] = None,
        building: Optional[PathLike] = None,
    ):
        pre, over = native(settings)
        if map is not None and not isinstance(map, Map):
            map = load_map(map)
        self._args = dict(
            map=None if map is None else map._native,
            start=_start_arg(start),
            height_m=height_m,
            person=person,
            carrying_mode=carrying_mode,
            attitude_updates=attitude_updates,
            snapshot=snapshot,
            six_axis=bool(six_axis),
            start_floor=None if start_floor is None else int(start_floor),
            building=None if building is None else os.fspath(building),
        )
        self._pre, self._over = pre, over
        self._t: Optional[_pdr.Tracker] = None
        # Built now when the start time is known (errors show at once); else at the first sample.
        if t0 is not None:
            self._build(float(t0))
        else:  # check the settings and start now all the same
            _pdr.Tracker(pre, over, t0=0.0, **self._args)

    def _build(self, t0: float) -> "_pdr.Tracker":
        self._t = _pdr.Tracker(self._pre, self._over, t0=t0, **self._args)
        return self._t

    def _get(self, t: float) -> "_pdr.Tracker":
        return self._t if self._t is not None else self._build(float(t))

    def push_accel(self, t: float, a: Any) -> List[Update]:
        """Accelerometer (m/s², with gravity)."""
        return _updates(self._get(t).push_accel(float(t), [float(x) for x in a]))

    def push_gyro(self, t: float, w: Any) -> List[Update]:
        """Gyroscope (rad/s)."""
        return _updates(self._get(t).push_gyro(float(t), [float(x) for x in w]))

    def push_mag(self, t: float, m: Any) -> List[Update]:
        """Magnetometer (µT)."""
        return _updates(self._get(t).push_mag(float(t), [float(x) for x in m]))

    def push_rotation(self, t: float, q: Any) -> List[Update]:
        """The phone's rotation vector (w, x, y, z), with heading source rotation-vector."""
        return _updates(self._get(t).push_rotation(float(t), [float(x) for x in q]))

    def push_pressure(self, t: float, hpa: float) -> List[Update]:
        """Barometer (hPa): the floor track; a change comes as a ``FloorChangeUpdate``."""
        return _updates(self._get(t).push_pressure(float(t), float(hpa)))

    def push_event(self, t: float, kind: str, confidence: float = 1.0) -> None:
        """A landmark event (e.g. "door") at ``t``: reweights the particles near the
        map's landmarks of that kind."""
        self._get(t).push_event(float(t), kind, float(confidence))

    def finish(self) -> List[Update]:
        """The end of the walk: pending updates (and the smoothed path, with smoothing)."""
        if self._t is None:
            return []
        return _updates(self._t.finish())

    def notes(self) -> List[str]:
        return [] if self._t is None else self._t.notes()
