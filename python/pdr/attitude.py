"""The attitude filter (Kok, Hol & Schön 2017 quaternion EKF, pdr's settings ``[attitude]``).

Quaternions are (w, x, y, z), Hamilton, body → East-North-Up with magnetic north; the body
is the phone's sensor frame (x right, y top edge, z out of the screen).
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional

import numpy as np

from . import _pdr
from .recording import Recording, _matrix, _vector
from .settings import Settings, native


class AttitudeFilter:
    """The filter sample by sample. Give each sensor's samples in time order (any order
    across sensors; at equal times the gyroscope first); any sensor may be absent from a
    call. ``quaternion`` is None while the filter initialises (the first ~0.5 s, averaging
    the accelerometer and magnetometer; without a magnetometer it waits 1 s more for one,
    then starts six-axis, the heading relative to the start; ``six_axis()`` says at once
    that none will come)::

        f = pdr.AttitudeFilter()
        f.update_gyro(t, w)        # rad/s
        f.update_accel(t, a)       # m/s², with gravity; False when gated out
        f.update_mag(t, m)         # µT; False when gated or rejected
        f.quaternion               # np.array([w, x, y, z]) or None
    """

    def __init__(self, settings: Optional[Settings] = None):
        self._f = _pdr.AttitudeFilter(*native(settings))

    def six_axis(self) -> None:
        """No magnetometer samples will come: start from gravity alone (the heading
        relative to the start, drifting with the gyroscope's bias) once the window is full."""
        self._f.six_axis()

    def update_gyro(self, t: float, w: Any) -> None:
        """Time update with an angular rate (rad/s, body axes) at ``t`` s."""
        self._f.update_gyro(float(t), [float(x) for x in w])

    def update_accel(self, t: float, a: Any) -> bool:
        """Measurement update with a specific force (m/s², with gravity); False when the
        sample was gated out (its magnitude far from gravity: the phone accelerating)."""
        return self._f.update_accel(float(t), [float(x) for x in a])

    def update_mag(self, t: float, m: Any) -> bool:
        """Measurement update with a magnetic field (µT); False when gated (magnitude or
        dip off the reference: a disturbance) or rejected (disagrees with the gyroscope)."""
        return self._f.update_mag(float(t), [float(x) for x in m])

    @property
    def quaternion(self) -> Optional[np.ndarray]:
        q = self._f.quaternion
        return None if q is None else np.array(q)

    @property
    def initialising(self) -> bool:
        return self._f.initialising

    @property
    def accel_gated(self) -> bool:
        """The last accelerometer sample was gated out."""
        return self._f.accel_gated

    @property
    def mag_gated(self) -> bool:
        """The last magnetometer sample was gated (magnitude or dip)."""
        return self._f.mag_gated

    @property
    def mag_rejected(self) -> bool:
        """The last magnetometer sample was rejected by the innovation gate."""
        return self._f.mag_rejected

    def stats(self) -> Dict[str, int]:
        """Counts: gyro_updates, acc_updates, acc_gated, mag_updates, mag_gated, mag_rejected;
        flags: relative_heading (six-axis so far), mag_aligned (a late magnetometer turned
        the heading to magnetic north)."""
        return self._f.stats()


def estimate_attitude(
    t: Any,
    gyr: Any,
    acc: Any,
    mag: Any = None,
    *,
    t_acc: Any = None,
    t_mag: Any = None,
    settings: Optional[Settings] = None,
) -> np.ndarray:
    """The attitude after every gyroscope sample: (N, 4) rows of w, x, y, z aligned with
    ``t``, smoothed over the whole arrays (the filter run backward too; settings
    ``attitude.smooth_heading``, on by default; off: the forward filter's, NaN rows while
    it initialises, as ``AttitudeFilter`` streams them). ``gyr`` (N, 3) rad/s; ``acc`` and
    ``mag`` (m/s², µT) on the same times as ``t`` unless ``t_acc`` / ``t_mag`` give theirs.
    Without ``mag`` (None) the filter runs on six axes: tilt from gravity, the heading
    relative to the start (0 where the phone's top edge pointed; its back when upright)
    and drifting with the gyroscope's bias. The GIL is released while it runs."""
    t = _vector(t, "t")
    tg = t
    ta = tg if t_acc is None else _vector(t_acc, "t_acc")
    if mag is None:
        tm, mag = np.empty(0), np.empty((0, 3))
    else:
        tm = tg if t_mag is None else _vector(t_mag, "t_mag")
    _, q, _ = _pdr.estimate_attitude(
        tg,
        _matrix(gyr, "gyr", 3),
        ta,
        _matrix(acc, "acc", 3),
        tm,
        _matrix(mag, "mag", 3),
        *native(settings),
    )
    return q


class Attitude:
    """A recording's attitude: ``t`` (N,) and ``q`` (N, 4) w, x, y, z per filter state."""

    def __init__(self, t: np.ndarray, q: np.ndarray, notes: List[str], stats: Dict[str, int]):
        self.t, self.q, self.notes, self.stats = t, q, notes, stats

    def euler_deg(self) -> np.ndarray:
        """(N, 3) yaw, pitch, roll in degrees (ZYX; yaw about Up from East,
        counter-clockwise), as ``pdr attitude --euler`` writes them."""
        w, x, y, z = self.q.T
        roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
        pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1, 1))
        yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        return np.degrees(np.column_stack([yaw, pitch, roll]))

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame(self.q, index=pd.Index(self.t, name="t"), columns=["qw", "qx", "qy", "qz"])

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        return f"<Attitude: {len(self)} states>"


def attitude(recording: Recording, settings: Optional[Settings] = None) -> Attitude:
    """The attitude of a recording exactly as ``pdr attitude`` computes it (the platform's
    corrected streams, magnetic north)."""
    t, q, notes, stats = _pdr.recording_attitude(recording._native, *native(settings))
    return Attitude(t, q, notes, stats)


def attitude_error(
    recording: Recording, t: Any, q: Any, *, skip_s: float = 5.0, declination_deg: float = 0.0
) -> Dict[str, Any]:
    """Any attitude track (``t`` (N,), ``q`` (N, 4) w, x, y, z body → ENU: pdr's, or another
    filter's) against the recording's reference orientation, scored as ``pdr eval attitude``
    scores pdr's: the estimate slerped at each reference frame from ``skip_s`` after the
    start, ``angle_deg`` the total angle error and ``yaw_deg`` the heading error, each with
    n, mean, median, rmse, p75, p90, max. ``declination_deg`` turns a magnetic-north
    estimate to a true-north reference."""
    import json

    text = _pdr.attitude_error(recording._native, _vector(t, "t"), _matrix(q, "q", 4), skip_s, declination_deg)
    return json.loads(text)
