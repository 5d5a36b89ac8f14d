"""The ``road_profile`` message: a :class:`SampledRoad` as a ``std_msgs/Float64MultiArray``.

Layout (SPEC section 3): ``layout.dim[0]`` is the sample count (label ``samples``, stride
``3 n``), ``layout.dim[1]`` the three columns (label ``x,z_left,z_right``, size 3, stride 3),
``data_offset`` 0 and ``data`` the rows ``[x, z_left, z_right]`` (m) one after another. The
topic is latched (:data:`ROAD_QOS`) so a node that starts late still gets the road in use.
"""

from __future__ import annotations

import numpy as np
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from tractor_ride_ros.model import RoadError, SampledRoad

SAMPLES_LABEL = "samples"
COLUMNS_LABEL = "x,z_left,z_right"
COLUMNS = ("x", "z_left", "z_right")

ROAD_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
)
"""QoS of ``road_profile``: reliable and latched, so the last road reaches late subscribers."""


def road_to_message(road: SampledRoad) -> Float64MultiArray:
    """Pack ``road`` into the ``road_profile`` layout."""
    rows = road.to_rows()
    count = rows.shape[0]
    msg = Float64MultiArray()
    msg.layout.dim = [
        MultiArrayDimension(label=SAMPLES_LABEL, size=count, stride=3 * count),
        MultiArrayDimension(label=COLUMNS_LABEL, size=3, stride=3),
    ]
    msg.layout.data_offset = 0
    msg.data = rows.ravel().tolist()
    return msg


def road_from_message(
    msg: Float64MultiArray, *, max_samples: int, max_abs_elevation: float
) -> SampledRoad:
    """Unpack a ``road_profile`` message, refusing any malformed one.

    Raises
    ------
    RoadError
        The message names the fault: layout (dimension count, label, size, stride, offset),
        data length, a non-finite value (row and column), x not strictly increasing (row),
        too many or too few samples, or an elevation beyond ``max_abs_elevation`` (row, track,
        value).
    """
    count = _checked_layout(msg, max_samples=max_samples)
    data = np.asarray(msg.data, dtype=np.float64)
    if data.size != 3 * count:
        raise RoadError(
            f"road_profile: data has {data.size} values, layout needs {count} samples * 3 = "
            f"{3 * count}"
        )
    rows = data.reshape(count, 3)
    bad = np.argwhere(~np.isfinite(rows))
    if bad.size:
        row, column = (int(i) for i in bad[0])
        raise RoadError(
            f"road_profile: row {row} column {COLUMNS[column]}: not finite: {rows[row, column]}"
        )
    steps = np.flatnonzero(np.diff(rows[:, 0]) <= 0.0)
    if steps.size:
        row = int(steps[0]) + 1
        raise RoadError(
            f"road_profile: row {row}: x must be strictly increasing, got {rows[row, 0]} "
            f"after {rows[row - 1, 0]}"
        )
    high = np.argwhere(np.abs(rows[:, 1:]) > max_abs_elevation)
    if high.size:
        row, track = (int(i) for i in high[0])
        raise RoadError(
            f"road_profile: row {row} track {COLUMNS[track + 1]}: elevation "
            f"{rows[row, track + 1]} m exceeds max_abs_elevation {max_abs_elevation} m"
        )
    return SampledRoad.from_rows(rows, source="road_profile")


def _checked_layout(msg: Float64MultiArray, *, max_samples: int) -> int:
    """Check the layout of a ``road_profile`` message and return its sample count."""
    dims = msg.layout.dim
    if len(dims) != 2:
        raise RoadError(f"road_profile: layout must have 2 dims, got {len(dims)}")
    samples, columns = dims
    if samples.label != SAMPLES_LABEL:
        raise RoadError(
            f"road_profile: dim[0] label must be {SAMPLES_LABEL!r}, got {samples.label!r}"
        )
    if columns.label != COLUMNS_LABEL:
        raise RoadError(
            f"road_profile: dim[1] label must be {COLUMNS_LABEL!r}, got {columns.label!r}"
        )
    if columns.size != 3 or columns.stride != 3:
        raise RoadError(
            f"road_profile: dim[1] must have size 3 and stride 3, got size {columns.size} "
            f"stride {columns.stride}"
        )
    count = samples.size
    if samples.stride != 3 * count:
        raise RoadError(
            f"road_profile: dim[0] stride must be 3 * size = {3 * count}, got {samples.stride}"
        )
    if msg.layout.data_offset != 0:
        raise RoadError(f"road_profile: data_offset must be 0, got {msg.layout.data_offset}")
    if count < 2:
        raise RoadError(f"road_profile: needs at least 2 samples, got {count}")
    if count > max_samples:
        raise RoadError(f"road_profile: {count} samples exceed max_samples {max_samples}")
    return count


__all__ = [
    "COLUMNS_LABEL",
    "ROAD_QOS",
    "SAMPLES_LABEL",
    "road_from_message",
    "road_to_message",
]
