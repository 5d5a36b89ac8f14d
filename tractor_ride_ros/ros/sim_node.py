"""``sim_node``: the ride model stepping in a ROS graph and publishing its states.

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
with each step and serving its services between batches of steps.

Exit status: 0 when ``duration`` is reached or on SIGINT/SIGTERM; 1 if the model fails; 2 for a
parameter that cannot be used (the message names it).
"""

from __future__ import annotations

import sys
import time
from typing import Protocol

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray

from tractor_ride_ros.model import ModelError, RideOutputs, RoadError
from tractor_ride_ros.ros.messages import SimStatus, StateMessages, diagnostics_message
from tractor_ride_ros.ros.road_message import ROAD_QOS, road_from_message
from tractor_ride_ros.ros.sim_parameters import (
    SimParameterError,
    apply_changes,
    change_refusal,
    declare_sim_parameters,
)

STATE_QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=10
)
"""QoS of the state topics, ``/diagnostics`` and ``/clock``."""

FREE_RUN_BATCH_S = 0.02
"""Without real time, wall time (s) of stepping between two turns of the executor."""

EXIT_OK, EXIT_MODEL_FAILED, EXIT_BAD_PARAMETER = 0, 1, 2


class StepRecorder(Protocol):
    """Where a recorder plugs in: it gets every published message with its stamp."""

    def record(self, topic: str, message: object, stamp_ns: int) -> None:
        """Store ``message`` published on the resolved ``topic`` at ``stamp_ns``."""
        ...

    def close(self) -> None:
        """Finish the log (called once, also on SIGINT/SIGTERM)."""
        ...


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
        self._messages = StateMessages(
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
        self.create_subscription(Float64MultiArray, "road_profile", self._on_road, ROAD_QOS)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._after_set_parameters)
        self._recorder = self._make_recorder()
        self._dt_ns = settings.dt_ns
        self._last_step = settings.steps
        self.overruns = 0
        self.max_steps_per_tick = 0
        self.road_updates = 0
        self.rejected_roads = 0
        self.last_road_error = ""
        self.model_error = ""
        self._reported = (0, 0)  # overruns and rejections at the previous diagnostics
        self._peak_ltr = 0.0
        self._lifted = np.zeros(len(vehicle.wheel_names), dtype=bool)
        self._outputs: RideOutputs = self.stepper.output()
        self.finished = False
        self._start_ns = self.get_clock().now().nanoseconds if settings.realtime else 0
        self._start_mono_ns = time.monotonic_ns()
        self._emit()
        self.create_timer(settings.diagnostics_period, self.publish_diagnostics)
        if settings.realtime:
            self.create_timer(settings.dt, self._on_tick)
        self.get_logger().info(
            f"{self._setup.scenario.name}: {settings.integrator}, dt {settings.dt} s, "
            f"speed {settings.speed} m/s, "
            + ("real time" if settings.realtime else "as fast as possible")
            + (f", {settings.duration} s" if self._last_step else ", until stopped")
        )

    @property
    def steps(self) -> int:
        """Steps done since start-up."""
        return self.stepper.k

    def _make_recorder(self) -> StepRecorder | None:
        """The recorder of this run (``record``, ``bag_path``), or None."""
        if self.settings.record:
            self.get_logger().warning("record is true, but this build has no recorder: no log")
        return None

    def _emit(self) -> None:
        """Publish (and record) the messages of the current step."""
        stamp_ns = self._start_ns + self.stepper.k * self._dt_ns
        messages = self._messages
        messages.fill(self._outputs, distance=self.stepper.distance, stamp_ns=stamp_ns)
        if self._clock_pub is not None:
            self._clock_pub.publish(messages.clock)
        self._pose_pub.publish(messages.pose)
        self._imu_pub.publish(messages.imu)
        self._wheels_pub.publish(messages.wheels)
        if self._recorder is not None:
            for publisher, message in (
                (self._pose_pub, messages.pose),
                (self._imu_pub, messages.imu),
                (self._wheels_pub, messages.wheels),
            ):
                self._recorder.record(publisher.topic_name, message, stamp_ns)

    def step_once(self) -> None:
        """Advance the model one step and publish; marks the run finished at its last step."""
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
        self.stepper.road = road
        self.road_updates += 1
        self.get_logger().info(
            f"road_profile: {road.x.size} samples over x {road.x[0]:g}..{road.x[-1]:g} m in use"
        )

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
        self._diagnostics_pub.publish(message)
        if self._recorder is not None:
            self._recorder.record(self._diagnostics_pub.topic_name, message, stamp_ns)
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
        self.publish_diagnostics()
        self.get_logger().info(
            f"finished: {self.steps} steps ({self.steps * self.settings.dt:g} s simulated) in "
            f"{elapsed:.3f} s, {self.overruns} overruns"
        )
        return EXIT_OK

    def close(self) -> None:
        """Finish the recording, if any."""
        if self._recorder is not None:
            self._recorder.close()
            self._recorder = None


def main(args: list[str] | None = None) -> int:
    """Run ``sim_node``; SIGINT and SIGTERM stop it cleanly (exit 0)."""
    rclpy.init(args=args)
    node: SimNode | None = None
    try:
        node = SimNode()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        return node.run(executor)
    except SimParameterError as error:
        get_logger("sim_node").error(str(error))
        return EXIT_BAD_PARAMETER
    except (KeyboardInterrupt, ExternalShutdownException):
        return EXIT_OK
    except rclpy_implementation.RCLError:
        if rclpy.ok():
            raise
        return EXIT_OK  # a signal shut the context down while a message was being published
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
