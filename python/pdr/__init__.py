"""pdr: pedestrian dead reckoning on floor plans, from the sensors people carry.

The Python face of the pdr library (Rust): numpy arrays in and out, SI units inside
(seconds, m/s², rad/s, µT, metres). A recording to a trajectory::

    import pdr
    rec = pdr.read("walk.txt.gz")                 # any format pdr reads
    rec.streams["gyroscope"].values               # (N, 3) rad/s
    q = pdr.estimate_attitude(t, gyr, acc, mag)   # (N, 4) w, x, y, z body → ENU
    run = pdr.track(rec, map="auto")              # steps, headings, particle filter
    run.best.to_pandas()
    pdr.evaluate_track(["site1/"], map="auto")    # the statistics of `pdr eval track --json`

Streaming: ``AttitudeFilter``, ``StepDetector``, ``EventDetector``, ``Tracker``. Batch on a Dask cluster:
``pdr.batch.evaluate(paths, map=..., client=client)``.
"""

from . import _pdr, batch
from .attitude import Attitude, AttitudeFilter, attitude, attitude_error, estimate_attitude
from .errors import BadInput, InvalidArray, MissingSensor, NoTruth, PdrError, ReadError, SettingsError
from .evaluate import evaluate_steps, evaluate_track, fit_steps
from .events import Detected, Event, EventDetector, detect_events
from .recording import Device, Recording, Stream, Truth, find_recordings, read, simulate
from .settings import Settings
from .steps import Step, StepDetector, Steps, detect_steps
from .track import (
    AttitudeUpdate,
    Map,
    ParticlesUpdate,
    FloorChangeUpdate,
    PoseUpdate,
    StepUpdate,
    Tracker,
    TrackResult,
    Trajectory,
    load_map,
    track,
)

__version__ = _pdr.__version__

__all__ = [
    "Attitude",
    "AttitudeFilter",
    "AttitudeUpdate",
    "BadInput",
    "Detected",
    "Device",
    "Event",
    "EventDetector",
    "InvalidArray",
    "Map",
    "MissingSensor",
    "NoTruth",
    "ParticlesUpdate",
    "FloorChangeUpdate",
    "PdrError",
    "PoseUpdate",
    "ReadError",
    "Recording",
    "Settings",
    "SettingsError",
    "Step",
    "StepDetector",
    "StepUpdate",
    "Steps",
    "Stream",
    "TrackResult",
    "Tracker",
    "Trajectory",
    "Truth",
    "attitude",
    "attitude_error",
    "batch",
    "detect_events",
    "detect_steps",
    "estimate_attitude",
    "evaluate_steps",
    "evaluate_track",
    "find_recordings",
    "fit_steps",
    "load_map",
    "read",
    "simulate",
    "track",
]
