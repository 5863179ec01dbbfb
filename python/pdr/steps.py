"""Step detection (Salvi et al. 2018's windowed peak detector, settings ``[steps]``)."""

from __future__ import annotations

from typing import Any, List, NamedTuple, Optional, Union

import numpy as np

from . import _pdr
from .recording import Recording, _matrix, _vector
from .settings import Settings, native


class Step(NamedTuple):
    """A step: ``t`` the instant of its peak (s), ``frequency_hz`` 1 / interval to the
    previous step (None after a pause), ``acc_range`` Amax − Amin of the filtered
    magnitude within the step (m/s², Weinberg's term)."""

    t: float
    frequency_hz: Optional[float]
    acc_range: float


class Steps(NamedTuple):
    """Steps as arrays: ``t``, ``frequency_hz`` (NaN after a pause), ``acc_range``."""

    t: np.ndarray
    frequency_hz: np.ndarray
    acc_range: np.ndarray

    def __len__(self) -> int:  # type: ignore[override]
        return len(self.t)


class StepDetector:
    """The detector sample by sample: ``push(t, acc)`` returns the steps it confirmed
    (a step is known ~0.4 s after its peak), ``finish()`` the pending ones."""

    def __init__(self, settings: Optional[Settings] = None):
        self._d = _pdr.StepDetector(*native(settings))

    def push(self, t: float, acc: Any) -> List[Step]:
        return [Step(*s) for s in self._d.push(float(t), [float(x) for x in acc])]

    def push_gyro(self, t: float, gyro: Any) -> None:
        """A gyroscope sample (rad/s) for the handling gate, in time order with ``push``."""
        self._d.push_gyro(float(t), [float(x) for x in gyro])

    def finish(self) -> List[Step]:
        return [Step(*s) for s in self._d.finish()]


def detect_steps(
    t: Union[Any, Recording],
    acc: Any = None,
    *,
    gyro_t: Any = None,
    gyro: Any = None,
    settings: Optional[Settings] = None,
) -> Steps:
    """The steps in accelerometer arrays (``t`` (N,) s, ``acc`` (N, 3) m/s²), or in a
    recording (its accelerometer, as ``pdr steps`` finds them). With a gyroscope
    (``gyro_t`` (M,) s, ``gyro`` (M, 3) rad/s; a recording's own is used) the handling gate
    drops peaks while the phone is waved or fiddled with rather than walked with. The GIL
    is released."""
    if isinstance(t, Recording):
        return Steps(*_pdr.recording_steps(t._native, *native(settings)))
    if acc is None:
        from .errors import InvalidArray

        raise InvalidArray("detect_steps wants a Recording, or arrays t and acc")
    g = (None, None)
    if gyro_t is not None or gyro is not None:
        g = (_vector(gyro_t, "gyro_t"), _matrix(gyro, "gyro", 3))
    return Steps(*_pdr.detect_steps(_vector(t, "t"), _matrix(acc, "acc", 3), *native(settings), *g))
