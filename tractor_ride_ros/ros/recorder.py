"""Record ROS messages into an MCAP log that explains itself (SPEC section 5).

:class:`Recorder` serializes rclpy messages (or takes CDR bytes serialized elsewhere) and writes
them through :class:`~tractor_ride_ros.log.LogWriter`, so the log layer's guarantees hold
(``ros2`` profile, full schemas, at most ``flush_period`` of data lost on a kill, a complete
file after ``close``).
:func:`run_metadata` builds the metadata records ``vehicle``, ``scenario`` and ``run``.

rclpy's serializer pads an empty sequence of 8-byte numbers (``float64[]``, ``int64[]``,
``uint64[]``) as if it had elements; rosbags and Foxglove then misread the message. Such a
message is refused with the topic and field named, so every recorded message decodes everywhere.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import UTC, datetime
from functools import cache
from pathlib import Path
from types import TracebackType
from typing import Any, Self

import yaml
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from rosidl_parser.definition import (
    AbstractNestedType,
    AbstractSequence,
    BasicType,
    NamespacedType,
)

from tractor_ride_ros import __version__
from tractor_ride_ros.log import LogError, LogWriter, message_class, qos_profile_yaml
from tractor_ride_ros.model.params import VehicleParams
from tractor_ride_ros.model.scenario import Scenario

BAG_DIR = Path("bags")
BAG_TIME_FORMAT = "%Y%m%dT%H%M%S"
_WIDE_NUMBERS = frozenset({"double", "int64", "uint64", "long double"})


@dataclass(frozen=True)
class TopicHandle:
    """A registered topic: what :meth:`Recorder.write` needs to check and store a message."""

    topic: str
    msgtype: str
    message_type: type
    channel: int


def qos_text(qos: QoSProfile) -> str:
    """rosbag2's ``offered_qos_profiles`` text of an rclpy QoS profile."""
    return qos_profile_yaml(
        reliability=qos.reliability.name.lower(),
        durability=qos.durability.name.lower(),
        depth=qos.depth,
        history=qos.history.name.lower(),
    )


@cache
def _padded_fields(message_type: Any) -> tuple[tuple[str, str, Any], ...]:
    """Fields of ``message_type`` that can hold an empty 8-byte-number sequence.

    Each entry is ``(field, kind, nested type)``: kind ``"wide"`` for such a sequence,
    ``"message"`` for a nested message, ``"messages"`` for an array or sequence of them.
    """
    plan: list[tuple[str, str, Any]] = []
    for name, slot in zip(
        message_type.get_fields_and_field_types(),
        message_type.SLOT_TYPES,
        strict=True,
    ):
        inner = slot.value_type if isinstance(slot, AbstractNestedType) else slot
        if isinstance(slot, AbstractSequence) and isinstance(inner, BasicType):
            if inner.typename in _WIDE_NUMBERS:
                plan.append((name, "wide", None))
        elif isinstance(inner, NamespacedType):
            nested = message_class(f"{inner.namespaces[0]}/msg/{inner.name}")
            if _padded_fields(nested):
                kind = "messages" if isinstance(slot, AbstractNestedType) else "message"
                plan.append((name, kind, nested))
    return tuple(plan)


def empty_wide_sequence(message: Any, prefix: str = "") -> str | None:
    """Path (``status[0].values``) of the first empty 8-byte-number sequence, or ``None``."""
    message_type: Any = type(message)
    for name, kind, _ in _padded_fields(message_type):
        value = getattr(message, name)
        if kind == "wide":
            if len(value) == 0:
                return f"{prefix}{name}"
        elif kind == "message":
            found = empty_wide_sequence(value, f"{prefix}{name}.")
            if found:
                return found
        else:
            for index, item in enumerate(value):
                found = empty_wide_sequence(item, f"{prefix}{name}[{index}].")
                if found:
                    return found
    return None


class Recorder:
    """Record messages of resolved topics into a new MCAP log; a context manager.

    Parameters
    ----------
    path
        Destination ``.mcap`` file; parent folders are created.
    metadata
        Metadata records ``{name: {key: value}}``, usually from :func:`run_metadata`.
    overwrite
        Replace an existing file instead of refusing with ``LogExistsError``.
    flush_period
        Longest wall time (s) that written messages stay only in memory.

    Raises
    ------
    LogWriteError
        The destination cannot be created, opened or written (full); names path and reason.
    LogExistsError
        ``path`` exists and ``overwrite`` is false.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        metadata: Mapping[str, Mapping[str, str]],
        overwrite: bool = False,
        flush_period: float = 1.0,
    ) -> None:
        self._writer = LogWriter(
            path, overwrite=overwrite, metadata=metadata, flush_period=flush_period
        )
        self.path = self._writer.path

    @property
    def message_counts(self) -> dict[str, int]:
        """Messages written so far per topic."""
        return self._writer.message_counts

    def add_topic(self, topic: str, msgtype: str, qos: QoSProfile) -> TopicHandle:
        """Register ``topic`` (resolved, e.g. ``/imu/data``) of ``msgtype``, offered as ``qos``."""
        message_type = message_class(msgtype)
        channel = self._writer.add_topic(topic, msgtype, qos_text(qos))
        return TopicHandle(topic, msgtype, message_type, channel)

    def add_metadata(self, name: str, record: Mapping[str, str]) -> None:
        """Add the metadata record ``name`` (string keys and values)."""
        self._writer.add_metadata(name, record)

    def write(self, handle: TopicHandle, msg: Any, stamp_ns: int) -> bytes:
        """Serialize ``msg``, store it with log and publish time ``stamp_ns``; its CDR bytes.

        The bytes can be published as they are (``Publisher.publish`` takes them), so a
        recorded message is serialized once.

        Raises
        ------
        LogError
            ``msg`` is not of the topic's type, or holds an empty 8-byte-number sequence
            (fill it, e.g. with NaN, so that every reader decodes the message).
        """
        if not isinstance(msg, handle.message_type):
            raise LogError(
                f"topic {handle.topic} records {handle.msgtype}, got {type(msg).__name__}"
            )
        empty = empty_wide_sequence(msg)
        if empty is not None:
            raise LogError(
                f"topic {handle.topic}: field {empty} of {handle.msgtype} is an empty sequence "
                "of 8-byte numbers, which rclpy serializes with stray padding that rosbags and "
                "Foxglove misread; fill it (e.g. with NaN)"
            )
        data = serialize_message(msg)
        self.write_serialized(handle, data, stamp_ns)
        return data

    def write_serialized(self, handle: TopicHandle, data: bytes, stamp_ns: int) -> None:
        """Store CDR bytes of the topic's type (zero padding, as given) at ``stamp_ns``.

        For messages serialized without rclpy (:mod:`tractor_ride_ros.ros.cdr`); the bytes are
        not checked, so they must be whole messages of ``handle.msgtype``.
        """
        self._writer.write(handle.channel, data, stamp_ns, stamp_ns)

    def close(self) -> None:
        """Finish the log (summary and index); safe to call twice."""
        self._writer.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()


def _yaml_text(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=False)


def run_metadata(
    vehicle: VehicleParams,
    scenario: Scenario,
    *,
    integrator: str,
    dt: float,
    tire_liftoff: bool,
    extra: Mapping[str, str] | None = None,
    now: datetime | None = None,
) -> dict[str, dict[str, str]]:
    """Metadata records of a run, so that its log explains itself.

    ``vehicle``: ``name`` and ``yaml``, the parameters under their YAML keys (read them back
    with ``vehicle_from_mapping(yaml.safe_load(text), ...)``); ``scenario``: ``name`` and
    ``yaml``, the scenario mapping as read; ``run``: ``integrator``, ``dt_s``, ``tire_liftoff``
    (``true``/``false``), ``package_version``, ``start_time`` (UTC, ISO 8601) and ``extra``.
    """
    start = (now or datetime.now(UTC)).astimezone(UTC)
    run = {
        "integrator": integrator,
        "dt_s": repr(float(dt)),
        "tire_liftoff": "true" if tire_liftoff else "false",
        "package_version": __version__,
        "start_time": start.isoformat(timespec="microseconds"),
    }
    run.update(extra or {})
    return {
        "vehicle": {"name": vehicle.name, "yaml": _yaml_text(vehicle.to_mapping())},
        "scenario": {"name": scenario.name, "yaml": _yaml_text(dict(scenario.source))},
        "run": run,
    }


def default_bag_path(
    scenario_name: str, now: datetime | None = None, *, node: str = "/sim_node"
) -> Path:
    """``bags/<scenario>_<UTC time YYYYMMDDTHHMMSS.mmmZ>.mcap``, relative to the working folder.

    A node with another name or in a namespace (``/truck1/sim_node``) adds it
    (``paper_bump_truck1_sim_node_...``), so that nodes started together never share a file.
    """
    now = (now or datetime.now(UTC)).astimezone(UTC)
    stamp = f"{now.strftime(BAG_TIME_FORMAT)}.{now.microsecond // 1000:03d}Z"
    who = "" if node == "/sim_node" else "_" + node.strip("/").replace("/", "_")
    return BAG_DIR / f"{scenario_name}{who}_{stamp}.mcap"


__all__ = [
    "Recorder",
    "TopicHandle",
    "default_bag_path",
    "empty_wide_sequence",
    "qos_text",
    "run_metadata",
]
