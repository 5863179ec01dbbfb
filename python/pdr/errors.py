"""The exceptions pdr raises. Each carries ``path`` and ``line`` where pdr knows them, so a
notebook can point at the line of the file that was wrong."""

from __future__ import annotations

from typing import Optional


class PdrError(Exception):
    """Base of every pdr error."""

    def __init__(self, message: str, path: Optional[str] = None, line: Optional[int] = None):
        super().__init__(message)
        self.path = path
        self.line = line

    def __reduce__(self):  # picklable (Dask sends errors between processes)
        return (type(self), (str(self), self.path, self.line))


class BadInput(PdrError, ValueError):
    """A file is not what its format says (``path`` and, for a bad line, ``line``)."""


class ReadError(PdrError, OSError):
    """The operating system could not read a file (missing, permissions, ...)."""


class MissingSensor(PdrError, LookupError):
    """A stage needs a sensor stream the recording does not have."""


class NoTruth(PdrError, LookupError):
    """An evaluation needs ground truth the recording does not have."""


class SettingsError(PdrError, ValueError):
    """A setting is unknown or out of its bounds, or the arguments cannot run together."""


class InvalidArray(PdrError, ValueError):
    """An array passed in has the wrong shape, a NaN or infinity, or time going backwards."""


__all__ = [
    "PdrError",
    "BadInput",
    "ReadError",
    "MissingSensor",
    "NoTruth",
    "SettingsError",
    "InvalidArray",
]
