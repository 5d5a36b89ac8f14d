from __future__ import annotations

import random
import signal
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from std_msgs.msg import Float64MultiArray

from tests.ros.graph import PATIENCE_S, RosGraph
from tests.ros.probe import Probe, probe
from tractor_ride_ros.interface import decode_road_profile
from tractor_ride_ros.model import SampledRoad, default_config_dir, load_scenario
from tractor_ride_ros.model.iso8608 import iso8608_road
from tractor_ride_ros.ros.qos import ROAD_QOS

EXECUTABLE = str(Path(sys.executable).parent / "road_profile_node")
LIMITS = {"max_samples": 1_000_000, "max_abs_elevation": 10.0}


def _receive(probe_: Probe) -> list[SampledRoad]:
    """Subscribe to road_profile now and collect the decoded roads (waits for the first)."""
    roads: list[SampledRoad] = []
    probe_.node.create_subscription(
        Float64MultiArray,
        "road_profile",
        lambda data: roads.append(decode_road_profile(data, **LIMITS)),
        ROAD_QOS,
        raw=True,
    )
    probe_.spin_until(lambda: bool(roads), PATIENCE_S)
    return roads


def test_the_node_publishes_the_paper_scenario_road_to_early_and_late_subscribers(
    ros_graph: RosGraph,
) -> None:
    expected = load_scenario(default_config_dir() / "scenarios" / "paper_bump.yaml").sampled_road()
    node = ros_graph.start([EXECUTABLE])
    with probe(ros_graph) as listener:
        first = _receive(listener)
        assert first, "no road_profile message"
        np.testing.assert_array_equal(first[0].to_rows(), expected.to_rows())
        late = _receive(listener)
        assert late, "a late subscriber did not get the latched road"
        np.testing.assert_array_equal(late[0].to_rows(), expected.to_rows())
        # The road goes out once the node spins; a SIGINT is a clean stop then, which its
        # answering a service shows.
        client = listener.node.create_client(GetParameters, "road_profile_node/get_parameters")
        assert client.wait_for_service(timeout_sec=PATIENCE_S)
        future = client.call_async(GetParameters.Request(names=["iso_class"]))
        assert listener.spin_until(future.done, PATIENCE_S)
    node.send_signal(signal.SIGINT)
    _, stderr = node.communicate(timeout=PATIENCE_S)
    assert node.returncode == 0, stderr
    assert "Traceback" not in stderr


def test_the_road_is_published_on_sim_time_without_a_clock(ros_graph: RosGraph) -> None:
    node = ros_graph.start([EXECUTABLE, "--ros-args", "-p", "use_sim_time:=true"])
    with probe(ros_graph) as listener:
        roads = _receive(listener)  # nobody publishes /clock
    node.send_signal(signal.SIGINT)
    _, stderr = node.communicate(timeout=PATIENCE_S)
    assert roads, "no road_profile on sim time without /clock"
    assert node.returncode == 0, stderr


def test_an_iso8608_road_is_generated_from_the_parameters_and_republished_on_change(
    ros_graph: RosGraph,
) -> None:
    args = ["-p", "iso_class:=C", "-p", "iso_length:=50.0", "-p", "iso_seed:=3"]
    ros_graph.start([EXECUTABLE, "--ros-args", *args])
    with probe(ros_graph) as listener:
        roads = _receive(listener)
        assert roads, "no road_profile message"
        # The node's iso_correlation (default 0) is a constant coherence of its tracks.
        expected = iso8608_road("C", length_m=50.0, spacing_m=0.05, seed=3, track_correlation=0.0)
        np.testing.assert_array_equal(roads[0].to_rows(), expected.to_rows())

        client = listener.node.create_client(SetParameters, "road_profile_node/set_parameters")
        assert client.wait_for_service(timeout_sec=PATIENCE_S)
        seed = Parameter(
            name="iso_seed",
            value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=4),
        )
        future = client.call_async(SetParameters.Request(parameters=[seed]))
        assert listener.spin_until(lambda: future.done() and len(roads) > 1, PATIENCE_S)
        assert future.result() is not None
        assert future.result().results[0].successful
        changed = iso8608_road("C", length_m=50.0, spacing_m=0.05, seed=4, track_correlation=0.0)
        np.testing.assert_array_equal(roads[-1].to_rows(), changed.to_rows())


def test_a_refused_parameter_change_names_the_reason_and_keeps_the_road(
    ros_graph: RosGraph,
) -> None:
    ros_graph.start([EXECUTABLE])
    with probe(ros_graph) as listener:
        roads = _receive(listener)
        assert roads
        client = listener.node.create_client(SetParameters, "road_profile_node/set_parameters")
        assert client.wait_for_service(timeout_sec=PATIENCE_S)
        bad = Parameter(
            name="iso_class",
            value=ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="Z"),
        )
        future = client.call_async(SetParameters.Request(parameters=[bad]))
        assert listener.spin_until(future.done, PATIENCE_S)
        result = future.result().results[0]
        assert not result.successful
        assert "parameter iso_class: unknown value 'Z'" in result.reason
        assert len(roads) == 1


def test_a_missing_csv_file_stops_the_node_with_a_message_naming_it(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    missing = tmp_path / "no_such_road.csv"
    node = ros_graph.start([EXECUTABLE, "--ros-args", "-p", f"csv_file:={missing}"])
    _, stderr = node.communicate(timeout=PATIENCE_S)
    assert node.returncode == 2
    assert f"{missing}: cannot read" in stderr
    assert "Traceback" not in stderr


NOT_UTF8 = {
    "binary": random.Random(9).randbytes(4096) + b"\x00" * 16,
    "latin1": "x,z_left,z_right\n0,0,0\n1,0,0 # c\u00f4te\n".encode("latin-1"),
}
"""What a road or scenario file that is not UTF-8 text may hold: bytes with NULs, Latin-1."""


def _refusal(graph: RosGraph, *params: str) -> str:
    """Start the node with ``-p`` for each of ``params``; its stderr, once it exits 2."""
    args = [arg for param in params for arg in ("-p", param)]
    node = graph.start([EXECUTABLE, "--ros-args", *args])
    _, stderr = node.communicate(timeout=PATIENCE_S)
    assert node.returncode == 2, stderr
    assert "Traceback" not in stderr, stderr
    return stderr


@pytest.mark.parametrize("kind", NOT_UTF8)
@pytest.mark.parametrize(
    ("parameter", "suffix"), [("csv_file", ".csv"), ("scenario_file", ".yaml")]
)
def test_a_file_that_is_not_utf8_text_stops_the_node_naming_parameter_and_file(
    ros_graph: RosGraph, tmp_path: Path, parameter: str, suffix: str, kind: str
) -> None:
    path = tmp_path / f"{kind}{suffix}"
    path.write_bytes(NOT_UTF8[kind])
    stderr = _refusal(ros_graph, f"{parameter}:={path}")
    assert f"road_profile_node: error: parameter {parameter}: {path}: not UTF-8 text" in stderr


@pytest.mark.parametrize("kind", NOT_UTF8)
def test_a_scenarios_road_csv_that_is_not_utf8_text_is_named_with_its_field(
    ros_graph: RosGraph, tmp_path: Path, kind: str
) -> None:
    csv = tmp_path / f"{kind}.csv"
    csv.write_bytes(NOT_UTF8[kind])
    scenario = tmp_path / "scenario.yaml"
    road = {"type": "csv", "file": str(csv)}
    scenario.write_text(
        yaml.safe_dump({"name": "s", "speed_m_per_s": 10.0, "duration_s": 1.0, "road": road})
    )
    stderr = _refusal(ros_graph, f"scenario_file:={scenario}")
    assert f"parameter scenario_file: {scenario}: road.file: {csv}: not UTF-8 text" in stderr


def test_two_road_sources_at_once_are_refused(ros_graph: RosGraph) -> None:
    node = ros_graph.start(
        [EXECUTABLE, "--ros-args", "-p", "iso_class:=B", "-p", "csv_file:=road.csv"]
    )
    _, stderr = node.communicate(timeout=PATIENCE_S)
    assert node.returncode == 2
    assert "set only one of scenario_file, csv_file, iso_class" in stderr
