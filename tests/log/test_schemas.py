"""ros2msg schema text: rosbag2's layout, found dependencies, and clear errors."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from rosbags.typesys import get_types_from_msg

from tractor_ride_ros.log import LogSchemaError, ros2msg_schema
from tractor_ride_ros.log.schemas import field_dependencies

SEPARATOR = "\n" + "=" * 80 + "\n"
TYPES = [
    "sensor_msgs/msg/Imu",
    "sensor_msgs/msg/JointState",
    "geometry_msgs/msg/PoseStamped",
    "diagnostic_msgs/msg/DiagnosticArray",
    "std_msgs/msg/Float64MultiArray",
    "rosgraph_msgs/msg/Clock",
]


def installed(package: str, name: str) -> str:
    return (Path(sys.prefix) / "share" / package / "msg" / f"{name}.msg").read_text()


def dependency_names(schema: str) -> list[str]:
    blocks = schema.split(SEPARATOR)[1:]
    assert all(block.startswith("MSG: ") for block in blocks)
    return [block.split("\n", 1)[0].removeprefix("MSG: ") for block in blocks]


def test_imu_schema_is_the_imu_definition_then_each_dependency_once() -> None:
    schema = ros2msg_schema("sensor_msgs/msg/Imu")
    assert schema.startswith(installed("sensor_msgs", "Imu") + SEPARATOR + "MSG: ")
    names = dependency_names(schema)
    assert sorted(names) == [
        "builtin_interfaces/Time",
        "geometry_msgs/Quaternion",
        "geometry_msgs/Vector3",
        "std_msgs/Header",
    ]
    assert f"{SEPARATOR}MSG: std_msgs/Header\n{installed('std_msgs', 'Header')}" in schema


def test_dependencies_are_listed_depth_first_in_sorted_order() -> None:
    assert dependency_names(ros2msg_schema("geometry_msgs/msg/PoseStamped")) == [
        "geometry_msgs/Pose",
        "geometry_msgs/Point",
        "geometry_msgs/Quaternion",
        "std_msgs/Header",
        "builtin_interfaces/Time",
    ]


def test_the_short_type_name_gives_the_same_schema() -> None:
    assert ros2msg_schema("std_msgs/Float64MultiArray") == ros2msg_schema(
        "std_msgs/msg/Float64MultiArray"
    )


@pytest.mark.parametrize("msgtype", TYPES)
def test_rosbags_parses_every_schema_into_all_its_types(msgtype: str) -> None:
    schema = ros2msg_schema(msgtype)
    types = get_types_from_msg(schema, msgtype)
    expected = {msgtype} | {name.replace("/", "/msg/", 1) for name in dependency_names(schema)}
    assert set(types) == expected


def test_field_types_are_found_through_arrays_bounds_constants_and_comments() -> None:
    text = "\n".join(
        [
            "# a comment naming other_pkg/Thing",
            "Header header",
            "uint8 MODE_A=1  # constant",
            'string<=8 NAME="x#y"',
            "string<=16 label",
            "wstring wide",
            "Point[] points",
            "geometry_msgs/Vector3[3] axes",
            "geometry_msgs/msg/Twist[<=4] twists",
            "builtin_interfaces/Time stamp 0",
            "float64[<=9] values",
            "",
        ]
    )
    assert field_dependencies(text, "my_pkg") == [
        "builtin_interfaces/Time",
        "geometry_msgs/Twist",
        "geometry_msgs/Vector3",
        "my_pkg/Point",
        "std_msgs/Header",
    ]


def test_a_type_without_definition_names_it_and_the_places_searched() -> None:
    with pytest.raises(LogSchemaError, match=r"no_such_pkg/msg/Thing.*share/no_such_pkg/msg"):
        ros2msg_schema("no_such_pkg/msg/Thing")


@pytest.mark.parametrize("msgtype", ["Imu", "sensor_msgs/srv/Imu", "sensor_msgs/msg/", ""])
def test_a_malformed_type_name_is_refused(msgtype: str) -> None:
    with pytest.raises(LogSchemaError, match="is not of the form"):
        ros2msg_schema(msgtype)


def test_definitions_under_ament_prefix_path_are_found(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "share" / "ride_test_msgs" / "msg"
    folder.mkdir(parents=True)
    (folder / "Sample.msg").write_text("std_msgs/Header header\nride_test_msgs/Part[] parts\n")
    (folder / "Part.msg").write_text("float64 value\n")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    schema = ros2msg_schema("ride_test_msgs/msg/Sample")
    assert dependency_names(schema) == [
        "ride_test_msgs/Part",
        "std_msgs/Header",
        "builtin_interfaces/Time",
    ]
