"""Roads read from CSV files: a header line, then one row ``x, z_left, z_right`` per sample.

Every refusal names the file, the line and the column, so a bad file can be fixed at once.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from tractor_ride_ros.model.config import not_utf8
from tractor_ride_ros.model.errors import RoadError
from tractor_ride_ros.model.road import SampledRoad


def load_road_csv(
    path: str | Path,
    *,
    x_column: str = "x",
    left_column: str = "z_left",
    right_column: str = "z_right",
) -> SampledRoad:
    """Read a road from CSV: a header line, then one row of numbers per sample.

    Blank lines and lines starting with ``#`` are skipped. Errors name the file, the line and
    the column, e.g. ``road.csv: line 7: column z_right: not a number: 'abc'``.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise RoadError(f"{path}: cannot read: {error.strerror or error}") from error
    except UnicodeDecodeError as error:
        raise RoadError(f"{path}: {not_utf8(error)}") from error
    lines = [
        (number, line)
        for number, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not lines:
        raise RoadError(f"{path}: no header line")
    header_line, header_text = lines[0]
    header = [name.strip() for name in next(csv.reader([header_text]))]
    wanted = (x_column, left_column, right_column)
    for name in wanted:
        if name not in header:
            raise RoadError(
                f"{path}: line {header_line}: missing column {name!r}; header has {header}"
            )
    indices = [header.index(name) for name in wanted]
    rows: list[list[float]] = []
    previous_x = -math.inf
    for number, line in lines[1:]:
        fields = next(csv.reader([line]))
        if len(fields) != len(header):
            raise RoadError(
                f"{path}: line {number}: expected {len(header)} fields, got {len(fields)}"
            )
        row = [
            _csv_number(path, number, name, fields[i])
            for name, i in zip(wanted, indices, strict=True)
        ]
        if row[0] <= previous_x:
            raise RoadError(
                f"{path}: line {number}: column {x_column}: must be strictly increasing, "
                f"got {row[0]} after {previous_x}"
            )
        previous_x = row[0]
        rows.append(row)
    if len(rows) < 2:
        raise RoadError(f"{path}: needs at least 2 data rows, got {len(rows)}")
    return SampledRoad.from_rows(np.array(rows), source=str(path))


def _csv_number(path: Path, line: int, column: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise RoadError(f"{path}: line {line}: column {column}: not a number: {text!r}") from None
    if not math.isfinite(value):
        raise RoadError(f"{path}: line {line}: column {column}: not finite: {text.strip()!r}")
    return value


__all__ = ["load_road_csv"]
