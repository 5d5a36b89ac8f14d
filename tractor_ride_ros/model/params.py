"""Vehicle parameters of the ride model, read from YAML with every field checked.

The model is written for any number of axles (two wheels each); the package's default vehicle is
the paper's three-axle tractor, ``config/tractor_3axle.yaml``.
"""

from __future__ import annotations

import dataclasses
import itertools
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tractor_ride_ros.model.config import Section, load_yaml
from tractor_ride_ros.model.errors import ConfigError

SIDES = ("left", "right")

_AXLE_KEYS = {
    "name": "name",
    "x_m": "x",
    "unsprung_mass_per_wheel_kg": "unsprung_mass",
    "suspension_stiffness_per_wheel_n_per_m": "suspension_stiffness",
    "suspension_damping_per_wheel_n_s_per_m": "suspension_damping",
    "tire_stiffness_per_wheel_n_per_m": "tire_stiffness",
    "tire_damping_per_wheel_n_s_per_m": "tire_damping",
}
_VEHICLE_KEYS = {
    "name": "name",
    "sprung_mass_kg": "sprung_mass",
    "roll_inertia_kg_m2": "roll_inertia",
    "pitch_inertia_kg_m2": "pitch_inertia",
    "track_width_m": "track_width",
    "gravity_m_per_s2": "gravity",
    "axles": "axles",
}


@dataclass(frozen=True)
class Axle:
    """One axle: position ahead of the CG (m) and per-wheel masses, rates and damping (SI)."""

    name: str
    x: float
    unsprung_mass: float
    suspension_stiffness: float
    suspension_damping: float
    tire_stiffness: float
    tire_damping: float = 0.0


@dataclass(frozen=True)
class VehicleParams:
    """Sprung body, track width and axles (front to rear) of the ride model, SI units."""

    name: str
    sprung_mass: float
    roll_inertia: float
    pitch_inertia: float
    track_width: float
    axles: tuple[Axle, ...]
    gravity: float = 9.80665

    @property
    def wheel_names(self) -> tuple[str, ...]:
        """``axle1_left, axle1_right, ...``: the wheel order of every per-wheel array."""
        return tuple(f"{axle.name}_{side}" for axle in self.axles for side in SIDES)

    def per_wheel(self, field: str) -> np.ndarray:
        """An axle field repeated for the left and right wheel, in wheel order."""
        return np.repeat([float(getattr(axle, field)) for axle in self.axles], 2)

    @property
    def wheel_x(self) -> np.ndarray:
        """Longitudinal wheel positions relative to the CG (m), in wheel order."""
        return self.per_wheel("x")

    @property
    def wheel_y(self) -> np.ndarray:
        """Lateral wheel positions (m): +t/2 left, -t/2 right, in wheel order."""
        half = self.track_width / 2.0
        return np.tile([half, -half], len(self.axles))

    @property
    def total_mass(self) -> float:
        """Sprung plus all unsprung masses (kg)."""
        return self.sprung_mass + 2.0 * sum(axle.unsprung_mass for axle in self.axles)

    def to_mapping(self) -> dict[str, Any]:
        """The parameters under their YAML keys, for log metadata and round trips."""
        inverse = {field: key for key, field in _VEHICLE_KEYS.items()}
        axle_inverse = {field: key for key, field in _AXLE_KEYS.items()}
        data: dict[str, Any] = {inverse[f]: getattr(self, f) for f in inverse if f != "axles"}
        data["axles"] = [
            {axle_inverse[f.name]: getattr(axle, f.name) for f in dataclasses.fields(axle)}
            for axle in self.axles
        ]
        return data

    def replace(self, **changes: Any) -> VehicleParams:
        """A copy with some fields changed, validated like a loaded file."""
        candidate = dataclasses.replace(self, **changes)
        return vehicle_from_mapping(candidate.to_mapping(), "VehicleParams.replace")


def vehicle_from_mapping(data: Mapping[str, Any], source: str) -> VehicleParams:
    """Build and validate :class:`VehicleParams` from a mapping read from ``source``."""
    section = Section(data, source)
    section.only(_VEHICLE_KEYS)
    axles = []
    for item in section.sections("axles"):
        item.only(_AXLE_KEYS)
        axles.append(
            Axle(
                name=item.string("name"),
                x=item.number("x_m"),
                unsprung_mass=item.number("unsprung_mass_per_wheel_kg", positive=True),
                suspension_stiffness=item.number(
                    "suspension_stiffness_per_wheel_n_per_m", positive=True
                ),
                suspension_damping=item.number(
                    "suspension_damping_per_wheel_n_s_per_m", nonnegative=True
                ),
                tire_stiffness=item.number("tire_stiffness_per_wheel_n_per_m", positive=True),
                tire_damping=item.number(
                    "tire_damping_per_wheel_n_s_per_m", 0.0, nonnegative=True
                ),
            )
        )
    if len(axles) < 2:
        raise section.error("axles", f"needs at least two axles to carry pitch, got {len(axles)}")
    names = [axle.name for axle in axles]
    if len(set(names)) != len(names):
        raise section.error("axles", f"axle names must be unique, got {names}")
    positions = [axle.x for axle in axles]
    if any(front <= rear for front, rear in itertools.pairwise(positions)):
        raise section.error(
            "axles", f"axles must be listed front to rear (x_m falling), got x_m {positions}"
        )
    return VehicleParams(
        name=section.string("name"),
        sprung_mass=section.number("sprung_mass_kg", positive=True),
        roll_inertia=section.number("roll_inertia_kg_m2", positive=True),
        pitch_inertia=section.number("pitch_inertia_kg_m2", positive=True),
        track_width=section.number("track_width_m", positive=True),
        axles=tuple(axles),
        gravity=section.number("gravity_m_per_s2", 9.80665, positive=True),
    )


def load_vehicle(path: str | Path) -> VehicleParams:
    """Read and validate a vehicle YAML file; errors name the file, the key and the reason."""
    section = load_yaml(path)
    return vehicle_from_mapping(section.data, section.source)


def default_config_dir() -> Path:
    """The package's ``config/`` folder, installed or in the source tree.

    Looked for, in order: ``<prefix>/share/tractor_ride_ros/config`` of the prefix this module
    is installed under (pip or colcon), of ``sys.prefix``, then ``config/`` beside the package
    source (an editable install or a checkout).
    """
    package = Path(__file__).resolve().parents[1]  # .../site-packages/tractor_ride_ros
    share = Path("share") / "tractor_ride_ros" / "config"
    installed_prefix = package.parents[3] if len(package.parents) > 3 else package.parent
    candidates = [installed_prefix / share, Path(sys.prefix) / share, package.parent / "config"]
    for candidate in candidates:
        if (candidate / "tractor_3axle.yaml").is_file():
            return candidate
    raise ConfigError(f"cannot find the package's config folder; looked in {candidates}")
