"""Signals from this package's MCAP logs, read in one streaming pass over the needed topics.

Roll, pitch and vertical acceleration come from ``/imu/data`` (orientation and specific force),
bounce from ``/body_pose`` (position z), tire loads and load transfer ratios from
``/wheel_states`` (``effort``). The time of a sample is its ``header.stamp`` in seconds,
counted from the first ``header.stamp`` of the same topic in that log, so that two runs started
at different clock times line up at zero. Only a few floats per message are kept, in compact
growing buffers, so a long log verifies in bounded memory.
"""

from __future__ import annotations

from array import array
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tractor_ride_ros.log import deserialize, read_messages
from tractor_ride_ros.log.errors import LogError
from tractor_ride_ros.verify.errors import VerifyError
from tractor_ride_ros.verify.signals import (
    IMU_TOPIC,
    POSE_TOPIC,
    SIGNALS,
    WHEEL_TOPIC,
    WHEELS,
    TimeSeries,
    is_ltr,
    load_transfer_ratio,
    roll_pitch,
    vertical_acceleration,
)

MSGTYPES = {
    IMU_TOPIC: "sensor_msgs/msg/Imu",
    POSE_TOPIC: "geometry_msgs/msg/PoseStamped",
    WHEEL_TOPIC: "sensor_msgs/msg/JointState",
}

Progress = Callable[[int], None]
"""Called now and then with the number of messages read so far."""

PROGRESS_EVERY = 20_000


def _stamp(message: Any) -> int:
    stamp = message.header.stamp
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


class _TopicBuffer:
    """Stamps (ns) and a fixed number of floats per message of one topic."""

    def __init__(self, topic: str, width: int) -> None:
        self.topic = topic
        self.width = width
        self.stamps = array("q")
        self.values = array("d")
        self.wheel_index: dict[tuple[str, ...], list[int]] = {}

    def add(self, message: Any) -> None:
        self.stamps.append(_stamp(message))
        if self.topic == IMU_TOPIC:
            q, f = message.orientation, message.linear_acceleration
            self.values.extend((q.x, q.y, q.z, q.w, f.x, f.y, f.z))
        elif self.topic == POSE_TOPIC:
            self.values.append(message.pose.position.z)
        else:
            effort = message.effort
            self.values.extend(effort[i] for i in self._wheel_order(message, len(effort)))

    def _wheel_order(self, message: Any, efforts: int) -> list[int]:
        names = tuple(message.name)
        order = self.wheel_index.get(names)
        if order is None:
            missing = [wheel for wheel in WHEELS if wheel not in names]
            if missing:
                raise VerifyError(f"{self.topic}: joint {missing[0]!r} missing from {list(names)}")
            order = [names.index(wheel) for wheel in WHEELS]
            if max(order) >= efforts:
                raise VerifyError(
                    f"{self.topic}: {efforts} effort values for {len(names)} joint names"
                )
            self.wheel_index[names] = order
        return order

    def arrays(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        stamps = np.frombuffer(self.stamps, dtype=np.int64)
        time = (stamps - stamps[0]).astype(np.float64) * 1e-9
        values = np.frombuffer(self.values, dtype=np.float64).reshape(-1, self.width)
        return time, values


_WIDTH = {IMU_TOPIC: 7, POSE_TOPIC: 1, WHEEL_TOPIC: len(WHEELS)}


def read_mcap_signals(
    path: str | Path, names: Iterable[str], *, progress: Progress | None = None
) -> dict[str, TimeSeries]:
    """Read signals ``names`` from the MCAP log ``path`` into SI time series."""
    path = Path(path)
    names = list(names)
    topics = sorted({SIGNALS[name].topic for name in names})
    buffers = {topic: _TopicBuffer(topic, _WIDTH[topic]) for topic in topics}
    count = 0
    try:
        for record in read_messages(path, topics=topics):
            buffer = buffers.get(record.topic)
            if buffer is None:
                continue
            expected = MSGTYPES[record.topic]
            if record.msgtype.replace("/msg/", "/") != expected.replace("/msg/", "/"):
                raise VerifyError(
                    f"topic {record.topic} has type {record.msgtype}, expected {expected}"
                )
            buffer.add(deserialize(record.msgtype, record.data))
            count += 1
            if progress is not None and count % PROGRESS_EVERY == 0:
                progress(count)
    except VerifyError as error:
        raise VerifyError(f"{path}: {error}") from None
    except LogError as error:
        raise VerifyError(str(error) if str(path) in str(error) else f"{path}: {error}") from error
    except OSError as error:
        raise VerifyError(f"{path}: cannot read: {error.strerror or error}") from error
    if progress is not None:
        progress(count)
    return {name: _series(path, name, buffers) for name in names}


def _series(path: Path, name: str, buffers: dict[str, _TopicBuffer]) -> TimeSeries:
    topic = SIGNALS[name].topic
    buffer = buffers[topic]
    if len(buffer.stamps) == 0:
        raise VerifyError(f"{path}: signal {name!r} needs topic {topic}, which has no messages")
    time, values = buffer.arrays()
    if topic == IMU_TOPIC:
        quaternion = values[:, :4]
        if name == "vertical_acceleration":
            data = vertical_acceleration(quaternion, values[:, 4:])
        else:
            roll, pitch = roll_pitch(quaternion)
            data = roll if name == "roll" else pitch
    elif topic == POSE_TOPIC:
        data = values[:, 0].copy()
    elif is_ltr(name):
        data = load_transfer_ratio(name, {wheel: values[:, i] for i, wheel in enumerate(WHEELS)})
    else:
        data = values[:, WHEELS.index(name.removeprefix("tire_load_"))].copy()
    return TimeSeries(name, time, data, str(path))
