"""What the simulated states' messages hold: orientation, IMU covariances, diagnostics.

The per-step messages (body pose, IMU, wheel states, clock) are serialized straight from the
model outputs by :mod:`tractor_ride_ros.ros.cdr`, with the conventions and constants here;
``/diagnostics`` is built as an rclpy message (:func:`diagnostics_message`).

Orientation is roll φ and pitch θ with yaw 0, composed ZYX (``R = Rz(0) Ry(θ) Rx(φ)``), the
rotation the model uses for the IMU's specific force.

IMU covariances (sensor_msgs/Imu, REP-145): the model is noise-free and every field holds a
model output, so none is "unknown" (``-1`` in element 0) and none is all zeros (which means
"unknown" too). Each diagonal is a fixed small variance: :data:`ORIENTATION_VARIANCE`,
:data:`ANGULAR_VELOCITY_VARIANCE`, :data:`LINEAR_ACCELERATION_VARIANCE`; off-diagonals are 0.
Yaw and yaw rate are 0 by definition (the model has no yaw degree of freedom) and carry the same
small variance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

ORIENTATION_VARIANCE = 1e-9
"""rad², diagonal of ``Imu.orientation_covariance``."""
ANGULAR_VELOCITY_VARIANCE = 1e-9
"""(rad/s)², diagonal of ``Imu.angular_velocity_covariance``."""
LINEAR_ACCELERATION_VARIANCE = 1e-9
"""(m/s²)², diagonal of ``Imu.linear_acceleration_covariance``."""

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
"""Diagnostic levels (``bytes``: ``b'\\x00'``, ``b'\\x01'``, ``b'\\x02'``)."""

_NS_PER_S = 1_000_000_000


def quaternion_from_roll_pitch(roll: float, pitch: float) -> tuple[float, float, float, float]:
    """Quaternion ``(x, y, z, w)`` of roll then pitch (ZYX with yaw 0), angles in rad."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    return sr * cp, cr * sp, -sr * sp, cr * cp


def set_stamp(stamp: Time, stamp_ns: int) -> None:
    """Write integer nanoseconds into a ``Time`` (exact: no float on the way)."""
    stamp.sec, stamp.nanosec = divmod(stamp_ns, _NS_PER_S)


@dataclass(frozen=True)
class SimStatus:
    """What ``/diagnostics`` reports about a running simulation (SI units, LTR unitless)."""

    node: str
    steps: int
    overruns: int
    max_steps_per_tick: int
    speed: float
    integrator: str
    road_updates: int
    rejected_roads: int
    last_road_error: str
    axle_names: tuple[str, ...]
    load_transfer_ratio_axle: tuple[float, ...]
    load_transfer_ratio: float
    peak_load_transfer_ratio: float
    """Largest ``|LTR|`` since the previous report."""
    lifted_wheels: tuple[str, ...]
    """Wheels whose tire load was not positive at some step since the previous report."""
    new_overruns: bool
    """Whether an overrun happened since the previous report."""
    new_rejections: bool
    """Whether a road message was refused since the previous report."""
    model_error: str = ""
    """Why the model stopped, if it did (the node then stops too)."""


def _status(
    name: str, hardware_id: str, level: bytes, message: str, values: dict[str, str]
) -> DiagnosticStatus:
    return DiagnosticStatus(
        level=level,
        name=name,
        message=message,
        hardware_id=hardware_id,
        values=[KeyValue(key=key, value=value) for key, value in values.items()],
    )


def diagnostics_message(status: SimStatus, stamp_ns: int) -> DiagnosticArray:
    """Three statuses: the model (steps, overruns), the road input, the load transfer.

    Levels: model ERROR when it stopped, WARN after a new overrun; road WARN after a new
    refusal; load transfer WARN when a tire lifted (non-positive load) since the previous report.
    """
    node = status.node
    if status.model_error:
        model_level, model_message = ERROR, f"stopped: {status.model_error}"
    elif status.new_overruns:
        model_level, model_message = WARN, "stepping; late steps were caught up"
    else:
        model_level, model_message = OK, "stepping"
    model = _status(
        f"{node}: model",
        node,
        model_level,
        model_message,
        {
            "steps": str(status.steps),
            "overruns": str(status.overruns),
            "max_steps_per_tick": str(status.max_steps_per_tick),
            "speed_m_per_s": f"{status.speed:.6g}",
            "integrator": status.integrator,
        },
    )
    road_level = WARN if status.new_rejections else OK
    road = _status(
        f"{node}: road input",
        node,
        road_level,
        f"refused a road_profile message: {status.last_road_error}"
        if status.new_rejections
        else "road in use is valid",
        {
            "road_updates": str(status.road_updates),
            "rejected_road_messages": str(status.rejected_roads),
            "last_rejection_reason": status.last_road_error,
        },
    )
    values = {
        f"ltr_{name}": f"{ratio:.6f}"
        for name, ratio in zip(status.axle_names, status.load_transfer_ratio_axle, strict=True)
    }
    values["ltr_overall"] = f"{status.load_transfer_ratio:.6f}"
    values["ltr_peak_abs"] = f"{status.peak_load_transfer_ratio:.6f}"
    values["lifted_wheels"] = ",".join(status.lifted_wheels)
    lifted = bool(status.lifted_wheels)
    transfer = _status(
        f"{node}: load transfer",
        node,
        WARN if lifted else OK,
        f"tire lift-off: {', '.join(status.lifted_wheels)}" if lifted else "all tires loaded",
        values,
    )
    message = DiagnosticArray(status=[model, road, transfer])
    set_stamp(message.header.stamp, stamp_ns)
    return message


__all__ = [
    "ANGULAR_VELOCITY_VARIANCE",
    "ERROR",
    "LINEAR_ACCELERATION_VARIANCE",
    "OK",
    "ORIENTATION_VARIANCE",
    "WARN",
    "SimStatus",
    "diagnostics_message",
    "quaternion_from_roll_pitch",
    "set_stamp",
]
