"""``sim_node``: the ride model stepping in a ROS graph, publishing and recording its states.

The topics, their QoS and what they carry are the interface's (``docs/interface.md``,
:mod:`tractor_ride_ros.interface.topics`): ``body_pose``, ``imu/data``, ``wheel_states``,
``wheel_loads``, ``load_transfer`` and ``odom`` every step, ``markers`` every ``marker_period``
of simulated time, ``/diagnostics`` every ``diagnostics_period`` and, when ``realtime`` is
false, ``/clock``; it subscribes ``road_profile`` and ``cmd_vel`` (the speed and yaw rate that
drive the model: :mod:`tractor_ride_ros.ros.cmd_vel_intake`). ``/tf`` and ``/tf_static`` are
recorded, not published (``tf2_msgs`` is not installed here). The messages of a step come from
a table of :class:`Outlet` (topic and encoder), so a new per-step topic is one more row.

Start: step 0 (static equilibrium) is published when the run starts, which is at once, or
when ``wait_for_subscribers`` nodes subscribe to the state topics (at the latest after
``wait_for_subscribers_timeout``), or, with ``start_paused``, when the ``~/start`` service
(std_srvs/Trigger) is called; ``~/start`` also ends a wait for subscribers.

Timing: step ``k`` carries the stamp ``start + k · dt`` in integer nanoseconds, the same on every
message of the step, so a run of ``duration`` D publishes ``D / dt + 1`` states. In real time,
``start`` is the node clock when the run starts and a timer of period ``dt`` performs the steps
that are due: the count follows the nearest step boundary of the monotonic time since start,
so late ticks are caught up (an overrun is a tick that had to do more than one step) and jitter
under half a step costs nothing. Otherwise ``start`` is 0, ``/clock`` comes with every step,
``/diagnostics`` every ``diagnostics_period`` of simulated time (so such a run is
deterministic), and the node steps as fast as it can (``real_time_factor`` 0) or paced at
``real_time_factor`` simulated seconds per wall second. In real time and when paced, a
:class:`~tractor_ride_ros.ros.pacing.DeliveryGate` keeps the publishers from dropping states
reliable subscribers have not acknowledged, and counts the states that may be missed.

Recording (``record``, on by default): one MCAP file at ``bag_path`` (default
``bags/<scenario>_<UTC time>.mcap`` in the working folder; an existing file is refused unless
``overwrite``) through a :class:`~tractor_ride_ros.log.run_recorder.RunRecorder`: every
published topic under its resolved name with its QoS, the road in use on ``road_profile`` (the
road of step 0, then each road taken at the stamp of the first step computed on it),
``road_under_wheels`` every step, each ``cmd_vel`` command taken at the stamp of its first
step, each accepted run-time parameter change on
``/parameter_events`` at the stamp of the first step that uses it; log time = the step's stamp;
the metadata of a :class:`~tractor_ride_ros.interface.RunRecord`. Every message is encoded once
by the package (zero padding) and the same bytes are recorded and published.

Exit status (:class:`~tractor_ride_ros.interface.ExitStatus`): 0 when ``duration`` is reached
or on SIGINT/SIGTERM; 1 if the model fails or an output is not finite (nothing non-finite is
ever published; the log is closed); 2 for a parameter that cannot be used (the message names
it, ``bag_path`` included); 3 if the log cannot be written while running (the file is closed as
it stands).
"""

from __future__ import annotations

import contextlib
import dataclasses
import sys
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from std_srvs.srv import Trigger

from tractor_ride_ros.interface import (
    BODY_POSE,
    CLOCK,
    CMD_VEL,
    DIAGNOSTICS,
    FIFTH_WHEEL_WRENCH,
    IMU_DATA,
    MARKERS,
    PARAMETER_EVENTS,
    ROAD_PROFILE,
    TF_STATIC,
    WHEEL_STATES,
    ExitStatus,
    RunRecord,
    ScenarioRecord,
    StepState,
    Topic,
    VehicleEncoder,
    decode_road_profile,
    encode_cmd_vel,
    encode_diagnostics,
    encode_parameter_event,
    encode_road_profile,
    step_stamp,
)
from tractor_ride_ros.log import LogError, LogExistsError, message_class
from tractor_ride_ros.log.run_recorder import RunRecorder, default_bag_path
from tractor_ride_ros.model import ModelError, RideOutputs, SampledRoad
from tractor_ride_ros.model.rollover_threshold import rollover_thresholds
from tractor_ride_ros.ros import stopping
from tractor_ride_ros.ros.cmd_vel_intake import CmdVelIntake
from tractor_ride_ros.ros.errors import SimParameterError
from tractor_ride_ros.ros.pacing import DeliveryGate, Pacer
from tractor_ride_ros.ros.parameters import NodeHelp
from tractor_ride_ros.ros.qos import QOS_OVERRIDES_HELP, declare_qos, interface_qos, topic_qos
from tractor_ride_ros.ros.road_intake import Offer, RoadIntake
from tractor_ride_ros.ros.sim_parameters import (
    RUNTIME_PARAMETERS,
    apply_changes,
    change_refusal,
    declare_sim_parameters,
    parameter_table,
    run_settings,
)
from tractor_ride_ros.ros.spin import run_node
from tractor_ride_ros.ros.status import StatusAccumulator

NODE_NAME = "sim_node"

ACK_TIMEOUT_S = 2.0
"""At the end of a run, the longest wait (s) for subscribers to acknowledge the last steps."""

FREE_RUN_BATCH_S = 0.02
"""Without real time, wall time (s) of stepping between two turns of the executor."""

GATE_TIMEOUT_S = 0.05
"""In real time, the longest wait (s) of the delivery gate for subscribers' acknowledgements."""

PACED_GATE_TIMEOUT_S = 5.0
"""Paced by ``real_time_factor``, the same wait (s): the run may slow down, states are not lost,
and only a subscriber silent this long (stopped, or gone without a goodbye) is given up on.
Longer than Fast DDS's default heartbeat period (3 s), after which a reader acknowledges."""

WAIT_POLL_S = 0.05
"""While waiting to start, how often (s) the subscribers are counted."""

DISCOVERY_SETTLE_S = 0.5
"""Wall time (s) between seeing the subscribers matched and step 0.

The node sees a subscription matched when it has discovered the subscriber; the subscriber may
discover the node a little later, and a volatile subscriber drops what comes before. The wait
starts again whenever another subscription is seen: a node's subscriptions are discovered one
by one, and one already matched does not mean its others are."""


@dataclass
class Outlet:
    """A per-step message: its topic, its encoder, and its publisher (None: recorded only).

    ``state`` outlets (the vehicle's states) are what subscribers are waited for and what the
    delivery gate watches; their QoS may be overridden.
    """

    topic: Topic
    encode: Callable[[StepState], bytes | None]
    """The message of a step; None: none at this step."""
    publish: bool = True
    state: bool = True
    publisher: Publisher | None = None


def step_outlets(
    vehicle: VehicleEncoder, *, realtime: bool, marker_steps: int | None
) -> list[Outlet]:
    """The per-step messages of a run, in the order they are recorded and published.

    Every unit's topics under its name (:meth:`VehicleEncoder.messages`); ``markers`` come
    every ``marker_steps`` steps (None: never). The vehicle's states are what a step publishes
    but ``markers``.
    """
    outlets = [
        Outlet(
            row.topic,
            row.encode,
            publish=row.topic.role == "published",
            state=row.topic.role == "published" and row.topic.name != MARKERS.name,
        )
        for row in vehicle.messages(marker_steps)
    ]
    if not realtime:
        outlets.insert(0, Outlet(CLOCK, lambda s: vehicle.step.clock(s.stamp_ns), state=False))
    return outlets


def _finite(outputs: RideOutputs) -> bool:
    """Whether every number of a step's outputs (and so of its messages) is finite."""
    return all(
        bool(np.isfinite(value).all())
        for value in vars(outputs).values()
        if isinstance(value, np.ndarray) and value.dtype.kind == "f"
    )


class SimNode(Node):
    """The ride model stepped at ``dt`` (real time or paced), publishing and recording states."""

    def __init__(self, node_name: str = NODE_NAME) -> None:
        super().__init__(node_name)
        self._recorder: RunRecorder | None = None
        try:
            self._build()
        except BaseException:
            self._close_quietly()
            self.destroy_node()
            raise

    # --- construction --------------------------------------------------------------------

    def _build(self) -> None:
        self._table = parameter_table()
        self._setup = setup = declare_sim_parameters(self, self._table)
        self.settings = settings = setup.settings
        self.stepper = setup.stepper
        self._vehicle = vehicle = VehicleEncoder(
            setup.vehicle,
            odom_frame=settings.odom_frame,
            imu_frame=settings.imu_frame,
            imu_point=settings.imu_point,
        )
        naming = vehicle.naming
        self._unit = naming.units[0]
        wheel_x = vehicle.chain.wheel_x
        self._rear_offset = float(wheel_x[0] - wheel_x.min())  # front to rearmost axle, m
        self._status = StatusAccumulator(
            self.get_fully_qualified_name(),
            settings.integrator,
            naming.axles,
            naming.wheels,
            [unit.kind.name for unit in naming.units] if len(naming.units) > 1 else (),
        )
        self._outlets = step_outlets(
            vehicle,
            realtime=settings.realtime,
            marker_steps=(
                max(1, round(settings.marker_period / settings.dt))
                if settings.marker_period > 0.0
                else None
            ),
        )
        for outlet in self._outlets:
            if outlet.publish:
                outlet.publisher = self._publisher(outlet)
        self._diagnostics = self.create_publisher(
            message_class(DIAGNOSTICS.msgtype), DIAGNOSTICS.name, topic_qos(DIAGNOSTICS)
        )
        state_publishers = [o.publisher for o in self._outlets if o.publisher is not None]
        self._gate = DeliveryGate(
            state_publishers,
            timeout=GATE_TIMEOUT_S if settings.realtime else PACED_GATE_TIMEOUT_S,
            enabled=settings.realtime or settings.real_time_factor > 0.0,
        )
        self._pacer = Pacer(settings.dt, time.monotonic)
        self._road_changes = deque(setup.road_changes)
        self._parameter_changes = deque(setup.parameter_changes)
        self._road_data = encode_road_profile(setup.road)
        self._intake = RoadIntake(self._road_data, settings.road_min_interval_steps)
        self._road_end = float(setup.road.x[-1])
        self._commands = CmdVelIntake(
            self.stepper, settings.cmd_vel_limits, settings.dt_ns, setup.commands
        )
        self._thresholds = (
            rollover_thresholds(self.stepper.system) if self.stepper.system.takes_lateral else ()
        )
        if not settings.resimulate_from:
            self.create_subscription(
                message_class(ROAD_PROFILE.msgtype),
                ROAD_PROFILE.name,
                self._on_road,
                topic_qos(ROAD_PROFILE),
                raw=True,
            )
            qos = declare_qos(
                self, CMD_VEL.name, "subscription", topic_qos(CMD_VEL), SimParameterError
            )
            self.create_subscription(
                message_class(CMD_VEL.msgtype), CMD_VEL.name, self._on_cmd_vel, qos, raw=True
            )
        self._table.attach(self, refuse=self._refusal, apply=self._apply)
        self.create_service(Trigger, "~/start", self._on_start)
        self._dt_ns = settings.dt_ns
        self._last_step = settings.steps
        self._diagnostics_steps = (
            None if settings.realtime else max(1, round(settings.diagnostics_period / settings.dt))
        )
        self._outputs: RideOutputs = self.stepper.output()
        self.finished = False
        self.started = False
        self.log_error = ""
        self._start_ns = 0
        self._start_requested = False
        self._wait_deadline: float | None = None
        self._matched_since: float | None = None
        self._seen_subscriptions = 0
        topics = [o.topic for o in self._outlets]
        self._recorder = self._open_log(
            [*topics, TF_STATIC, ROAD_PROFILE, CMD_VEL, DIAGNOSTICS, PARAMETER_EVENTS]
        )
        self._announce()
        if self._waits():
            timeout = settings.wait_for_subscribers_timeout
            self._wait_deadline = time.monotonic() + timeout if timeout > 0 else None
            self._status.phase = self._waiting_text(0)
            self._wait_timer = self.create_timer(WAIT_POLL_S, self._poll_start)
            self._wait_report = self.create_timer(
                settings.diagnostics_period, self.publish_diagnostics
            )
            self.publish_diagnostics()
        else:
            self._begin()

    def _publisher(self, outlet: Outlet) -> Publisher:
        """The publisher of ``outlet``, with its QoS overrides when it carries states."""
        name = outlet.topic.name_for(self._unit)
        qos = topic_qos(outlet.topic)
        if outlet.state:
            qos = declare_qos(self, name, "publisher", qos, SimParameterError)
            outlet.topic = dataclasses.replace(outlet.topic, qos=interface_qos(qos))
        return self.create_publisher(message_class(outlet.topic.msgtype), name, qos)

    def _announce(self) -> None:
        settings = self.settings
        if settings.realtime:
            pace = "real time"
        elif settings.real_time_factor > 0.0:
            pace = f"{settings.real_time_factor:g} x real time"
        else:
            pace = "as fast as possible"
        self.get_logger().info(
            f"{self._setup.scenario.name}: {settings.integrator}, dt {settings.dt} s, "
            f"speed {settings.speed} m/s, {pace}"
            + (f", {settings.duration} s" if self._last_step else ", until stopped")
            + (f", recording to {self._recorder.path}" if self._recorder else ", not recording")
            + (
                f"; re-simulating {settings.resimulate_from} (vehicle, scenario, road, "
                "integrator, dt, speed and its changes, tire_liftoff, IMU point and frames "
                "from the log)"
                if settings.resimulate_from
                else ""
            )
        )
        if self._thresholds:
            self.get_logger().info(
                "static rollover threshold: "
                + "; ".join(
                    f"{t.name} {t.srt_g:.3f} g (rigid bound {t.rigid_bound_g:.3f} g)"
                    for t in self._thresholds
                )
            )

    @property
    def steps(self) -> int:
        """Steps done since start-up."""
        return self.stepper.k

    def _stamp(self, step: int) -> int:
        return step_stamp(self._start_ns, step, self._dt_ns)

    def _open_log(self, topics: list[Topic]) -> RunRecorder | None:
        """Open the log of this run (``record``, ``bag_path``, ``overwrite``) with its topics.

        Raises
        ------
        SimParameterError
            The file exists (without ``overwrite``), is the log re-simulated, or cannot be
            created or written.
        """
        settings = self.settings
        if not settings.record:
            return None
        name = self.get_fully_qualified_name()
        path = Path(settings.bag_path or default_bag_path(self._setup.scenario.name, node=name))
        resolved = [(t, self.resolve_topic_name(t.name_for(self._unit))) for t in topics]
        try:
            # The log re-simulated is an input: never written onto, by whatever name it is given.
            inputs = [settings.resimulate_from] if settings.resimulate_from else []
            return RunRecorder(path, resolved, overwrite=settings.overwrite, inputs=inputs)
        except LogExistsError as error:
            raise SimParameterError(
                f"parameter bag_path: {error}; set overwrite:=true to replace it"
            ) from None
        except LogError as error:
            raise SimParameterError(f"parameter bag_path: {error}") from None

    def _write_metadata(self) -> None:
        """The log's :class:`RunRecord`: vehicle, scenario, run settings with the start, topics."""
        if self._recorder is None:
            return
        scenario = self._setup.scenario
        run = run_settings(
            self.settings,
            start_position=scenario.start_position,
            start_ns=self._start_ns,
            start_time=datetime.now(UTC).isoformat(timespec="microseconds"),
            node=self.get_fully_qualified_name(),
        )
        record = RunRecord(
            vehicle=self._setup.vehicle,
            scenario=ScenarioRecord(scenario.name, scenario.source),
            run=run,
            topics=self._recorder.topics,
        )
        try:
            self._recorder.write_metadata(record)
        except LogError as error:
            self._stop_recording(error)

    # --- the start -------------------------------------------------------------------------

    def _waits(self) -> bool:
        return self.settings.start_paused or self.settings.wait_for_subscribers > 0

    def _waiting_text(self, subscribers: int) -> str:
        if self.settings.start_paused:
            return "paused: call the ~/start service (std_srvs/Trigger) to start"
        return (
            f"waiting for {self.settings.wait_for_subscribers} subscribing nodes on the state "
            f"topics ({subscribers} so far)"
        )

    def subscribers(self) -> int:
        """Nodes subscribed to a state topic, counted once every subscription is matched."""
        return self._subscription_census()[0]

    def _subscription_census(self) -> tuple[int, int]:
        """Subscribing nodes (0 while a subscription is unmatched), and subscriptions seen."""
        nodes: set[tuple[str, str]] = set()
        matched = True
        seen = 0
        for outlet in self._outlets:
            if not outlet.state or outlet.publisher is None:
                continue
            infos = self.get_subscriptions_info_by_topic(outlet.publisher.topic_name)
            nodes |= {(info.node_namespace, info.node_name) for info in infos}
            matched &= outlet.publisher.get_subscription_count() >= len(infos)
            seen += len(infos)
        return (len(nodes) if matched else 0), seen

    def _poll_start(self) -> None:
        if self.started:
            return
        if self._start_requested:
            self._begin("started by ~/start")
            return
        if self.settings.start_paused:
            return
        count, seen = self._subscription_census()
        self._status.phase = self._waiting_text(count)
        if count >= self.settings.wait_for_subscribers:
            now = time.monotonic()
            if self._matched_since is None or seen != self._seen_subscriptions:
                self._matched_since = now  # a node's other subscriptions may still come
                self._seen_subscriptions = seen
            if now - self._matched_since >= DISCOVERY_SETTLE_S:
                self._begin(f"{count} subscribing nodes")
            return
        self._matched_since = None
        if self._wait_deadline is not None and time.monotonic() >= self._wait_deadline:
            self.get_logger().warning(
                f"starting without the subscribers waited for: {count} of "
                f"{self.settings.wait_for_subscribers} after "
                f"{self.settings.wait_for_subscribers_timeout:g} s"
            )
            self._begin()

    def _on_start(self, request: Trigger.Request, response: Trigger.Response) -> Any:
        if self.started:
            response.success = False
            response.message = f"already running: step {self.steps}"
        else:
            self._start_requested = True
            self._poll_start()
            response.success = True
            response.message = f"started: step 0 at stamp {self._start_ns} ns"
        return response

    def _begin(self, why: str = "") -> None:
        """Start the run: fix the start stamp, record the metadata and road, publish step 0."""
        settings = self.settings
        if self._waits():
            self._wait_timer.cancel()
            self._wait_report.cancel()
            self.get_logger().info(f"run starts ({why})" if why else "run starts")
        self.started = True
        self._status.phase = ""
        if self._setup.start_ns is not None:
            self._start_ns = self._setup.start_ns
        elif settings.realtime:
            self._start_ns = self.get_clock().now().nanoseconds
        self._start_mono_ns = time.monotonic_ns()
        self._write_metadata()
        self._outputs = self.stepper.output()
        self._record(ROAD_PROFILE.name, self._road_data, self._start_ns)
        self._record(*self._vehicle.tf_static(self._start_ns), self._start_ns)
        self._emit()
        if settings.wait_for_subscribers > 0:  # the subscribers waited for get step 0
            self._gate.confirm(GATE_TIMEOUT_S if settings.realtime else PACED_GATE_TIMEOUT_S)
        if settings.realtime:
            self.create_timer(settings.diagnostics_period, self.publish_diagnostics)
            self.create_timer(settings.dt, self._on_tick)
        elif settings.real_time_factor > 0.0:
            self._pacer.pace(settings.real_time_factor, 0)

    # --- recording and publishing ----------------------------------------------------------

    def _record(self, name: str, data: bytes, stamp_ns: int) -> None:
        """Record one message (if recording); a failed write ends the run."""
        if self._recorder is not None and not self._recorder.record(name, data, stamp_ns):
            self._stop_recording(self._recorder.failure)

    def _stop_recording(self, failure: object) -> None:
        """After a write failure: close the file as it stands and end the run."""
        if self._recorder is None or self.log_error:
            return
        self.log_error = str(failure)
        self.get_logger().error(f"recording stopped, so the run stops: {failure}")
        self.close()
        self.finished = True

    def _emit(self) -> None:
        """Record, then publish, the messages of the current step.

        Recording the whole step before publishing any of it keeps a log made of whole steps:
        a signal that shuts the context down makes the next publish raise, never a record.
        """
        stepper = self.stepper
        view = self._vehicle.stepper_state(stepper, self._outputs, self._stamp(stepper.k))
        payloads = [
            (outlet, data) for outlet in self._outlets if (data := outlet.encode(view)) is not None
        ]
        recorder = self._recorder
        if recorder is not None and not recorder.record_step(
            view.stamp_ns, ((o.topic.name, data) for o, data in payloads)
        ):
            self._stop_recording(recorder.failure)
        if self._gate.before_publish():
            self._status.missed()
        for outlet, data in payloads:
            if outlet.publisher is not None:
                outlet.publisher.publish(data)
        self._gate.published()

    def step_once(self) -> None:
        """Advance the model one step and publish; marks the run finished at its last step."""
        next_step = self.stepper.k + 1
        self._take_due(next_step)
        try:
            outputs = self.stepper.step()
        except ModelError as error:
            self._fail(str(error))
            return
        if not _finite(outputs):
            self._fail(
                f"an output became non-finite at step {self.stepper.k} (t = "
                f"{self.stepper.time:.3f} s); nothing of that step was published"
            )
            return
        self._outputs = outputs
        tension_began = self._status.step(outputs)
        self._emit()
        self._check_road_end()
        if tension_began or (
            self._diagnostics_steps is not None and self.stepper.k % self._diagnostics_steps == 0
        ):
            self.publish_diagnostics()
        if self._last_step is not None and self.stepper.k >= self._last_step:
            self.finished = True

    def _fail(self, reason: str) -> None:
        self._status.model_failed(reason)
        self.get_logger().error(f"model stopped: {reason}")
        self.publish_diagnostics()
        self.finished = True

    def _take_due(self, next_step: int) -> None:
        """Roads and recorded parameter changes whose step is ``next_step``."""
        changes = self._road_changes
        while changes and changes[0].step <= next_step:
            self._use_road(changes.popleft().road, next_step)
        recorded = self._parameter_changes
        while recorded and recorded[0].step <= next_step:
            values = recorded.popleft().values
            parameters = [Parameter(name, value=value) for name, value in values.items()]
            for result in self.set_parameters(parameters):
                if not result.successful:
                    self.get_logger().warning(f"recorded change not made again: {result.reason}")
        offer = self._intake.due(next_step, self._rear())
        if offer is not None:
            self._after_offer(offer, held=True)
        command, silent = self._commands.take(next_step)
        if command is not None:
            self._record(CMD_VEL.name, encode_cmd_vel(command), self._stamp(next_step))
        elif silent:
            self.get_logger().warning(
                f"cmd_vel: no command for {self.settings.cmd_vel_timeout:g} s; the last one is "
                f"held from step {next_step} on"
            )

    def _rear(self) -> float:
        """Road coordinate of the rear axle now."""
        return self.stepper.position - self._rear_offset

    def _check_road_end(self) -> None:
        if self._status.past_road_end or self.stepper.position <= self._road_end:
            return
        where = f"x = {self._road_end:g} m at step {self.stepper.k} (t = {self.stepper.time:g} s)"
        self._status.past_road_end = where
        self.get_logger().info(
            f"the front axle passed the end of the road in use, {where}: its end elevations "
            "hold from here on"
        )

    # --- stepping ----------------------------------------------------------------------------

    def _on_tick(self) -> None:
        elapsed = time.monotonic_ns() - self._start_mono_ns
        due = (elapsed + self._dt_ns // 2) // self._dt_ns - self.stepper.k
        if self._last_step is not None:
            due = min(due, self._last_step - self.stepper.k)
        self._status.tick(due)
        for _ in range(due):
            if self.finished or stopping.requested():
                break
            self.step_once()

    def free_run(self) -> None:
        """Step for about :data:`FREE_RUN_BATCH_S` of wall time (non-real-time runs)."""
        deadline = time.perf_counter() + FREE_RUN_BATCH_S
        stop = stopping.requested
        while not self.finished and not stop() and time.perf_counter() < deadline:
            self.step_once()

    def paced_run(self) -> float:
        """Do the steps due at ``real_time_factor``; the wall time (s) until the next one."""
        for _ in range(self._pacer.due(self.stepper.k)):
            if self.finished or stopping.requested():
                break
            self.step_once()
        return self._pacer.wait(self.stepper.k)

    def run(self, executor: SingleThreadedExecutor) -> ExitStatus:
        """Step until ``duration`` is reached (or forever); the exit status."""
        started = time.perf_counter()
        while not (self.finished or stopping.requested()):
            if not self.started or self.settings.realtime:
                executor.spin_once(timeout_sec=0.1)
            elif self._pacer.factor > 0.0:
                executor.spin_once(timeout_sec=min(self.paced_run(), 0.05))
            else:
                self.free_run()
                executor.spin_once(timeout_sec=0.0)
        elapsed = time.perf_counter() - started
        if self._status.model_error:
            return ExitStatus.FAILED
        if self.log_error:
            return ExitStatus.LOG_FAILED
        self.publish_diagnostics()
        signalled = not self.finished
        self.get_logger().info(
            ("stopped by a signal after " if signalled else "finished: ")
            + f"{self.steps} steps ({self.steps * self.settings.dt:g} s simulated) in "
            f"{elapsed:.3f} s, {self._status.overruns} overruns, "
            f"{self._status.possibly_missed} states possibly missed by a subscriber"
        )
        if not signalled:
            for publisher in self.publishers:  # subscribers get the run's last steps too
                publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
        return ExitStatus.LOG_FAILED if self.log_error else ExitStatus.OK

    # --- road input --------------------------------------------------------------------------

    def _decode_road(self, data: bytes) -> SampledRoad:
        settings = self.settings
        return decode_road_profile(
            data,
            max_samples=settings.max_road_samples,
            max_abs_elevation=settings.max_road_elevation,
        )

    def _on_road(self, data: bytes) -> None:
        if not self.started:  # before step 0: the road of step 0, whatever its position
            offer = self._intake.offer(data, next_step=0, rear=-np.inf, decode=self._decode_road)
        else:
            offer = self._intake.offer(
                data, next_step=self.stepper.k + 1, rear=self._rear(), decode=self._decode_road
            )
        self._after_offer(offer, held=False)

    def _on_cmd_vel(self, data: bytes) -> None:
        offer = self._commands.offer(data, next_stamp_ns=self._stamp(self.stepper.k + 1))
        if offer.outcome == "refused":
            self.get_logger().warning(f"refused cmd_vel; command in force kept: {offer.reason}")
        elif offer.outcome == "stale":
            self.get_logger().warning(
                f"stale cmd_vel ignored: {offer.reason}", throttle_duration_sec=1.0
            )

    def _after_offer(self, offer: Offer, *, held: bool) -> None:
        status = self._status
        if offer.superseded:
            status.superseded_roads += 1
        if offer.outcome == "unchanged":
            status.unchanged_roads += 1
        elif offer.outcome == "refused":
            status.road_refused(offer.reason)
            self.get_logger().warning(f"refused road_profile; road in use kept: {offer.reason}")
        elif offer.outcome == "waiting":
            self.get_logger().debug(f"road_profile waits for step {offer.step}")
        elif offer.road is not None:
            if not self.started:
                self._use_initial_road(offer.road)
            else:
                self._use_road(offer.road, offer.step)
            road = offer.road
            self.get_logger().info(
                f"road_profile: {road.x.size} samples over x {road.x[0]:g}..{road.x[-1]:g} m "
                + ("in use" if not held else f"in use from step {offer.step} (it waited)")
            )

    def _use_initial_road(self, road: SampledRoad) -> None:
        self.stepper.road = road
        self._road_data = encode_road_profile(road)
        self._road_end = float(road.x[-1])
        self._status.road_accepted()

    def _use_road(self, road: SampledRoad, step: int) -> None:
        """Drive on ``road`` from step ``step`` (the next) on, and record it with that stamp."""
        self.stepper.road = road
        self._road_end = float(road.x[-1])
        self._status.road_accepted()
        if self._recorder is not None:
            self._record(ROAD_PROFILE.name, encode_road_profile(road), self._stamp(step))

    # --- parameters and diagnostics ----------------------------------------------------------

    def _refusal(self, changes: dict[str, Any]) -> str | None:
        reason = self._commands.speed_refusal() if "speed" in changes else None
        return reason or change_refusal(self.settings, changes)

    def _apply(self, changes: dict[str, Any]) -> None:
        accepted = {k: v for k, v in changes.items() if k in RUNTIME_PARAMETERS}
        if not accepted:
            return
        previous = self.settings
        self.settings = settings = apply_changes(previous, accepted)
        if "speed" in accepted:
            self.stepper.speed = settings.speed
        self._commands.limits = settings.cmd_vel_limits
        self._intake.min_interval_steps = settings.road_min_interval_steps
        if settings.real_time_factor != previous.real_time_factor and self.started:
            self._pacer.pace(settings.real_time_factor, self.stepper.k)
        if self.started and self._recorder is not None:
            stamp = self._stamp(self.stepper.k + 1)  # the first step that uses them
            data = encode_parameter_event(self.get_fully_qualified_name(), accepted, stamp)
            self._record(PARAMETER_EVENTS.name, data, stamp)

    def publish_diagnostics(self) -> None:
        """Publish ``/diagnostics`` (recorded once running) and start a new reporting period."""
        stamp_ns = (
            self._stamp(self.stepper.k) if self.started else self.get_clock().now().nanoseconds
        )
        status = self._commands.report(
            self._status.report(steps=self.steps, speed=self.stepper.speed, outputs=self._outputs)
        )
        status = dataclasses.replace(status, rollover_thresholds=self._thresholds)
        data = encode_diagnostics(status, stamp_ns)
        if self.started:
            self._record(DIAGNOSTICS.name, data, stamp_ns)
        self._diagnostics.publish(data)

    # --- the end -----------------------------------------------------------------------------

    def _close_quietly(self) -> None:
        """Close a log opened by a node that failed to start (nothing to report)."""
        recorder, self._recorder = self._recorder, None
        if recorder is not None:
            with contextlib.suppress(LogError):
                recorder.close()

    def close(self) -> ExitStatus:
        """Finish the recording, if any (summary and index); the exit status it leaves."""
        recorder, self._recorder = self._recorder, None
        if recorder is None:
            return ExitStatus.LOG_FAILED if self.log_error else ExitStatus.OK
        try:
            recorder.close()
        except LogError as error:
            self.log_error = str(error)
            self.get_logger().error(f"cannot finish the log: {error}")
        if self.log_error:
            self.get_logger().warning(
                f"{recorder.path} closed as it stands, without summary and index: read_messages "
                "reads it, ride_recover makes it complete"
            )
            return ExitStatus.LOG_FAILED
        self.get_logger().info(f"log complete: {recorder.path}")
        return ExitStatus.OK


HELP = NodeHelp(
    name=NODE_NAME,
    summary=(
        "The 9-DOF ride model of a three-axle tractor (or, with vehicle_file a combination, the "
        "tractor-semitrailer) stepped at a fixed step, in real time or paced, publishing its "
        "states and recording them to an MCAP log. With no parameters it runs the paper "
        "scenario (90 km/h, a 10 cm bump under the right tires) in real time until stopped, "
        "recording to bags/."
    ),
    topics=(
        ("publishes", BODY_POSE.name, "geometry_msgs/PoseStamped, every step"),
        ("publishes", IMU_DATA.name, "sensor_msgs/Imu, every step"),
        ("publishes", WHEEL_STATES.name, "sensor_msgs/JointState (effort: tire load, N)"),
        ("publishes", "semitrailer/...", "a combination: body_pose, imu/data, odom per unit"),
        ("publishes", FIFTH_WHEEL_WRENCH.name, "geometry_msgs/WrenchStamped, a combination"),
        ("publishes", DIAGNOSTICS.name, "diagnostic_msgs/DiagnosticArray, diagnostics_period"),
        ("publishes", CLOCK.name, "rosgraph_msgs/Clock, every step when realtime is false"),
        ("subscribes", ROAD_PROFILE.name, "std_msgs/Float64MultiArray rows [x, z_left, z_right]"),
        (
            "subscribes",
            CMD_VEL.name,
            "geometry_msgs/TwistStamped: speed linear.x, yaw rate angular.z",
        ),
        ("service", "~/start", "std_srvs/Trigger: start a paused or waiting run"),
    ),
    parameters=parameter_table(),
    notes=(QOS_OVERRIDES_HELP + " (the state topics, and cmd_vel's subscription)",),
    examples=(
        "sim_node",
        "sim_node --ros-args -p realtime:=false -p duration:=10.0 -p bag_path:=run.mcap",
        "sim_node --ros-args -p realtime:=false -p real_time_factor:=1.0 "
        "-p wait_for_subscribers:=1",
        "sim_node --ros-args --params-file config/sim_node.yaml -r __ns:=/truck1",
        "sim_node --ros-args -p vehicle_file:=config/tractor_semitrailer.yaml",
    ),
)


def main(args: list[str] | None = None) -> int:
    """Run ``sim_node``; SIGINT and SIGTERM stop it cleanly (exit 0) with a complete log."""
    # An overflow in the model is caught as a non-finite output, which stops the run with its
    # reason; numpy's own warning about it would only repeat that. Its error state, not a
    # warnings filter by module: numpy attributes some warnings (``ndarray.sum``) to itself.
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        return run_node(NODE_NAME, SimNode, args, HELP.text())


if __name__ == "__main__":
    sys.exit(main())
