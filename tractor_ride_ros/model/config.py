"""Typed access to YAML mappings that names the file and key in every refusal.

Loaders of vehicles, scenarios and roads read their fields through :class:`Section`, so that a
missing key, a wrong type or an out-of-range number always produces a :class:`ConfigError` such
as ``config/tractor_3axle.yaml: axles[1].tire_stiffness_n_per_m: must be positive, got -3.0``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml

from tractor_ride_ros.model.errors import ConfigError

_MISSING: Any = object()


def not_utf8(error: UnicodeDecodeError) -> str:
    """Why a file's bytes are not UTF-8 text, and where (for a message that names the file)."""
    return f"not UTF-8 text: {error.reason} at byte {error.start}"


def load_yaml(path: str | Path) -> Section:
    """Read a YAML file whose top level is a mapping, as a :class:`Section`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ConfigError(f"{path}: cannot read: {error.strerror or error}") from error
    except UnicodeDecodeError as error:
        raise ConfigError(f"{path}: {not_utf8(error)}") from error
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise ConfigError(f"{path}: not valid YAML{where}: {error}") from error
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path}: the top level must be a mapping, got {type(data).__name__}")
    return Section(data, str(path))


class Section:
    """A mapping read from ``source`` at key path ``path``, with checked accessors."""

    def __init__(self, data: Mapping[str, Any], source: str, path: str = "") -> None:
        self.data = data
        self.source = source
        self.path = path

    def where(self, key: str | None = None) -> str:
        """``source: path.key`` for messages."""
        full = self.path if key is None else (f"{self.path}.{key}" if self.path else key)
        return f"{self.source}: {full}" if full else self.source

    def error(self, key: str | None, reason: str) -> ConfigError:
        """A :class:`ConfigError` located at ``key`` of this section."""
        return ConfigError(f"{self.where(key)}: {reason}")

    def has(self, key: str) -> bool:
        """Whether ``key`` is present."""
        return key in self.data

    def _get(self, key: str, default: Any) -> Any:
        if key in self.data:
            return self.data[key]
        if default is _MISSING:
            raise self.error(key, "missing required key")
        return default

    def number(
        self,
        key: str,
        default: Any = _MISSING,
        *,
        positive: bool = False,
        nonnegative: bool = False,
    ) -> float:
        """A finite real number; optionally required to be positive or non-negative."""
        value = self._get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f"must be a number, got {type(value).__name__} {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise self.error(key, f"must be finite, got {value}")
        if positive and value <= 0.0:
            raise self.error(key, f"must be positive, got {value}")
        if nonnegative and value < 0.0:
            raise self.error(key, f"must not be negative, got {value}")
        return value

    def integer(self, key: str, default: Any = _MISSING, *, minimum: int | None = None) -> int:
        """An integer, optionally bounded below."""
        value = self._get(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"must be an integer, got {type(value).__name__} {value!r}")
        if minimum is not None and value < minimum:
            raise self.error(key, f"must be at least {minimum}, got {value}")
        return value

    def string(
        self, key: str, default: Any = _MISSING, *, choices: Iterable[str] | None = None
    ) -> str:
        """A string, optionally one of ``choices``."""
        value = self._get(key, default)
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, got {type(value).__name__} {value!r}")
        if choices is not None:
            allowed = sorted(choices)
            if value not in allowed:
                raise self.error(key, f"unknown value {value!r}; expected one of {allowed}")
        return value

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        """``true`` or ``false``."""
        value = self._get(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {value!r}")
        return value

    def section(self, key: str, default: Any = _MISSING) -> Section:
        """A nested mapping."""
        value = self._get(key, default)
        if not isinstance(value, Mapping):
            raise self.error(key, f"must be a mapping, got {type(value).__name__}")
        return Section(value, self.source, f"{self.path}.{key}" if self.path else key)

    def sections(self, key: str) -> list[Section]:
        """A non-empty list of mappings, each addressed as ``key[i]``."""
        value = self._get(key, _MISSING)
        if not isinstance(value, list) or not value:
            raise self.error(key, "must be a non-empty list of mappings")
        items = []
        for index, item in enumerate(value):
            label = f"{key}[{index}]"
            if not isinstance(item, Mapping):
                raise self.error(label, f"must be a mapping, got {type(item).__name__}")
            items.append(
                Section(item, self.source, f"{self.path}.{label}" if self.path else label)
            )
        return items

    def only(self, allowed: Iterable[str]) -> None:
        """Refuse keys outside ``allowed`` (catches misspelt keys that would be ignored)."""
        allowed = set(allowed)
        for key in self.data:
            if key not in allowed:
                raise self.error(str(key), f"unknown key; expected one of {sorted(allowed)}")
