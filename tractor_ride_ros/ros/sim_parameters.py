"""Parameters of ``sim_node``: their specs, the set-up they build, and the change policy.

Every parameter has a type, a range and a meaning in :data:`SPECS` (a
:class:`~tractor_ride_ros.ros.parameters.ParameterTable`: descriptors with ranges, integers
accepted for doubles, checks that never raise). Values are checked at start-up
(:func:`declare_sim_parameters` and :func:`build_setup`, which raise :class:`SimParameterError`
naming the parameter) and on every change (:func:`change_refusal`, the node's on-set check,
whose refusal reaches the caller of ``set_parameters``). Only the ``runtime`` parameters may
change while the node runs; the others shape the model, the timing or the outputs, are
``read_only`` and fixed at start-up.

``integrator``, ``dt``, ``speed`` and ``tire_liftoff`` default to the scenario's values, so a
scenario file alone describes a run; ``duration`` 0 runs until stopped (the scenario's duration
is for offline runs).

The node drives on the scenario's road as sampled for publication (``sample_spacing_m``), the
road it records on ``road_profile``, so that a log holds exactly the road its states came from;
a road that would be sampled into more than :data:`MAX_SCENARIO_SAMPLES` samples is refused
before it is allocated.

Re-simulation (``resimulate_from``: a log written by ``sim_node``): the vehicle, the scenario
and the parameters of :data:`RESIMULATED` come from the log's metadata (the files and values
given are not used), the road from its ``road_profile`` messages at their recorded steps
(:mod:`tractor_ride_ros.ros.recorded_run`); the run is not real time and lasts the recorded
number of steps unless ``duration`` is given. The log it writes (``bag_path``) can never be the
log it reads.

The README's parameter table and ``config/sim_node.yaml`` are generated from :data:`SPECS`
(:mod:`tractor_ride_ros.ros.parameter_docs`, ``make parameter-docs``); a test checks that they
agree.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

from rclpy.node import Node

from tractor_ride_ros import __version__
from tractor_ride_ros.interface import (
    DEFAULT_IMU_FRAME,
    DEFAULT_ODOM_FRAME,
    DEFAULT_VEHICLE_FILE,
    RunSettings,
    dt_ns,
)
from tractor_ride_ros.model import (
    INTEGRATORS,
    ModelError,
    RideSystem,
    SampledRoad,
    Scenario,
    StabilityError,
    Stepper,
    Vehicle,
    default_config_dir,
    load_combination,
    load_scenario,
)
from tractor_ride_ros.model.simulate import step_count
from tractor_ride_ros.ros.cmd_vel_intake import CmdVelLimits, CommandAt
from tractor_ride_ros.ros.errors import SimParameterError
from tractor_ride_ros.ros.parameters import (
    CHECK_FAILURES,
    ParameterSpec,
    ParameterTable,
    reject_sim_time,
)
from tractor_ride_ros.ros.recorded_run import ParameterChangeAt, RoadChange, read_recorded_run

DEFAULT_SCENARIO_FILE: Final = "scenarios/paper_bump.yaml"
"""The package's scenario (in its ``config/`` folder): the paper's bump test."""

MAX_SCENARIO_SAMPLES: Final = 1_000_000
"""Most samples of a scenario's road as the node samples it (checked before allocating)."""

MIN_REALTIME_DT: Final = 0.001
"""Shortest step (s) in real time: a Python timer keeps 1 kHz, not faster."""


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
    overwrite: bool = False
    resimulate_from: str = ""
    real_time_factor: float = 0.0
    road_min_interval: float = 1.0
    wait_for_subscribers: int = 0
    wait_for_subscribers_timeout: float = 0.0
    start_paused: bool = False
    marker_period: float = 0.1
    cmd_vel_timeout: float = 0.5
    max_lateral_acceleration: float = 9.81

    @property
    def dt_ns(self) -> int:
        """The step in integer nanoseconds: stamps are ``start + k · dt_ns`` exactly."""
        return dt_ns(self.dt)

    @property
    def imu_point(self) -> tuple[float, float, float]:
        """IMU position from the CG, body frame (m)."""
        return self.imu_x, self.imu_y, self.imu_z

    @property
    def steps(self) -> int | None:
        """Number of steps the run lasts, or None to run until stopped."""
        return step_count(self.duration, self.dt) if self.duration > 0.0 else None

    @property
    def cmd_vel_limits(self) -> CmdVelLimits:
        """What a ``cmd_vel`` command is judged by: the speed's range, ``|a_y|``, the timeout."""
        return CmdVelLimits(
            float(SPECS["speed"].high or math.inf),
            self.max_lateral_acceleration,
            round(self.cmd_vel_timeout * 1e9),
        )

    @property
    def road_min_interval_steps(self) -> int:
        """``road_min_interval`` in whole steps (rounded up)."""
        return math.ceil(self.road_min_interval / self.dt - 1e-9)


RUN_PARAMETERS: Final = tuple(
    item.name
    for item in dataclasses.fields(RunSettings)
    if item.name in {f.name for f in dataclasses.fields(SimSettings)}
)
"""Parameters the log's ``run`` record keeps, under the same names."""
RESIMULATED: Final = tuple(name for name in RUN_PARAMETERS if name not in ("duration", "realtime"))
"""Parameters a re-simulation takes from the log."""


def run_settings(
    settings: SimSettings, *, start_position: float, start_ns: int, start_time: str, node: str
) -> RunSettings:
    """The log's ``run`` record of a run with ``settings``, started as given."""
    return RunSettings(
        **{name: getattr(settings, name) for name in RUN_PARAMETERS},
        start_position=float(start_position),
        start_stamp_ns=start_ns,
        start_time=start_time,
        node=node,
        package_version=__version__,
        resimulated_from=settings.resimulate_from,
    )


@dataclass(frozen=True)
class SimSetup:
    """Checked settings and what they load: the vehicle, the scenario and a ready stepper.

    ``road`` is the stepper's road at step 0, the scenario's sampled. ``start_ns``,
    ``road_changes``, ``parameter_changes`` and ``commands`` are set when re-simulating a log:
    the stamp of its step 0, the roads it took after step 0, its recorded speed changes and
    ``cmd_vel`` commands, in order.
    """

    settings: SimSettings
    vehicle: Vehicle
    scenario: Scenario
    stepper: Stepper
    road: SampledRoad
    start_ns: int | None = None
    road_changes: tuple[RoadChange, ...] = ()
    parameter_changes: tuple[ParameterChangeAt, ...] = ()
    commands: tuple[CommandAt, ...] = ()


# --- the specs -----------------------------------------------------------------------------


class _FromScenario:
    def __repr__(self) -> str:
        return "the scenario's"


FROM_SCENARIO: Final = _FromScenario()
"""Default marker: the scenario's value (``integrator``, ``dt``, ``speed``, ``tire_liftoff``)."""


def _dt(value: float) -> str | None:
    if abs(value * 1e9 - round(value * 1e9)) > 1e-3:
        return f"must be a whole number of nanoseconds, got {value!r} s"
    return None


def _bag_path(value: str) -> str | None:
    if value and Path(value).suffix != ".mcap":
        return f"must name an .mcap file, got {value!r}"
    return None


def _log_file(value: str) -> str | None:
    if not value or Path(value).is_file():
        return None
    return f"no such log file {value!r}"


SPECS: Final[dict[str, ParameterSpec]] = {
    "vehicle_file": ParameterSpec(
        DEFAULT_VEHICLE_FILE,
        "vehicle YAML file, a vehicle alone or a combination (units); errors name the file, "
        "the key and the reason",
        config_file=True,
        allow_empty=False,
    ),
    "scenario_file": ParameterSpec(
        DEFAULT_SCENARIO_FILE, "scenario YAML file", config_file=True, allow_empty=False
    ),
    "integrator": ParameterSpec(
        FROM_SCENARIO,
        "the integrator (the shipped scenarios: exact, paper_bump: heun)",
        kind=str,
        choices=tuple(sorted(INTEGRATORS)),
    ),
    "dt": ParameterSpec(
        FROM_SCENARIO,
        f"fixed step and timer period: a whole number of ns, >= {MIN_REALTIME_DT:g} s in real "
        "time; a step unstable for the vehicle is refused with the largest stable one",
        kind=float,
        low=1e-4,
        high=0.1,
        unit="s",
        check=_dt,
    ),
    "speed": ParameterSpec(
        FROM_SCENARIO,
        "forward speed, from the next step",
        kind=float,
        low=0.0,
        high=60.0,
        unit="m/s",
        runtime=True,
    ),
    "cmd_vel_timeout": ParameterSpec(
        0.5,
        "a cmd_vel stamped longer before the step it would drive is stale (counted, the command "
        "in force stays), and a silence this long after a command holds it (counted once); "
        "0: no limit",
        low=0.0,
        high=3600.0,
        unit="s",
        runtime=True,
    ),
    "max_lateral_acceleration": ParameterSpec(
        9.81,
        "largest |a_y| = |linear.x * angular.z| a cmd_vel may ask for (1 g: beyond the grip of "
        "any truck tire)",
        low=0.1,
        high=30.0,
        unit="m/s^2",
        runtime=True,
    ),
    "realtime": ParameterSpec(
        True,
        "step on a wall-clock timer; false: steps paced by real_time_factor, publishing /clock",
    ),
    "real_time_factor": ParameterSpec(
        0.0,
        "when realtime is false: simulated seconds per wall second (0: as fast as possible, "
        "1: real time, 10: ten times faster); > 0 keeps every state for reliable subscribers",
        low=0.0,
        high=1000.0,
        runtime=True,
    ),
    "duration": ParameterSpec(
        0.0, "run length; 0 runs until stopped", low=0.0, high=1e6, unit="s"
    ),
    "record": ParameterSpec(True, "record the run to an MCAP log"),
    "bag_path": ParameterSpec(
        "",
        "MCAP log file; empty: bags/<scenario>_<UTC time>.mcap (working folder)",
        check=_bag_path,
    ),
    "overwrite": ParameterSpec(False, "replace an existing log at bag_path"),
    "resimulate_from": ParameterSpec(
        "",
        "a sim_node log to run again from its metadata and recorded road; empty: none",
        check=_log_file,
    ),
    "tire_liftoff": ParameterSpec(
        FROM_SCENARIO,
        "tires cannot pull on the road (Fz = max(0, ...)), lifted tires are flagged; false runs "
        "the paper's linear model (the shipped scenarios: true, paper_bump: false)",
        kind=bool,
    ),
    "imu_x": ParameterSpec(0.0, "IMU position ahead of the CG", low=-20.0, high=20.0, unit="m"),
    "imu_y": ParameterSpec(0.0, "IMU position left of the CG", low=-20.0, high=20.0, unit="m"),
    "imu_z": ParameterSpec(0.0, "IMU position above the CG", low=-20.0, high=20.0, unit="m"),
    "odom_frame": ParameterSpec(DEFAULT_ODOM_FRAME, "frame of body_pose", allow_empty=False),
    "imu_frame": ParameterSpec(DEFAULT_IMU_FRAME, "frame of imu/data", allow_empty=False),
    "max_road_samples": ParameterSpec(
        100_000,
        "most samples a road_profile message may have",
        low=2,
        high=1_000_000,
        runtime=True,
    ),
    "max_road_elevation": ParameterSpec(
        1.0,
        "largest |elevation| a road_profile may hold",
        low=0.001,
        high=10.0,
        unit="m",
        runtime=True,
    ),
    "road_min_interval": ParameterSpec(
        1.0,
        "shortest simulated time between two roads taken from road_profile; a road that comes "
        "sooner waits, and a later one replaces it",
        low=0.0,
        high=3600.0,
        unit="s",
        runtime=True,
    ),
    "diagnostics_period": ParameterSpec(
        1.0, "period of /diagnostics", low=0.05, high=3600.0, unit="s"
    ),
    "wait_for_subscribers": ParameterSpec(
        0,
        "before step 0, wait until this many nodes subscribe to the state topics (0: start at "
        "once)",
        low=0,
        high=100,
    ),
    "wait_for_subscribers_timeout": ParameterSpec(
        0.0,
        "longest wall time to wait for them, then start anyway with a warning (0: no limit)",
        low=0.0,
        high=86400.0,
        unit="s",
    ),
    "start_paused": ParameterSpec(
        False, "wait before step 0 until the ~/start service (std_srvs/Trigger) is called"
    ),
    "marker_period": ParameterSpec(
        0.1, "period of markers in simulated time (0: none)", low=0.0, high=3600.0, unit="s"
    ),
}
"""Every parameter with its type, default, range and meaning, in declaration order."""

PARAMETER_NAMES: Final = tuple(SPECS)
"""Every parameter the node declares, in declaration order."""
RUNTIME_PARAMETERS: Final = frozenset(name for name, spec in SPECS.items() if spec.runtime)
"""Parameters that may change while the node runs; each applies from the next step."""


def parameter_table() -> ParameterTable:
    """A fresh table of :data:`SPECS` for one node."""
    return ParameterTable(SPECS, SimParameterError)


# --- set-up --------------------------------------------------------------------------------


def _scenario_default(scenario: Scenario, name: str) -> Any:
    return {
        "integrator": scenario.integrator,
        "dt": scenario.dt,
        "speed": scenario.speed,
        "tire_liftoff": scenario.tire_liftoff,
    }[name]


def _file_error(path: str, error: BaseException) -> str:
    if isinstance(error, MemoryError):
        return f"{path}: what it describes does not fit in memory"
    return f"{path}: {error}"


def load_any_vehicle(path: str) -> Vehicle:
    """A vehicle file's vehicle: alone, or a ``Combination`` when the file has ``units``.

    The file's keys decide (:func:`load_combination` reads both kinds, and names the file and
    the key path of any fault, ``units[1].fifth_wheel.kingpin_x_m``). A vehicle alone, or a
    combination file of one unit, runs as a ``VehicleParams``, so its logs and messages
    are those the tractor always had.
    """
    chain = load_combination(path)
    return chain if len(chain.units) > 1 else chain.units[0].vehicle


def _load(name: str, path: str, loader: Callable[[str], Any]) -> Any:
    try:
        return loader(path)
    except ModelError as error:
        raise SimParameterError(f"parameter {name}: {error}") from None
    except (UnicodeError, OSError, MemoryError, RecursionError) as error:
        raise SimParameterError(f"parameter {name}: {_file_error(path, error)}") from None


def declare_sim_parameters(node: Node, table: ParameterTable) -> SimSetup:
    """Declare every parameter on ``node`` (overrides from ``--ros-args`` apply) and check them.

    Raises
    ------
    SimParameterError
        A value is out of range, a file cannot be loaded (the model's message names the file
        and key), the integrator is unknown, ``dt`` is unstable for the vehicle, or
        ``use_sim_time`` is true.
    """
    reason = reject_sim_time(
        "sim_node", {"use_sim_time": node.get_parameter("use_sim_time").value}
    )
    if reason is not None:
        raise SimParameterError(reason)
    config_dir = default_config_dir()
    values: dict[str, Any] = {}
    scenario: Scenario | None = None
    for name, spec in SPECS.items():
        default = spec.default
        if spec.config_file:
            default = str(config_dir / default)
        elif default is FROM_SCENARIO:
            if scenario is None:
                scenario = _load("scenario_file", values["scenario_file"], load_scenario)
            default = _scenario_default(scenario, name)
        values[name] = table.declare_one(node, name, default)
    return build_setup(values)


def _defaults() -> dict[str, Any]:
    """The specs' own defaults (not those taken from files or the scenario)."""
    return {
        name: spec.default
        for name, spec in SPECS.items()
        if not spec.config_file and spec.default is not FROM_SCENARIO
    }


def _check(values: Mapping[str, Any]) -> None:
    for name, value in values.items():
        reason = SPECS[name].refusal(SPECS[name].coerce(value))
        if reason is not None:
            raise SimParameterError(f"parameter {name}: {reason}")
    if values["realtime"] and values["dt"] < MIN_REALTIME_DT:
        raise SimParameterError(
            f"parameter dt: must be >= {MIN_REALTIME_DT:g} s in real time, got {values['dt']!r} "
            "(realtime:=false runs any step)"
        )
    if values["realtime"] and values["real_time_factor"] != 0.0:
        raise SimParameterError(
            "parameter real_time_factor: paces runs with realtime:=false; a real-time run keeps "
            "the wall clock, so leave it 0"
        )


def _same_file(first: str, second: str) -> bool:
    try:
        return os.path.samefile(first, second)
    except OSError:
        return os.path.abspath(first) == os.path.abspath(second)


def _check_destination(settings: SimSettings) -> None:
    """Refuse a ``bag_path`` that exists (without ``overwrite``) or is the log re-simulated."""
    if not (settings.record and settings.bag_path):
        return
    bag = settings.bag_path
    if settings.resimulate_from and _same_file(bag, settings.resimulate_from):
        raise SimParameterError(
            f"parameter bag_path: {bag} is the log being re-simulated (resimulate_from); the "
            "new run needs a file of its own"
        )
    try:
        os.lstat(bag)
        exists = True
    except (FileNotFoundError, NotADirectoryError):  # the recorder creates it, or says why not
        exists = False
    except OSError as error:  # a name the system refuses (too long), a folder not readable
        raise SimParameterError(f"parameter bag_path: {_file_error(bag, error)}") from None
    if exists and not settings.overwrite:
        raise SimParameterError(
            f"parameter bag_path: {bag} exists already; a log is never overwritten unless "
            "overwrite is true"
        )


def sampled_road(scenario: Scenario, max_samples: int) -> SampledRoad:
    """The scenario's road as the node drives and records it, at most ``max_samples`` samples.

    The sample count is bounded before anything is allocated.

    Raises
    ------
    SimParameterError
        ``parameter scenario_file: ...``: the road cannot be sampled or has too many samples.
    """
    road = scenario.road
    count: float
    if isinstance(road, SampledRoad):
        count = road.x.size
    else:
        start, end = road.extent
        count = (end - start) / scenario.sample_spacing + 1
    if not count <= max_samples:
        raise SimParameterError(
            f"parameter scenario_file: {scenario.name}: its road would have {count:.3g} samples "
            f"(sample_spacing_m {scenario.sample_spacing:g} over {_extent(road)}), more than "
            f"{max_samples}"
        )
    try:
        return scenario.sampled_road()
    except ModelError as error:
        raise SimParameterError(f"parameter scenario_file: {error}") from None


def _extent(road: Any) -> str:
    start, end = road.extent
    return f"x {start:g}..{end:g} m"


def build_setup(values: Mapping[str, Any]) -> SimSetup:
    """Check a set of parameter values and load what they name (or the log's).

    Values not given take the specs' defaults; files and scenario values must be given.
    """
    values = {**_defaults(), **values}
    values = {name: SPECS[name].coerce(value) for name, value in values.items()}
    _check(values)
    source = values["resimulate_from"]
    recorded = read_recorded_run(source) if source else None
    if recorded is not None:
        run = recorded.record.run
        values = {**values, **{name: getattr(run, name) for name in RESIMULATED}}
        values["realtime"] = False
        if not values["duration"] > 0.0:
            values["duration"] = recorded.steps * values["dt"]
        _check(values)  # the log's values meet the same ranges
    settings = SimSettings(**values)
    _check_destination(settings)
    if recorded is not None:
        vehicle, scenario = recorded.record.vehicle, recorded.scenario
    else:
        vehicle = _load("vehicle_file", settings.vehicle_file, load_any_vehicle)
        scenario = _load("scenario_file", settings.scenario_file, load_scenario)
    road = sampled_road(scenario, MAX_SCENARIO_SAMPLES if recorded is None else 2**62)
    try:
        step_count(settings.duration or settings.dt, settings.dt)
    except ModelError as error:
        raise SimParameterError(f"parameter duration: {error}") from error
    vehicle_source = "vehicle_file" if recorded is None else "resimulate_from"
    try:
        system = RideSystem(vehicle)
    except ModelError as error:
        raise SimParameterError(f"parameter {vehicle_source}: {error}") from error
    try:
        stepper = Stepper(
            system,
            road,
            integrator=settings.integrator,
            dt=settings.dt,
            speed=settings.speed,
            start_position=scenario.start_position,
            imu_point=settings.imu_point,
            tire_liftoff=settings.tire_liftoff,
            lateral=scenario.lateral,
        )
    except StabilityError as error:  # the step, for this integrator and vehicle
        raise SimParameterError(f"parameter dt: {error}") from error
    except ModelError as error:
        raise SimParameterError(f"parameter {vehicle_source}: {error}") from error
    if recorded is None:
        return SimSetup(settings, vehicle, scenario, stepper, road)
    return SimSetup(
        settings,
        vehicle,
        scenario,
        stepper,
        road,
        recorded.start_ns,
        recorded.road_changes,
        recorded.parameter_changes,
        recorded.commands,
    )


# --- change policy -------------------------------------------------------------------------


def change_refusal(settings: SimSettings, changes: Mapping[str, Any]) -> str | None:
    """Why a set of run-time changes must be refused (beyond each value's own checks), or None.

    ``use_sim_time`` cannot become true (the node is a clock source); ``real_time_factor``
    cannot change in a real-time run. A parameter fixed at start-up is ``read_only``, so rclpy
    refuses a change of it before this is asked.
    """
    reason = reject_sim_time("sim_node", changes)
    if reason is not None:
        return reason
    if "real_time_factor" in changes and settings.realtime:
        return (
            "parameter real_time_factor: paces runs with realtime:=false; this run keeps the "
            "wall clock"
        )
    for name, value in changes.items():
        if name in SPECS and name not in RUNTIME_PARAMETERS and value != getattr(settings, name):
            return f"parameter {name} is fixed at start-up ({getattr(settings, name)!r})"
    return None


def apply_changes(settings: SimSettings, changes: Mapping[str, Any]) -> SimSettings:
    """``settings`` with the accepted run-time changes applied."""
    accepted = {name: value for name, value in changes.items() if name in RUNTIME_PARAMETERS}
    return dataclasses.replace(settings, **accepted)


__all__ = [
    "CHECK_FAILURES",
    "DEFAULT_SCENARIO_FILE",
    "FROM_SCENARIO",
    "MAX_SCENARIO_SAMPLES",
    "MIN_REALTIME_DT",
    "PARAMETER_NAMES",
    "RESIMULATED",
    "RUNTIME_PARAMETERS",
    "RUN_PARAMETERS",
    "SPECS",
    "ParameterSpec",
    "SimParameterError",
    "SimSettings",
    "SimSetup",
    "apply_changes",
    "build_setup",
    "change_refusal",
    "declare_sim_parameters",
    "parameter_table",
    "run_settings",
    "sampled_road",
]
