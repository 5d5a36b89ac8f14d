from __future__ import annotations

import pytest
from geometry_msgs.msg import PoseStamped
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu, JointState

from tractor_ride_ros.verify.cdr_fields import CdrLayoutError, imu_fields, joint_efforts, pose_z

frames = st.text(alphabet="abcdefghijklmnopqrstuvwxyz_/", max_size=17)
numbers = st.floats(-1e6, 1e6, allow_nan=False)
stamps = st.tuples(st.integers(0, 2**31 - 1), st.integers(0, 999_999_999))


@settings(max_examples=60, deadline=None)
@given(frames, stamps, st.lists(numbers, min_size=7, max_size=7))
def test_imu_fields_read_what_rclpy_serialized(frame, stamp, values):
    message = Imu()
    message.header.frame_id = frame
    message.header.stamp.sec, message.header.stamp.nanosec = stamp
    q, f = message.orientation, message.linear_acceleration
    q.x, q.y, q.z, q.w, f.x, f.y, f.z = values
    message.angular_velocity.x = 123.0  # between the two: must not be read as either
    read_stamp, read = imu_fields(serialize_message(message))
    assert read_stamp == stamp[0] * 10**9 + stamp[1]
    assert list(read) == values


@settings(max_examples=60, deadline=None)
@given(frames, numbers)
def test_pose_z_reads_what_rclpy_serialized(frame, z):
    message = PoseStamped()
    message.header.frame_id = frame
    message.pose.position.x, message.pose.position.y, message.pose.position.z = 1.0, 2.0, z
    assert pose_z(serialize_message(message))[1] == z


@settings(max_examples=60, deadline=None)
@given(
    frames,
    st.lists(frames, min_size=1, max_size=8),
    st.data(),
)
def test_joint_efforts_read_names_and_efforts_past_any_positions_and_velocities(
    frame, names, data
):
    size = len(names)
    message = JointState()
    message.header.frame_id = frame
    message.name = names
    message.position = data.draw(st.lists(numbers, min_size=size, max_size=size))
    message.velocity = data.draw(st.lists(numbers, min_size=size, max_size=size))
    message.effort = data.draw(st.lists(numbers, min_size=size, max_size=size))
    _, read_names, efforts = joint_efforts(serialize_message(message))
    assert read_names == tuple(names)
    assert list(efforts) == list(message.effort)


def test_bytes_of_another_layout_are_refused_so_the_full_deserializer_reads_them():
    data = serialize_message(Imu())
    with pytest.raises(CdrLayoutError, match="little-endian"):
        imu_fields(b"\x00\x00" + data[2:])  # big-endian encapsulation
    with pytest.raises(CdrLayoutError):
        imu_fields(data[:40])  # cut short
