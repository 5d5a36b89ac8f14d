"""Static equilibrium and the structure of the linear model."""

from __future__ import annotations

import numpy as np
import pytest

from tests.model.helpers import table1_vehicle
from tractor_ride_ros.model import ModelError, RideSystem


def test_static_loads_sum_to_the_total_weight() -> None:
    vehicle = table1_vehicle()
    system = RideSystem(vehicle)
    weight = vehicle.total_mass * vehicle.gravity
    assert system.static_tire_load.sum() == pytest.approx(weight, rel=1e-12)
    assert weight == pytest.approx(97.3e3, abs=0.1e3)


def test_static_loads_balance_the_pitch_and_roll_moments() -> None:
    vehicle = table1_vehicle()
    system = RideSystem(vehicle)
    unsprung_weight = vehicle.per_wheel("unsprung_mass") * vehicle.gravity
    # Sprung weight acts at the CG (x = 0), each unsprung weight at its axle.
    pitch_moment = np.sum((system.static_tire_load - unsprung_weight) * vehicle.wheel_x)
    roll_moment = np.sum(system.static_tire_load * vehicle.wheel_y)
    assert pitch_moment == pytest.approx(0.0, abs=1e-6 * system.static_tire_load.sum())
    assert roll_moment == pytest.approx(0.0, abs=1e-6 * system.static_tire_load.sum())


def test_static_loads_depend_on_the_spring_rates_because_three_axles_are_indeterminate() -> None:
    vehicle = table1_vehicle()
    stiff_rear = vehicle.replace(
        axles=(
            vehicle.axles[0],
            vehicle.axles[1],
            vehicle.axles[2].__class__(
                **{**vehicle.axles[2].__dict__, "suspension_stiffness": 7.0e6}
            ),
        )
    )
    base = RideSystem(vehicle).static_tire_load
    changed = RideSystem(stiff_rear).static_tire_load
    assert changed.sum() == pytest.approx(base.sum(), rel=1e-12)
    assert changed[4] > base[4] + 100.0


def test_mass_damping_and_stiffness_matrices_are_symmetric_and_positive() -> None:
    system = RideSystem(table1_vehicle())
    for matrix in (system.mass, system.damping, system.stiffness):
        np.testing.assert_allclose(matrix, matrix.T, rtol=0.0, atol=1e-9 * np.abs(matrix).max())
    assert np.all(np.linalg.eigvalsh(system.stiffness) > 0.0)
    assert np.all(np.linalg.eigvalsh(system.damping) >= -1e-6)


def test_every_mode_of_the_table1_tractor_is_damped() -> None:
    eigenvalues = RideSystem(table1_vehicle()).eigenvalues()
    assert eigenvalues.shape == (18,)
    assert np.all(eigenvalues.real < 0.0)


def test_the_body_point_above_a_wheel_follows_the_small_angle_kinematics() -> None:
    vehicle = table1_vehicle()
    system = RideSystem(vehicle)
    z, roll, pitch = 0.01, 0.02, -0.03
    body = system.body_to_wheel @ np.array([z, roll, pitch])
    expected = z - vehicle.wheel_x * pitch + vehicle.wheel_y * roll
    np.testing.assert_allclose(body, expected)
    # Positive roll lowers the right side, positive pitch lowers the nose (REP-103).
    assert (system.body_to_wheel @ [0, 0.1, 0])[1] < 0 < (system.body_to_wheel @ [0, 0.1, 0])[0]
    assert (system.body_to_wheel @ [0, 0, 0.1])[0] < 0 < (system.body_to_wheel @ [0, 0, 0.1])[4]


def test_a_vehicle_whose_static_load_would_lift_a_tire_is_refused() -> None:
    vehicle = table1_vehicle()
    far_forward = vehicle.replace(
        axles=tuple(
            axle.__class__(**{**axle.__dict__, "x": axle.x + 6.0}) for axle in vehicle.axles
        )
    )
    with pytest.raises(ModelError, match="static tire loads must all be positive"):
        RideSystem(far_forward)
