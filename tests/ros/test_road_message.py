from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from std_msgs.msg import Float64MultiArray

from tractor_ride_ros.model import RoadError, SampledRoad
from tractor_ride_ros.ros.road_message import road_from_message, road_to_message

LIMITS = {"max_samples": 100, "max_abs_elevation": 0.5}


def _road() -> SampledRoad:
    x = np.array([0.0, 1.0, 2.5, 4.0])
    return SampledRoad(x, np.array([0.0, 0.01, -0.02, 0.0]), np.array([0.0, 0.1, 0.1, 0.0]))


def _message() -> Float64MultiArray:
    return road_to_message(_road())


def test_a_road_survives_the_round_trip_through_its_message() -> None:
    road = _road()
    decoded = road_from_message(road_to_message(road), **LIMITS)
    np.testing.assert_array_equal(decoded.to_rows(), road.to_rows())


def test_the_message_layout_follows_the_spec() -> None:
    msg = _message()
    samples, columns = msg.layout.dim
    assert (samples.label, samples.size, samples.stride) == ("samples", 4, 12)
    assert (columns.label, columns.size, columns.stride) == ("x,z_left,z_right", 3, 3)
    assert msg.layout.data_offset == 0
    assert list(msg.data[3:6]) == [1.0, 0.01, 0.1]


def _drop_dim(msg: Float64MultiArray) -> None:
    msg.layout.dim = msg.layout.dim[:1]


def _samples_label(msg: Float64MultiArray) -> None:
    msg.layout.dim[0].label = "rows"


def _columns_label(msg: Float64MultiArray) -> None:
    msg.layout.dim[1].label = "x,z"


def _columns_size(msg: Float64MultiArray) -> None:
    msg.layout.dim[1].size = 2


def _samples_stride(msg: Float64MultiArray) -> None:
    msg.layout.dim[0].stride = 5


def _offset(msg: Float64MultiArray) -> None:
    msg.layout.data_offset = 3


def _short_data(msg: Float64MultiArray) -> None:
    msg.data = list(msg.data)[:-1]


def _nan(msg: Float64MultiArray) -> None:
    data = list(msg.data)
    data[2 * 3 + 1] = math.nan
    msg.data = data


def _inf(msg: Float64MultiArray) -> None:
    data = list(msg.data)
    data[3 * 3 + 0] = math.inf
    msg.data = data


def _x_repeats(msg: Float64MultiArray) -> None:
    data = list(msg.data)
    data[2 * 3] = data[1 * 3]
    msg.data = data


def _too_high(msg: Float64MultiArray) -> None:
    data = list(msg.data)
    data[1 * 3 + 2] = 0.75
    msg.data = data


def _one_sample(msg: Float64MultiArray) -> None:
    msg.layout.dim[0].size = 1
    msg.layout.dim[0].stride = 3
    msg.data = list(msg.data)[:3]


@pytest.mark.parametrize(
    ("damage", "expected"),
    [
        (_drop_dim, "layout must have 2 dims, got 1"),
        (_samples_label, "dim[0] label must be 'samples', got 'rows'"),
        (_columns_label, "dim[1] label must be 'x,z_left,z_right', got 'x,z'"),
        (_columns_size, "dim[1] must have size 3 and stride 3, got size 2"),
        (_samples_stride, "dim[0] stride must be 3 * size = 12, got 5"),
        (_offset, "data_offset must be 0, got 3"),
        (_short_data, "data has 11 values, layout needs 4 samples * 3 = 12"),
        (_nan, "row 2 column z_left: not finite: nan"),
        (_inf, "row 3 column x: not finite: inf"),
        (_x_repeats, "row 2: x must be strictly increasing, got 1.0 after 1.0"),
        (_too_high, "row 1 track z_right: elevation 0.75 m exceeds max_abs_elevation 0.5 m"),
        (_one_sample, "needs at least 2 samples, got 1"),
    ],
)
def test_every_malformed_message_is_refused_with_its_fault_named(
    damage: Callable[[Float64MultiArray], None], expected: str
) -> None:
    msg = _message()
    damage(msg)
    with pytest.raises(RoadError) as caught:
        road_from_message(msg, **LIMITS)
    assert expected in str(caught.value)
    assert str(caught.value).startswith("road_profile: ")


def test_a_road_with_more_samples_than_allowed_is_refused() -> None:
    with pytest.raises(RoadError, match="4 samples exceed max_samples 3"):
        road_from_message(_message(), max_samples=3, max_abs_elevation=1.0)
