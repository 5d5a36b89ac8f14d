"""Start-up as a hostile user tries it: each case ends in exit 2 and a message, no traceback."""

from __future__ import annotations

import importlib.metadata
import random
import re
from pathlib import Path

import pytest
import yaml

from tests.hostile.nodes import NODES, assert_refused, executable, ros_args, run
from tests.ros.graph import PATIENCE_S, RosGraph
from tractor_ride_ros.log import read_metadata
from tractor_ride_ros.model import default_config_dir

CONFIG = default_config_dir()
SETUP = Path(__file__).parents[2] / "setup.py"
LONG_NAME = "a" * 300 + ".mcap"


def _scenario(tmp_path: Path, **road: object) -> Path:
    path = tmp_path / "scenario.yaml"
    mapping = {"name": "hostile", "speed_m_per_s": 10.0, "duration_s": 1.0, "road": road}
    path.write_text(yaml.safe_dump(mapping))
    return path


def _files(tmp_path: Path) -> dict[str, Path]:
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(bytes(range(256)) * 4)
    latin1 = tmp_path / "latin1.yaml"
    latin1.write_bytes("name: tracteur à trois essieux\n".encode("latin-1"))
    listed = tmp_path / "list.yaml"
    listed.write_text("[1, 2, 3]\n")
    csv = tmp_path / "latin1.csv"
    csv.write_bytes("x,z_left,z_right\n0,0,0\n1,0,0 # côte\n".encode("latin-1"))
    binary_csv = tmp_path / "binary.csv"
    binary_csv.write_bytes(random.Random(9).randbytes(4096) + b"\x00" * 16)
    return {
        "binary": binary,
        "latin1": latin1,
        "list": listed,
        "csv": csv,
        "binary_csv": binary_csv,
    }


CASES = {
    "dt 1e300": (["dt:=1e300"], ["parameter dt: must be in [0.0001, 0.1] s"]),
    "empty integrator": (["integrator:="], ["cannot start", "integrator:="]),
    "integrator euler": (["integrator:=euler"], ["parameter integrator: unknown value 'euler'"]),
    "speed 1e308": (["speed:=1e308"], ["parameter speed: must be in [0, 60] m/s"]),
    "duration 1e300": (["duration:=1e300"], ["parameter duration: must be in [0, 1000000] s"]),
    "max_road_samples 2^63-1": (
        [f"max_road_samples:={2**63 - 1}"],
        ["parameter max_road_samples: must be in [2, 1000000]"],
    ),
    "diagnostics_period 1e-9": (
        ["diagnostics_period:=1e-9"],
        ["parameter diagnostics_period: must be in [0.05, 3600] s"],
    ),
    "real-time dt 1e-5": (["dt:=0.00001"], ["parameter dt: must be in [0.0001, 0.1] s"]),
    "real-time dt 1e-4": (["dt:=0.0001"], ["parameter dt: must be >= 0.001 s in real time"]),
    "speed as text": (["speed:=fast"], ["parameter speed: must be a number, got 'fast'"]),
    "use_sim_time": (["use_sim_time:=true"], ["parameter use_sim_time: sim_node is a clock"]),
    "300-character bag_path": (
        ["record:=true", f"bag_path:=/tmp/{LONG_NAME}"],
        ["parameter bag_path: ", "File name too long"],
    ),
    "300-character resimulate_from": (
        [f"resimulate_from:=/tmp/{LONG_NAME}"],
        ["parameter resimulate_from: ", "File name too long"],
    ),
}


@pytest.mark.parametrize(("params", "fragments"), CASES.values(), ids=CASES.keys())
def test_a_bad_parameter_value_ends_sim_node_with_status_2_naming_it(
    ros_graph: RosGraph, params: list[str], fragments: list[str]
) -> None:
    status, stderr = run(ros_graph, "sim_node", *ros_args("record:=false", *params))
    assert_refused(status, stderr, *fragments)


@pytest.mark.parametrize("kind", ["binary", "latin1", "list"])
@pytest.mark.parametrize("parameter", ["vehicle_file", "scenario_file"])
def test_a_vehicle_or_scenario_file_that_is_not_a_yaml_mapping_is_named(
    ros_graph: RosGraph, tmp_path: Path, parameter: str, kind: str
) -> None:
    path = _files(tmp_path)[kind]
    status, stderr = run(ros_graph, "sim_node", *ros_args("record:=false", f"{parameter}:={path}"))
    assert_refused(status, stderr, f"parameter {parameter}: {path}")


@pytest.mark.parametrize("kind", ["csv", "binary_csv"])
def test_a_latin1_or_binary_road_csv_of_a_scenario_is_refused_naming_scenario_and_csv(
    ros_graph: RosGraph, tmp_path: Path, kind: str
) -> None:
    csv = _files(tmp_path)[kind]
    scenario = _scenario(tmp_path, type="csv", file=str(csv))
    status, stderr = run(
        ros_graph, "sim_node", *ros_args("record:=false", f"scenario_file:={scenario}")
    )
    assert_refused(
        status, stderr, f"parameter scenario_file: {scenario}: road.file: {csv}: not UTF-8 text"
    )


BUMP = {
    "type": "trapezoid",
    "start_m": 10.0,
    "height_m": 0.1,
    "ramp_up_m": 1.0,
    "plateau_m": 1.0,
    "ramp_down_m": 1.0,
}


@pytest.mark.parametrize(
    "road",
    [
        {"sample_spacing_m": 1e-9, "left": {"type": "flat"}, "right": BUMP},
        {"left": {"type": "flat"}, "right": {**BUMP, "plateau_m": 1e12}},
    ],
    ids=["sample_spacing_m 1e-9", "plateau_m 1e12"],
)
def test_a_road_of_too_many_samples_is_refused_before_it_is_allocated(
    ros_graph: RosGraph, tmp_path: Path, road: dict[str, object]
) -> None:
    scenario = _scenario(tmp_path, **road)
    status, stderr = run(
        ros_graph, "sim_node", *ros_args("record:=false", f"scenario_file:={scenario}")
    )
    assert_refused(
        status,
        stderr,
        "parameter scenario_file: hostile: its road would have",
        "more than 1000000",
    )


@pytest.mark.parametrize("kind", ["missing", "binary", "list"])
@pytest.mark.parametrize("name", NODES)
def test_a_params_file_that_cannot_be_read_ends_every_node_with_status_2(
    ros_graph: RosGraph, tmp_path: Path, name: str, kind: str
) -> None:
    path = tmp_path / "missing.yaml" if kind == "missing" else _files(tmp_path)[kind]
    status, stderr = run(ros_graph, name, "--ros-args", "--params-file", str(path))
    assert_refused(status, stderr, f"{name}: error: cannot start", str(path))


@pytest.mark.parametrize("name", NODES)
def test_an_empty_parameter_value_ends_every_node_with_status_2_naming_it(
    ros_graph: RosGraph, name: str
) -> None:
    from tractor_ride_ros.ros.parameter_docs import node_specs  # noqa: PLC0415

    for parameter in list(node_specs()[name])[:2]:
        status, stderr = run(ros_graph, name, *ros_args(f"{parameter}:="))
        assert_refused(status, stderr, f"{name}: error: cannot start", f"-p {parameter}:='")


def test_overwriting_a_symlinked_bag_path_replaces_the_link_never_its_target(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    target, link = tmp_path / "precious.mcap", tmp_path / "latest.mcap"
    target.write_bytes(b"precious\n")
    link.symlink_to(target)
    params = ("realtime:=false", "duration:=0.5", f"bag_path:={link}")
    status, stderr = run(ros_graph, "sim_node", *ros_args(*params))
    assert_refused(status, stderr, f"parameter bag_path: {link} exists already")
    assert link.is_symlink()
    status, stderr = run(ros_graph, "sim_node", *ros_args(*params, "overwrite:=true"))
    assert status == 0, stderr
    assert target.read_bytes() == b"precious\n"
    assert not link.is_symlink()  # the link itself became the log
    assert read_metadata(link)["run"]["duration_s"] == "0.5"


def test_resimulating_a_log_onto_itself_is_refused_and_the_log_kept(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    log = tmp_path / "run.mcap"
    status, stderr = run(
        ros_graph, "sim_node", *ros_args("realtime:=false", "duration:=0.5", f"bag_path:={log}")
    )
    assert status == 0, stderr
    before = log.read_bytes()
    link = tmp_path / "link.mcap"
    link.symlink_to(log)
    for target in (log, link):
        params = (f"resimulate_from:={log}", f"bag_path:={target}", "overwrite:=true")
        status, stderr = run(ros_graph, "sim_node", *ros_args(*params))
        assert_refused(status, stderr, "is the log being re-simulated")
    assert log.read_bytes() == before


def test_an_integer_for_a_double_is_taken_on_the_command_line_and_in_a_params_file(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    log, params = tmp_path / "run.mcap", tmp_path / "params.yaml"
    params.write_text(yaml.safe_dump({"/**": {"ros__parameters": {"duration": 1}}}))
    args = ros_args("speed:=20", "realtime:=false", f"bag_path:={log}")
    status, stderr = run(ros_graph, "sim_node", *args, "--params-file", str(params))
    assert status == 0, stderr
    assert "finished: 100 steps" in stderr
    run_record = read_metadata(log)["run"]
    assert (run_record["speed_m_per_s"], run_record["duration_s"]) == ("20.0", "1.0")


def test_an_unknown_argument_before_ros_args_is_refused(ros_graph: RosGraph) -> None:
    status, stderr = run(ros_graph, "sim_node", "--duration", "10")
    assert_refused(status, stderr, "unknown argument '--duration'", "sim_node --help")


def _console_scripts() -> list[str]:
    """Every executable the installed package declares: setup.py's console_scripts."""
    entry_points = importlib.metadata.distribution("tractor_ride_ros").entry_points
    return sorted(point.name for point in entry_points if point.group == "console_scripts")


EXECUTABLES = _console_scripts()


def test_the_help_cases_cover_every_console_script_of_setup_py() -> None:
    declared = re.findall(r'f"(\w+) = \{PACKAGE\}\.', SETUP.read_text("utf-8"))
    assert sorted(declared) == EXECUTABLES  # else the installed metadata is stale: reinstall
    assert set(NODES) <= set(EXECUTABLES)


@pytest.mark.parametrize("name", EXECUTABLES)
@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_every_executable_answers_help_with_an_example_and_does_nothing_else(
    ros_graph: RosGraph, tmp_path: Path, name: str, flag: str
) -> None:
    work = tmp_path / "work"
    work.mkdir()
    process = ros_graph.start([executable(name), flag], cwd=work)
    stdout, stderr = process.communicate(timeout=PATIENCE_S)
    assert process.returncode == 0, stderr
    assert stderr == ""
    assert stdout.startswith(f"usage: {name} ")
    assert f"\nexamples:\n  {name}" in stdout  # at least one example, of this executable
    assert "exit status" in stdout.lower()
    assert list(work.iterdir()) == []  # no log, table or folder: nothing was run
    assert not any((tmp_path / "ros_log").iterdir())  # and no ROS log: rclpy never started


@pytest.mark.parametrize("name", NODES)
def test_every_nodes_help_lists_its_topics_and_each_parameter(
    ros_graph: RosGraph, name: str
) -> None:
    stdout, stderr = ros_graph.start([executable(name), "--help"]).communicate(timeout=PATIENCE_S)
    assert stdout.startswith(f"usage: {name} "), stderr
    for heading in ("topics", "parameters"):
        assert f"\n{heading}" in stdout
    from tractor_ride_ros.ros.parameter_docs import node_specs  # noqa: PLC0415

    for parameter in node_specs()[name]:
        assert f"\n  {parameter} (" in stdout, parameter
