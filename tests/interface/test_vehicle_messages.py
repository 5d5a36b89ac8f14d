"""A vehicle's messages, one unit or a tractor–semitrailer, as rclpy and rosbags read them."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from rclpy.serialization import deserialize_message

from tests.interface.strategies import plain
from tests.interface.test_scene_messages import decoded, xyz, xyzw
from tests.verify.combination_log import paper_stepper
from tractor_ride_ros.interface import (
    FIFTH_WHEEL_WRENCH,
    InterfaceError,
    SceneEncoder,
    StepEncoder,
    VehicleEncoder,
    VehicleNaming,
    WheelLoadsEncoder,
    default_vehicle_naming,
    quaternion_from_roll_pitch,
    read_fifth_wheel_load,
    read_labelled,
)
from tractor_ride_ros.interface.unit_state import unit_views
from tractor_ride_ros.model import (
    Combination,
    default_config_dir,
    load_combination,
    load_vehicle,
    unit_outputs,
)

CONFIG = default_config_dir()
TRACTOR = load_vehicle(CONFIG / "tractor_3axle.yaml")
COMBINATION = load_combination(CONFIG / "tractor_semitrailer.yaml")
FRAMES = {"odom_frame": "odom", "imu_frame": "imu_link"}


def test_the_combination_is_named_from_its_file_without_a_second_prefix() -> None:
    naming = VehicleNaming.of(COMBINATION)
    assert [unit.kind.name for unit in naming.units] == ["tractor", "semitrailer"]
    assert naming.wheels == COMBINATION.wheel_names
    assert naming.wheels[6:8] == ("trailer_axle1_left", "trailer_axle1_right")
    assert naming.axles[3:] == ("trailer_axle1", "trailer_axle2", "trailer_axle3")
    assert VehicleNaming.from_wheels(naming.wheels) == naming  # a log without its vehicle
    assert VehicleNaming.of(Combination.single(TRACTOR)) == default_vehicle_naming()


def _renamed(unit: int, **changes: Any) -> Combination:
    units = list(COMBINATION.units)
    units[unit] = dataclasses.replace(units[unit], **changes)
    return Combination(COMBINATION.name, tuple(units))


def test_a_unit_no_kind_names_or_an_axle_without_its_prefix_is_refused_naming_it() -> None:
    with pytest.raises(InterfaceError, match=r"unit 'dolly' \(units\[1\]\).*\['semitrailer'\]"):
        VehicleNaming.of(_renamed(1, name="dolly"))
    trailer = COMBINATION.units[1].vehicle
    axles = tuple(
        dataclasses.replace(axle, name=f"rear{index}") for index, axle in enumerate(trailer.axles)
    )
    with pytest.raises(
        InterfaceError, match=r"axles\[0\].name 'rear0' must start with 'trailer_'"
    ):
        VehicleNaming.of(_renamed(1, vehicle=trailer.replace(axles=axles)))


def test_a_vehicle_alone_gives_the_bytes_of_the_tractors_own_encoders() -> None:
    stepper = paper_stepper(TRACTOR)
    for _ in range(170):  # on the bump: the front tires loaded, the rear about to lift
        outputs = stepper.step()
    naming = default_vehicle_naming()
    point = (0.3, -0.2, 0.5)
    vehicle = VehicleEncoder(TRACTOR, imu_point=point, **FRAMES)
    step = StepEncoder(naming.wheels, **FRAMES)
    loads = WheelLoadsEncoder(naming.wheels, naming.axles)
    scene = SceneEncoder(TRACTOR, naming.units[0], imu_point=point, **FRAMES)
    distance, speed, stamp = stepper.distance, stepper.speed, 1_700_000_000_123_456_789
    front, road = stepper.position, stepper.road
    state = vehicle.state(
        outputs, k=20, distance=distance, position=front, speed=speed, road=road, stamp_ns=stamp
    )
    assert state.units == [outputs]
    assert vehicle.encode_step(state, marker_steps=10) == [
        ("body_pose", step.pose(outputs, distance, stamp)),
        ("imu/data", step.imu(outputs, stamp)),
        ("wheel_states", step.wheel_states(outputs, stamp)),
        ("wheel_loads", loads.wheel_loads(outputs)),
        ("load_transfer", loads.load_transfer(outputs)),
        ("odom", scene.odom(outputs, distance, speed, stamp)),
        ("markers", scene.markers(outputs, distance, front, road, stamp)),
        ("road_under_wheels", step.road_under_wheels(outputs)),
        ("/tf", scene.tf(outputs, distance, stamp)),
    ]
    assert "markers" not in dict(vehicle.encode_step(dataclasses.replace(state, k=21), 10))
    assert vehicle.tf_static(stamp) == ("/tf_static", scene.tf_static(stamp))
    assert FIFTH_WHEEL_WRENCH.name not in [topic.name for topic in vehicle.topics]


def test_the_fifth_wheel_wrench_carries_the_load_and_the_moment_on_the_kingpin() -> None:
    stepper = paper_stepper(COMBINATION)
    encoder = VehicleEncoder(COMBINATION, **FRAMES)
    seen = []
    for step in range(400):  # the bump passes both units by 4 s
        outputs = stepper.step() if step else stepper.output()
        payloads = dict(encoder.encode_step(encoder.stepper_state(stepper, outputs, step * 10**7)))
        data = payloads[FIFTH_WHEEL_WRENCH.name]
        by_rosbags = decoded(data, FIFTH_WHEEL_WRENCH.msgtype)
        assert plain(deserialize_message(data, WrenchStamped)) == plain(by_rosbags)
        assert by_rosbags.header.frame_id == "fifth_wheel"
        wrench = by_rosbags.wrench
        assert xyz(wrench.force).tolist() == [0.0, 0.0, float(outputs.fifth_wheel_load[0])]
        assert xyz(wrench.torque).tolist() == [-float(outputs.fifth_wheel_roll_moment[0]), 0, 0]
        assert read_fifth_wheel_load(data)[2] == wrench.force.z
        seen.append((wrench.force.z, wrench.torque.x))
    loads, moments = np.array(seen).T
    assert loads[0] == pytest.approx(43.0e3, rel=2e-3)  # the static load the issue gives
    assert loads.min() < 0.9 * loads[0] < 1.1 * loads[0] < loads.max()  # the bump reaches it
    # The moment on the trailer follows the tractor's roll less the trailer's.
    roll = COMBINATION.fifth_wheels[0].roll_stiffness
    assert np.abs(moments).max() > 0.01 * roll * np.radians(1.0)


def test_every_unit_has_its_pose_imu_and_odom_in_the_one_odom_frame() -> None:
    stepper = paper_stepper(COMBINATION)
    encoder = VehicleEncoder(COMBINATION, imu_point=(0.0, 0.0, 0.4), **FRAMES)
    for _ in range(300):  # the trailer's axles on the bump
        outputs = stepper.step()
    distance = stepper.distance
    payloads = encoder.encode_step(encoder.stepper_state(stepper, outputs, 3 * 10**9))
    names = [name for name, _ in payloads]
    assert names == [
        "body_pose",
        "semitrailer/body_pose",
        "imu/data",
        "semitrailer/imu/data",
        "wheel_states",
        "wheel_loads",
        "load_transfer",
        "odom",
        "semitrailer/odom",
        "fifth_wheel/wrench",
        "road_under_wheels",
        "/tf",
    ]
    assert [t.name for t in encoder.topics if t.name in names] == names
    messages = dict(payloads)
    behind = COMBINATION.unit_positions[1]
    assert behind == pytest.approx(-2.45 - 5.96)
    whole = unit_outputs(outputs, COMBINATION, "semitrailer")  # the model's own split
    pose = decoded(messages["semitrailer/body_pose"], "geometry_msgs/msg/PoseStamped")
    assert pose.header.frame_id == "odom"
    assert xyz(pose.pose.position).tolist() == [distance + behind, 0.0, float(whole.bounce)]
    assert xyzw(pose.pose.orientation) == quaternion_from_roll_pitch(
        float(whole.roll), float(whole.pitch)
    )
    imu = decoded(messages["semitrailer/imu/data"], "sensor_msgs/msg/Imu")
    assert imu.header.frame_id == "semitrailer/imu_link"
    assert xyz(imu.linear_acceleration).tolist() == whole.imu_specific_force.tolist()  # at CG
    tractor_imu = decoded(messages["imu/data"], "sensor_msgs/msg/Imu")
    assert xyz(tractor_imu.linear_acceleration).tolist() == outputs.imu_specific_force.tolist()
    odom = decoded(messages["semitrailer/odom"], "nav_msgs/msg/Odometry")
    assert (odom.header.frame_id, odom.child_frame_id) == ("odom", "semitrailer/base_link")
    assert odom.pose.pose.position.x == distance + behind

    wheels = decoded(messages["wheel_states"], "sensor_msgs/msg/JointState")
    assert tuple(wheels.name) == COMBINATION.wheel_names
    assert list(wheels.effort) == outputs.tire_load.tolist()
    (wheel_names, _), rows = read_labelled(messages["wheel_loads"])
    assert wheel_names == COMBINATION.wheel_names and rows.shape == (12, 3)
    (labels,), ratios = read_labelled(messages["load_transfer"])
    assert labels[-3:] == ("tractor", "semitrailer", "overall")
    assert labels[:6] == VehicleNaming.of(COMBINATION).axles
    expected = [
        *outputs.load_transfer_ratio_axle.tolist(),
        *outputs.load_transfer_ratio_unit.tolist(),
        float(outputs.load_transfer_ratio),
    ]
    assert ratios.tolist() == expected


def test_the_transforms_and_markers_hold_every_unit_and_the_fifth_wheel() -> None:
    stepper = paper_stepper(COMBINATION)
    encoder = VehicleEncoder(COMBINATION, **FRAMES)
    outputs = stepper.step()
    views = unit_views(outputs, COMBINATION)
    assert [unit.wheel_position.size for unit in views] == [6, 6]
    distance = stepper.distance
    state = encoder.stepper_state(stepper, outputs, 0)
    _, static = encoder.tf_static(0)
    transforms = decoded(static, "tf2_msgs/msg/TFMessage").transforms
    assert [(t.header.frame_id, t.child_frame_id) for t in transforms] == [
        ("base_link", "imu_link"),
        ("semitrailer/base_link", "semitrailer/imu_link"),
        ("base_link", "fifth_wheel"),
    ]
    assert xyz(transforms[2].transform.translation).tolist() == [-2.45, 0.0, 0.0]

    tf = dict(encoder.encode_step(state))["/tf"]
    children = [t.child_frame_id for t in decoded(tf, "tf2_msgs/msg/TFMessage").transforms]
    assert children[0] == "base_link" and children[7] == "semitrailer/base_link"
    assert children[8:] == [f"semitrailer/{wheel}_wheel" for wheel in COMBINATION.wheel_names[6:]]

    markers = decoded(encoder.markers(state), "visualization_msgs/msg/MarkerArray").markers
    by_ns = {(m.ns, m.id): m for m in markers}
    assert len(by_ns) == len(markers) == 2 * (1 + 2 * 6 + 2)
    trailer_body = by_ns["semitrailer/body", 0]
    tractor_body = by_ns["body", 0]
    assert trailer_body.pose.position.x < tractor_body.pose.position.x - 5.0
    # The trailer's front tire-load arrow stands on the road under the trailer's front axle.
    arrow = by_ns["semitrailer/tire_loads", 0].points[0]
    assert arrow.x == pytest.approx(distance + COMBINATION.wheel_x[6])
