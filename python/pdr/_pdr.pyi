"""The native module (Rust, PyO3). Use the documented API in ``pdr`` instead: these take
contiguous float64 arrays (the Python layer converts) and settings as (preset, overrides
JSON). Units: seconds, m/s² (with gravity), rad/s, µT, metres; quaternions w, x, y, z,
body → East-North-Up."""

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
Event = Tuple[float, str, float, Optional[str]]

__version__: str

class Recording:
    name: str
    source: str
    format: str
    notes: List[str]
    def devices(self) -> List[Tuple[str, Optional[str]]]: ...
    def streams(self, i: int) -> List[Tuple[str, str, List[str], F64, F64]]: ...
    def meta(self) -> Dict[str, Any]: ...
    def truth(self) -> Dict[str, Any]: ...

def read(path: str, format: Optional[str] = None) -> Recording: ...
def find_recordings(paths: Sequence[str]) -> List[str]: ...
def from_arrays(
    name: str,
    devices: Sequence[Tuple[str, Sequence[Tuple[str, F64, F64]]]],
    steps: Optional[F64] = None,
    waypoints: Optional[F64] = None,
    distance_m: Optional[float] = None,
    height_m: Optional[float] = None,
    carrying_mode: Optional[str] = None,
) -> Recording: ...
def simulate(out: str, minutes: Optional[float] = None, seed: Optional[int] = None) -> str: ...
def settings_resolve(preset: str, overrides: str, eval: bool = False) -> str: ...
def settings_toml_overrides(text: str, path: str, preset: str) -> str: ...

class AttitudeFilter:
    quaternion: Optional[Tuple[float, float, float, float]]
    initialising: bool
    accel_gated: bool
    mag_gated: bool
    mag_rejected: bool
    def __init__(self, preset: str, overrides: str) -> None: ...
    def six_axis(self) -> None: ...
    def update_gyro(self, t: float, w: Sequence[float]) -> None: ...
    def update_accel(self, t: float, a: Sequence[float]) -> bool: ...
    def update_mag(self, t: float, m: Sequence[float]) -> bool: ...
    def stats(self) -> Dict[str, int]: ...

def estimate_attitude(
    t_gyr: F64, gyr: F64, t_acc: F64, acc: F64, t_mag: F64, mag: F64, preset: str, overrides: str
) -> Tuple[F64, F64, Dict[str, int]]: ...
def recording_attitude(rec: Recording, preset: str, overrides: str) -> Tuple[F64, F64, List[str], Dict[str, int]]: ...

class StepDetector:
    def __init__(self, preset: str, overrides: str) -> None: ...
    def push(self, t: float, acc: Sequence[float]) -> List[Tuple[float, Optional[float], float]]: ...
    def push_gyro(self, t: float, gyro: Sequence[float]) -> None: ...
    def finish(self) -> List[Tuple[float, Optional[float], float]]: ...

def detect_steps(
    t: F64, acc: F64, preset: str, overrides: str, gyro_t: Optional[F64] = None, gyro: Optional[F64] = None
) -> Tuple[F64, F64, F64]: ...
def recording_steps(rec: Recording, preset: str, overrides: str) -> Tuple[F64, F64, F64]: ...

EventTuple = Tuple[float, str, float]

class EventDetector:
    def __init__(self, preset: str, overrides: str, wrist: str, watch_offset: float, in_hand: bool) -> None: ...
    def push_acc(self, t: float, acc: Sequence[float]) -> List[EventTuple]: ...
    def push_gyro(self, t: float, gyro: Sequence[float]) -> List[EventTuple]: ...
    def push_watch_gyro(self, t: float, gyro: Sequence[float]) -> None: ...
    def push_pressure(self, t: float, hpa: float) -> List[EventTuple]: ...
    def push_step(self, t: float) -> None: ...
    def finish(self) -> List[EventTuple]: ...

def detect_events(
    rec: Recording, preset: str, overrides: str
) -> Tuple[List[EventTuple], Optional[float], Optional[float], List[str]]: ...

class Map:
    name: str
    bounds: Tuple[float, float, float, float]
    def landmarks(self) -> List[Tuple[float, float, str]]: ...
    def is_free(self, x: float, y: float) -> bool: ...

def load_map(spec: str) -> Map: ...
def track(
    rec: Recording,
    map: Any,
    start: str,
    preset: str,
    overrides: str,
    events: Optional[str] = None,
    height_m: Optional[float] = None,
    landmarks: Optional[str] = None,
    event_list: Optional[Sequence[Tuple[float, str, float]]] = None,
) -> Dict[str, Any]: ...

class Tracker:
    def __init__(
        self,
        preset: str,
        overrides: str,
        map: Optional[Map] = None,
        start: Optional[str] = None,
        t0: float = 0.0,
        height_m: Optional[float] = None,
        person: Optional[str] = None,
        carrying_mode: Optional[str] = None,
        attitude_updates: bool = False,
        snapshot: int = 0,
        six_axis: bool = False,
        start_floor: Optional[int] = None,
        building: Optional[str] = None,
    ) -> None: ...
    def push_accel(self, t: float, a: Sequence[float]) -> List[Tuple[Any, ...]]: ...
    def push_gyro(self, t: float, w: Sequence[float]) -> List[Tuple[Any, ...]]: ...
    def push_mag(self, t: float, m: Sequence[float]) -> List[Tuple[Any, ...]]: ...
    def push_rotation(self, t: float, q: Sequence[float]) -> List[Tuple[Any, ...]]: ...
    def push_pressure(self, t: float, hpa: float) -> List[Tuple[Any, ...]]: ...
    def push_event(self, t: float, kind: str, confidence: float = 1.0) -> None: ...
    def finish(self) -> List[Tuple[Any, ...]]: ...
    def notes(self) -> List[str]: ...

def evaluate_track(
    paths: Sequence[str],
    map: Optional[str],
    start: str,
    preset: str,
    overrides: str,
    events: Optional[str] = None,
    height_m: Optional[float] = None,
    format: Optional[str] = None,
    threads: int = 0,
) -> str: ...
def score_track(
    path: str,
    map: Optional[str],
    start: str,
    preset: str,
    overrides: str,
    events: Optional[str] = None,
    height_m: Optional[float] = None,
    format: Optional[str] = None,
) -> Tuple[str, str]: ...
def pool_track(paths: Sequence[str], results: Sequence[Tuple[str, str]]) -> str: ...
def evaluate_steps(
    paths: Sequence[str],
    preset: str,
    overrides: str,
    tolerance_s: float = 0.2,
    debounce_s: float = 0.0,
    format: Optional[str] = None,
    threads: int = 0,
) -> str: ...
def fit_steps(
    paths: Sequence[str],
    model: str,
    preset: str,
    overrides: str,
    per_person: bool = False,
    height_m: Optional[float] = None,
    format: Optional[str] = None,
    threads: int = 0,
) -> str: ...
def attitude_error(rec: Recording, t: F64, q: F64, skip_s: float = 5.0, declination_deg: float = 0.0) -> str: ...
