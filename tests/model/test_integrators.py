"""Integrator accuracy, order, stability checks and energy conservation."""

from __future__ import annotations

import numpy as np
import pytest

from tests.model.helpers import scenario, table1_vehicle, undamped
from tractor_ride_ros.model import (
    ModelError,
    RideSystem,
    StabilityError,
    make_integrator,
    simulate,
)
from tractor_ride_ros.model.road import Haversine, Trapezoid, TwoTrackRoad, on_tracks_of


class GaussianBump:
    """An infinitely smooth bump on the right track, so that no input kink limits the order."""

    extent = (0.0, 20.0)

    def elevation(self, x: np.ndarray) -> np.ndarray:
        right = 0.05 * np.exp(-(((np.asarray(x) - 8.0) / 1.5) ** 2))
        return np.stack([np.zeros_like(right), right], axis=-1)

    def slope(self, x: np.ndarray) -> np.ndarray:
        u = (np.asarray(x) - 8.0) / 1.5
        right = 0.05 * np.exp(-(u**2)) * (-2.0 * u / 1.5)
        return np.stack([np.zeros_like(right), right], axis=-1)

    def on_tracks(self, x: np.ndarray, track: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return on_tracks_of(self, x, track)


def _smooth_run(integrator: str, dt: float) -> np.ndarray:
    """Roll, pitch and bounce every 0.01 s over a smooth bump on the right track."""
    road = GaussianBump()
    result = simulate(
        table1_vehicle(), scenario(road, speed=10.0, duration=1.2, dt=dt), integrator=integrator
    )
    every = round(0.01 / dt)
    out = result.outputs
    return np.stack([out.roll, out.pitch, out.bounce])[:, ::every]


@pytest.fixture(scope="module")
def reference() -> np.ndarray:
    return _smooth_run("exact", 0.01 / 1024)


@pytest.mark.parametrize(
    ("name", "order", "steps"),
    [("heun", 2, (0.01, 0.005, 0.0025)), ("rk4", 4, (0.01, 0.005, 0.0025))],
)
def test_explicit_integrators_converge_at_their_order_against_exact(
    reference: np.ndarray, name: str, order: int, steps: tuple[float, ...]
) -> None:
    errors = [np.abs(_smooth_run(name, dt) - reference).max() for dt in steps]
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(observed - order) < 0.35), f"{name}: errors {errors}, orders {observed}"


def test_exact_integrator_at_the_paper_step_matches_a_fine_step() -> None:
    coarse = _smooth_run("exact", 0.01)
    fine = _smooth_run("exact", 0.01 / 64)
    scale = np.abs(fine).max(axis=1, keepdims=True)
    assert np.all(np.abs(coarse - fine).max(axis=1, keepdims=True) < 2e-3 * scale)


def test_exact_integrator_without_damping_conserves_energy() -> None:
    system = RideSystem(undamped(table1_vehicle()))
    integrator = make_integrator("exact", system, 0.01)
    n = system.n_dof
    x0 = np.zeros(system.n_states)
    x0[:n] = 0.01 * np.linspace(1.0, -1.0, n)
    states = integrator.propagate(x0, np.zeros((2001, system.n_wheels)))
    q, v = states[:, :n], states[:, n:]
    energy = 0.5 * np.einsum("ki,ij,kj->k", v, system.mass, v) + 0.5 * np.einsum(
        "ki,ij,kj->k", q, system.stiffness, q
    )
    assert np.abs(energy / energy[0] - 1.0).max() < 1e-9


def test_heun_without_damping_is_refused_as_unstable_with_the_mode_named() -> None:
    system = RideSystem(undamped(table1_vehicle()))
    with pytest.raises(StabilityError, match=r"'heun' is unstable with dt=0.01 s.*Hz"):
        make_integrator("heun", system, 0.01)


@pytest.mark.parametrize("name", ["heun", "rk4"])
def test_an_explicit_step_beyond_the_stability_limit_is_refused_with_the_largest_stable_step(
    name: str,
) -> None:
    system = RideSystem(table1_vehicle())
    with pytest.raises(StabilityError, match="largest stable step is") as error:
        make_integrator(name, system, 0.08)
    largest = float(str(error.value).rsplit("largest stable step is ", 1)[1].split(" ")[0])
    make_integrator(name, system, 0.99 * largest)
    with pytest.raises(StabilityError):
        make_integrator(name, system, 1.01 * largest)


def test_the_exact_integrator_accepts_any_step_of_a_stable_model() -> None:
    make_integrator("exact", RideSystem(table1_vehicle()), 0.25)


@pytest.mark.parametrize("dt", [0.0, -0.01, float("nan"), float("inf")])
def test_a_step_that_is_not_a_positive_number_is_refused(dt: float) -> None:
    with pytest.raises(StabilityError, match="dt must be a positive number"):
        make_integrator("heun", RideSystem(table1_vehicle()), dt)


def test_an_unknown_integrator_is_refused_with_the_choices() -> None:
    with pytest.raises(
        ModelError, match=r"unknown integrator 'euler'; expected one of \['exact', 'heun', 'rk4'\]"
    ):
        make_integrator("euler", RideSystem(table1_vehicle()), 0.01)


def test_the_doubling_scan_equals_stepping_one_step_at_a_time() -> None:
    road = TwoTrackRoad(right=Haversine(start_m=3.0, height_m=0.03, length_m=3.0))
    vehicle = table1_vehicle()
    gentle = scenario(road, speed=10.0, duration=2.0)
    scanned = simulate(vehicle, gentle, integrator="exact")
    stepped = simulate(vehicle, gentle, integrator="exact", tire_liftoff=True)
    assert not stepped.outputs.lifted.any()
    np.testing.assert_allclose(scanned.states, stepped.states, rtol=0, atol=1e-12)


def test_exact_with_lift_off_converges_at_second_order_and_matches_heuns_accuracy() -> None:
    vehicle = table1_vehicle()
    bump = Trapezoid(start_m=5.0, height_m=0.1, ramp_up_m=2.0, plateau_m=12.0, ramp_down_m=2.0)
    harsh = scenario(TwoTrackRoad(right=bump), speed=40.0, duration=2.0)
    fine = simulate(vehicle, harsh, integrator="rk4", dt=1e-4, tire_liftoff=True).outputs
    assert fine.lifted.any()

    def error(integrator: str, dt: float) -> float:
        out = simulate(vehicle, harsh, integrator=integrator, dt=dt, tire_liftoff=True).outputs
        return float(np.abs(out.roll - fine.roll[:: round(dt / 1e-4)]).max())

    errors = [error("exact", dt) for dt in (0.01, 0.005, 0.0025)]
    overall_order = np.log2(errors[0] / errors[-1]) / 2.0
    assert overall_order > 1.6, f"errors {errors}"
    assert errors[0] < 3.0 * error("heun", 0.01)
