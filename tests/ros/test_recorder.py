from __future__ import annotations

import math
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from tests.log.test_writer import plain
from tractor_ride_ros import __version__
from tractor_ride_ros.log import (
    LogError,
    LogExistsError,
    LogWriteError,
    deserialize,
    message_counts,
    read_messages,
    read_metadata,
    read_topics,
)
from tractor_ride_ros.model import default_config_dir, load_scenario, load_vehicle
from tractor_ride_ros.model.params import vehicle_from_mapping
from tractor_ride_ros.ros.recorder import Recorder, default_bag_path, run_metadata

STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED_QOS = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _metadata() -> dict[str, dict[str, str]]:
    vehicle = load_vehicle(default_config_dir() / "tractor_3axle.yaml")
    scenario = load_scenario(default_config_dir() / "scenarios" / "paper_bump.yaml")
    return run_metadata(vehicle, scenario, integrator="heun", dt=0.01, tire_liftoff=True)


def _stamped(message: Any, stamp_ns: int) -> Any:
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    message.header.frame_id = "base_link"
    return message


def _messages(step: int, stamp_ns: int) -> dict[str, Any]:
    """One message of each recorded type, with values that change from step to step."""
    pose = _stamped(PoseStamped(), stamp_ns)
    pose.pose.position.z = 0.01 * step
    pose.pose.orientation.w = 1.0
    imu = _stamped(Imu(), stamp_ns)
    imu.linear_acceleration.z = 9.8 + 0.001 * step
    imu.orientation_covariance[0] = 1e-4
    wheels = _stamped(JointState(), stamp_ns)
    wheels.name = ["axle1_left", "axle1_right"]
    wheels.position = [0.1 * step, -0.1 * step]
    wheels.velocity = [1.0, 2.0]
    wheels.effort = [40_000.0 + step, 41_000.0]
    status = DiagnosticStatus(level=b"\x01", name="sim_node: model", message="slow")
    status.values = [KeyValue(key="overruns", value=str(step))]
    diagnostics = _stamped(DiagnosticArray(), stamp_ns)
    diagnostics.status = [status]
    road = Float64MultiArray(data=[0.0, 0.1 * step, 0.2])
    road.layout.dim = [MultiArrayDimension(label="samples", size=1, stride=3)]
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = divmod(stamp_ns, 1_000_000_000)
    return {
        "/body_pose": pose,
        "/imu/data": imu,
        "/wheel_states": wheels,
        "/diagnostics": diagnostics,
        "/road_profile": road,
        "/clock": clock,
    }


TYPES = {
    "/body_pose": "geometry_msgs/msg/PoseStamped",
    "/imu/data": "sensor_msgs/msg/Imu",
    "/wheel_states": "sensor_msgs/msg/JointState",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "/road_profile": "std_msgs/msg/Float64MultiArray",
    "/clock": "rosgraph_msgs/msg/Clock",
}


def _record(path: Path, steps: int = 20) -> list[tuple[str, int, Any]]:
    written = []
    with Recorder(path, metadata=_metadata()) as recorder:
        handles = {
            topic: recorder.add_topic(
                topic, msgtype, LATCHED_QOS if topic == "/road_profile" else STATE_QOS
            )
            for topic, msgtype in TYPES.items()
        }
        for step in range(steps):
            stamp_ns = 1_000_000_000 + step * 10_000_000
            for topic, message in _messages(step, stamp_ns).items():
                recorder.write(handles[topic], message, stamp_ns)
                written.append((topic, stamp_ns, message))
    return written


def test_recorded_messages_read_back_equal_with_the_package_reader(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    written = _record(path)
    assert read_topics(path) == TYPES
    assert message_counts(path) == dict.fromkeys(TYPES, 20)
    read = list(read_messages(path))
    assert [(m.topic, m.log_time_ns) for m in read] == [(t, s) for t, s, _ in written]
    for message, (_, stamp_ns, original) in zip(read, written, strict=True):
        assert message.publish_time_ns == stamp_ns
        assert plain(deserialize(message.msgtype, message.data)) == plain(original)


def test_rosbags_decodes_every_recorded_message_with_the_schemas_of_the_file(
    tmp_path: Path,
) -> None:
    path = tmp_path / "run.mcap"
    written = _record(path)
    with AnyReader([path]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == TYPES
        decoded = [
            (c.topic, t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages()
        ]
    assert len(decoded) == len(written)
    for (topic, stamp_ns, value), (w_topic, w_stamp, original) in zip(
        decoded, written, strict=True
    ):
        assert (topic, stamp_ns) == (w_topic, w_stamp)
        assert plain(value) == plain(original)


def test_the_offered_qos_of_each_topic_is_stored_as_rosbag2_writes_it(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    _record(path, steps=1)
    with AnyReader([path]) as reader:
        qos = {c.topic: c.ext.offered_qos_profiles[0] for c in reader.connections}
    assert qos["/road_profile"].durability == QosDurability.TRANSIENT_LOCAL
    assert qos["/road_profile"].depth == 1
    assert qos["/imu/data"].durability == QosDurability.VOLATILE
    assert qos["/imu/data"].reliability == QosReliability.RELIABLE
    assert qos["/imu/data"].history == QosHistory.KEEP_LAST
    assert qos["/imu/data"].depth == 10


def test_the_metadata_gives_back_the_vehicle_scenario_and_run_settings(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    _record(path, steps=1)
    metadata = read_metadata(path)
    vehicle = load_vehicle(default_config_dir() / "tractor_3axle.yaml")
    scenario = load_scenario(default_config_dir() / "scenarios" / "paper_bump.yaml")
    assert metadata["vehicle"]["name"] == vehicle.name
    assert vehicle_from_mapping(yaml.safe_load(metadata["vehicle"]["yaml"]), "log") == vehicle
    assert metadata["scenario"]["name"] == scenario.name
    assert yaml.safe_load(metadata["scenario"]["yaml"]) == dict(scenario.source)
    run = metadata["run"]
    assert run["integrator"] == "heun"
    assert float(run["dt_s"]) == 0.01
    assert run["tire_liftoff"] == "true"
    assert run["package_version"] == __version__
    started = datetime.fromisoformat(run["start_time"])
    assert abs((datetime.now(UTC) - started).total_seconds()) < 60


def test_extra_run_entries_join_the_run_record() -> None:
    vehicle = load_vehicle(default_config_dir() / "tractor_3axle.yaml")
    scenario = load_scenario(default_config_dir() / "scenarios" / "step.yaml")
    records = run_metadata(
        vehicle,
        scenario,
        integrator="exact",
        dt=0.005,
        tire_liftoff=False,
        extra={"realtime": "false"},
    )
    assert records["run"]["realtime"] == "false"
    assert records["run"]["tire_liftoff"] == "false"
    assert math.isclose(float(records["run"]["dt_s"]), 0.005)


def test_an_existing_log_is_not_overwritten_unless_asked(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    _record(path, steps=1)
    with pytest.raises(LogExistsError, match=r"run\.mcap exists already"):
        Recorder(path, metadata={})
    with Recorder(path, metadata={}, overwrite=True):
        pass
    assert read_metadata(path) == {}


def test_an_unwritable_destination_is_refused_at_open_naming_the_path(tmp_path: Path) -> None:
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    target = blocker / "run.mcap"
    with pytest.raises(LogWriteError, match=rf"{target}.*cannot create folder"):
        Recorder(target, metadata=_metadata())


def test_a_full_destination_is_refused_at_open_naming_the_path_and_reason() -> None:
    with pytest.raises(LogWriteError, match=r"/dev/full.*No space left on device"):
        Recorder("/dev/full", metadata=_metadata(), overwrite=True)


def test_an_empty_float64_sequence_is_refused_naming_topic_and_field(tmp_path: Path) -> None:
    with Recorder(tmp_path / "run.mcap", metadata={}) as recorder:
        handle = recorder.add_topic("/wheel_states", "sensor_msgs/msg/JointState", STATE_QOS)
        wheels = JointState(name=["a"], position=[0.0], velocity=[0.0], effort=[])
        with pytest.raises(LogError, match=r"/wheel_states: field effort .* empty"):
            recorder.write(handle, wheels, 0)
        road = recorder.add_topic("/road_profile", "std_msgs/msg/Float64MultiArray", STATE_QOS)
        with pytest.raises(LogError, match=r"/road_profile: field data"):
            recorder.write(road, Float64MultiArray(), 0)
    assert message_counts(tmp_path / "run.mcap") == {"/wheel_states": 0, "/road_profile": 0}


def test_a_message_of_another_type_is_refused_naming_the_topic(tmp_path: Path) -> None:
    with Recorder(tmp_path / "run.mcap", metadata={}) as recorder:
        handle = recorder.add_topic("/imu/data", "sensor_msgs/msg/Imu", STATE_QOS)
        with pytest.raises(LogError, match=r"/imu/data records sensor_msgs/msg/Imu"):
            recorder.write(handle, PoseStamped(), 0)


def test_the_default_bag_path_names_the_scenario_the_utc_time_and_a_namespaced_node() -> None:
    now = datetime(2025, 3, 4, 5, 6, 7, 89_000, tzinfo=UTC)
    assert default_bag_path("paper_bump", now) == Path("bags/paper_bump_20250304T050607.089Z.mcap")
    assert default_bag_path("paper_bump", now, node="/truck1/sim_node") == Path(
        "bags/paper_bump_truck1_sim_node_20250304T050607.089Z.mcap"
    )
