from __future__ import annotations

import numpy as np
import pytest

from tests.verify.builders import quaternion, specific_force
from tractor_ride_ros.verify.errors import VerifyError
from tractor_ride_ros.verify.signals import (
    GRAVITY,
    TimeSeries,
    check_series,
    load_transfer_ratio,
    roll_pitch,
    signal_names,
    vertical_acceleration,
)


def _arrays(roll, pitch, vertical):
    q = quaternion(roll, pitch)
    return np.array([[q.x, q.y, q.z, q.w]]), np.array([specific_force(roll, pitch, vertical)])


@pytest.mark.parametrize(("roll", "pitch"), [(0.06, 0.0), (0.0, -0.02), (-0.3, 0.25)])
def test_roll_and_pitch_come_back_from_the_quaternion(roll, pitch):
    q, _ = _arrays(roll, pitch, 0.0)
    got_roll, got_pitch = roll_pitch(q)
    assert got_roll[0] == pytest.approx(roll, abs=1e-12)
    assert got_pitch[0] == pytest.approx(pitch, abs=1e-12)


def test_a_rolled_body_at_rest_has_no_vertical_acceleration_though_its_z_force_is_below_g():
    q, f = _arrays(0.3, 0.1, 0.0)
    assert f[0, 2] < GRAVITY - 0.3
    assert vertical_acceleration(q, f)[0] == pytest.approx(0.0, abs=1e-12)


def test_vertical_acceleration_of_a_tilted_body_is_recovered():
    q, f = _arrays(-0.2, 0.15, 4.2)
    assert vertical_acceleration(q, f)[0] == pytest.approx(4.2, abs=1e-12)


def test_load_transfer_ratio_is_positive_when_load_moves_to_the_right():
    loads = {
        "axle1_left": np.array([10.0]),
        "axle1_right": np.array([30.0]),
        "axle2_left": np.array([20.0]),
        "axle2_right": np.array([20.0]),
        "axle3_left": np.array([20.0]),
        "axle3_right": np.array([20.0]),
    }
    assert load_transfer_ratio("ltr_axle1", loads)[0] == pytest.approx(0.5)
    assert load_transfer_ratio("ltr_axle2", loads)[0] == 0.0
    assert load_transfer_ratio("ltr", loads)[0] == pytest.approx(20.0 / 120.0)


def test_an_axle_without_load_has_a_load_transfer_ratio_of_zero_as_in_the_model():
    loads = {
        f"axle{axle}_{side}": np.array([0.0 if axle == 2 else 10.0, 10.0])
        for axle in (1, 2, 3)
        for side in ("left", "right")
    }
    loads["axle1_right"] = np.array([30.0, 10.0])
    assert load_transfer_ratio("ltr_axle2", loads).tolist() == [0.0, 0.0]
    assert load_transfer_ratio("ltr_axle1", loads)[0] == pytest.approx(0.5)
    assert load_transfer_ratio("ltr", loads)[0] == pytest.approx(20.0 / 60.0)


def test_unknown_signal_names_are_refused_with_the_name():
    assert signal_names("roll, pitch") == ["roll", "pitch"]
    with pytest.raises(VerifyError, match="'yaw'"):
        signal_names("roll,yaw")


def test_nan_in_a_series_is_refused_naming_the_signal_and_time():
    t = np.array([0.0, 0.01, 0.02])
    with pytest.raises(VerifyError, match=r"'pitch'.*t = 0.01 s"):
        check_series(TimeSeries("pitch", t, np.array([0.0, np.nan, 0.0]), "a.csv"))
    with pytest.raises(VerifyError, match="does not increase"):
        check_series(TimeSeries("pitch", t[::-1].copy(), np.zeros(3), "a.csv"))
