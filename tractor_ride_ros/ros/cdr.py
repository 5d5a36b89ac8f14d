"""CDR bytes of the per-step messages, packed straight from the model outputs.

``sim_node`` publishes and records these bytes, so every step's messages are serialized once,
without rclpy message objects. The encoding is XCDR1 little-endian (encapsulation header
``00 01 00 00``): each number is aligned to its size counted from the byte after the header,
a string is a ``uint32`` length that counts the closing NUL, its bytes and the NUL, a sequence
is a ``uint32`` count then its elements; padding bytes are zero, and nothing follows the last
field, so rclpy, rosbags and Foxglove decode the bytes alike.

Frame ids, joint names and the ``road_under_wheels`` layout are fixed for a run, so each
message has a fixed layout: its ``struct.Struct`` is compiled once, with the constant parts
(strings, counts, covariances, padding) as prepacked byte blocks, and a step only packs its
numbers. Message contents are those of the product's ROS interface: orientation from roll and
pitch (:func:`~tractor_ride_ros.ros.messages.quaternion_from_roll_pitch`), IMU covariances the
fixed diagonals of :mod:`tractor_ride_ros.ros.messages`, yaw, yaw rate and ``position.y`` zero.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

import numpy as np

from tractor_ride_ros.model import RideOutputs
from tractor_ride_ros.ros.messages import (
    ANGULAR_VELOCITY_VARIANCE,
    LINEAR_ACCELERATION_VARIANCE,
    ORIENTATION_VARIANCE,
    quaternion_from_roll_pitch,
)

ENCAPSULATION_HEADER = b"\x00\x01\x00\x00"
"""XCDR1 (plain CDR), little-endian, no options."""

WHEELS_LABEL = "wheels"
"""``road_under_wheels`` ``layout.dim[0].label``: one row per wheel."""
WHEEL_ROAD_COLUMNS_LABEL = "elevation_m,velocity_m_per_s"
"""``road_under_wheels`` ``layout.dim[1].label``: elevation ``zr`` (m) then ``żr`` (m/s)."""

_NS_PER_S = 1_000_000_000


class _Layout:
    """A message of fixed layout, built field by field: constants and numbers to pack later.

    Constant bytes (and the padding before any field) gather into blocks; :meth:`build`
    returns one ``struct.Struct`` whose arguments are, in order, each constant block (as one
    ``bytes``) and the numbers declared between them.
    """

    def __init__(self) -> None:
        self._format = ["<"]
        self._offset = 0  # from the byte after the encapsulation header
        self._pending = bytearray(ENCAPSULATION_HEADER)
        self._blocks: list[bytes] = []

    def _align(self, size: int) -> None:
        padding = -self._offset % size
        self._pending += bytes(padding)
        self._offset += padding

    def _flush(self) -> None:
        if self._pending:
            self._format.append(f"{len(self._pending)}s")
            self._blocks.append(bytes(self._pending))
            self._pending = bytearray()

    def constant(self, code: str, *values: float) -> None:
        """Constant numbers of ``struct`` type ``code`` (``"I"``, ``"d"``), aligned."""
        size = struct.calcsize(code)
        self._align(size)
        self._pending += struct.pack(f"<{len(values)}{code}", *values)
        self._offset += size * len(values)

    def string(self, text: str) -> None:
        """A constant string: ``uint32`` length with the NUL, UTF-8 bytes, NUL."""
        data = text.encode() + b"\0"
        self.constant("I", len(data))
        self._pending += data
        self._offset += len(data)

    def numbers(self, code: str, count: int = 1) -> None:
        """``count`` numbers of ``struct`` type ``code``, packed at every step, aligned."""
        size = struct.calcsize(code)
        self._align(size)
        self._flush()
        self._format.append(f"{count}{code}")
        self._offset += size * count

    def header(self, frame_id: str) -> None:
        """``std_msgs/Header``: the stamp, packed (``int32`` s, ``uint32`` ns), and the frame."""
        self.numbers("i")
        self.numbers("I")
        self.string(frame_id)

    def build(self) -> tuple[struct.Struct, tuple[bytes, ...]]:
        """The compiled layout and its constant blocks, in argument order."""
        self._flush()
        return struct.Struct("".join(self._format)), tuple(self._blocks)


def _diagonal(variance: float) -> tuple[float, ...]:
    return tuple(np.diag(np.full(3, variance)).ravel().tolist())


class StepEncoder:
    """CDR bytes of one run's per-step messages, from one step's :class:`RideOutputs`.

    Parameters
    ----------
    wheel_names
        ``wheel_states`` joint names and ``road_under_wheels`` row order.
    odom_frame, imu_frame
        ``header.frame_id`` of ``body_pose`` and ``imu/data``.
    """

    def __init__(
        self,
        wheel_names: Sequence[str],
        *,
        odom_frame: str = "odom",
        imu_frame: str = "imu_link",
    ) -> None:
        count = len(wheel_names)
        if count == 0:
            raise ValueError("wheel_names: a vehicle needs at least one wheel")
        self.wheel_names = tuple(wheel_names)

        clock = _Layout()
        clock.numbers("i")
        clock.numbers("I")
        self._clock, (self._clock_head,) = clock.build()

        pose = _Layout()
        pose.header(odom_frame)
        pose.numbers("d", 7)  # position x y z, orientation x y z w
        self._pose, (self._pose_head, self._pose_frame) = pose.build()

        imu = _Layout()
        imu.header(imu_frame)
        imu.numbers("d", 4)
        imu.constant("d", *_diagonal(ORIENTATION_VARIANCE))
        imu.numbers("d", 3)
        imu.constant("d", *_diagonal(ANGULAR_VELOCITY_VARIANCE))
        imu.numbers("d", 3)
        imu.constant("d", *_diagonal(LINEAR_ACCELERATION_VARIANCE))
        self._imu, (self._imu_head, self._imu_frame, *self._imu_covariances) = imu.build()

        wheels = _Layout()
        wheels.header("")
        wheels.constant("I", count)
        for name in self.wheel_names:
            wheels.string(name)
        for _ in range(3):  # position, velocity, effort
            wheels.constant("I", count)
            wheels.numbers("d", count)
        self._wheels, (self._wheels_head, *self._wheels_blocks) = wheels.build()

        road = _Layout()
        road.constant("I", 2)  # layout.dim
        for label, size, stride in (
            (WHEELS_LABEL, count, 2 * count),
            (WHEEL_ROAD_COLUMNS_LABEL, 2, 2),
        ):
            road.string(label)
            road.constant("I", size, stride)
        road.constant("I", 0)  # layout.data_offset
        road.constant("I", 2 * count)
        road.numbers("d", 2 * count)
        self._road, (self._road_head,) = road.build()
        self._road_values = [0.0] * (2 * count)

    def clock(self, stamp_ns: int) -> bytes:
        """``rosgraph_msgs/Clock`` at ``stamp_ns`` (integer ns)."""
        sec, nanosec = divmod(stamp_ns, _NS_PER_S)
        return self._clock.pack(self._clock_head, sec, nanosec)

    def pose(self, outputs: RideOutputs, distance: float, stamp_ns: int) -> bytes:
        """``geometry_msgs/PoseStamped``: ``(distance, 0, bounce)`` and the roll-pitch rotation.

        ``distance`` is the distance travelled by the CG (m).
        """
        sec, nanosec = divmod(stamp_ns, _NS_PER_S)
        qx, qy, qz, qw = quaternion_from_roll_pitch(float(outputs.roll), float(outputs.pitch))
        return self._pose.pack(
            self._pose_head,
            sec,
            nanosec,
            self._pose_frame,
            float(distance),
            0.0,
            float(outputs.bounce),
            qx,
            qy,
            qz,
            qw,
        )

    def imu(self, outputs: RideOutputs, stamp_ns: int) -> bytes:
        """``sensor_msgs/Imu``: orientation, roll and pitch rates, specific force (+g at rest)."""
        sec, nanosec = divmod(stamp_ns, _NS_PER_S)
        qx, qy, qz, qw = quaternion_from_roll_pitch(float(outputs.roll), float(outputs.pitch))
        orientation_cov, rate_cov, force_cov = self._imu_covariances
        fx, fy, fz = outputs.imu_specific_force.tolist()
        return self._imu.pack(
            self._imu_head,
            sec,
            nanosec,
            self._imu_frame,
            qx,
            qy,
            qz,
            qw,
            orientation_cov,
            float(outputs.roll_rate),
            float(outputs.pitch_rate),
            0.0,
            rate_cov,
            fx,
            fy,
            fz,
            force_cov,
        )

    def wheel_states(self, outputs: RideOutputs, stamp_ns: int) -> bytes:
        """``sensor_msgs/JointState``: wheel position (m), velocity (m/s), tire load (N)."""
        sec, nanosec = divmod(stamp_ns, _NS_PER_S)
        names, velocity_count, effort_count = self._wheels_blocks
        return self._wheels.pack(
            self._wheels_head,
            sec,
            nanosec,
            names,
            *outputs.wheel_position.tolist(),
            velocity_count,
            *outputs.wheel_velocity.tolist(),
            effort_count,
            *outputs.tire_load.tolist(),
        )

    def road_under_wheels(self, outputs: RideOutputs) -> bytes:
        """``std_msgs/Float64MultiArray``: per wheel, road elevation (m) then its rate (m/s)."""
        values = self._road_values
        values[0::2] = outputs.road_elevation.tolist()
        values[1::2] = outputs.road_velocity.tolist()
        return self._road.pack(self._road_head, *values)


__all__ = ["ENCAPSULATION_HEADER", "WHEELS_LABEL", "WHEEL_ROAD_COLUMNS_LABEL", "StepEncoder"]
