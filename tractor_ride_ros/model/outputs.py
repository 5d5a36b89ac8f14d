"""What the model reports at each step, computed from states and road input.

Every field is an array whose leading shape is that of the states it came from: ``()`` for one
step of a :class:`~tractor_ride_ros.model.stepper.Stepper`, ``(n_samples,)`` for a simulation,
``(n_runs, n_samples)`` for a batch. Per-wheel fields end in an axis of ``n_wheels`` in the
order of :attr:`VehicleParams.wheel_names`; per-axle fields in one of ``n_axles``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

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


def tire_load_linear(system: RideSystem, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Tire loads ``Fstatic + Kt (zr − zu) + Ct (żr − żu)`` before any lift-off clipping (N)."""
    n_dof, n_wheels = system.n_dof, system.n_wheels
    kt = np.diag(system.input_stiffness[BODY_DOF:])
    ct = np.diag(system.input_damping[BODY_DOF:])
    zu, zu_rate = x[..., BODY_DOF:n_dof], x[..., n_dof + BODY_DOF :]
    zr, zr_rate = u[..., :n_wheels], u[..., n_wheels:]
    return system.static_tire_load + kt * (zr - zu) + ct * (zr_rate - zu_rate)


class LiftoffForce:
    """Upward force that cancels a tire's pull on the road: ``max(0, −Fz_linear)`` per wheel."""

    def __init__(self, system: RideSystem) -> None:
        self.system = system

    def __call__(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Correction force (N) for states ``x`` and road input ``u``."""
        return np.maximum(0.0, -tire_load_linear(self.system, x, u))


def compute_outputs(
    system: RideSystem,
    x: np.ndarray,
    u: np.ndarray,
    *,
    imu_point: tuple[float, float, float] = (0.0, 0.0, 0.0),
    tire_liftoff: bool = False,
) -> RideOutputs:
    """Outputs for states ``x (..., n_states)`` and road input ``u (..., 2 n_wheels)``.

    Accelerations come from the equations of motion (with the lift-off force when enabled), so
    they hold at the instant of the state, not as a finite difference.
    """
    n_dof, n_wheels = system.n_dof, system.n_wheels
    load = tire_load_linear(system, x, u)
    rate = system.derivative(x, u)
    if tire_liftoff:
        correction = np.maximum(0.0, -load)
        rate = rate + correction @ system.b_wheel_force.T
        load = load + correction
    q, q_rate, q_acc = x[..., :n_dof], x[..., n_dof:], rate[..., n_dof:]
    body_points = q[..., :BODY_DOF] @ system.body_to_wheel.T
    roll, pitch = q[..., 1], q[..., 2]
    px, py, pz = imu_point
    # Linearized acceleration of the IMU point in the world frame, then rotated into the body
    # frame with the full roll/pitch rotation R = Ry(pitch) Rx(roll): f = Rᵀ (a + g ẑ).
    world = np.stack(
        [
            pz * q_acc[..., 2],
            -pz * q_acc[..., 1],
            q_acc[..., 0] - px * q_acc[..., 2] + py * q_acc[..., 1] + system.vehicle.gravity,
        ],
        axis=-1,
    )
    specific_force = _world_to_body(world, roll, pitch)
    ltr_axle, ltr = load_transfer_ratios(load)
    return RideOutputs(
        bounce=q[..., 0],
        roll=roll,
        pitch=pitch,
        bounce_rate=q_rate[..., 0],
        roll_rate=q_rate[..., 1],
        pitch_rate=q_rate[..., 2],
        vertical_acceleration=q_acc[..., 0],
        roll_acceleration=q_acc[..., 1],
        pitch_acceleration=q_acc[..., 2],
        imu_specific_force=specific_force,
        wheel_position=q[..., BODY_DOF:],
        wheel_velocity=q_rate[..., BODY_DOF:],
        road_elevation=u[..., :n_wheels],
        road_velocity=u[..., n_wheels:],
        suspension_deflection=q[..., BODY_DOF:] - body_points,
        tire_load=load,
        lifted=load <= 0.0,
        load_transfer_ratio_axle=ltr_axle,
        load_transfer_ratio=ltr,
    )


def load_transfer_ratios(tire_load: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Load transfer ratio per axle ``(..., n_axles)`` and overall ``(...)`` from tire loads.

    ``(ΣFz_right − ΣFz_left) / ΣFz`` with loads in wheel order (left, right per axle);
    positive when load moves to the right side, ±1 when one side carries nothing. An axle or a
    vehicle with no load at all (airborne) reports 0; its tires are flagged as lifted.
    """
    load = np.asarray(tire_load, dtype=float)
    left, right = load[..., 0::2], load[..., 1::2]
    axle_total = right + left
    per_axle = np.divide(
        right - left, axle_total, out=np.zeros_like(axle_total), where=axle_total > 0
    )
    total = axle_total.sum(axis=-1)
    overall = np.divide(
        (right - left).sum(axis=-1), total, out=np.zeros_like(total), where=total > 0
    )
    return per_axle, overall


def _world_to_body(vector: np.ndarray, roll: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    """``Rᵀ v`` with ``R = Ry(pitch) Rx(roll)`` (yaw zero), for vectors ``(..., 3)``."""
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    vx, vy, vz = vector[..., 0], vector[..., 1], vector[..., 2]
    return np.stack(
        [
            cp * vx - sp * vz,
            sr * sp * vx + cr * vy + sr * cp * vz,
            cr * sp * vx - sr * vy + cr * cp * vz,
        ],
        axis=-1,
    )
