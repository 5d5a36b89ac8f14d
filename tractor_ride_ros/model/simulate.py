"""Offline runs: one scenario (:func:`simulate`) or many at once (:func:`simulate_batch`).

Both return results with a fixed orientation: time along the first axis of a single run, runs
first then time for a batch. Runs that share a vehicle are integrated together, vectorized
across runs; a single linear run with the ``exact`` integrator is solved in one doubling scan.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tractor_ride_ros.model.errors import ModelError
from tractor_ride_ros.model.integrators import Exact, Integrator, make_integrator
from tractor_ride_ros.model.outputs import LiftoffForce, OutputMap, RideOutputs, compute_outputs
from tractor_ride_ros.model.params import VehicleParams
from tractor_ride_ros.model.road_input import WheelRoad
from tractor_ride_ros.model.scenario import Scenario
from tractor_ride_ros.model.stepper import check_speed
from tractor_ride_ros.model.system import RideSystem


@dataclass(frozen=True)
class SimulationResult:
    """A run's time series, time along the first axis (a batch adds a leading run axis).

    ``time (n,)`` is ``k · dt``; ``position (n,)`` the front axle's road coordinate;
    ``states (n, n_states)``; :class:`RideOutputs` with leading shape ``(n,)``.
    """

    time: np.ndarray
    position: np.ndarray
    states: np.ndarray
    outputs: RideOutputs
    integrator: str
    dt: float
    vehicle: VehicleParams

    @property
    def distance(self) -> np.ndarray:
        """Distance travelled by the CG since the start (m)."""
        return self.position - self.position[..., :1]


def as_system(vehicle: VehicleParams | RideSystem) -> RideSystem:
    """The :class:`RideSystem` of a vehicle (built once; passing a system reuses it)."""
    return vehicle if isinstance(vehicle, RideSystem) else RideSystem(vehicle)


def step_count(duration: float, dt: float) -> int:
    """Number of steps of ``dt`` in ``duration``; refuses a duration that is not a multiple."""
    if not np.isfinite(duration) or duration <= 0.0:
        raise ModelError(f"duration must be a positive number of seconds, got {duration}")
    steps = round(duration / dt)
    if steps < 1 or abs(steps * dt - duration) > 1e-9 * max(1.0, duration):
        raise ModelError(f"duration {duration} s is not a whole number of steps of dt = {dt} s")
    return steps


def simulate(
    vehicle: VehicleParams | RideSystem,
    scenario: Scenario,
    *,
    integrator: str | None = None,
    dt: float | None = None,
    duration: float | None = None,
    speed: float | None = None,
    tire_liftoff: bool = False,
    imu_point: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> SimulationResult:
    """Run ``scenario`` from static equilibrium; options override the scenario's settings."""
    batch = simulate_batch(
        [vehicle],
        [scenario],
        integrator=integrator or scenario.integrator,
        dt=dt or scenario.dt,
        duration=duration or scenario.duration,
        speeds=None if speed is None else [speed],
        tire_liftoff=tire_liftoff,
        imu_point=imu_point,
    )
    return SimulationResult(
        time=batch.time,
        position=batch.position[0],
        states=batch.states[0],
        outputs=batch.outputs[0],
        integrator=batch.integrator,
        dt=batch.dt,
        vehicle=batch.vehicle,
    )


def simulate_batch(
    vehicles: Sequence[VehicleParams | RideSystem],
    scenarios: Sequence[Scenario],
    *,
    integrator: str = "exact",
    dt: float = 0.01,
    duration: float | None = None,
    speeds: Sequence[float] | None = None,
    tire_liftoff: bool = False,
    imu_point: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> SimulationResult:
    """Run ``len(scenarios)`` scenarios at once, with one vehicle for all or one per scenario.

    Every run uses the same ``integrator``, ``dt`` and ``duration`` (default: the first
    scenario's); ``speeds`` overrides the scenarios' speeds. ``time`` is shared, ``(n,)``;
    every other array has a leading run axis. ``vehicle`` of the result is the first run's.
    """
    runs = len(scenarios)
    if runs == 0:
        raise ModelError("simulate_batch needs at least one scenario")
    if len(vehicles) not in (1, runs):
        raise ModelError(
            f"give one vehicle or one per scenario: {len(vehicles)} vehicles for {runs} scenarios"
        )
    duration = scenarios[0].duration if duration is None else duration
    known: dict[VehicleParams, RideSystem] = {}
    for vehicle in vehicles:
        system = as_system(vehicle)
        known.setdefault(system.vehicle, system)
    systems = [known[as_vehicle(v)] for v in vehicles]
    systems = systems * runs if len(systems) == 1 else systems
    speed = np.array(
        [check_speed(s) for s in (speeds or [sc.speed for sc in scenarios])], dtype=float
    )
    if speed.size != runs:
        raise ModelError(f"give one speed per scenario: {speed.size} speeds for {runs} scenarios")
    steps = step_count(duration, dt)
    time = np.arange(steps + 1) * dt
    start = np.array([sc.start_position for sc in scenarios], dtype=float)
    position = start[:, None] + speed[:, None] * time[None, :]

    groups: dict[VehicleParams, list[int]] = {}
    for index, system in enumerate(systems):
        groups.setdefault(system.vehicle, []).append(index)
    n_states = systems[0].n_states
    states = np.empty((runs, steps + 1, n_states))
    parts: list[tuple[list[int], RideOutputs]] = []
    for members in groups.values():
        system = systems[members[0]]
        if system.n_states != n_states:
            raise ModelError("every vehicle of a batch must have the same number of axles")
        stepper = make_integrator(integrator, system, dt)
        wheel_road = WheelRoad(system.vehicle)
        inputs = np.stack(
            [wheel_road(scenarios[run].road, position[run], speed[run]) for run in members]
        )
        if isinstance(stepper, Exact) and not tire_liftoff:
            zr = inputs[..., : system.n_wheels]
            group_states = stepper.propagate(np.zeros((*inputs.shape[:-2], n_states)), zr)
        else:
            offsets = np.asarray(stepper.stages) * dt
            stage_inputs = np.stack(
                [
                    wheel_road(
                        scenarios[run].road,
                        position[run, :-1, None] + speed[run] * offsets,
                        speed[run],
                    )
                    for run in members
                ]
            )
            group_states = _step_through(stepper, stage_inputs, tire_liftoff)
        group_outputs = compute_outputs(
            system, group_states, inputs, imu_point=imu_point, tire_liftoff=tire_liftoff
        )
        states[members] = group_states
        parts.append((members, group_outputs))
    return SimulationResult(
        time=time,
        position=position,
        states=states,
        outputs=_in_run_order(parts, runs),
        integrator=integrator,
        dt=float(dt),
        vehicle=systems[0].vehicle,
    )


def _in_run_order(parts: list[tuple[list[int], RideOutputs]], runs: int) -> RideOutputs:
    """One :class:`RideOutputs` with the runs of every vehicle group back in their order."""
    if len(parts) == 1:
        return parts[0][1]  # one vehicle: its group is every run, in order
    fields: dict[str, np.ndarray] = {}
    for name in RideOutputs.__dataclass_fields__:
        first = getattr(parts[0][1], name)
        fields[name] = np.empty((runs, *first.shape[1:]), dtype=first.dtype)
        for members, outputs in parts:
            fields[name][members] = getattr(outputs, name)
    return RideOutputs(**fields)


def as_vehicle(vehicle: VehicleParams | RideSystem) -> VehicleParams:
    """The parameters of a vehicle given as parameters or as a built system."""
    return vehicle.vehicle if isinstance(vehicle, RideSystem) else vehicle


def _step_through(
    integrator: Integrator, stage_inputs: np.ndarray, tire_liftoff: bool
) -> np.ndarray:
    """States ``(runs, n+1, n_states)`` stepped one by one from the road at each stage."""
    runs, steps = stage_inputs.shape[:2]
    wheel_force = LiftoffForce(OutputMap(integrator.system)) if tire_liftoff else None
    states = np.zeros((runs, steps + 1, integrator.system.n_states))
    x = states[:, 0]
    for k in range(steps):
        x = integrator.step(x, stage_inputs[:, k], wheel_force)
        states[:, k + 1] = x
    if not np.all(np.isfinite(states)):
        raise ModelError("the simulation produced non-finite states")
    return states
