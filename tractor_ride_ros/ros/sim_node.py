"""``sim_node``: the ride model stepping in a ROS graph, publishing and recording its states.

Publishes ``body_pose``, ``imu/data`` and ``wheel_states`` (reliable, depth 10) every step,
``/diagnostics`` every ``diagnostics_period`` and, when ``realtime`` is false, ``/clock``;
subscribes ``road_profile`` (reliable, transient local, depth 1). Topic names are relative
except ``/diagnostics`` and ``/clock``.

Timing: step ``k`` carries the stamp ``start + k · dt`` in integer nanoseconds, the same on every
message of the step. The initial state (``k = 0``, static equilibrium) is published at start-up,
so a run of ``duration`` D publishes ``D / dt + 1`` states. In real time, ``start`` is the node
clock at start-up and a timer of period ``dt`` performs the steps that are due: the count
follows the nearest step boundary of the monotonic time since start, so late ticks are caught
up (an overrun is a tick that had to do more than one step) and jitter under half a step costs
nothing. Otherwise ``start`` is 0 and the node steps as fast as it can, publishing ``/clock``
with each step and serving its services between batches of steps; ``/diagnostics`` then comes
every ``diagnostics_period`` of simulated time, so such a run is deterministic.

Recording (``record``, on by default; SPEC section 5): one MCAP file at ``bag_path`` (default
``bags/<scenario>_<UTC time>.mcap`` in the working folder; an existing file is refused unless
``overwrite``), log and publish time of every message = its step's stamp. It holds every
published topic under its resolved name with its QoS, and the road in use:

- ``road_profile`` (``std_msgs/Float64MultiArray``, the ``road_profile`` layout): the road of
  step 0 at step 0's stamp, then each accepted road at the stamp of the first step computed on
  it (the step after the one in use when it arrived);
- ``road_under_wheels`` (record-only, ``std_msgs/Float64MultiArray``) every step: the road
  input of that state, ``layout.dim[0]`` label ``wheels`` (size = wheel count, stride
  ``2 · size``), ``dim[1]`` label ``elevation_m,velocity_m_per_s`` (size 2, stride 2), ``data``
  per wheel in ``wheel_states`` name order: elevation ``zr`` (m) then its rate ``żr`` (m/s).

The step's messages are serialized once, straight from the model outputs, by
:class:`~tractor_ride_ros.ros.cdr.StepEncoder`; the same bytes are recorded and published.

The metadata records ``vehicle``, ``scenario`` and ``run`` (``run_metadata`` plus what
``resimulate_from`` needs: see ``sim_parameters.run_extras``). A writer error at start-up is a
bad ``bag_path``; a write failure while running (disk full) is logged with path and reason, the
file is closed as it stands and the node stops.

Exit status: 0 when ``duration`` is reached or on SIGINT/SIGTERM; 1 if the model fails or the
log cannot be written while running; 2 for a parameter that cannot be used (the message names
it, ``bag_path`` included).
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray

from tractor_ride_ros.log import LogError, LogExistsError, LogWriteError
from tractor_ride_ros.model import ModelError, RideOutputs, RoadError, SampledRoad
from tractor_ride_ros.ros.cdr import StepEncoder
from tractor_ride_ros.ros.messages import SimStatus, diagnostics_message
from tractor_ride_ros.ros.recorder import Recorder, TopicHandle, default_bag_path, run_metadata
from tractor_ride_ros.ros.road_message import ROAD_QOS, road_from_message, road_to_message
from tractor_ride_ros.ros.sim_parameters import (
    ROAD_PROFILE_TOPIC_KEY,
    ROAD_UNDER_WHEELS_TOPIC_KEY,
    SimParameterError,
    apply_changes,
    change_refusal,
    declare_sim_parameters,
    run_extras,
)

STATE_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=10
)
"""QoS of the state topics, ``/diagnostics`` and ``/clock``."""

ACK_TIMEOUT_S = 2.0
"""At the end of a run, the longest wait (s) for subscribers to acknowledge the last steps."""

FREE_RUN_BATCH_S = 0.02
"""Without real time, wall time (s) of stepping between two turns of the executor."""

ROAD_PROFILE_TOPIC = "road_profile"
ROAD_UNDER_WHEELS_TOPIC = "road_under_wheels"

EXIT_OK, EXIT_MODEL_FAILED, EXIT_BAD_PARAMETER = 0, 1, 2
EXIT_LOG_FAILED = 1


class SimNode(Node):
    """The ride model stepped at ``dt`` (real time or as fast as possible), publishing states."""

    def __init__(self, node_name: str = "sim_node") -> None:
        super().__init__(node_name)
        try:
            self._setup = declare_sim_parameters(self)
        except SimParameterError:
            self.destroy_node()
            raise
        self.settings = self._setup.settings
        self.stepper = self._setup.stepper
        settings = self.settings
        vehicle = self._setup.vehicle
        self._encoder = StepEncoder(
            vehicle.wheel_names, odom_frame=settings.odom_frame, imu_frame=settings.imu_frame
        )
        self._axle_names = tuple(axle.name for axle in vehicle.axles)
        self._wheel_names = np.array(vehicle.wheel_names)
        self._pose_pub = self.create_publisher(PoseStamped, "body_pose", STATE_QOS)
        self._imu_pub = self.create_publisher(Imu, "imu/data", STATE_QOS)
        self._wheels_pub = self.create_publisher(JointState, "wheel_states", STATE_QOS)
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", STATE_QOS)
        self._clock_pub = (
            None if settings.realtime else self.create_publisher(Clock, "/clock", STATE_QOS)
        )
        self._road_changes = deque(self._setup.road_changes)
        if not settings.resimulate_from:
            self.create_subscription(
                Float64MultiArray, ROAD_PROFILE_TOPIC, self._on_road, ROAD_QOS
            )
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._after_set_parameters)
        self._dt_ns = settings.dt_ns
        self._last_step = settings.steps
        self._diagnostics_steps = (
            None if settings.realtime else max(1, round(settings.diagnostics_period / settings.dt))
        )
        self.overruns = 0
        self.max_steps_per_tick = 0
        self.road_updates = 0
        self.rejected_roads = 0
        self.last_road_error = ""
        self.model_error = ""
        self.log_error = ""
        self._reported = (0, 0)  # overruns and rejections at the previous diagnostics
        self._peak_ltr = 0.0
        self._lifted = np.zeros(len(vehicle.wheel_names), dtype=bool)
        self._outputs: RideOutputs = self.stepper.output()
        self.finished = False
        self._recorder: Recorder | None = None
        self._handles: dict[Publisher, TopicHandle] = {}
        self._road_handle: TopicHandle | None = None
        self._wheel_road_handle: TopicHandle | None = None
        self._start_ns = 0
        try:
            self._open_log()
            if self._setup.start_ns is not None:
                self._start_ns = self._setup.start_ns
            elif settings.realtime:
                self._start_ns = self.get_clock().now().nanoseconds
            self._start_mono_ns = time.monotonic_ns()
            self._write_metadata()
        except SimParameterError:
            if self._recorder is not None:
                with contextlib.suppress(LogError):
                    self._recorder.close()
            self.destroy_node()
            raise
        self._record_road(self._setup.road, self._start_ns)
        self._emit()
        if settings.realtime:
            self.create_timer(settings.diagnostics_period, self.publish_diagnostics)
            self.create_timer(settings.dt, self._on_tick)
        self.get_logger().info(
            f"{self._setup.scenario.name}: {settings.integrator}, dt {settings.dt} s, "
            f"speed {settings.speed} m/s, "
            + ("real time" if settings.realtime else "as fast as possible")
            + (f", {settings.duration} s" if self._last_step else ", until stopped")
            + (f", recording to {self._recorder.path}" if self._recorder else ", not recording")
            + (
                f"; re-simulating {settings.resimulate_from} (vehicle, scenario, road, "
                "integrator, dt, speed, tire_liftoff, IMU point and frames from the log)"
                if settings.resimulate_from
                else ""
            )
        )

    @property
    def steps(self) -> int:
        """Steps done since start-up."""
        return self.stepper.k

    def _open_log(self) -> None:
        """Open the log of this run (``record``, ``bag_path``, ``overwrite``) and its topics.

        Raises
        ------
        SimParameterError
            The file exists (without ``overwrite``) or cannot be created or written.
        """
        settings = self.settings
        if not settings.record:
            return
        name = self.get_fully_qualified_name()
        path = Path(settings.bag_path or default_bag_path(self._setup.scenario.name, node=name))
        try:
            self._recorder = Recorder(path, metadata={}, overwrite=settings.overwrite)
            for publisher, msgtype in (
                (self._clock_pub, "rosgraph_msgs/msg/Clock"),
                (self._pose_pub, "geometry_msgs/msg/PoseStamped"),
                (self._imu_pub, "sensor_msgs/msg/Imu"),
                (self._wheels_pub, "sensor_msgs/msg/JointState"),
                (self._diagnostics_pub, "diagnostic_msgs/msg/DiagnosticArray"),
            ):
                if publisher is not None:
                    self._handles[publisher] = self._recorder.add_topic(
                        publisher.topic_name, msgtype, STATE_QOS
                    )
            road_type = "std_msgs/msg/Float64MultiArray"
            self._road_handle = self._recorder.add_topic(
                self.resolve_topic_name(ROAD_PROFILE_TOPIC), road_type, ROAD_QOS
            )
            self._wheel_road_handle = self._recorder.add_topic(
                self.resolve_topic_name(ROAD_UNDER_WHEELS_TOPIC), road_type, STATE_QOS
            )
        except LogExistsError as error:
            raise SimParameterError(
                f"parameter bag_path: {error}; set overwrite:=true to replace it"
            ) from None
        except LogError as error:
            raise SimParameterError(f"parameter bag_path: {error}") from None

    def _write_metadata(self) -> None:
        """Metadata records of the run: vehicle, scenario and run settings with the start.

        Raises
        ------
        SimParameterError
            The destination cannot take them (``parameter bag_path``).
        """
        if self._recorder is None or self._road_handle is None or self._wheel_road_handle is None:
            return
        settings, scenario = self.settings, self._setup.scenario
        topics = {
            ROAD_PROFILE_TOPIC_KEY: self._road_handle.topic,
            ROAD_UNDER_WHEELS_TOPIC_KEY: self._wheel_road_handle.topic,
        }
        records = run_metadata(
            self._setup.vehicle,
            scenario,
            integrator=settings.integrator,
            dt=settings.dt,
            tire_liftoff=settings.tire_liftoff,
            extra=run_extras(settings, scenario, start_ns=self._start_ns, topics=topics),
        )
        try:
            for name, record in records.items():
                self._recorder.add_metadata(name, record)
        except LogError as error:
            raise SimParameterError(f"parameter bag_path: {error}") from None

    def _record(self, handle: TopicHandle | None, message: Any, stamp_ns: int) -> Any:
        """Record the rclpy ``message``; what to publish: its CDR bytes, or itself."""
        if handle is None or self._recorder is None:
            return message
        try:
            return self._recorder.write(handle, message, stamp_ns)
        except LogWriteError as error:
            self._stop_recording(error)
            return message

    def _record_serialized(self, handle: TopicHandle | None, data: bytes, stamp_ns: int) -> None:
        """Record the CDR bytes ``data`` of a message (if recording and still able to)."""
        if handle is None or self._recorder is None:
            return
        try:
            self._recorder.write_serialized(handle, data, stamp_ns)
        except LogWriteError as error:
            self._stop_recording(error)

    def _stop_recording(self, error: LogWriteError) -> None:
        """After a write failure: close the file as it stands and end the run."""
        self.log_error = str(error)
        self.get_logger().error(f"recording stopped, so the run stops: {error}")
        self.close()
        self.finished = True

    def _record_road(self, road: SampledRoad, stamp_ns: int) -> None:
        """Record the road that the step stamped ``stamp_ns`` and the later ones use."""
        if self._recorder is not None:
            self._record(self._road_handle, road_to_message(road), stamp_ns)

    def _emit(self) -> None:
        """Record, then publish, the messages of the current step.

        Recording the whole step before publishing any of it keeps a log made of whole steps:
        a signal that shuts the context down makes the next publish raise, never a record.
        """
        stamp_ns = self._start_ns + self.stepper.k * self._dt_ns
        encoder, outputs = self._encoder, self._outputs
        payloads = [
            (self._pose_pub, encoder.pose(outputs, self.stepper.distance, stamp_ns)),
            (self._imu_pub, encoder.imu(outputs, stamp_ns)),
            (self._wheels_pub, encoder.wheel_states(outputs, stamp_ns)),
        ]
        if self._clock_pub is not None:
            payloads.insert(0, (self._clock_pub, encoder.clock(stamp_ns)))
        if self._recorder is not None:
            record, handles = self._record_serialized, self._handles
            for publisher, data in payloads:
                record(handles[publisher], data, stamp_ns)
            record(self._wheel_road_handle, encoder.road_under_wheels(outputs), stamp_ns)
        for publisher, data in payloads:
            publisher.publish(data)

    def step_once(self) -> None:
        """Advance the model one step and publish; marks the run finished at its last step."""
        changes = self._road_changes
        while changes and changes[0].step <= self.stepper.k + 1:
            self._use_road(changes.popleft().road)
        try:
            self._outputs = outputs = self.stepper.step()
        except ModelError as error:
            self.model_error = str(error)
            self.get_logger().error(f"model stopped: {error}")
            self.publish_diagnostics()
            self.finished = True
            return
        self._lifted |= outputs.lifted
        self._peak_ltr = max(self._peak_ltr, abs(float(outputs.load_transfer_ratio)))
        self._emit()
        if self._diagnostics_steps is not None and self.stepper.k % self._diagnostics_steps == 0:
            self.publish_diagnostics()
        if self._last_step is not None and self.stepper.k >= self._last_step:
            self.finished = True

    def _on_tick(self) -> None:
        elapsed = time.monotonic_ns() - self._start_mono_ns
        due = (elapsed + self._dt_ns // 2) // self._dt_ns - self.stepper.k
        if self._last_step is not None:
            due = min(due, self._last_step - self.stepper.k)
        if due > 1:
            self.overruns += 1
        self.max_steps_per_tick = max(self.max_steps_per_tick, due)
        for _ in range(due):
            if self.finished:
                break
            self.step_once()

    def free_run(self) -> None:
        """Step for about :data:`FREE_RUN_BATCH_S` of wall time (non-real-time runs)."""
        deadline = time.perf_counter() + FREE_RUN_BATCH_S
        ok = self.context.ok
        while not self.finished and ok() and time.perf_counter() < deadline:
            self.step_once()

    def _on_road(self, msg: Float64MultiArray) -> None:
        settings = self.settings
        try:
            road = road_from_message(
                msg,
                max_samples=settings.max_road_samples,
                max_abs_elevation=settings.max_road_elevation,
            )
        except RoadError as error:
            self.rejected_roads += 1
            self.last_road_error = str(error)
            self.get_logger().warning(f"refused road_profile; road in use kept: {error}")
            return
        self._use_road(road)
        self.get_logger().info(
            f"road_profile: {road.x.size} samples over x {road.x[0]:g}..{road.x[-1]:g} m in use"
        )

    def _use_road(self, road: SampledRoad) -> None:
        """Drive on ``road`` from the next step on, and record it with that step's stamp."""
        self.stepper.road = road
        self.road_updates += 1
        self._record_road(road, self._start_ns + (self.stepper.k + 1) * self._dt_ns)

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        reason = change_refusal(self.settings, parameters)
        if reason is not None:
            return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _after_set_parameters(self, parameters: list[Parameter]) -> None:
        self.settings = apply_changes(self.settings, parameters)
        self.stepper.speed = self.settings.speed

    def status(self) -> SimStatus:
        """The run's state as ``/diagnostics`` reports it."""
        reported_overruns, reported_rejections = self._reported
        outputs = self._outputs
        return SimStatus(
            node=self.get_name(),
            steps=self.steps,
            overruns=self.overruns,
            max_steps_per_tick=self.max_steps_per_tick,
            speed=self.stepper.speed,
            integrator=self.settings.integrator,
            road_updates=self.road_updates,
            rejected_roads=self.rejected_roads,
            last_road_error=self.last_road_error,
            axle_names=self._axle_names,
            load_transfer_ratio_axle=tuple(outputs.load_transfer_ratio_axle.tolist()),
            load_transfer_ratio=float(outputs.load_transfer_ratio),
            peak_load_transfer_ratio=self._peak_ltr,
            lifted_wheels=tuple(self._wheel_names[self._lifted].tolist()),
            new_overruns=self.overruns > reported_overruns,
            new_rejections=self.rejected_roads > reported_rejections,
            model_error=self.model_error,
        )

    def publish_diagnostics(self) -> None:
        """Publish ``/diagnostics`` and start a new reporting period."""
        stamp_ns = self._start_ns + self.stepper.k * self._dt_ns
        message = diagnostics_message(self.status(), stamp_ns)
        publisher = self._diagnostics_pub
        publisher.publish(self._record(self._handles.get(publisher), message, stamp_ns))
        self._reported = (self.overruns, self.rejected_roads)
        self._peak_ltr = 0.0
        self._lifted[:] = False

    def run(self, executor: SingleThreadedExecutor) -> int:
        """Step until ``duration`` is reached (or forever); the exit status."""
        started = time.perf_counter()
        if self.settings.realtime:
            while not self.finished:
                executor.spin_once(timeout_sec=0.1)
        else:
            while not self.finished:
                self.free_run()
                executor.spin_once(timeout_sec=0.0)
        elapsed = time.perf_counter() - started
        if self.model_error:
            return EXIT_MODEL_FAILED
        if self.log_error:
            return EXIT_LOG_FAILED
        self.publish_diagnostics()
        self.get_logger().info(
            f"finished: {self.steps} steps ({self.steps * self.settings.dt:g} s simulated) in "
            f"{elapsed:.3f} s, {self.overruns} overruns"
        )
        for publisher in self.publishers:  # subscribers get the run's last steps too
            publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
        return EXIT_LOG_FAILED if self.log_error else EXIT_OK

    def close(self) -> int:
        """Finish the recording, if any (summary and index); the exit status it leaves."""
        recorder, self._recorder = self._recorder, None
        if recorder is None:
            return EXIT_LOG_FAILED if self.log_error else EXIT_OK
        try:
            recorder.close()
        except LogWriteError as error:
            self.log_error = str(error)
            self.get_logger().error(f"cannot finish the log: {error}")
        if self.log_error:
            self.get_logger().warning(
                f"{recorder.path} closed as it stands, without summary and index: read_messages "
                "reads it, ride_recover makes it complete"
            )
            return EXIT_LOG_FAILED
        self.get_logger().info(f"log complete: {recorder.path}")
        return EXIT_OK


def main(args: list[str] | None = None) -> int:
    """Run ``sim_node``; SIGINT and SIGTERM stop it cleanly (exit 0) with a complete log."""
    rclpy.init(args=args)
    node: SimNode | None = None
    status = EXIT_OK
    try:
        node = SimNode()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        status = node.run(executor)
    except SimParameterError as error:
        get_logger("sim_node").error(str(error))
        status = EXIT_BAD_PARAMETER
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except rclpy_implementation.RCLError:
        if rclpy.ok():
            raise
        # a signal shut the context down while a message was being published
    finally:
        if node is not None:
            status = max(status, node.close())
            node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == "__main__":
    sys.exit(main())
