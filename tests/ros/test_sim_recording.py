"""sim_node's MCAP log (docs/interface.md), read back with independent readers."""

from __future__ import annotations

import resource
import signal
import subprocess
import sys
import warnings
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray, MultiArrayDimension, MultiArrayLayout
from std_srvs.srv import Trigger

from tests.log.test_writer import plain
from tests.ros.graph import PATIENCE_S, RosGraph
from tests.ros.probe import Probe, probe
from tests.ros.test_replay_node import LISTEN_QOS
from tests.ros.test_sim_node import Diagnostics
from tractor_ride_ros import __version__
from tractor_ride_ros.interface import (
    ExitStatus,
    RunRecord,
    default_vehicle_naming,
    encode_road_profile,
    vehicle_topics,
)
from tractor_ride_ros.log import LogTruncatedWarning, read_messages
from tractor_ride_ros.model import SampledRoad, default_config_dir, load_scenario, load_vehicle
from tractor_ride_ros.ros.qos import ROAD_QOS, STATE_QOS
from tractor_ride_ros.ros.rollover_monitor import WARNING_QOS

BIN = Path(sys.executable).parent
SIM_NODE, RIDE_RECOVER = str(BIN / "sim_node"), str(BIN / "ride_recover")
DT_NS = 10_000_000
VEHICLE = load_vehicle(default_config_dir() / "tractor_3axle.yaml")
STEP_TOPICS = ("/body_pose", "/imu/data", "/wheel_states", "/road_under_wheels")
TYPES = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/body_pose": "geometry_msgs/msg/PoseStamped",
    "/imu/data": "sensor_msgs/msg/Imu",
    "/wheel_states": "sensor_msgs/msg/JointState",
    "/wheel_loads": "std_msgs/msg/Float64MultiArray",
    "/load_transfer": "std_msgs/msg/Float64MultiArray",
    "/odom": "nav_msgs/msg/Odometry",
    "/markers": "visualization_msgs/msg/MarkerArray",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/road_under_wheels": "std_msgs/msg/Float64MultiArray",
    "/road_profile": "std_msgs/msg/Float64MultiArray",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
}


def stamp_ns(message: Any) -> int:
    """The header stamp of a message, integer nanoseconds."""
    return int(message.header.stamp.sec) * 10**9 + int(message.header.stamp.nanosec)


def collect_pose_stamps(listener: Probe, stamps: list[int]) -> None:
    """Append the stamp (ns) of every ``body_pose`` the listener receives to ``stamps``."""
    listener.node.create_subscription(
        PoseStamped, "body_pose", lambda m: stamps.append(stamp_ns(m)), STATE_QOS
    )


def sim_args(*params: str) -> list[str]:
    """The sim_node command line with ``-p`` parameters (``name:=value``)."""
    args = [SIM_NODE, "--ros-args"]
    for param in params:
        args += ["-p", param]
    return args


def run_sim(graph: RosGraph, *params: str) -> str:
    """Run sim_node to its end; its stderr after checking for a clean exit."""
    process = graph.start(sim_args(*params))
    _, stderr = process.communicate(timeout=PATIENCE_S)
    assert process.returncode == 0, stderr
    assert "Traceback" not in stderr
    return stderr


def decoded(path: Path) -> list[tuple[str, int, int, Any]]:
    """(topic, log time, header stamp or -1, plain value) of every message, decoded by rosbags."""
    rows = []
    with AnyReader([path]) as reader:
        for connection, log_time, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            header = getattr(message, "header", None)
            stamp = -1 if header is None else header.stamp.sec * 10**9 + header.stamp.nanosec
            rows.append((connection.topic, log_time, stamp, plain(message)))
    return rows


def by_topic(rows: list[tuple[str, int, int, Any]]) -> dict[str, list[tuple[int, int, Any]]]:
    topics: dict[str, list[tuple[int, int, Any]]] = {}
    for topic, log_time, stamp, value in rows:
        topics.setdefault(topic, []).append((log_time, stamp, value))
    return topics


def test_a_run_reads_back_with_rosbags_with_every_topic_exact_stamps_and_its_metadata(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    log = tmp_path / "run.mcap"
    run_sim(ros_graph, "realtime:=false", "duration:=3.0", f"bag_path:={log}")
    topics = by_topic(decoded(log))
    assert set(topics) == set(TYPES)
    steps = 300
    for topic in (*STEP_TOPICS, "/clock"):
        log_times = [log_time for log_time, _, _ in topics[topic]]
        assert log_times == [k * DT_NS for k in range(steps + 1)], topic
    for topic in ("/body_pose", "/imu/data", "/wheel_states", "/diagnostics"):
        assert all(stamp == log_time for log_time, stamp, _ in topics[topic]), topic
    clock = [value["clock"] for _, _, value in topics["/clock"]]
    assert [c["sec"] * 10**9 + c["nanosec"] for c in clock] == [
        k * DT_NS for k in range(steps + 1)
    ]
    assert [log_time for log_time, _, _ in topics["/road_profile"]] == [0]
    assert len(topics["/diagnostics"]) >= 3  # every simulated second, and at the end
    # The road of step 0 is the scenario's, sampled; under the wheels it is what they met.
    scenario = load_scenario(default_config_dir() / "scenarios" / "paper_bump.yaml")
    road = topics["/road_profile"][0][2]
    assert road["layout"]["dim"][0]["label"] == "samples"
    assert np.array(road["data"]).reshape(-1, 3) == pytest.approx(
        scenario.sampled_road().to_rows()
    )
    wheel_road = topics["/road_under_wheels"]
    dims = wheel_road[0][2]["layout"]["dim"]
    assert [(d["label"], d["size"], d["stride"]) for d in dims] == [
        ("wheels", 6, 12),
        ("elevation_m,velocity_m_per_s", 2, 2),
    ]
    rows = np.array([value["data"] for _, _, value in wheel_road]).reshape(steps + 1, 6, 2)
    names = VEHICLE.wheel_names
    right, left = names.index("axle1_right"), names.index("axle1_left")
    # 25 m/s from 0 m: the front right tire is at 0.25 m per step; it crosses the whole bump.
    elevation, slope = scenario.road.on_tracks(0.25 * np.arange(steps + 1), np.array(1))
    assert elevation.max() == pytest.approx(0.10)
    assert rows[:, right, 0] == pytest.approx(elevation)
    assert rows[:, right, 1] == pytest.approx(25.0 * slope)
    assert np.all(rows[:, left] == 0.0)
    # The metadata explains the run.
    with log.open("rb") as stream:
        reader = make_reader(stream)
        header, summary = reader.get_header(), reader.get_summary()
        metadata = {record.name: dict(record.metadata) for record in reader.iter_metadata()}
    assert header.profile == "ros2"
    assert summary is not None and summary.chunk_indexes
    assert {index.compression for index in summary.chunk_indexes} == {"zstd"}
    assert {channel.message_encoding for channel in summary.channels.values()} == {"cdr"}
    assert {schema.encoding for schema in summary.schemas.values()} == {"ros2msg"}
    imu_schema = next(s for s in summary.schemas.values() if s.name == "sensor_msgs/msg/Imu")
    assert b"MSG: geometry_msgs/Quaternion" in imu_schema.data
    qos = {
        c.topic: yaml.safe_load(c.metadata["offered_qos_profiles"])[0]
        for c in summary.channels.values()
    }
    assert qos["/road_profile"]["durability"] == "transient_local"
    assert qos["/body_pose"]["reliability"] == "reliable"
    assert yaml.safe_load(metadata["vehicle"]["yaml"]) == VEHICLE.to_mapping()
    assert metadata["scenario"]["name"] == "paper_bump"
    run = metadata["run"]
    assert (run["integrator"], run["dt_s"], run["package_version"]) == (
        "heun",
        "0.01",
        __version__,
    )
    assert (run["speed_m_per_s"], run["realtime"], run["duration_s"]) == ("25.0", "false", "3.0")
    record = RunRecord.from_records(metadata, source=str(log))
    assert record.vehicle == VEHICLE
    assert (record.run.node, record.run.start_stamp_ns) == ("/sim_node", 0)
    assert record.topics == {
        topic.name: topic.name if topic.name.startswith("/") else f"/{topic.name}"
        for topic in vehicle_topics(default_vehicle_naming())  # the tractor's topics
    }


def test_every_recorded_message_decodes_the_same_with_mcap_ros2_as_with_rosbags(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    log = tmp_path / "run.mcap"
    run_sim(ros_graph, "realtime:=false", "duration:=1.0", f"bag_path:={log}")
    with_rosbags = [(topic, log_time, value) for topic, log_time, _, value in decoded(log)]
    with_mcap_ros2 = [
        (m.channel.topic, m.log_time_ns, plain(m.ros_msg)) for m in read_ros2_messages(str(log))
    ]
    assert with_mcap_ros2 == with_rosbags
    assert len(with_rosbags) > 500


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_leaves_a_complete_indexed_log_of_every_step_done(
    ros_graph: RosGraph, tmp_path: Path, sig: int
) -> None:
    log = tmp_path / "run.mcap"
    stamps: list[int] = []
    with probe(ros_graph) as listener:
        collect_pose_stamps(listener, stamps)
        process = ros_graph.start(sim_args(f"bag_path:={log}"))
        assert listener.spin_until(lambda: len(stamps) >= 100, PATIENCE_S), "no body_pose"
    process.send_signal(sig)
    _, stderr = process.communicate(timeout=PATIENCE_S)
    assert process.returncode == 0, stderr
    assert "log complete" in stderr
    topics = by_topic(decoded(log))  # rosbags needs the summary and index
    poses = [stamp for _, stamp, _ in topics["/body_pose"]]
    assert poses[0] % DT_NS == stamps[0] % DT_NS
    assert np.all(np.diff(poses) == DT_NS)
    assert poses[-1] >= stamps[-1]
    for topic in STEP_TOPICS:
        assert [log_time for log_time, _, _ in topics[topic]] == poses, topic


def _ride_recover(damaged: Path, output: Path) -> None:
    result = subprocess.run(
        [RIDE_RECOVER, str(damaged), str(output)],
        capture_output=True,
        text=True,
        timeout=PATIENCE_S,
        check=False,
    )
    assert result.returncode == 0, result.stderr


def _flushed_poses(log: Path) -> list[int]:
    """Log times of the complete body_pose messages of a log still being written."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LogTruncatedWarning)
        return [m.log_time_ns for m in read_messages(log, topics=["/body_pose"])]


def test_a_sigkill_then_recovery_keeps_every_step_flushed_before(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    # How much a kill loses (about the last second) is measured in benchmarks/bench_log.py.
    log, recovered = tmp_path / "killed.mcap", tmp_path / "recovered.mcap"
    stamps: list[int] = []
    with probe(ros_graph) as listener:
        collect_pose_stamps(listener, stamps)
        process = ros_graph.start(sim_args(f"bag_path:={log}"))
        assert listener.spin_until(lambda: len(stamps) >= 50, PATIENCE_S), "no body_pose"
        flushed = listener.spin_until(lambda: len(_flushed_poses(log)) >= 150, PATIENCE_S)
    # The kill comes after the listener has left the graph: a participant that is destroyed
    # while it is still matched with a SIGKILLed one can crash inside Fast DDS (seen once as
    # a SIGSEGV in destroy_node under load), which would take the test process with it.
    process.kill()
    process.communicate(timeout=PATIENCE_S)
    assert flushed, "no 1.5 s of steps in the log while the node ran"
    with pytest.warns(LogTruncatedWarning):  # the reader copes with the cut file
        kept = [m.log_time_ns for m in read_messages(log, topics=["/body_pose"])]
    _ride_recover(log, recovered)
    poses = [stamp for _, stamp, _ in by_topic(decoded(recovered))["/body_pose"]]
    assert poses == kept
    assert len(poses) >= 150
    assert poses[0] <= stamps[0] and np.all(np.diff(poses) == DT_NS)
    for topic in STEP_TOPICS:  # whole steps: every topic of a kept step is kept
        assert len(by_topic(decoded(recovered))[topic]) >= len(poses) - 1, topic


def test_an_unwritable_or_existing_bag_path_is_refused_at_start_with_its_reason(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    process = ros_graph.start(sim_args(f"bag_path:={blocker / 'run.mcap'}"))
    _, stderr = process.communicate(timeout=PATIENCE_S)
    assert process.returncode == 2, stderr
    assert "Traceback" not in stderr
    assert f"parameter bag_path: cannot write log {blocker / 'run.mcap'}" in stderr
    assert "cannot create folder" in stderr
    existing = tmp_path / "old.mcap"
    existing.write_bytes(b"keep me")
    process = ros_graph.start(sim_args(f"bag_path:={existing}", "duration:=0.1"))
    _, stderr = process.communicate(timeout=PATIENCE_S)
    assert process.returncode == 2, stderr
    assert f"parameter bag_path: {existing} exists already" in stderr
    assert existing.read_bytes() == b"keep me"
    run_sim(
        ros_graph, f"bag_path:={existing}", "overwrite:=true", "realtime:=false", "duration:=0.1"
    )
    assert Counter(topic for topic, *_ in decoded(existing))["/body_pose"] == 11


def test_by_default_the_log_goes_to_bags_under_the_working_folder_and_record_false_writes_none(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    for folder, record in ((tmp_path / "on", "true"), (tmp_path / "off", "false")):
        folder.mkdir()
        args = sim_args("realtime:=false", "duration:=0.5", f"record:={record}")
        process = ros_graph.start(args, cwd=folder)
        _, stderr = process.communicate(timeout=PATIENCE_S)
        assert process.returncode == 0, stderr
    logs = list((tmp_path / "on").rglob("*.mcap"))
    assert [log.relative_to(tmp_path / "on").parts[0] for log in logs] == ["bags"]
    assert logs[0].name.startswith("paper_bump_") and logs[0].name.endswith("Z.mcap")
    assert list((tmp_path / "off").rglob("*")) == []


def _limit_file_size() -> None:
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (300_000, resource.RLIM_INFINITY))


def test_a_disk_full_mid_run_stops_the_node_with_the_reason_and_leaves_a_readable_file(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    log = tmp_path / "full.mcap"
    process = ros_graph.start(
        sim_args("realtime:=false", f"bag_path:={log}"), preexec_fn=_limit_file_size
    )
    _, stderr = process.communicate(timeout=PATIENCE_S)
    assert process.returncode == ExitStatus.LOG_FAILED, stderr
    assert "Traceback" not in stderr
    assert f"writing log {log} failed: File too large" in stderr
    assert "log complete" not in stderr  # a failed log is never called complete
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LogTruncatedWarning)
        poses = [m.log_time_ns for m in read_messages(log, topics=["/body_pose"])]
    assert len(poses) > 100
    assert poses == [k * DT_NS for k in range(len(poses))]


PUBLISHED_ROAD = np.array(
    [[-10.0, 0.0, 0.0], [20.0, 0.0, 0.0], [20.5, 0.04, 0.0], [80.0, 0.04, 0.0]]
)
"""A 4 cm step under the left track at 20 m, rows ``x, z_left, z_right``."""


TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
ROAD_TYPE = TYPES["/road_profile"]
ROAD_PADDING = slice(49, 52)
"""The 3 bytes that align the size after the 17-byte label ``x,z_left,z_right`` in the
road_profile of :func:`_road_bytes_with_padding_not_zero`."""


def _road_bytes_with_padding_not_zero(rows: np.ndarray) -> bytes:
    """``rows`` serialised by rclpy, with padding as its memory may leave it (0xa5, not 0)."""
    count = rows.shape[0]
    layout = MultiArrayLayout(
        dim=[
            MultiArrayDimension(label="samples", size=count, stride=3 * count),
            MultiArrayDimension(label="x,z_left,z_right", size=3, stride=3),
        ],
        data_offset=0,
    )
    data = bytearray(
        serialize_message(Float64MultiArray(layout=layout, data=rows.ravel().tolist()))
    )
    data[ROAD_PADDING] = b"\xa5" * 3
    message = TYPESTORE.deserialize_cdr(bytes(data), ROAD_TYPE)
    assert plain(message) == plain(
        TYPESTORE.deserialize_cdr(encode_road_profile(SampledRoad.from_rows(rows)), ROAD_TYPE)
    )  # padding: the same message
    assert bytes(TYPESTORE.serialize_cdr(message, ROAD_TYPE)) != bytes(data)
    return bytes(data)


def _record_a_run_on_a_published_road(graph: RosGraph, log: Path) -> None:
    """A paused sim_node takes a road from an rclpy publisher, then runs 1 s into ``log``."""
    with probe(graph) as listener:
        publisher = listener.node.create_publisher(Float64MultiArray, "road_profile", ROAD_QOS)
        diagnostics = Diagnostics(listener)
        process = graph.start(
            sim_args(
                "realtime:=false",
                "duration:=1.0",
                "diagnostics_period:=0.1",
                "start_paused:=true",
                f"bag_path:={log}",
            )
        )
        publisher.publish(_road_bytes_with_padding_not_zero(PUBLISHED_ROAD))
        taken = listener.spin_until(lambda: diagnostics.number("road_updates") >= 1, PATIENCE_S)
        assert taken, "the published road was not taken"
        client = listener.node.create_client(Trigger, "/sim_node/start")
        assert client.wait_for_service(timeout_sec=PATIENCE_S), "no /sim_node/start"
        future = client.call_async(Trigger.Request())
        assert listener.spin_until(future.done, PATIENCE_S), "no answer from /sim_node/start"
        assert future.result().success, future.result().message
    _, stderr = process.communicate(timeout=PATIENCE_S)
    assert process.returncode == 0, stderr


def _raw(log: Path, topics: tuple[str, ...]) -> list[tuple[str, int, bytes, bytes]]:
    """(topic, log time, recorded bytes, the bytes rosbags serialises after deserialising)."""
    rows = []
    with AnyReader([log]) as reader:
        typestore = reader.typestore
        connections = [c for c in reader.connections if c.topic in topics]
        for connection, log_time, raw in reader.messages(connections=connections):
            again = typestore.serialize_cdr(
                typestore.deserialize_cdr(raw, connection.msgtype), connection.msgtype
            )
            rows.append((connection.topic, log_time, bytes(raw), bytes(again)))
    return rows


def test_diagnostics_and_a_road_from_an_rclpy_publisher_are_recorded_with_zero_padding(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    # rclpy's serializer leaves padding bytes as they were in memory: the road arrives in such
    # bytes, and /diagnostics once went out in them. A log holds neither: every message is
    # rosbags' own serialisation of what it decodes, and identical runs log identical bytes.
    topics = ("/diagnostics", "/road_profile")
    first, second = tmp_path / "first.mcap", tmp_path / "second.mcap"
    _record_a_run_on_a_published_road(ros_graph, first)
    _record_a_run_on_a_published_road(ros_graph, second)
    rows = _raw(first, topics)
    counts = Counter(topic for topic, *_ in rows)
    assert counts["/road_profile"] == 1 and counts["/diagnostics"] >= 10, counts
    for topic, log_time, raw, again in rows:
        assert raw == again, f"{topic} at {log_time} ns: padding not zero"
    road = by_topic(decoded(first))["/road_profile"]
    assert road[0][0] == 0  # the published road is the road of step 0
    assert np.array(road[0][2]["data"]).reshape(-1, 3) == pytest.approx(PUBLISHED_ROAD)
    assert [row[:3] for row in _raw(second, topics)] == [row[:3] for row in rows]


ONE_SIDED_STEP = {
    "name": "right_step_25cm",
    "description": "A 0.25 m step up under the right track at 30 m, at 25 m/s.",
    "speed_m_per_s": 25.0,
    "duration_s": 3.0,
    "integrator": "heun",
    "dt_s": 0.01,
    "road": {
        "left": {"type": "flat"},
        "right": {"type": "step", "start_m": 30.0, "height_m": 0.25},
    },
}


def test_a_replayed_sim_node_log_makes_the_rollover_monitor_warn_on_a_one_sided_step(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    scenario, log = tmp_path / "right_step.yaml", tmp_path / "right_step.mcap"
    scenario.write_text(yaml.safe_dump(ONE_SIDED_STEP))
    run_sim(
        ros_graph,
        f"scenario_file:={scenario}",
        "tire_liftoff:=true",
        "realtime:=false",
        "duration:=3.0",
        f"bag_path:={log}",
    )
    wheel_states = [m.log_time_ns for m in read_messages(log, topics=["/wheel_states"])]
    warnings_seen: list[bool] = []
    levels: list[int] = []
    arrivals: list[int] = []

    def on_diagnostics(message: DiagnosticArray) -> None:
        levels.extend(s.level[0] for s in message.status if s.name.endswith(": rollover overall"))

    def on_wheels(message: JointState) -> None:
        arrivals.append(stamp_ns(message))

    def on_warning(message: Bool) -> None:
        warnings_seen.append(message.data)

    with probe(ros_graph) as listener:
        node = listener.node
        node.create_subscription(Bool, "rollover_warning", on_warning, WARNING_QOS)
        node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, STATE_QOS)
        node.create_subscription(JointState, "wheel_states", on_wheels, LISTEN_QOS)
        # Only this probe takes body_pose and only the monitor imu/data: replay_node waits for
        # a subscriber on each, so for both processes.
        node.create_subscription(PoseStamped, "body_pose", lambda _: None, LISTEN_QOS)
        monitor = ros_graph.start([str(BIN / "rollover_monitor")])
        ready = listener.spin_until(
            lambda: node.count_subscribers("wheel_states") >= 2, PATIENCE_S
        )
        assert ready, "rollover_monitor did not subscribe wheel_states"
        replay = ros_graph.start(
            [
                str(BIN / "replay_node"),
                "--ros-args",
                *("-p", f"bag_path:={log}"),
                *("-p", "topics:=[/wheel_states,/imu/data,/body_pose]"),
                *("-p", "publish_clock:=false"),
                *("-p", f"wait_for_subscribers:={PATIENCE_S}"),
            ]
        )
        listener.spin_until(
            lambda: (
                replay.poll() is not None
                and arrivals[-1:] == wheel_states[-1:]
                and True in warnings_seen
                and max(levels, default=0) >= 1
            ),
            PATIENCE_S,
        )
    _, replay_err = replay.communicate(timeout=PATIENCE_S)
    assert replay.returncode == 0, replay_err
    monitor.send_signal(signal.SIGINT)
    monitor.communicate(timeout=PATIENCE_S)
    # The log's QoS (depth 10) is replayed: a subscriber starved of CPU may miss some states;
    # what arrives is the log's, in order, to its last. The replay's timing: benchmarks/.
    assert arrivals == sorted(set(arrivals)) and set(arrivals) <= set(wheel_states)
    assert arrivals[-1] == wheel_states[-1]
    assert True in warnings_seen, "no rollover warning on a 0.25 m one-sided step at 25 m/s"
    assert max(levels) >= 1  # WARN or ERROR
