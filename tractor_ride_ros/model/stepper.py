"""One step at a time: the model as a real-time node drives it.

A :class:`Stepper` owns the state, the step counter and the front axle's road coordinate. Speed
and road may change between steps; each step samples the road at the integrator's stages with
the speed in force for that step, and the exact integrator takes the road's kinks met during
the step into account.

A step is one matrix product (:class:`~tractor_ride_ros.model.step_map.StepMap`: the next
state, its linear outputs and the gates that tell whether a per-wheel force could act); only a
step where a tire may lift or a stop may touch runs the integrator with the forces, and only a
state with a tire that carries nothing has its outputs clipped the general way.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from tractor_ride_ros.model.errors import ModelError
from tractor_ride_ros.model.integrators import Exact, make_integrator
from tractor_ride_ros.model.lateral import LateralProfile
from tractor_ride_ros.model.outputs import (
    OutputMap,
    Point,
    RideOutputs,
    TireTension,
    tire_tensions,
)
from tractor_ride_ros.model.road import RoadProfile, TrackKinks
from tractor_ride_ros.model.road_input import WheelRoad, feature_kinks
from tractor_ride_ros.model.step_map import StepMap
from tractor_ride_ros.model.system import RideSystem

if TYPE_CHECKING:
    from tractor_ride_ros.model.scenario import Scenario


def check_lateral(system: RideSystem, lateral: LateralProfile | None, what: str = "") -> None:
    """Refuse a lateral acceleration for a vehicle without heights (nothing could carry it)."""
    if lateral is not None and not system.takes_lateral:
        raise ModelError(
            f"{what}a lateral acceleration ({lateral.kind}) needs a vehicle with heights, and "
            f"{system.vehicle.name!r} gives none (cg_height_m, roll_axis_height_m and every "
            "axle's wheel_center_height_m)"
        )


def check_speed(speed: float) -> float:
    """A finite, non-negative speed (m/s), or :class:`ModelError` naming the value."""
    speed = float(speed)
    if not math.isfinite(speed) or speed < 0.0:
        raise ModelError(f"speed must be a finite, non-negative number of m/s, got {speed}")
    return speed


class Stepper:
    """The ride model advanced one fixed step per call, from static equilibrium at step 0.

    ``tire_liftoff`` is taken as given (a scenario's choice is the caller's to pass). Without
    lift-off, a step whose state has a tire in tension says so: :meth:`tire_tension`.
    ``imu_point`` is the first unit's IMU point, the others at their CG, or one point per unit.
    ``lateral`` is the lateral acceleration against the simulation time (m/s², +y left; none:
    straight running); only a vehicle that gives its heights takes one.
    """

    def __init__(
        self,
        system: RideSystem,
        road: RoadProfile,
        *,
        integrator: str = "exact",
        dt: float = 0.01,
        speed: float,
        start_position: float = 0.0,
        imu_point: Point | Sequence[Point] = (0.0, 0.0, 0.0),
        tire_liftoff: bool,
        lateral: LateralProfile | None = None,
    ) -> None:
        self.system = system
        self.integrator = make_integrator(integrator, system, dt)
        self.dt = self.integrator.dt
        self.speed = speed
        self.imu_point = imu_point
        self.tire_liftoff = tire_liftoff
        self._output_map = OutputMap(system, imu_point=imu_point, tire_liftoff=tire_liftoff)
        forces = self._output_map.forces
        self._wheel_force = forces if forces.active else None
        self._step_map = StepMap(self.integrator, self._output_map)
        self._wheel_road = WheelRoad(system.combination)
        self._exact = self.integrator if isinstance(self.integrator, Exact) else None
        self._stages = np.asarray(self.integrator.stages)
        self.road = road
        self.lateral = lateral
        self.start_position = float(start_position)
        self.position = self.start_position
        self.k = 0
        self.state = np.zeros(system.n_states)
        self._last: RideOutputs | None = None

    @classmethod
    def for_scenario(
        cls,
        system: RideSystem,
        scenario: Scenario,
        *,
        integrator: str | None = None,
        dt: float | None = None,
        tire_liftoff: bool | None = None,
        imu_point: Point | Sequence[Point] = (0.0, 0.0, 0.0),
    ) -> Stepper:
        """A stepper of ``scenario`` as it is written; a keyword given replaces its value.

        The scenario gives the sampled road, speed, start, lateral input, integrator, step and
        lift-off.
        """
        return cls(
            system,
            scenario.sampled_road(),
            integrator=scenario.integrator if integrator is None else integrator,
            dt=scenario.dt if dt is None else dt,
            speed=scenario.speed,
            start_position=scenario.start_position,
            imu_point=imu_point,
            tire_liftoff=scenario.tire_liftoff if tire_liftoff is None else tire_liftoff,
            lateral=scenario.lateral,
        )

    @property
    def road(self) -> RoadProfile:
        """The road in use; a new one applies from the next step."""
        return self._road

    @road.setter
    def road(self, road: RoadProfile) -> None:
        self._road = road
        start, end = road.extent
        # Every wheel before the road, or every wheel past it: a level road, nothing to sample.
        self._level = (start, end + float(self._wheel_road.offsets.max()))
        stages = len(self._stages)
        before, after = (np.tile(u, (stages, 1)) for u in self._wheel_road.beyond(road))
        before.setflags(write=False)
        after.setflags(write=False)
        self._beyond = (before, after)
        self._kinks: tuple[TrackKinks, TrackKinks] | None = None
        if self._exact is not None and self._exact.takes_kinks:
            kinks = feature_kinks(road)
            every = np.concatenate([kinks[0].x, kinks[1].x])
            if every.size:
                self._kinks = kinks
                # A step can only meet a kink if its wheels' span reaches it.
                self._kink_span = (
                    float(every.min()),
                    float(every.max()) + float(self._wheel_road.offsets.max()),
                )

    @property
    def lateral(self) -> LateralProfile | None:
        """The lateral acceleration against time in use (None: 0); a new one applies next step."""
        return self._lateral

    @lateral.setter
    def lateral(self, lateral: LateralProfile | None) -> None:
        check_lateral(self.system, lateral)
        self._lateral = lateral

    @property
    def speed(self) -> float:
        """Forward speed (m/s); may change between steps."""
        return self._speed

    @speed.setter
    def speed(self, value: float) -> None:
        self._speed = check_speed(value)

    @property
    def time(self) -> float:
        """Simulation time of the current state, exactly ``k · dt`` (s)."""
        return self.k * self.dt

    @property
    def distance(self) -> float:
        """Distance travelled by the CG since the start (m)."""
        return self.position - self.start_position

    def road_input(self, front: float | np.ndarray) -> np.ndarray:
        """``[zr, żr]`` under the wheels with the front axle at ``front``."""
        return self._wheel_road(self.road, np.asarray(front), self._speed)

    def output(self) -> RideOutputs:
        """Outputs of the current state."""
        u = self.road_input(self.position)
        if self.system.takes_lateral:
            u = self._with_lateral(u[None], np.array([0.0]))[0]
        return self._outputs(u)

    def step(self) -> RideOutputs:
        """Advance one step and return the outputs of the new state."""
        advance = self._speed * self.dt
        fronts = self.position + advance * self._stages
        stages = self.stage_inputs(fronts)
        step_map = self._step_map
        v = step_map.vector(self.state, stages) @ step_map.main
        kinks = self._kink_forcing(fronts)
        if kinks is not None and step_map.kink is not None:
            v += kinks @ step_map.kink
        self.position += advance
        self.k += 1
        end = stages[-1]  # every integrator's last stage is the step's end
        if step_map.clear(v, step_map.gates):
            self.state = v[step_map.state]
            self._last = self._output_map.step_outputs(v[step_map.outputs], self.state, end)
        else:
            self._last = self._forced(v, stages)
        return self._last

    def stage_inputs(self, fronts: np.ndarray) -> np.ndarray:
        """The inputs at the stages of the next step, the front axle at ``fronts`` (m).

        The road under the wheels, then (a vehicle with heights) ``a_y`` at the stages' times.
        """
        road = self._road_at(fronts)
        if self.system.takes_lateral:
            return self._with_lateral(road, self._stages)
        return road

    def _road_at(self, fronts: np.ndarray) -> np.ndarray:
        """The road input at the stages of a step.

        Nothing to sample with every wheel before the road or every wheel past it: level road.
        """
        first, last = self._level
        if fronts[-1] < first:
            return self._beyond[0]
        if fronts[0] > last:
            return self._beyond[1]
        return self.road_input(fronts)

    def _with_lateral(self, road: np.ndarray, fractions: np.ndarray) -> np.ndarray:
        """``[zr, żr, a_y]`` at the fractions of the step from the current state, a new array."""
        inputs = np.empty((len(road), road.shape[1] + 1))
        inputs[:, :-1] = road
        if self._lateral is None:
            inputs[:, -1] = 0.0
        else:
            inputs[:, -1] = self._lateral((self.k + fractions) * self.dt)
        return inputs

    def _forced(self, v: np.ndarray, stages: np.ndarray) -> RideOutputs:
        """A step whose gates are open: the forces where one may act, outputs clipped.

        ``v`` is the step's product (its kinks included); the exact integrator takes its forces
        from the contacts at both ends that ``v`` holds, the others step again with them.
        """
        step_map, output_map, forces = self._step_map, self._output_map, self._wheel_force
        linear = v[step_map.state]
        if forces is None or step_map.clear(v, step_map.force_gates):
            state = linear  # no force acts: only the outputs need clipping
        elif self._exact is not None:
            start, finish = (v[columns] for columns in step_map.contacts)
            state = self._exact.correct(
                linear,
                forces.from_contact(start),
                lambda held: forces.from_contact(finish + held @ forces.contact_x),
            )
        else:
            state = self.integrator.step(self.state, stages, forces)
        y = v[step_map.outputs]
        if state is not linear:
            y = y + (state - linear) @ output_map.state_rows
        self.state = state
        if not np.all(np.isfinite(state)):
            raise ModelError(f"state became non-finite at step {self.k} (t = {self.time:.3f} s)")
        return output_map.finish(y, state, stages[-1])

    def tire_tension(self) -> tuple[TireTension, ...]:
        """The tires in tension in the current state (a run without lift-off), with the load."""
        outputs = self._last if self._last is not None else self.output()
        return tire_tensions(outputs, np.asarray(self.time), self.system.vehicle.wheel_names)

    def _kink_forcing(self, fronts: np.ndarray) -> np.ndarray | None:
        """The road kinks' share of this step (exact integrator), or None if it meets none."""
        if self._kinks is None or self._exact is None:
            return None
        first, last = self._kink_span
        if fronts[-1] < first or fronts[0] > last:
            return None
        events = self._wheel_road.kink_events(self._kinks, fronts[[0, -1]], self._speed)
        if not len(events):
            return None
        terms = self._exact.kink_forcing(events.wheel, events.lag, events.rise, events.rate)
        total: np.ndarray = terms.sum(axis=0)
        return total

    def _outputs(self, u: np.ndarray) -> RideOutputs:
        out = self._output_map(self.state, u)
        if not np.all(np.isfinite(self.state)):
            raise ModelError(f"state became non-finite at step {self.k} (t = {self.time:.3f} s)")
        self._last = out
        return out
