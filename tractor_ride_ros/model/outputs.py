"""What the model reports at each step, computed from states and road input.

Every field is an array whose leading shape is that of the states it came from: ``()`` for one
step of a :class:`~tractor_ride_ros.model.stepper.Stepper`, ``(n_samples,)`` for a simulation,
``(n_runs, n_samples)`` for a batch. Per-wheel fields end in an axis of ``n_wheels`` in the
order of :attr:`VehicleParams.wheel_names`; per-axle fields in one of ``n_axles``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import cache

import numpy as np

from tractor_ride_ros.model.system import BODY_DOF, RideSystem


@dataclass(frozen=True)
class RideOutputs:
    """Body motion, IMU, wheel and tire states; SI units (m, rad, s, N).

    ``suspension_deflection`` is ``zu - zs`` (positive: compression). ``tire_load`` is the
    vertical load of each tire on the ground including its static share; ``lifted`` flags a tire
    whose load is not positive. ``load_transfer_ratio`` is ``(ΣFz_right − ΣFz_left) / ΣFz``
    (positive: load moved to the right; ±1: one side unloaded), per axle and overall.
    ``imu_specific_force`` is in the body-fixed IMU frame and includes gravity (REP-145: +g on
    z at rest).
    """

    bounce: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    bounce_rate: np.ndarray
    roll_rate: np.ndarray
    pitch_rate: np.ndarray
    vertical_acceleration: np.ndarray
    roll_acceleration: np.ndarray
    pitch_acceleration: np.ndarray
    imu_specific_force: np.ndarray
    wheel_position: np.ndarray
    wheel_velocity: np.ndarray
    road_elevation: np.ndarray
    road_velocity: np.ndarray
    suspension_deflection: np.ndarray
    tire_load: np.ndarray
    lifted: np.ndarray
    load_transfer_ratio_axle: np.ndarray
    load_transfer_ratio: np.ndarray

    def __getitem__(self, index: int | slice | tuple[int | slice, ...]) -> RideOutputs:
        """The outputs at ``index`` of the leading axes (a sample, a run, a range)."""
        return RideOutputs(**{f.name: getattr(self, f.name)[index] for f in fields(self)})

    def body_point_acceleration(self, x: float, y: float) -> np.ndarray:
        """Vertical acceleration (m/s²) of the body point ``(x, y)`` from the CG (small angles)."""
        return (
            self.vertical_acceleration - x * self.pitch_acceleration + y * self.roll_acceleration
        )


class OutputMap:
    """The output equation ``y = C x + D u + y0`` of one vehicle, built once and applied often.

    Positions, rates and the road input are read from ``x`` and ``u`` as they are; the outputs
    that mix them (accelerations, the IMU point's acceleration, suspension deflections, tire
    loads) come from one matrix product. Only the IMU's rotation into the body frame and the
    load transfer ratios are nonlinear. Lift-off adds, where a tire would pull, the force that
    cancels the pull (``max(0, −Fz)``) through the matrix ``E``. Accelerations come from the
    equations of motion, so they hold at the instant of the state.
    """

    def __init__(
        self,
        system: RideSystem,
        *,
        imu_point: tuple[float, float, float] = (0.0, 0.0, 0.0),
        tire_liftoff: bool = False,
    ) -> None:
        self.system = system
        self.tire_liftoff = tire_liftoff
        n_dof, n_states, n_wheels = system.n_dof, system.n_states, system.n_wheels
        state = np.eye(n_states)
        acceleration_x, acceleration_u = system.a[n_dof:], system.b[n_dof:]
        acceleration_f = system.b_wheel_force[n_dof:]
        px, py, pz = imu_point
        # Linearized acceleration of the IMU point in the world frame (gravity added later).
        imu = np.array([[0.0, 0.0, pz], [0.0, -pz, 0.0], [1.0, py, -px]])
        kt = np.diag(system.input_stiffness[BODY_DOF:])
        ct = np.diag(system.input_damping[BODY_DOF:])
        wheels = state[BODY_DOF:n_dof]
        wheel_rates = state[n_dof + BODY_DOF :]
        rows_x = {
            "q_acc": acceleration_x,
            "imu_world": imu @ acceleration_x[:BODY_DOF],
            "deflection": wheels - system.body_to_wheel @ state[:BODY_DOF],
            "tire_load": -(kt[:, None] * wheels + ct[:, None] * wheel_rates),
        }
        rows_u = {
            "q_acc": acceleration_u,
            "imu_world": imu @ acceleration_u[:BODY_DOF],
            "deflection": np.zeros((n_wheels, 2 * n_wheels)),
            "tire_load": np.hstack([np.diag(kt), np.diag(ct)]),
        }
        self.slices: dict[str, slice] = {}
        start = 0
        for name, rows in rows_x.items():
            self.slices[name] = slice(start, start + rows.shape[0])
            start += rows.shape[0]
        self.c_t = np.ascontiguousarray(np.vstack(list(rows_x.values())).T)
        self.d_t = np.ascontiguousarray(np.vstack(list(rows_u.values())).T)
        self.offset = np.zeros(start)
        self.offset[self.slices["imu_world"].stop - 1] = system.vehicle.gravity
        self.offset[self.slices["tire_load"]] = system.static_tire_load
        lift = np.zeros((start, n_wheels))
        lift[self.slices["q_acc"]] = acceleration_f
        lift[self.slices["imu_world"]] = imu @ acceleration_f[:BODY_DOF]
        lift[self.slices["tire_load"]] = np.eye(n_wheels)
        self.e_t = lift.T

    def tire_load_linear(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Tire loads ``Fstatic + Kt (zr − zu) + Ct (żr − żu)`` before lift-off clipping (N)."""
        rows = self.slices["tire_load"]
        return x @ self.c_t[:, rows] + u @ self.d_t[:, rows] + self.offset[rows]

    def __call__(self, x: np.ndarray, u: np.ndarray) -> RideOutputs:
        """Outputs for states ``x (..., n_states)`` and road input ``u (..., 2 n_wheels)``."""
        y = x @ self.c_t + u @ self.d_t + self.offset
        if self.tire_liftoff:
            y = y + np.maximum(0.0, -y[..., self.slices["tire_load"]]) @ self.e_t
        part = {name: y[..., rows] for name, rows in self.slices.items()}
        q_acc, load = part["q_acc"], part["tire_load"]
        n_dof, n_wheels = self.system.n_dof, self.system.n_wheels
        q, q_rate = x[..., :n_dof], x[..., n_dof:]
        ltr_axle, ltr = load_transfer_ratios(load)
        return RideOutputs(
            bounce=q[..., 0],
            roll=q[..., 1],
            pitch=q[..., 2],
            bounce_rate=q_rate[..., 0],
            roll_rate=q_rate[..., 1],
            pitch_rate=q_rate[..., 2],
            vertical_acceleration=q_acc[..., 0],
            roll_acceleration=q_acc[..., 1],
            pitch_acceleration=q_acc[..., 2],
            imu_specific_force=_world_to_body(part["imu_world"], q[..., 1:3]),
            wheel_position=q[..., BODY_DOF:],
            wheel_velocity=q_rate[..., BODY_DOF:],
            road_elevation=u[..., :n_wheels],
            road_velocity=u[..., n_wheels:],
            suspension_deflection=part["deflection"],
            tire_load=load,
            lifted=load <= 0.0,
            load_transfer_ratio_axle=ltr_axle,
            load_transfer_ratio=ltr,
        )


class LiftoffForce:
    """Upward force that cancels a tire's pull on the road: ``max(0, −Fz_linear)`` per wheel."""

    def __init__(self, outputs: OutputMap) -> None:
        self._outputs = outputs

    def __call__(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Correction force (N) for states ``x`` and road input ``u``."""
        return np.maximum(0.0, -self._outputs.tire_load_linear(x, u))


def compute_outputs(
    system: RideSystem,
    x: np.ndarray,
    u: np.ndarray,
    *,
    imu_point: tuple[float, float, float] = (0.0, 0.0, 0.0),
    tire_liftoff: bool = False,
) -> RideOutputs:
    """Outputs for states ``x (..., n_states)`` and road input ``u (..., 2 n_wheels)``.

    Builds an :class:`OutputMap` for the call; code that computes outputs repeatedly keeps one.
    """
    return OutputMap(system, imu_point=imu_point, tire_liftoff=tire_liftoff)(x, u)


def load_transfer_ratios(tire_load: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Load transfer ratio per axle ``(..., n_axles)`` and overall ``(...)`` from tire loads.

    ``(ΣFz_right − ΣFz_left) / ΣFz`` with loads in wheel order (left, right per axle);
    positive when load moves to the right side, ±1 when one side carries nothing. An axle or a
    vehicle with no load at all (airborne) reports 0; its tires are flagged as lifted.
    """
    load = np.asarray(tire_load, dtype=float)
    sums = load @ _side_sums(load.shape[-1])
    half = sums.shape[-1] // 2
    totals = sums[..., half:]
    ratios = sums[..., :half] / np.where(totals > 0.0, totals, np.inf)
    return ratios[..., :-1], ratios[..., -1]


@cache
def _side_sums(n_wheels: int) -> np.ndarray:
    """``(n_wheels, 2 (n_axles + 1))``: right − left and right + left per axle, then overall."""
    n_axles = n_wheels // 2
    sign = np.tile([-1.0, 1.0], n_axles)
    axle = np.repeat(np.eye(n_axles), 2, axis=0)
    sums = np.hstack([sign[:, None] * axle, sign[:, None], axle, np.ones((n_wheels, 1))])
    sums.setflags(write=False)
    return sums


def _world_to_body(vector: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """``Rᵀ v`` with ``R = Ry(pitch) Rx(roll)`` (yaw zero); ``angles (..., 2)`` = roll, pitch."""
    cos, sin = np.cos(angles), np.sin(angles)
    cr, cp, sr, sp = cos[..., 0], cos[..., 1], sin[..., 0], sin[..., 1]
    vx, vy, vz = vector[..., 0], vector[..., 1], vector[..., 2]
    tilted = sp * vx + cp * vz
    body = np.empty_like(vector)
    body[..., 0] = cp * vx - sp * vz
    body[..., 1] = sr * tilted + cr * vy
    body[..., 2] = cr * tilted - sr * vy
    return body
