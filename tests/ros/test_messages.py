from __future__ import annotations

import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.serialization import deserialize_message, serialize_message

from tractor_ride_ros.ros.messages import (
    ERROR,
    OK,
    WARN,
    SimStatus,
    diagnostics_message,
    quaternion_from_roll_pitch,
)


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
