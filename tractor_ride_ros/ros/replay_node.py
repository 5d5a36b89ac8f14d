"""``replay_node``: republish an MCAP log's topics with their recorded timing.

Parameters (:data:`SPECS`, with their ranges): ``bag_path`` (the log, required), ``rate``
(speed factor, default 1.0), ``loop`` (start again at the end, default false), ``topics``
(resolved names to replay; empty means all those whose message type can be published here,
with a warning naming the others), ``publish_clock`` (default true),
``wait_for_subscribers`` (the longest wall time, s, to wait before the first message until
every replayed topic has a subscriber; default 0.5) and ``max_gap`` (log time, s, beyond which
a gap between two messages is not waited out; default 10). All are fixed at start-up.

Message ``k`` is published at wall time ``start + (log_time_k - log_time_0) / rate`` as the
recorded CDR bytes, under its recorded (absolute) topic name and type, with the recorded offered
QoS (reliability, durability, history, depth: a latched ``road_profile`` stays latched), which
``qos_overrides./<topic>.publisher.reliability`` and ``.depth`` may change. ``/clock`` follows
the recorded stamps: the log's own ``/clock`` when it has one, else a ``rosgraph_msgs/Clock`` of
each new log time published just before the message; with ``publish_clock`` false there is no
``/clock`` at all. On a loop the clock jumps back to the start of the log. Being a clock
source, the node refuses ``use_sim_time``. ``/clock`` is published at least
:data:`CLOCK_DEPTH` deep.

What is refused, and what is skipped: a channel that is not CDR-encoded (json, ...) or whose
name is not a ROS topic name is refused at start (exit status 2, naming it; ``topics`` selects
the others), as is a log with no readable message on the selected topics; a message whose bytes
are not CDR is skipped with a warning; a gap longer than ``max_gap`` (a log time far from the
others) is replayed without waiting, with a warning. A truncated log replays every complete
message, with a warning.

Exit status (:class:`~tractor_ride_ros.interface.ExitStatus`): 0 at the end of the log or on
SIGINT/SIGTERM; 2 for a parameter that cannot be used (the message names it, an unreadable
``bag_path`` included); 3 if the log turns out unreadable while replaying.
"""

from __future__ import annotations

import sys
import time
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Final

import yaml
from rclpy.duration import Duration
from rclpy.exceptions import InvalidTopicNameException
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from tractor_ride_ros.interface import CLOCK, ENCAPSULATION_HEADER, ExitStatus, encode_clock
from tractor_ride_ros.log import ChannelInfo, LogError, message_class, read_channels, read_messages
from tractor_ride_ros.ros import stopping
from tractor_ride_ros.ros.errors import ReplayError
from tractor_ride_ros.ros.parameters import (
    CHECK_FAILURES,
    NodeHelp,
    ParameterSpec,
    ParameterTable,
    reject_sim_time,
)
from tractor_ride_ros.ros.qos import QOS_OVERRIDES_HELP, STATE_QOS, declare_qos, topic_qos
from tractor_ride_ros.ros.spin import run_node

NODE_NAME = "replay_node"
SLEEP_SLICE_S = 0.05
"""Longest wait for work between two checks for a stop (s)."""
DEFAULT_QOS = STATE_QOS
"""QoS of a topic whose recorded offered QoS is missing or unreadable."""
CLOCK_DEPTH: Final = 100
"""Least depth of ``/clock`` (1 s of 100 Hz steps). Nothing paces a replay by its subscribers,
and ``/clock`` comes with every step: a reliable clock subscriber that falls behind by more than
the recorded depth (10) would otherwise lose ticks, and a use-sim-time node its time steps."""

ACK_TIMEOUT_S = 2.0
"""At the end of a log, the longest wait (s) for subscribers to acknowledge the last messages."""

CDR_HEADERS: Final = (ENCAPSULATION_HEADER, b"\x00\x00\x00\x00")
"""The encapsulations a CDR message starts with here: little- and big-endian plain CDR."""


def _log_file(value: str) -> str | None:
    if not value:
        return "is required (-p bag_path:=LOG.mcap)"
    return None if Path(value).is_file() else f"no such log file {value}"


SPECS: Final[dict[str, ParameterSpec]] = {
    "bag_path": ParameterSpec("", "the MCAP log to replay (required)", check=_log_file),
    "rate": ParameterSpec(1.0, "speed of the replay against the log's time", low=0.01, high=100.0),
    "loop": ParameterSpec(False, "start again at the end of the log"),
    "topics": ParameterSpec([], "resolved names of the topics to replay; empty: all", kind=list),
    "publish_clock": ParameterSpec(True, "publish /clock from the log's times"),
    "wait_for_subscribers": ParameterSpec(
        0.5,
        "longest wall time to wait before the first message until every topic has a subscriber",
        low=0.0,
        high=3600.0,
        unit="s",
    ),
    "max_gap": ParameterSpec(
        10.0,
        "longest gap of log time between two messages that is waited out (at rate)",
        low=0.001,
        high=86400.0,
        unit="s",
    ),
}
"""Every parameter with its type, default, range and meaning, in declaration order."""


@dataclass(frozen=True)
class ReplaySettings:
    """The node's parameters, checked."""

    bag_path: str = ""
    rate: float = 1.0
    loop: bool = False
    topics: tuple[str, ...] = ()
    publish_clock: bool = True
    wait_for_subscribers: float = 0.5
    max_gap: float = 10.0

    def __post_init__(self) -> None:
        for name, spec in SPECS.items():
            value = getattr(self, name)
            reason = spec.refusal(list(value) if isinstance(value, tuple) else value)
            if reason is not None:
                raise ReplayError(f"parameter {name}: {reason}")


@dataclass(frozen=True)
class RecordedTopic:
    """A topic of a log: its message type and offered QoS as recorded."""

    msgtype: str
    qos: QoSProfile
    encoding: str = "cdr"


def recorded_topics(path: str) -> dict[str, RecordedTopic]:
    """Topic → type and QoS of every channel of a log (summary, or a scan if truncated)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the replay itself warns about truncation
        channels = read_channels(path)
    return {
        topic: RecordedTopic(channel.msgtype, recorded_qos(channel), channel.encoding)
        for topic, channel in channels.items()
    }


def _publishable(msgtype: str) -> bool:
    """Whether rclpy can publish ``msgtype`` here (its Python message package is installed)."""
    try:
        message_class(msgtype)
    except LogError:
        return False
    return True


def _clock_qos(base: QoSProfile) -> QoSProfile:
    """``base`` kept at least :data:`CLOCK_DEPTH` deep."""
    return QoSProfile(
        reliability=base.reliability,
        durability=base.durability,
        history=HistoryPolicy.KEEP_LAST,
        depth=max(base.depth, CLOCK_DEPTH),
    )


def recorded_qos(channel: ChannelInfo) -> QoSProfile:
    """The first offered QoS profile stored with ``channel``, or :data:`DEFAULT_QOS`."""
    try:
        profile = yaml.safe_load(channel.metadata.get("offered_qos_profiles", ""))[0]
        return QoSProfile(
            history=HistoryPolicy[str(profile["history"]).upper()],
            depth=max(1, int(profile["depth"])),
            reliability=ReliabilityPolicy[str(profile["reliability"]).upper()],
            durability=DurabilityPolicy[str(profile["durability"]).upper()],
        )
    except (yaml.YAMLError, LookupError, TypeError, ValueError):
        return DEFAULT_QOS


def _selected(recorded: dict[str, RecordedTopic], topics: Iterable[str]) -> list[str]:
    """The topics to republish besides ``/clock``; all when ``topics`` is empty.

    Raises
    ------
    ReplayError
        A topic asked for is not in the log, or one to replay is not CDR-encoded.
    """
    wanted = list(topics) or list(recorded)
    unknown = sorted(set(wanted) - set(recorded))
    if unknown:
        raise ReplayError(f"parameter topics: {unknown} not in the log; it has {sorted(recorded)}")
    for topic in wanted:
        encoding = recorded[topic].encoding
        if encoding != "cdr":
            raise ReplayError(
                f"parameter bag_path: topic {topic} is {encoding!r}-encoded; replay_node "
                "republishes CDR messages only (choose the others with topics)"
            )
    return [topic for topic in wanted if topic != CLOCK.name]


class ReplayNode(Node):
    """Publishers of a log's topics and the paced replay of its messages."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        sim_time = self.get_parameter("use_sim_time").value
        reason = reject_sim_time(NODE_NAME, {"use_sim_time": sim_time})
        if reason is not None:
            raise ReplayError(reason)
        self._table = ParameterTable(SPECS, ReplayError)
        value = self._table.declare(self)
        self._table.attach(self, refuse=lambda changes: reject_sim_time(NODE_NAME, changes))
        self.settings = ReplaySettings(**{**value, "topics": tuple(value["topics"])})
        try:
            recorded = recorded_topics(self.settings.bag_path)
        except LogError as error:
            raise ReplayError(f"parameter bag_path: {error}") from None
        except CHECK_FAILURES as error:
            raise ReplayError(f"parameter bag_path: {self.settings.bag_path}: {error}") from None
        topics = _selected(recorded, self.settings.topics)
        clock = recorded.get(CLOCK.name)
        self._recorded_clock = (
            self.settings.publish_clock and clock is not None and clock.msgtype == CLOCK.msgtype
        )
        if self._recorded_clock:
            topics.append(CLOCK.name)
        self._outputs: dict[str, Publisher] = {}
        unpublishable = []
        for topic in topics:
            if not self.settings.topics and not _publishable(recorded[topic].msgtype):
                unpublishable.append(topic)
                continue
            self._outputs[topic] = self._publisher(topic, recorded[topic])
        if unpublishable:
            self.get_logger().warning(
                f"not replayed: {', '.join(unpublishable)}: their message types have no Python "
                "package here (a sim_node log records /tf and /tf_static without publishing "
                "them); name a topic in topics to be refused with the reason"
            )
        self._clock_out = (
            self.create_publisher(
                message_class(CLOCK.msgtype),
                CLOCK.name,
                declare_qos(
                    self, CLOCK.name, "publisher", _clock_qos(topic_qos(CLOCK)), ReplayError
                ),
            )
            if self.settings.publish_clock and not self._recorded_clock
            else None
        )
        self._last_clock_ns: int | None = None
        self._skipped: dict[str, int] = {}
        self.replayed = 0
        """Messages published in the first pass over the log."""
        clock_source = (
            "recorded /clock"
            if self._recorded_clock
            else ("log times" if self._clock_out is not None else "none")
        )
        self.get_logger().info(
            f"replaying {self.settings.bag_path} at rate {self.settings.rate:g}: "
            f"{', '.join(sorted(self._outputs)) or 'no topics'}; /clock from {clock_source}"
        )

    def _publisher(self, topic: str, recorded: RecordedTopic) -> Publisher:
        """The publisher of a recorded topic, its QoS overridable; refuses an invalid name."""
        try:
            kind = message_class(recorded.msgtype)
            base = _clock_qos(recorded.qos) if topic == CLOCK.name else recorded.qos
            qos = declare_qos(self, topic, "publisher", base, ReplayError)
            return self.create_publisher(kind, topic, qos)
        except (InvalidTopicNameException, LogError, rclpy_implementation.RCLError) as error:
            raise ReplayError(
                f"parameter bag_path: topic {topic!r} of the log cannot be republished: "
                f"{error} (choose the others with topics)"
            ) from None

    def run(self, executor: SingleThreadedExecutor) -> ExitStatus:
        """Replay the log (again and again when looping) until its end or a shutdown.

        The exit status: OK; BAD_INPUT when the log has no readable message on the topics to
        replay; LOG_FAILED when the log turns out unreadable.
        """
        self._executor = executor
        self._served = time.monotonic()
        try:
            finished = self._replay()
        except LogError as error:
            self.get_logger().error(f"cannot replay {self.settings.bag_path}: {error}")
            return ExitStatus.LOG_FAILED
        if finished and self.replayed == 0:
            self.get_logger().error(
                f"{self.settings.bag_path}: no readable message on "
                f"{', '.join(sorted(self._outputs)) or 'any topic'}: nothing replayed"
            )
            return ExitStatus.BAD_INPUT
        if finished:
            self.get_logger().info(f"end of {self.settings.bag_path}: {self.replayed} messages")
        return ExitStatus.OK

    def _replay(self) -> bool:
        """Replay the log (again and again when looping); false when stopped by shutdown."""
        deadline = time.monotonic() + self.settings.wait_for_subscribers
        publishers: list[Publisher] = [
            *self._outputs.values(),
            *([self._clock_out] if self._clock_out else []),
        ]
        while not all(p.get_subscription_count() > 0 for p in publishers):
            if time.monotonic() >= deadline or not self._sleep_until(time.monotonic() + 0.01):
                break
        start = time.monotonic()
        first_pass = True
        while True:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                finished, count = self._replay_once(start, confirm_first=first_pass)
            if first_pass:
                self.replayed = count
                for warning in caught:
                    self.get_logger().warning(str(warning.message))
            if not finished:
                return False
            if not self.settings.loop or count == 0:
                for publisher in publishers:  # reliable topics: let the last ones arrive
                    publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
                return True
            first_pass = False
            start = time.monotonic()
            self._last_clock_ns = None

    def _replay_once(self, start: float, *, confirm_first: bool) -> tuple[bool, int]:
        """One pass over the log; whether it reached the end, and the messages published.

        With ``confirm_first``, each topic's first message is waited for until its reliable
        subscribers acknowledge it (at most :data:`ACK_TIMEOUT_S`; the schedule resumes where
        it was): a subscriber's side can match this node's writer later than the node sees it,
        and the messages published meanwhile would be lost to it.
        """
        unconfirmed = set(self._outputs) if confirm_first else set()
        first_ns: int | None = None
        skipped_ns = 0  # log time of the gaps replayed without waiting
        previous_ns = 0
        count = 0
        max_gap_ns = round(self.settings.max_gap * 1e9)
        for message in read_messages(self.settings.bag_path, topics=self._outputs):
            data = bytes(message.data)
            if data[:4] not in CDR_HEADERS:
                self._skip(message.topic, data)
                continue
            if first_ns is None:
                first_ns = previous_ns = message.log_time_ns
            gap = message.log_time_ns - previous_ns
            if abs(gap) > max_gap_ns:
                skipped_ns += gap
                self.get_logger().warning(
                    f"log time jumps by {gap / 1e9:.6g} s at {message.topic} {message.log_time_ns}"
                    f" ns (more than max_gap {self.settings.max_gap:g} s): replayed without "
                    "waiting"
                )
            previous_ns = message.log_time_ns
            offset_ns = message.log_time_ns - first_ns - skipped_ns
            if not self._sleep_until(start + offset_ns / 1e9 / self.settings.rate):
                return False, count
            if self._clock_out is not None and (
                self._last_clock_ns is None or message.log_time_ns > self._last_clock_ns
            ):
                self._clock_out.publish(encode_clock(message.log_time_ns))
                self._last_clock_ns = message.log_time_ns
            publisher = self._outputs[message.topic]
            publisher.publish(data)
            count += 1
            if message.topic in unconfirmed:
                unconfirmed.discard(message.topic)
                waited = time.monotonic()
                publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
                start += time.monotonic() - waited
        return True, count

    def _skip(self, topic: str, data: bytes) -> None:
        """A message that is not CDR: skipped, with a warning the first time on its topic."""
        skipped = self._skipped.get(topic, 0)
        if skipped == 0:
            self.get_logger().warning(
                f"{topic}: a message that is not CDR (starts {data[:4].hex(' ') or 'empty'}) "
                "skipped; later ones are counted at the end"
            )
        self._skipped[topic] = skipped + 1

    def _sleep_until(self, due: float) -> bool:
        """Serve the node (its parameter services) until monotonic time ``due``.

        False as soon as the node is to stop. A replay behind its schedule (a loaded machine, a
        high ``rate``) still serves the node every :data:`SLEEP_SLICE_S`.
        """
        while self.context.ok() and not stopping.requested():
            now = time.monotonic()
            remaining = due - now
            if remaining <= 0:
                if now - self._served >= SLEEP_SLICE_S:
                    self._executor.spin_once(timeout_sec=0.0)
                    self._served = time.monotonic()
                return True
            self._executor.spin_once(timeout_sec=min(remaining, SLEEP_SLICE_S))
            self._served = time.monotonic()
        return False

    def close(self) -> ExitStatus:
        """Say how many messages were skipped as not CDR."""
        for topic, count in sorted(self._skipped.items()):
            self.get_logger().warning(f"{topic}: {count} messages that are not CDR skipped")
        return ExitStatus.OK


HELP = NodeHelp(
    name=NODE_NAME,
    summary=(
        "Republishes the topics of an MCAP log (sim_node's or any ROS 2 log) with their "
        "recorded timing, types and QoS, and /clock from the log's times."
    ),
    topics=(
        ("publishes", "<each topic of the log>", "its recorded type and QoS, the recorded bytes"),
        ("publishes", CLOCK.name, "rosgraph_msgs/Clock: the log's /clock or its log times"),
    ),
    parameters=ParameterTable(SPECS),
    notes=(QOS_OVERRIDES_HELP + " (the republished topics)",),
    examples=(
        "replay_node --ros-args -p bag_path:=run.mcap",
        'replay_node --ros-args -p bag_path:=run.mcap -p rate:=2.0 -p topics:="[/imu/data]"',
    ),
)


def main(args: list[str] | None = None) -> int:
    """Replay until the end of the log (or SIGINT/SIGTERM); see the module for exit codes."""
    return run_node(NODE_NAME, ReplayNode, args, HELP.text())


if __name__ == "__main__":
    sys.exit(main())
