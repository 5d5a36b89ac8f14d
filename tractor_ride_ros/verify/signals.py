"""Catalogue of the signals the verifier compares, and their extraction into time series.

Every signal is held in SI units (rad, m, m/s², N, dimensionless ratios); degrees appear only in
human-facing output, through :attr:`Signal.display_unit` and :attr:`Signal.display_scale`.

The load transfer ratio of a set of tires is ``(ΣFz_right − ΣFz_left) / ΣFz``: positive when
load has moved to the right side (the side that goes down for positive roll). ``ltr`` takes all
six tires, ``ltr_axle<i>`` the two tires of axle ``i``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tractor_ride_ros.model import load_transfer_ratios
from tractor_ride_ros.verify.errors import VerifyError

GRAVITY = 9.80665
"""Standard gravity (m/s²), removed from the IMU specific force to give vertical acceleration."""

AXLES = (1, 2, 3)
SIDES = ("left", "right")
WHEELS = tuple(f"axle{axle}_{side}" for axle in AXLES for side in SIDES)
"""Joint names of ``wheel_states``, in the order the simulator publishes them."""

IMU_TOPIC = "/imu/data"
POSE_TOPIC = "/body_pose"
WHEEL_TOPIC = "/wheel_states"


@dataclass(frozen=True)
class Signal:
    """One comparable quantity: its name, meaning, SI unit and where a log carries it."""

    name: str
    label: str
    unit: str
    dimension: str
    topic: str
    display_unit: str
    display_scale: float = 1.0

    @property
    def is_angle(self) -> bool:
        """Whether the signal is an angle (shown in degrees)."""
        return self.dimension == "angle"


def _angle(name: str, label: str) -> Signal:
    return Signal(name, label, "rad", "angle", IMU_TOPIC, "deg", 180.0 / math.pi)


def _catalogue() -> dict[str, Signal]:
    signals = [
        _angle("roll", "Roll angle"),
        _angle("pitch", "Pitch angle"),
        Signal(
            "vertical_acceleration",
            "Vertical acceleration",
            "m/s^2",
            "acceleration",
            IMU_TOPIC,
            "m/s^2",
        ),
        Signal("bounce", "Bounce", "m", "length", POSE_TOPIC, "m"),
    ]
    for wheel in WHEELS:
        axle, side = wheel.split("_")
        label = f"Tire load {axle.replace('axle', 'axle ')} {side}"
        signals.append(Signal(f"tire_load_{wheel}", label, "N", "force", WHEEL_TOPIC, "N"))
    signals.append(Signal("ltr", "Load transfer ratio", "1", "ratio", WHEEL_TOPIC, "1"))
    for number in AXLES:
        label = f"Load transfer ratio axle {number}"
        signals.append(Signal(f"ltr_axle{number}", label, "1", "ratio", WHEEL_TOPIC, "1"))
    return {signal.name: signal for signal in signals}


SIGNALS: dict[str, Signal] = _catalogue()
"""Every signal the verifier knows, by name."""

DEFAULT_SIGNALS = ("roll", "pitch", "vertical_acceleration")
"""The paper's Table 2: roll angle, pitch angle and CG vertical acceleration."""


@dataclass(frozen=True)
class TimeSeries:
    """Samples of one signal: ``time`` (s, increasing), ``values`` (SI), and their ``source``."""

    name: str
    time: NDArray[np.float64]
    values: NDArray[np.float64]
    source: str

    @property
    def signal(self) -> Signal:
        """Catalogue entry of this series."""
        return SIGNALS[self.name]


def signal_names(text: str) -> list[str]:
    """Parse a comma-separated list of signal names, refusing unknown or repeated ones."""
    names = [part.strip() for part in text.split(",") if part.strip()]
    if not names:
        raise VerifyError("no signal names given")
    for name in names:
        if name not in SIGNALS:
            raise VerifyError(f"unknown signal {name!r}; known signals: {', '.join(SIGNALS)}")
    if len(set(names)) != len(names):
        raise VerifyError(f"signal list {text!r} names a signal twice")
    return names


def roll_pitch(quaternion: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return roll and pitch (rad) of ZYX Euler angles from quaternions, rows ``[x, y, z, w]``."""
    x, y, z, w = quaternion.T
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    return roll, pitch


def vertical_acceleration(
    quaternion: NDArray[np.float64],
    specific_force: NDArray[np.float64],
    gravity: float = GRAVITY,
) -> NDArray[np.float64]:
    """Return the world-frame vertical acceleration ``(R·f)_z − g`` (m/s²).

    ``R`` is the body-to-world rotation of each quaternion (rows ``[x, y, z, w]``) and ``f`` the
    specific force in the body frame (REP-145: ``+g`` on z at rest), rows ``[fx, fy, fz]``.
    """
    x, y, z, w = quaternion.T
    row_z = np.column_stack(
        (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))
    )
    return np.einsum("ij,ij->i", row_z, specific_force) - gravity


def load_transfer_ratio(name: str, loads: dict[str, NDArray[np.float64]]) -> NDArray[np.float64]:
    """Compute the load transfer ratio ``name`` (``ltr``, ``ltr_axle<i>``) from the tire loads.

    The model's own definition (:func:`tractor_ride_ros.model.load_transfer_ratios`), so a log
    and its verification agree, also where an axle carries no load (0). ``loads`` needs the
    tires of the axles involved (all of them for ``ltr``); the others count as unloaded.
    """
    absent = np.zeros_like(next(iter(loads.values())))
    wheels = np.stack(
        [loads.get(f"axle{axle}_{side}", absent) for axle in AXLES for side in SIDES], axis=-1
    )
    per_axle, overall = load_transfer_ratios(wheels)
    if name == "ltr":
        return np.asarray(overall, dtype=np.float64)
    return np.asarray(per_axle[..., int(name.removeprefix("ltr_axle")) - 1], dtype=np.float64)


def is_ltr(name: str) -> bool:
    """Whether ``name`` is a load transfer ratio (derived from the tire loads)."""
    return name == "ltr" or name.startswith("ltr_axle")


def tire_loads_needed(name: str) -> list[str]:
    """Return the tire-load signal names a load transfer ratio is computed from."""
    axles = AXLES if name == "ltr" else (int(name.removeprefix("ltr_axle")),)
    return [f"tire_load_axle{axle}_{side}" for axle in axles for side in SIDES]


def check_series(series: TimeSeries) -> None:
    """Refuse NaN or infinite values, and time that does not increase; name signal and time."""
    if series.time.size == 0:
        raise VerifyError(f"{series.source}: signal {series.name!r} has no samples")
    bad_time = ~np.isfinite(series.time)
    if np.any(bad_time):
        index = int(np.argmax(bad_time))
        raise VerifyError(f"{series.source}: sample {index} of {series.name!r} has no valid time")
    bad = ~np.isfinite(series.values)
    if np.any(bad):
        index = int(np.argmax(bad))
        raise VerifyError(
            f"{series.source}: signal {series.name!r} is {series.values[index]} "
            f"(not a finite number) at t = {series.time[index]:.6g} s"
        )
    steps = np.diff(series.time)
    if np.any(steps <= 0.0):
        index = int(np.argmax(steps <= 0.0)) + 1
        raise VerifyError(
            f"{series.source}: time of {series.name!r} does not increase at t = "
            f"{series.time[index]:.6g} s (after {series.time[index - 1]:.6g} s)"
        )
