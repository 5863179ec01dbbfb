"""Landmark events along a walk (``pdr events``): ``still``, ``turn_left`` /
``turn_right``, ``door`` (from a wrist), ``stand_up`` / ``sit_down`` (a phone in a
pocket), ``stairs_up`` / ``stairs_down`` (barometer); settings ``[events]``."""

from __future__ import annotations

from typing import Any, List, NamedTuple, Optional

from . import _pdr
from .recording import Recording
from .settings import Settings, native


class Event(NamedTuple):
    """An event: ``t`` on the phone's clock (s), its ``kind``, a ``confidence`` in 0.5-1."""

    t: float
    kind: str
    confidence: float


class Detected(NamedTuple):
    """What ``detect_events`` found: the events in time order, the watch's clock offset
    (watch = phone + offset, s; None without a watch) and, when it was estimated, its
    confidence; ``notes`` say what could not be detected and how the clock was set."""

    events: List[Event]
    watch_offset_s: Optional[float]
    offset_confidence: Optional[float]
    notes: List[str]


def detect_events(rec: Recording, *, settings: Optional[Settings] = None) -> Detected:
    """Every detector over a recording, as ``pdr events`` runs them (steps from the default
    pipeline; the watch's clock from ``settings`` ``events.watch_offset_s``, estimated when
    unset). The GIL is released."""
    events, offset, confidence, notes = _pdr.detect_events(rec._native, *native(settings))
    return Detected([Event(*e) for e in events], offset, confidence, notes)


class EventDetector:
    """The detectors sample by sample, in bounded memory, for an app: push the phone's
    accelerometer, gyroscope and pressure samples and the watch's gyroscope in time order
    (within a second or two of each other), and the steps a ``StepDetector`` finds (within
    10 s of their time). Each ``push_*`` returns the events it completed, which are not in
    time order (a still period is reported at its start, a door when its pause ends): sort
    them by ``t`` if you need order. ``wrist``: ``"watch"`` (the watch's clock is
    ``watch_offset`` s ahead of the phone's), ``"phone"`` (the phone is in the hand that
    opens doors) or ``"none"``; ``in_hand``: the phone is carried in a hand (no posture
    events)."""

    def __init__(
        self,
        settings: Optional[Settings] = None,
        *,
        wrist: str = "watch",
        watch_offset: float = 0.0,
        in_hand: bool = False,
    ):
        self._d = _pdr.EventDetector(*native(settings), wrist, float(watch_offset), bool(in_hand))

    def push_acc(self, t: float, acc: Any) -> List[Event]:
        return [Event(*e) for e in self._d.push_acc(float(t), [float(x) for x in acc])]

    def push_gyro(self, t: float, gyro: Any) -> List[Event]:
        return [Event(*e) for e in self._d.push_gyro(float(t), [float(x) for x in gyro])]

    def push_watch_gyro(self, t: float, gyro: Any) -> None:
        """A watch gyroscope sample, ``t`` on the watch's own clock."""
        self._d.push_watch_gyro(float(t), [float(x) for x in gyro])

    def push_pressure(self, t: float, hpa: float) -> List[Event]:
        return [Event(*e) for e in self._d.push_pressure(float(t), float(hpa))]

    def push_step(self, t: float) -> None:
        self._d.push_step(float(t))

    def finish(self) -> List[Event]:
        return [Event(*e) for e in self._d.finish()]
