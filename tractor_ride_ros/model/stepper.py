"""One step at a time: the model as a real-time node drives it.

A :class:`Stepper` owns the state, the step counter and the front axle's road coordinate. Speed
and road may change between steps; each step samples the road at the integrator's stages with
the speed in force for that step.
"""

from __future__ import annotations

import math

import numpy as np

from tractor_ride_ros.model.errors import ModelError
from tractor_ride_ros.model.integrators import make_integrator
from tractor_ride_ros.model.outputs import LiftoffForce, OutputMap, RideOutputs
from tractor_ride_ros.model.road import RoadProfile
from tractor_ride_ros.model.road_input import WheelRoad
from tractor_ride_ros.model.system import RideSystem


def check_speed(speed: float) -> float:
    """A finite, non-negative speed (m/s), or :class:`ModelError` naming the value."""
    speed = float(speed)
    if not math.isfinite(speed) or speed < 0.0:
        raise ModelError(f"speed must be a finite, non-negative number of m/s, got {speed}")
    return speed


class Stepper:
    """The ride model advanced one fixed step per call, from static equilibrium at step 0."""

    def __init__(
        self,
        system: RideSystem,
        road: RoadProfile,
        *,
        integrator: str = "heun",
        dt: float = 0.01,
        speed: float,
        start_position: float = 0.0,
        imu_point: tuple[float, float, float] = (0.0, 0.0, 0.0),
        tire_liftoff: bool = False,
    ) -> None:
        self.system = system
        self.integrator = make_integrator(integrator, system, dt)
        self.dt = self.integrator.dt
        self.road = road
        self.speed = speed
        self.imu_point = imu_point
        self.tire_liftoff = tire_liftoff
        self._output_map = OutputMap(system, imu_point=imu_point, tire_liftoff=tire_liftoff)
        self._wheel_force = LiftoffForce(self._output_map) if tire_liftoff else None
        self._wheel_road = WheelRoad(system.vehicle)
        self.start_position = float(start_position)
        self.position = self.start_position
        self.k = 0
        self.state = np.zeros(system.n_states)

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
        return self._outputs(self.road_input(self.position))

    def step(self) -> RideOutputs:
        """Advance one step and return the outputs of the new state."""
        advance = self._speed * self.dt
        fronts = self.position + advance * np.asarray(self.integrator.stages)
        stages = self.road_input(fronts)
        self.state = self.integrator.step(self.state, stages, self._wheel_force)
        self.position += advance
        self.k += 1
        return self._outputs(stages[-1])  # every integrator's last stage is the step's end

    def _outputs(self, u: np.ndarray) -> RideOutputs:
        out = self._output_map(self.state, u)
        if not np.all(np.isfinite(self.state)):
            raise ModelError(f"state became non-finite at step {self.k} (t = {self.time:.3f} s)")
        return out
