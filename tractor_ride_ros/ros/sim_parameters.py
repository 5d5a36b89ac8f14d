"""Parameters of ``sim_node``: declared with their defaults, read, and validated.

Every value is checked at start-up (:func:`declare_sim_parameters`, which raises
:class:`SimParameterError` naming the parameter) and on every change (:func:`change_refusal`,
used by the node's on-set callback, whose refusal reaches the caller of ``set_parameters``).
Only :data:`RUNTIME_PARAMETERS` may change while the node runs; the others shape the model, the
timing or the outputs and are fixed at start-up.

``integrator``, ``dt`` and ``speed`` default to the scenario's values, so a scenario file alone
describes a run; ``duration`` 0 runs until stopped (the scenario's duration is for offline runs).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from tractor_ride_ros.model import (
    INTEGRATORS,
    ModelError,
    RideSystem,
    Scenario,
    Stepper,
    VehicleParams,
    check_speed,
    default_config_dir,
    load_scenario,
    load_vehicle,
)
from tractor_ride_ros.model.simulate import step_count

RUNTIME_PARAMETERS = frozenset({"speed", "max_road_samples", "max_road_elevation"})
"""Parameters that may change while the node runs; a speed change applies from the next step."""


class SimParameterError(ValueError):
    """A ``sim_node`` parameter cannot be used; the message names it, its value and why."""


@dataclass(frozen=True)
class SimSettings:
    """The node's parameters, checked; fields are named as the parameters (SI units)."""

    vehicle_file: str
    scenario_file: str
    integrator: str
    dt: float
    speed: float
    realtime: bool
    duration: float
    record: bool
    bag_path: str
    tire_liftoff: bool
    imu_x: float
    imu_y: float
    imu_z: float
    odom_frame: str
    imu_frame: str
    max_road_samples: int
    max_road_elevation: float
    diagnostics_period: float

    @property
    def dt_ns(self) -> int:
        """The step in integer nanoseconds: stamps are ``start + k · dt_ns`` exactly."""
        return round(self.dt * 1e9)

    @property
    def imu_point(self) -> tuple[float, float, float]:
        """IMU position from the CG, body frame (m)."""
        return self.imu_x, self.imu_y, self.imu_z

    @property
    def steps(self) -> int | None:
        """Number of steps the run lasts, or None to run until stopped."""
        return step_count(self.duration, self.dt) if self.duration > 0.0 else None


@dataclass(frozen=True)
class SimSetup:
    """Checked settings and what they load: the vehicle, the scenario and a ready stepper."""

    settings: SimSettings
    vehicle: VehicleParams
    scenario: Scenario
    stepper: Stepper


@dataclass(frozen=True)
class _Spec:
    default: Any
    description: str
    check: Callable[[Any], str | None] = lambda _value: None


def _finite(value: float) -> str | None:
    return None if math.isfinite(value) else f"must be finite, got {value}"


def _positive(value: float) -> str | None:
    return None if math.isfinite(value) and value > 0.0 else f"must be positive, got {value}"


def _duration(value: float) -> str | None:
    if math.isfinite(value) and value >= 0.0:
        return None
    return f"must be a finite number of seconds >= 0 (0: until stopped), got {value}"


def _dt(value: float) -> str | None:
    if not (math.isfinite(value) and value > 0.0):
        return f"must be a positive number of seconds, got {value}"
    if abs(value * 1e9 - round(value * 1e9)) > 1e-3:
        return f"must be a whole number of nanoseconds, got {value!r} s"
    return None


def _speed(value: float) -> str | None:
    try:
        check_speed(value)
    except ModelError as error:
        return str(error)
    return None


def _integrator(value: str) -> str | None:
    if value in INTEGRATORS:
        return None
    return f"unknown integrator {value!r}; expected one of {sorted(INTEGRATORS)}"


def _non_empty(value: str) -> str | None:
    return None if value.strip() else "must not be empty"


def _samples(value: int) -> str | None:
    return None if value >= 2 else f"must be at least 2, got {value}"


def _bag_path(value: str) -> str | None:
    if not value:
        return None
    path = Path(value)
    if path.suffix != ".mcap":
        return f"must name an .mcap file, got {value!r}"
    if path.exists():
        return f"{value} exists already; a log is never overwritten"
    if not path.parent.resolve().is_dir():
        return f"folder {path.parent} does not exist"
    return None


_FROM_SCENARIO: Any = object()
"""Default marker: the scenario's value."""

_SPECS: dict[str, _Spec] = {
    "vehicle_file": _Spec("tractor_3axle.yaml", "vehicle YAML file", _non_empty),
    "scenario_file": _Spec("scenarios/paper_bump.yaml", "scenario YAML file", _non_empty),
    "integrator": _Spec(
        _FROM_SCENARIO, "heun, rk4 or exact (default: the scenario's)", _integrator
    ),
    "dt": _Spec(_FROM_SCENARIO, "fixed step and timer period, s (default: the scenario's)", _dt),
    "speed": _Spec(_FROM_SCENARIO, "forward speed, m/s, >= 0 (default: the scenario's)", _speed),
    "realtime": _Spec(True, "step on a wall-clock timer; false: as fast as possible"),
    "duration": _Spec(0.0, "run length, s; 0 runs until stopped", _duration),
    "record": _Spec(True, "record the run to an MCAP log"),
    "bag_path": _Spec("", "MCAP log file; empty: a timestamped name", _bag_path),
    "tire_liftoff": _Spec(False, "tires cannot pull on the road (Fz >= 0)"),
    "imu_x": _Spec(0.0, "IMU position ahead of the CG, m", _finite),
    "imu_y": _Spec(0.0, "IMU position left of the CG, m", _finite),
    "imu_z": _Spec(0.0, "IMU position above the CG, m", _finite),
    "odom_frame": _Spec("odom", "frame of body_pose", _non_empty),
    "imu_frame": _Spec("imu_link", "frame of imu/data", _non_empty),
    "max_road_samples": _Spec(100_000, "most samples a road_profile may have", _samples),
    "max_road_elevation": _Spec(1.0, "largest |elevation| a road_profile may hold, m", _positive),
    "diagnostics_period": _Spec(1.0, "period of /diagnostics, s", _positive),
}
"""Every parameter with its default, meaning and value check. The file defaults are relative to
the package's config folder."""

_CONFIG_FILES = ("vehicle_file", "scenario_file")

PARAMETER_NAMES = tuple(_SPECS)
"""Every parameter the node declares, in declaration order."""


def _scenario_default(scenario: Scenario, name: str) -> Any:
    return {"integrator": scenario.integrator, "dt": scenario.dt, "speed": scenario.speed}[name]


def _declare(node: Node, name: str, spec: _Spec, default: Any) -> Any:
    descriptor = ParameterDescriptor(
        description=spec.description
        + ("" if name in RUNTIME_PARAMETERS else " (fixed at start-up)")
    )
    try:
        return node.declare_parameter(name, default, descriptor).value
    except (InvalidParameterTypeException, InvalidParameterValueException) as error:
        raise SimParameterError(f"parameter {name}: {error}") from error


def _load(name: str, path: str, loader: Callable[[str], Any]) -> Any:
    try:
        return loader(path)
    except ModelError as error:
        raise SimParameterError(f"parameter {name}: {error}") from error


def declare_sim_parameters(node: Node) -> SimSetup:
    """Declare every parameter on ``node`` (overrides from ``--ros-args`` apply) and check them.

    Raises
    ------
    SimParameterError
        A value is out of range, a file cannot be loaded (the model's message names the file
        and key), the integrator is unknown, or ``dt`` is unstable for the vehicle.
    """
    config_dir = default_config_dir()
    values: dict[str, Any] = {}
    scenario: Scenario | None = None
    for name, spec in _SPECS.items():
        default = spec.default
        if name in _CONFIG_FILES:
            default = str(config_dir / default)
        elif default is _FROM_SCENARIO:
            if scenario is None:
                scenario = _load("scenario_file", values["scenario_file"], load_scenario)
            default = _scenario_default(scenario, name)
        values[name] = _declare(node, name, spec, default)
    return build_setup(values)


def build_setup(values: dict[str, Any]) -> SimSetup:
    """Check a complete set of parameter values and load what they name."""
    for name, value in values.items():
        reason = _SPECS[name].check(value)
        if reason is not None:
            raise SimParameterError(f"parameter {name}: {reason}")
    settings = SimSettings(**values)
    vehicle: VehicleParams = _load("vehicle_file", settings.vehicle_file, load_vehicle)
    scenario: Scenario = _load("scenario_file", settings.scenario_file, load_scenario)
    try:
        step_count(settings.duration or settings.dt, settings.dt)
    except ModelError as error:
        raise SimParameterError(f"parameter duration: {error}") from error
    try:
        system = RideSystem(vehicle)
    except ModelError as error:
        raise SimParameterError(f"parameter vehicle_file: {error}") from error
    try:
        stepper = Stepper(
            system,
            scenario.road,
            integrator=settings.integrator,
            dt=settings.dt,
            speed=settings.speed,
            start_position=scenario.start_position,
            imu_point=settings.imu_point,
            tire_liftoff=settings.tire_liftoff,
        )
    except ModelError as error:
        raise SimParameterError(f"parameter dt: {error}") from error
    return SimSetup(settings, vehicle, scenario, stepper)


def change_refusal(settings: SimSettings, parameters: Sequence[Parameter]) -> str | None:
    """Why a run-time change must be refused, or None to accept it.

    A bad value is refused with the reason its check gives, a valid new value of a parameter
    fixed at start-up because it cannot change. Parameters the node does not own (such as
    ``use_sim_time``) pass; setting a fixed parameter to its current value passes too.
    """
    for parameter in parameters:
        name, value = parameter.name, parameter.value
        if name not in _SPECS or value == getattr(settings, name):
            continue
        reason = _SPECS[name].check(value)
        if reason is not None:
            return f"parameter {name}: {reason}"
        if name not in RUNTIME_PARAMETERS:
            return (
                f"parameter {name} cannot change while sim_node runs (fixed at start-up, "
                f"{getattr(settings, name)!r}); restart the node to use {value!r}"
            )
    return None


def apply_changes(settings: SimSettings, parameters: Sequence[Parameter]) -> SimSettings:
    """``settings`` with the accepted run-time changes applied."""
    changes = {p.name: p.value for p in parameters if p.name in RUNTIME_PARAMETERS}
    return dataclasses.replace(settings, **changes)


__all__ = [
    "PARAMETER_NAMES",
    "RUNTIME_PARAMETERS",
    "SimParameterError",
    "SimSettings",
    "SimSetup",
    "apply_changes",
    "build_setup",
    "change_refusal",
    "declare_sim_parameters",
]
