"""Reference or candidate signals from a CSV file with a header row, such as a TruckSim export.

A :class:`ColumnMapping` says which column holds each signal (default: a column named like the
signal, and ``time`` for the time) and how to scale it into SI units: a unit name (``deg``,
``g``, ``kN``, ``ms`` ...) checked against the signal's dimension, the same with a minus sign
for a reference whose axis points the other way (``pitch=-deg``: SAE J670's pitch, positive nose
up, is REP-103's negated), or a plain numeric factor (which may be negative too). Times are used
as written, after scaling.
A load transfer ratio without its own column is computed from the six tire-load columns.

The file is UTF-8 text, with or without a byte order mark. A column that is read must appear
once in the header, and its values, in SI units, within what a vehicle shows
(:mod:`tractor_ride_ros.verify.limits`); refusals name the file, line and column.
"""

from __future__ import annotations

import contextlib
import csv
import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tractor_ride_ros.model.config import load_yaml
from tractor_ride_ros.model.errors import ConfigError
from tractor_ride_ros.verify.errors import VerifyError
from tractor_ride_ros.verify.limits import beyond_text, first_beyond
from tractor_ride_ros.verify.pairs import split_pairs
from tractor_ride_ros.verify.signals import (
    GRAVITY,
    TimeSeries,
    is_ltr,
    load_transfer_ratio,
    signal_of,
    tire_loads_needed,
)

TIME = "time"

UNITS: dict[str, tuple[str, float]] = {
    "rad": ("angle", 1.0),
    "deg": ("angle", math.pi / 180.0),
    "m/s^2": ("acceleration", 1.0),
    "m/s2": ("acceleration", 1.0),
    "g": ("acceleration", GRAVITY),
    "m": ("length", 1.0),
    "cm": ("length", 1e-2),
    "mm": ("length", 1e-3),
    "rad/s": ("angular_rate", 1.0),
    "deg/s": ("angular_rate", math.pi / 180.0),
    "N": ("force", 1.0),
    "kN": ("force", 1e3),
    "1": ("ratio", 1.0),
    "%": ("ratio", 1e-2),
    "s": ("time", 1.0),
    "ms": ("time", 1e-3),
}
"""Unit names accepted in a mapping: dimension and factor into SI (a leading ``-`` flips it)."""


@dataclass(frozen=True)
class ColumnMapping:
    """Column name (``columns``) and SI factor (``scales``) per signal name or ``time``."""

    columns: Mapping[str, str] = field(default_factory=dict)
    scales: Mapping[str, float] = field(default_factory=dict)

    def column(self, key: str) -> str:
        """Return the column holding ``key``; by default the key itself."""
        return self.columns.get(key, key)

    def scale(self, key: str) -> float:
        """Return the factor into SI for ``key``; by default 1."""
        return self.scales.get(key, 1.0)


def _check_key(key: str, where: str) -> None:
    if key == TIME:
        return
    try:
        signal_of(key)
    except VerifyError as error:
        raise VerifyError(
            f"{where}: unknown key {key!r}; expected 'time' or a signal: {error}"
        ) from None


def _pairs(text: str, where: str) -> dict[str, str]:
    pairs = split_pairs(text, where)
    for key in pairs:
        _check_key(key, where)
    return pairs


def unit_scale(key: str, unit: str, where: str) -> float:
    """Return the SI factor of ``unit`` (a unit name or a number) for ``key`` (signal or time)."""
    _check_key(key, where)
    dimension = "time" if key == TIME else signal_of(key).dimension
    name = unit.removeprefix("-")
    if name in UNITS:
        unit_dimension, factor = UNITS[name]
        if unit_dimension != dimension:
            raise VerifyError(
                f"{where}: unit {unit!r} is a {unit_dimension}, {key!r} is a {dimension}"
            )
        if name != unit and key == TIME:
            raise VerifyError(f"{where}: time cannot run backwards ({key}={unit})")
        return -factor if name != unit else factor
    try:
        factor = float(unit)
    except ValueError:
        known = [name for name, (dim, _) in UNITS.items() if dim == dimension]
        raise VerifyError(
            f"{where}: unknown unit {unit!r} for {key!r}; use one of {known}, the same with a "
            "leading - to flip the sign, or a number"
        ) from None
    if not math.isfinite(factor) or factor == 0.0:
        raise VerifyError(f"{where}: factor for {key!r} must be finite and non-zero, got {unit}")
    return factor


def parse_mapping(columns: str = "", units: str = "", where: str = "mapping") -> ColumnMapping:
    """Parse a mapping from ``'time=Time,roll=Roll_deg'`` and ``'roll=deg,time=ms'`` text."""
    unit_texts = _pairs(units, f"{where} units")
    scales = {key: unit_scale(key, unit, f"{where} units") for key, unit in unit_texts.items()}
    return ColumnMapping(_pairs(columns, f"{where} columns"), scales)


def load_mapping(path: str | Path) -> ColumnMapping:
    """Read a mapping from a YAML file with optional mappings ``columns:`` and ``units:``.

    Example::

        columns: {time: Time, roll: Roll_deg, vertical_acceleration: AAz}
        units: {roll: deg, vertical_acceleration: g}
    """
    try:
        root = load_yaml(path)
    except ConfigError as error:  # names the file: unreadable, not UTF-8, not YAML
        raise VerifyError(str(error)) from error
    try:
        root.only(("columns", "units"))
        columns = root.section("columns", {})
        units = root.section("units", {})
        names = {str(key): columns.string(str(key)) for key in columns.data}
        unit_texts = {str(key): str(units.data[key]) for key in units.data}
    except ConfigError as error:
        raise VerifyError(str(error)) from error
    for key in names:
        _check_key(key, columns.where())
    scales = {key: unit_scale(key, text, units.where(key)) for key, text in unit_texts.items()}
    return ColumnMapping(names, scales)


def _direct_names(names: Iterable[str], header: set[str], mapping: ColumnMapping) -> list[str]:
    """Signals read from columns: the requested ones, or the tire loads behind a missing LTR."""
    direct: list[str] = []
    for name in names:
        wanted = [name]
        if is_ltr(name) and mapping.column(name) not in header and name not in mapping.columns:
            wanted = tire_loads_needed(name)
        direct.extend(item for item in wanted if item not in direct)
    return direct


@contextlib.contextmanager
def _rows_of(path: Path) -> Iterator[tuple[list[str], Iterator[list[str]]]]:
    """The header (cells stripped) and the rows after it; errors as :class:`VerifyError`."""
    try:
        with path.open(newline="", encoding="utf-8-sig") as stream:  # a BOM is not a name
            rows = csv.reader(stream)
            header = [cell.strip() for cell in next(rows, [])]
            if not any(header):
                raise VerifyError(f"{path}: empty file, expected a header row")
            yield header, rows
    except FileNotFoundError:
        raise VerifyError(f"{path}: no such file") from None
    except UnicodeDecodeError:
        raise VerifyError(f"{path}: not a CSV text file (not UTF-8 text)") from None
    except csv.Error as error:
        raise VerifyError(f"{path}: not a valid CSV file: {error}") from None
    except OSError as error:
        raise VerifyError(f"{path}: cannot read: {error.strerror or error}") from None


def available_signals(
    path: str | Path, names: Iterable[str], mapping: ColumnMapping | None = None
) -> list[str]:
    """Those of ``names`` the CSV file ``path`` has a column for (mapped, or named alike)."""
    mapping = mapping or ColumnMapping()
    with _rows_of(Path(path)) as (header, _):
        return [name for name in names if mapping.column(name) in header]


def read_csv_signals(
    path: str | Path, names: Iterable[str], mapping: ColumnMapping | None = None
) -> dict[str, TimeSeries]:
    """Read signals ``names`` from the CSV file ``path`` into SI time series."""
    path = Path(path)
    mapping = mapping or ColumnMapping()
    names = list(names)
    with _rows_of(path) as (header, rows):
        direct = _direct_names(names, set(header), mapping)
        keys = [TIME, *direct]
        indices = [_column_index(path, header, mapping.column(key), key) for key in keys]
        names_in_file = [mapping.column(k) for k in keys]
        data, lines = _read_rows(path, rows, keys, indices, names_in_file)
    if data.shape[0] == 0:
        raise VerifyError(f"{path}: no data rows after the header")
    scales = np.array([mapping.scale(key) for key in keys])
    data *= scales
    for i, key in enumerate(direct, start=1):
        row = first_beyond(data[:, i], key)
        if row is not None:
            raise VerifyError(
                f"{path}: line {lines[row]}: column {names_in_file[i]!r}: "
                + beyond_text(float(data[row, i]), key)
            )
    time = data[:, 0]
    columns = {key: data[:, i + 1] for i, key in enumerate(direct)}
    series = {}
    for name in names:
        if name in columns:
            values = columns[name]
        else:
            loads = {
                key.removeprefix("tire_load_"): columns[key] for key in tire_loads_needed(name)
            }
            values = load_transfer_ratio(name, loads)
        series[name] = TimeSeries(name, time, np.ascontiguousarray(values), str(path))
    return series


def _column_index(path: Path, header: list[str], column: str, key: str) -> int:
    """Position of ``column`` in ``header``; refused if it is missing or appears twice."""
    what = "the time" if key == TIME else f"signal {key!r}"
    positions = [i + 1 for i, name in enumerate(header) if name == column]
    if not positions:
        shown = ", ".join(repr(name) for name in header[:20])
        raise VerifyError(f"{path}: line 1: no column {column!r} for {what}; columns: {shown}")
    if len(positions) > 1:
        raise VerifyError(
            f"{path}: line 1: column {column!r} for {what} appears {len(positions)} times "
            f"(columns {', '.join(map(str, positions))}); rename all but one"
        )
    return positions[0] - 1


def _read_rows(
    path: Path,
    rows: Iterable[list[str]],
    keys: list[str],
    indices: list[int],
    columns: list[str],
) -> tuple[np.ndarray, list[int]]:
    """The values of the columns at ``indices``, one row per data line; and the line numbers."""
    values: list[list[float]] = []
    lines: list[int] = []
    for line, row in enumerate(rows, start=2):
        if not any(cell.strip() for cell in row):
            continue
        record = []
        for index, column in zip(indices, columns, strict=True):
            if index >= len(row):
                raise VerifyError(
                    f"{path}: line {line}: column {column!r} missing "
                    f"(the row has {len(row)} fields)"
                )
            text = row[index].strip()
            try:
                record.append(float(text))
            except ValueError:
                raise VerifyError(
                    f"{path}: line {line}: column {column!r}: {text!r} is not a number"
                ) from None
        values.append(record)
        lines.append(line)
    return np.array(values, dtype=np.float64).reshape(-1, len(keys)), lines
