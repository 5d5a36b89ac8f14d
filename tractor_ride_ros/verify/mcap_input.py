"""Signals from this package's MCAP logs, read in one streaming pass over the needed topics.

Roll, pitch and vertical acceleration come from ``/imu/data`` (orientation and specific force),
bounce from ``/body_pose`` (position z), tire loads and load transfer ratios from
``/wheel_states`` (``effort``). The time of a sample is its ``header.stamp`` in seconds,
counted from the first ``header.stamp`` of the same topic in that log, so that two runs started
at different clock times line up at zero. Only a few floats per message are kept, in compact
growing buffers, so a long log verifies in bounded memory.

A log of a node run in a namespace has its topics under it (``/truck1/imu/data``): a topic is
found by its name or, failing that, as the one topic that ends in it. What the log's metadata
says of the run is used: gravity from the vehicle, and the IMU point, since the specific force
measured away from the CG is not the CG's (such a log is refused for ``vertical_acceleration``).
"""

from __future__ import annotations

from array import array
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from tractor_ride_ros.log import deserialize, read_messages, read_metadata, read_topics
from tractor_ride_ros.log.errors import LogError
from tractor_ride_ros.verify.cdr_fields import (
    CdrLayoutError,
    imu_fields,
    joint_efforts,
    pose_z,
)
from tractor_ride_ros.verify.errors import VerifyError
from tractor_ride_ros.verify.signals import (
    GRAVITY,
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
    """Stamps (ns) and a fixed number of floats per message of one topic.

    ``kind`` is the topic's name without a namespace (:data:`IMU_TOPIC`, ...), ``topic`` its
    name in the log.
    """

    def __init__(self, kind: str, topic: str) -> None:
        self.kind = kind
        self.topic = topic
        self.width = _WIDTH[kind]
        self.stamps = array("q")
        self.values = array("d")
        self.wheel_index: dict[tuple[str, ...], list[int]] = {}
        self._time: NDArray[np.float64] | None = None

    def add(self, msgtype: str, data: bytes) -> None:
        """Keep the stamp and values of one serialized message."""
        try:
            stamp, values = self._read(data)
        except CdrLayoutError:  # not the plain layout: let the full deserializer read it
            stamp, values = self._take(deserialize(msgtype, data))
        self.stamps.append(stamp)
        self.values.extend(values)

    def _read(self, data: bytes) -> tuple[int, Iterable[float]]:
        if self.kind == IMU_TOPIC:
            return imu_fields(data)
        if self.kind == POSE_TOPIC:
            stamp, z = pose_z(data)
            return stamp, (z,)
        stamp, names, efforts = joint_efforts(data)
        if len(efforts) != len(names):
            raise CdrLayoutError("efforts and names differ in length")
        return stamp, [efforts[i] for i in self._wheel_order(names, len(efforts))]

    def _take(self, message: Any) -> tuple[int, Iterable[float]]:
        if self.kind == IMU_TOPIC:
            q, f = message.orientation, message.linear_acceleration
            return _stamp(message), (q.x, q.y, q.z, q.w, f.x, f.y, f.z)
        if self.kind == POSE_TOPIC:
            return _stamp(message), (message.pose.position.z,)
        effort = message.effort
        order = self._wheel_order(tuple(message.name), len(effort))
        return _stamp(message), [effort[i] for i in order]

    def _wheel_order(self, names: tuple[str, ...], efforts: int) -> list[int]:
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
        """Time (s from the first stamp) and values, one row per message, once read.

        The time array is built once and shared by every signal of the topic (a one-hour
        log's ten tire-load signals would otherwise hold ten copies).
        """
        if self._time is None:
            stamps = np.frombuffer(self.stamps, dtype=np.int64)
            self._time = (stamps - stamps[0]).astype(np.float64) * 1e-9
            self._time.setflags(write=False)
        values = np.frombuffer(self.values, dtype=np.float64).reshape(-1, self.width)
        return self._time, values


_WIDTH = {IMU_TOPIC: 7, POSE_TOPIC: 1, WHEEL_TOPIC: len(WHEELS)}


def read_mcap_signals(
    path: str | Path, names: Iterable[str], *, progress: Progress | None = None
) -> dict[str, TimeSeries]:
    """Read signals ``names`` from the MCAP log ``path`` into SI time series."""
    path = Path(path)
    names = list(names)
    kinds = sorted({SIGNALS[name].topic for name in names})
    count = 0
    try:
        run = _Run.of(path)
        buffers = {kind: _TopicBuffer(kind, run.topic(kind)) for kind in kinds}
        by_topic = {buffer.topic: buffer for buffer in buffers.values()}
        for record in read_messages(path, topics=by_topic):
            buffer = by_topic.get(record.topic)
            if buffer is None:
                continue
            expected = MSGTYPES[buffer.kind]
            if record.msgtype.replace("/msg/", "/") != expected.replace("/msg/", "/"):
                raise VerifyError(
                    f"topic {record.topic} has type {record.msgtype}, expected {expected}"
                )
            buffer.add(record.msgtype, record.data)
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
    return {name: _series(path, name, buffers, run) for name in names}


class _Run:
    """What a log says of its run: its topics, the vehicle's gravity and the IMU point."""

    def __init__(self, topics: Iterable[str], metadata: dict[str, dict[str, str]]) -> None:
        self.topics = sorted(topics)
        run = metadata.get("run", {})
        self.imu_point = tuple(float(run.get(f"imu_{axis}_m", 0.0)) for axis in "xyz")
        vehicle = yaml.safe_load(metadata.get("vehicle", {}).get("yaml", "")) or {}
        self.gravity = float(vehicle.get("gravity_m_per_s2", GRAVITY))

    @classmethod
    def of(cls, path: Path) -> _Run:
        """Read the topics and metadata of the log ``path``."""
        return cls(read_topics(path), read_metadata(path))

    def topic(self, kind: str) -> str:
        """The log's name of topic ``kind``: itself, else the one topic that ends in it."""
        if kind in self.topics:
            return kind
        namespaced = [topic for topic in self.topics if topic.endswith(kind)]
        if len(namespaced) > 1:
            raise VerifyError(f"several topics end in {kind}: {namespaced}; keep one per log")
        return namespaced[0] if namespaced else kind


def _series(path: Path, name: str, buffers: dict[str, _TopicBuffer], run: _Run) -> TimeSeries:
    kind = SIGNALS[name].topic
    buffer = buffers[kind]
    topic = buffer.topic
    if len(buffer.stamps) == 0:
        raise VerifyError(f"{path}: signal {name!r} needs topic {topic}, which has no messages")
    time, values = buffer.arrays()
    if kind == IMU_TOPIC:
        quaternion = values[:, :4]
        if name == "vertical_acceleration":
            if any(run.imu_point):
                raise VerifyError(
                    f"{path}: vertical_acceleration is the CG's, but this log's IMU is at "
                    f"{run.imu_point} m from the CG; record with imu_x, imu_y, imu_z at 0"
                )
            data = vertical_acceleration(quaternion, values[:, 4:], run.gravity)
        else:
            roll, pitch = roll_pitch(quaternion)
            data = roll if name == "roll" else pitch
    elif kind == POSE_TOPIC:
        data = values[:, 0].copy()
    elif is_ltr(name):
        data = load_transfer_ratio(name, {wheel: values[:, i] for i, wheel in enumerate(WHEELS)})
    else:
        data = values[:, WHEELS.index(name.removeprefix("tire_load_"))].copy()
    return TimeSeries(name, time, data, str(path))
