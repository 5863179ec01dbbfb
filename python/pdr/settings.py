"""Settings: every stage's settings, as in pdr's one settings file (docs/settings.md).

A ``Settings`` keeps the preset and what you set on top of it; the full values come from the
library, which checks every key and bound (``SettingsError`` otherwise)::

    s = pdr.Settings(filter={"particles": 1000, "seed": 3})
    s.filter.particles        # 1000
    s.steps.walk_std          # the default, m/s²
    s.filter.seed = 4         # checked at once
    pdr.Settings.from_toml("my-settings.toml")

Settings pickle (for Dask workers) and their ``repr`` evaluates back to an equal object.
"""

from __future__ import annotations

import copy
import json
import os
from typing import Any, Dict, Mapping, Tuple, Union

from . import _pdr

SECTIONS = ("steps", "length", "attitude", "heading", "filter", "events")


def _merge(base: Dict[str, Any], over: Mapping[str, Any]) -> Dict[str, Any]:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


class Section:
    """One table of the settings (``s.filter``): read and set its keys as attributes."""

    __slots__ = ("_owner", "_name")

    def __init__(self, owner: "Settings", name: str):
        object.__setattr__(self, "_owner", owner)
        object.__setattr__(self, "_name", name)

    def __getattr__(self, key: str) -> Any:
        values = self._owner._full[self._name]
        if key not in values:
            raise AttributeError(f"[{self._name}] has no key {key!r}; it has: {', '.join(values)}")
        return copy.deepcopy(values[key])

    def __setattr__(self, key: str, value: Any) -> None:
        self._owner._set({self._name: {key: value}})

    def __dir__(self):
        return list(self._owner._full[self._name])

    def to_dict(self) -> Dict[str, Any]:
        return copy.deepcopy(self._owner._full[self._name])

    def __repr__(self) -> str:
        return f"[{self._name}] {self._owner._full[self._name]!r}"


class Settings:
    """Every stage's settings: ``preset`` ("default" or "thesis") with tables on top.

    Each keyword is a table of the settings file (``steps``, ``length``, ``attitude``,
    ``heading``, ``filter``, ``events``) given as a dict of the keys to change.
    """

    def __init__(self, preset: str = "default", **sections: Mapping[str, Any]):
        from .errors import SettingsError

        unknown = [k for k in sections if k not in SECTIONS]
        if unknown:
            raise SettingsError(f"unknown settings table(s) {unknown}; the tables are {list(SECTIONS)}")
        over: Dict[str, Dict[str, Any]] = {}
        for name in SECTIONS:
            table = sections.get(name)
            if table:
                if not isinstance(table, Mapping):
                    raise SettingsError(f"{name}= wants a dict of keys to set, got {type(table).__name__}")
                over[name] = copy.deepcopy(dict(table))
        self._preset = preset
        self._over = over
        self._full = self._resolve(over)

    def _resolve(self, over: Mapping[str, Any]) -> Dict[str, Any]:
        return json.loads(_pdr.settings_resolve(self._preset, json.dumps(over)))

    def _set(self, over: Mapping[str, Any]) -> None:
        merged = _merge(self._over, over)
        self._full = self._resolve(merged)  # raises before anything changes
        self._over = merged

    def _native(self) -> Tuple[str, str]:
        return self._preset, json.dumps(self._over)

    def __getattr__(self, name: str) -> Section:
        if name in SECTIONS:
            return Section(self, name)
        raise AttributeError(name)

    def __dir__(self):
        return list(SECTIONS) + ["preset", "overrides", "to_dict", "replace", "from_toml", "from_toml_str"]

    @property
    def preset(self) -> str:
        return self._preset

    def overrides(self) -> Dict[str, Dict[str, Any]]:
        """What was set on top of the preset."""
        return copy.deepcopy(self._over)

    def to_dict(self) -> Dict[str, Dict[str, Any]]:
        """Every value of every table (None where a setting is unset, e.g. "auto")."""
        return copy.deepcopy(self._full)

    def replace(self, **sections: Mapping[str, Any]) -> "Settings":
        """A copy with these tables' keys changed (merged key by key)."""
        return Settings(self._preset, **_merge(self._over, sections))

    @classmethod
    def from_toml(cls, path: Union[str, "os.PathLike[str]"], preset: str = "default") -> "Settings":
        """A settings file (TOML; the format of ``pdr ... --settings FILE``)."""
        from .errors import ReadError

        try:
            with open(path, encoding="utf-8-sig") as f:
                text = f.read()
        except OSError as e:
            raise ReadError(f"{path}: {e.strerror or e}", str(path)) from e
        return cls.from_toml_str(text, preset, path=str(path))

    @classmethod
    def from_toml_str(cls, text: str, preset: str = "default", path: str = "<settings>") -> "Settings":
        over = json.loads(_pdr.settings_toml_overrides(text, path, preset))
        return cls(preset, **over)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Settings) and self._full == other._full

    def __hash__(self) -> int:
        return hash(json.dumps(self._full, sort_keys=True))

    def __repr__(self) -> str:
        parts = [] if self._preset == "default" else [f"preset={self._preset!r}"]
        parts += [f"{k}={self._over[k]!r}" for k in SECTIONS if k in self._over]
        return f"pdr.Settings({', '.join(parts)})"

    def __reduce__(self):
        return (_rebuild, (self._preset, self._over))


def _rebuild(preset: str, over: Dict[str, Any]) -> Settings:
    return Settings(preset, **over)


def native(settings: "Settings | None", **filter_keys: Any) -> Tuple[str, str]:
    """(preset, overrides JSON) for the native module, with the ``filter`` keys the call
    gave (seed=, particles=, ...) on top; None keys are left alone."""
    s = settings if settings is not None else Settings()
    if not isinstance(s, Settings):
        from .errors import SettingsError

        raise SettingsError(f"settings= wants a pdr.Settings, got {type(s).__name__}")
    extra = {k: v for k, v in filter_keys.items() if v is not None}
    if extra:
        s = s.replace(filter=extra)
    return s._native()
