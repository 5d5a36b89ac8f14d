"""The few fields the verifier needs, read straight from CDR bytes (no message objects).

A one-hour log holds a million state messages; building an rclpy message for each costs about
40 µs, reading the handful of numbers the signals need from the bytes about 2 µs. The layouts
are those of ``sensor_msgs/Imu``, ``geometry_msgs/PoseStamped`` and ``sensor_msgs/JointState``
in little-endian XCDR1 (a 4-byte encapsulation header, then every primitive aligned to its
size from the byte after it). A message these readers cannot take (big-endian, cut short,
inconsistent lengths) raises :class:`CdrLayoutError`, and the caller falls back to the full
deserializer.
"""

from __future__ import annotations

import struct

_LITTLE_ENDIAN = (b"\x00\x01", b"\x00\x03")  # CDR_LE, PL_CDR_LE
_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_IMU = struct.Struct("<4d72x24x72x3d")  # orientation, its covariance, angular velocity ...
_Z = struct.Struct("<16xd")  # position.z of a pose


class CdrLayoutError(ValueError):
    """The bytes are not a little-endian message of the expected layout."""


def _align(offset: int, size: int) -> int:
    return (offset + size - 1) & ~(size - 1)


def _header(data: bytes) -> tuple[int, int]:
    """Stamp (ns) of a message that starts with a ``std_msgs/Header``; offset after it."""
    if data[:2] not in _LITTLE_ENDIAN:
        raise CdrLayoutError("not little-endian CDR")
    body = memoryview(data)[4:]
    sec, nanosec = _STAMP.unpack_from(body, 0)
    (length,) = _U32.unpack_from(body, 8)
    end = 12 + length
    if end > len(body):
        raise CdrLayoutError("frame_id runs past the message")
    return sec * 1_000_000_000 + nanosec, end


def imu_fields(data: bytes) -> tuple[int, tuple[float, ...]]:
    """Stamp (ns) and ``(qx, qy, qz, qw, fx, fy, fz)`` of a ``sensor_msgs/Imu``."""
    try:
        stamp, offset = _header(data)
        return stamp, _IMU.unpack_from(data, 4 + _align(offset, 8))
    except struct.error as error:
        raise CdrLayoutError(str(error)) from None


def pose_z(data: bytes) -> tuple[int, float]:
    """Stamp (ns) and ``pose.position.z`` of a ``geometry_msgs/PoseStamped``."""
    try:
        stamp, offset = _header(data)
        return stamp, _Z.unpack_from(data, 4 + _align(offset, 8))[0]
    except struct.error as error:
        raise CdrLayoutError(str(error)) from None


def joint_efforts(data: bytes) -> tuple[int, tuple[str, ...], tuple[float, ...]]:
    """Stamp (ns), joint names and efforts of a ``sensor_msgs/JointState``."""
    try:
        stamp, offset = _header(data)
        body = memoryview(data)[4:]
        offset = _align(offset, 4)
        (count,) = _U32.unpack_from(body, offset)
        offset += 4
        names = []
        for _ in range(count):
            offset = _align(offset, 4)
            (length,) = _U32.unpack_from(body, offset)
            names.append(bytes(body[offset + 4 : offset + 3 + length]).decode())
            offset += 4 + length
        for _ in range(2):  # position and velocity: skip
            offset = _align(offset, 4)
            (size,) = _U32.unpack_from(body, offset)
            offset = _align(offset + 4, 8) + 8 * size if size else offset + 4
        offset = _align(offset, 4)
        (size,) = _U32.unpack_from(body, offset)
        efforts = struct.unpack_from(f"<{size}d", body, _align(offset + 4, 8)) if size else ()
    except (struct.error, UnicodeDecodeError) as error:
        raise CdrLayoutError(str(error)) from None
    return stamp, tuple(names), efforts
