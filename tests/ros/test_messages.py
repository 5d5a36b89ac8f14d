from __future__ import annotations

import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import Imu, JointState

from tractor_ride_ros.model import RideSystem, Stepper, default_config_dir, load_vehicle
from tractor_ride_ros.model.road import Ramp, TwoTrackRoad
from tractor_ride_ros.ros.messages import (
    ERROR,
    OK,
    WARN,
    SimStatus,
    StateMessages,
    diagnostics_message,
    quaternion_from_roll_pitch,
)

VEHICLE = load_vehicle(default_config_dir() / "tractor_3axle.yaml")


def _rotation(q: tuple[float, float, float, float]) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


@pytest.mark.parametrize(("roll", "pitch"), [(0.0, 0.0), (0.1, 0.0), (0.0, -0.2), (0.3, 0.25)])
def test_the_quaternion_is_pitch_after_roll_with_no_yaw(roll: float, pitch: float) -> None:
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    q = quaternion_from_roll_pitch(roll, pitch)
    assert math.isclose(sum(c * c for c in q), 1.0)
    np.testing.assert_allclose(_rotation(q), ry @ rx, atol=1e-12)


def test_positive_roll_puts_the_right_side_down() -> None:
    right_side = np.array([0.0, -1.0, 0.0])  # y left, so the right side is at -y
    assert (_rotation(quaternion_from_roll_pitch(0.1, 0.0)) @ right_side)[2] < 0.0


def _stepper(road: TwoTrackRoad | None = None) -> Stepper:
    return Stepper(RideSystem(VEHICLE), road or TwoTrackRoad(), speed=10.0)


def test_at_rest_the_imu_reads_plus_g_on_z_and_the_wheels_their_static_loads() -> None:
    stepper = _stepper()
    messages = StateMessages(VEHICLE.wheel_names)
    messages.fill(stepper.output(), distance=0.0, stamp_ns=0)
    acceleration = messages.imu.linear_acceleration
    assert (acceleration.x, acceleration.y) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert acceleration.z == pytest.approx(VEHICLE.gravity, rel=1e-9)
    assert messages.imu.orientation.w == 1.0
    np.testing.assert_allclose(messages.wheels.effort, RideSystem(VEHICLE).static_tire_load)
    assert sum(messages.wheels.effort) == pytest.approx(VEHICLE.total_mass * VEHICLE.gravity)


def test_frames_and_joint_names_follow_the_spec() -> None:
    messages = StateMessages(VEHICLE.wheel_names)
    assert messages.pose.header.frame_id == "odom"
    assert messages.imu.header.frame_id == "imu_link"
    assert messages.wheels.name == [
        "axle1_left",
        "axle1_right",
        "axle2_left",
        "axle2_right",
        "axle3_left",
        "axle3_right",
    ]


def test_every_message_of_a_step_carries_the_same_exact_stamp() -> None:
    messages = StateMessages(VEHICLE.wheel_names)
    stamp_ns = 1_765_000_000_000_000_000 + 123_456_789 * 10_000_000 + 7
    messages.fill(_stepper().output(), distance=0.0, stamp_ns=stamp_ns)
    for header_stamp in (
        messages.pose.header.stamp,
        messages.imu.header.stamp,
        messages.wheels.header.stamp,
        messages.clock.clock,
    ):
        assert header_stamp.sec * 1_000_000_000 + header_stamp.nanosec == stamp_ns


def test_the_imu_covariances_are_a_small_known_diagonal() -> None:
    imu = StateMessages(VEHICLE.wheel_names).imu
    for covariance in (
        imu.orientation_covariance,
        imu.angular_velocity_covariance,
        imu.linear_acceleration_covariance,
    ):
        matrix = np.asarray(covariance).reshape(3, 3)
        assert np.all(np.diag(matrix) > 0.0)
        assert np.all(np.diag(matrix) < 1e-6)
        assert np.count_nonzero(matrix - np.diag(np.diag(matrix))) == 0


def test_the_state_messages_survive_serialization_with_every_value() -> None:
    road = TwoTrackRoad(right=Ramp(start_m=0.5, height_m=0.05, length_m=0.5))
    stepper = _stepper(road)
    for _ in range(20):
        outputs = stepper.step()
    messages = StateMessages(VEHICLE.wheel_names)
    messages.fill(outputs, distance=stepper.distance, stamp_ns=200_000_000)
    assert float(outputs.roll) < 0.0  # the right track rose
    for message, kind in ((messages.pose, PoseStamped), (messages.imu, Imu)):
        assert deserialize_message(serialize_message(message), kind) == message
    wheels = deserialize_message(serialize_message(messages.wheels), JointState)
    assert wheels.name == messages.wheels.name
    np.testing.assert_array_equal(wheels.position, outputs.wheel_position)
    np.testing.assert_array_equal(wheels.velocity, outputs.wheel_velocity)
    np.testing.assert_array_equal(wheels.effort, outputs.tire_load)
    typestore = get_typestore(Stores.ROS2_JAZZY)
    for message, name in (
        (messages.pose, "geometry_msgs/msg/PoseStamped"),
        (messages.imu, "sensor_msgs/msg/Imu"),
        (messages.wheels, "sensor_msgs/msg/JointState"),
    ):
        decoded = typestore.deserialize_cdr(serialize_message(message), name)
        assert decoded.header.stamp.nanosec == 200_000_000
    np.testing.assert_array_equal(decoded.effort, outputs.tire_load)
    pose = messages.pose.pose
    assert pose.position.x == pytest.approx(20 * 0.01 * 10.0)
    assert pose.position.z == float(outputs.bounce)
    assert messages.imu.angular_velocity.x == float(outputs.roll_rate)
    assert messages.imu.angular_velocity.y == float(outputs.pitch_rate)
    assert messages.imu.angular_velocity.z == 0.0


def _status(**changes: object) -> SimStatus:
    fields: dict[str, object] = {
        "node": "sim_node",
        "steps": 150,
        "overruns": 2,
        "max_steps_per_tick": 3,
        "speed": 25.0,
        "integrator": "heun",
        "road_updates": 1,
        "rejected_roads": 4,
        "last_road_error": "road_profile: row 3: x must be strictly increasing",
        "axle_names": ("axle1", "axle2", "axle3"),
        "load_transfer_ratio_axle": (0.1, 0.2, 0.3),
        "load_transfer_ratio": 0.2,
        "peak_load_transfer_ratio": 0.4,
        "lifted_wheels": (),
        "new_overruns": False,
        "new_rejections": False,
    }
    fields.update(changes)
    return SimStatus(**fields)  # type: ignore[arg-type]


def _values(array: DiagnosticArray) -> dict[str, dict[str, str]]:
    return {s.name: {kv.key: kv.value for kv in s.values} for s in array.status}


def test_diagnostics_report_counts_and_load_transfer_and_survive_serialization() -> None:
    message = diagnostics_message(_status(), stamp_ns=1_500_000_000)
    assert (message.header.stamp.sec, message.header.stamp.nanosec) == (1, 500_000_000)
    assert [s.level for s in message.status] == [OK, OK, OK]
    values = _values(message)
    assert values["sim_node: model"]["steps"] == "150"
    assert values["sim_node: model"]["overruns"] == "2"
    assert values["sim_node: road input"]["rejected_road_messages"] == "4"
    assert "strictly increasing" in values["sim_node: road input"]["last_rejection_reason"]
    transfer = values["sim_node: load transfer"]
    assert [transfer[f"ltr_axle{i}"] for i in (1, 2, 3)] == ["0.100000", "0.200000", "0.300000"]
    assert transfer["ltr_overall"] == "0.200000"
    assert deserialize_message(serialize_message(message), DiagnosticArray) == message


def test_diagnostic_levels_rise_with_new_faults() -> None:
    message = diagnostics_message(
        _status(new_overruns=True, new_rejections=True, lifted_wheels=("axle1_left",)), 0
    )
    assert [s.level for s in message.status] == [WARN, WARN, WARN]
    assert "axle1_left" in message.status[2].message
    failed = diagnostics_message(_status(model_error="state became non-finite"), 0)
    assert failed.status[0].level == ERROR
    assert OK == b"\x00" and WARN == b"\x01" and ERROR == b"\x02"
