"""Lateral acceleration profiles in scenario files: the shipped turns, their shapes, refusals."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from tests.model.helpers import table1_vehicle
from tractor_ride_ros.model import (
    ConfigError,
    RideSystem,
    Stepper,
    default_config_dir,
    load_scenario,
    simulate,
)
from tractor_ride_ros.model.lateral import DoubleLaneChange, JTurn, LaneChange, SteadyTurn
from tractor_ride_ros.model.road import Trapezoid
from tractor_ride_ros.model.scenario import scenario_from_mapping

SCENARIOS = default_config_dir() / "scenarios"
TIME = np.arange(0, 1001) * 0.01


def test_each_shipped_turn_carries_its_profile_with_the_files_parameters() -> None:
    kinds = {
        "steady_turn": SteadyTurn(1.0, 4.0, 2.5),
        "j_turn": JTurn(1.0, 0.8, 3.0, 4.5),
        "lane_change": LaneChange(1.0, 3.0, 2.0),
        "double_lane_change": DoubleLaneChange(1.0, 2.5, 1.0, 3.0),
    }
    for name, profile in kinds.items():
        assert load_scenario(SCENARIOS / f"{name}.yaml").lateral == profile
    assert load_scenario(SCENARIOS / "paper_bump.yaml").lateral is None


def test_the_profiles_have_the_shapes_their_parameters_say() -> None:
    steady = SteadyTurn(1.0, 4.0, 2.5)(TIME)
    assert np.all(steady[TIME <= 1.0] == 0.0) and np.all(steady[TIME >= 5.0] == 2.5)
    assert steady[300] == pytest.approx(1.25)  # half way up the ramp at 3 s
    j = JTurn(1.0, 0.8, 3.0, 4.5)(TIME)
    assert j.max() == pytest.approx(4.5) and np.all(j[(TIME >= 1.8) & (TIME <= 4.8)] == 4.5)
    assert np.all(j[TIME >= 5.6] == 0.0) and np.all(np.diff(j[TIME < 1.8]) >= 0.0)
    one = LaneChange(1.0, 3.0, 2.0)(TIME)
    assert one[175] == pytest.approx(2.0) and one[325] == pytest.approx(-2.0)
    assert np.all(one[(TIME < 1.0) | (TIME > 4.0)] == 0.0)
    # A lane change ends parallel and offset: the velocity returns to 0, the offset a T²/(2π).
    fine = np.linspace(0.0, 5.0, 500001)
    velocity = np.cumsum(LaneChange(1.0, 3.0, 2.0)(fine)) * (fine[1] - fine[0])
    assert abs(velocity[-1]) < 1e-4
    offset = np.sum(velocity) * (fine[1] - fine[0])
    assert offset == pytest.approx(2.0 * 3.0**2 / (2.0 * np.pi), rel=1e-3)
    double = DoubleLaneChange(1.0, 2.5, 1.0, 3.0)(TIME)
    back = LaneChange(4.5, 2.5, -3.0)(TIME)
    np.testing.assert_allclose(double, LaneChange(1.0, 2.5, 3.0)(TIME) + back)
    assert double[:450].max() == pytest.approx(3.0, rel=1e-3) and double[450:].min() > -3.0001


def _turn() -> dict[str, Any]:
    return yaml.safe_load((SCENARIOS / "steady_turn.yaml").read_text())


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda d: d["lateral_acceleration"].update(type="circle"),
            r"lateral_acceleration.type: unknown value 'circle'",
        ),
        (
            lambda d: d["lateral_acceleration"].pop("a_y_m_per_s2"),
            r"lateral_acceleration.a_y_m_per_s2: missing required key",
        ),
        (
            lambda d: d["lateral_acceleration"].update(ramp_s=0.0),
            r"lateral_acceleration.ramp_s: must be positive",
        ),
        (
            lambda d: d["lateral_acceleration"].update(start_s=-1.0),
            r"lateral_acceleration.start_s: must not be negative",
        ),
        (
            lambda d: d["lateral_acceleration"].update(a_y_m_per_s2="0.3 g"),
            r"lateral_acceleration.a_y_m_per_s2: must be a number",
        ),
        (
            lambda d: d["lateral_acceleration"].update(period_s=3.0),
            r"lateral_acceleration.period_s: unknown key",
        ),
        (lambda d: d.update(lateral_acceleration=2.5), r"lateral_acceleration: must be a mapping"),
        (
            lambda d: d.update(
                lateral_acceleration={
                    "type": "lane_change",
                    "start_s": 1.0,
                    "period_s": float("inf"),
                    "a_y_m_per_s2": 1,
                }
            ),
            r"lateral_acceleration.period_s: must be finite",
        ),
    ],
)
def test_a_bad_profile_is_refused_naming_the_file_and_the_key(
    tmp_path: Path, edit: Any, message: str
) -> None:
    data = _turn()
    edit(data)
    path = tmp_path / "turn.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    with pytest.raises(ConfigError, match=message) as error:
        load_scenario(path)
    assert str(error.value).startswith(str(path))


def test_a_turn_combines_with_any_road() -> None:
    data = copy.deepcopy(yaml.safe_load((SCENARIOS / "j_turn.yaml").read_text()))
    bump = yaml.safe_load((SCENARIOS / "paper_bump.yaml").read_text())["road"]
    data["road"] = bump
    both = scenario_from_mapping(data, "j_turn_on_a_bump", SCENARIOS)
    assert isinstance(both.road.right, Trapezoid)  # type: ignore[attr-defined]
    turn = simulate(table1_vehicle(), load_scenario(SCENARIOS / "j_turn.yaml")).outputs
    on_bump = simulate(table1_vehicle(), both).outputs
    assert np.abs(on_bump.roll - turn.roll).max() > 0.01  # the bump adds to the turn's roll
    assert np.all(on_bump.tire_load >= 0.0) and np.all(np.abs(on_bump.load_transfer_ratio) <= 1)


def test_a_stepper_of_a_scenario_steps_what_simulate_runs_of_it() -> None:
    scenario = load_scenario(SCENARIOS / "j_turn.yaml")
    vehicle = table1_vehicle()
    run = simulate(vehicle, scenario, duration=3.0, integrator="heun").outputs
    stepper = Stepper.for_scenario(RideSystem(vehicle), scenario, integrator="heun")
    assert (stepper.dt, stepper.speed, stepper.tire_liftoff) == (
        scenario.dt,
        scenario.speed,
        scenario.tire_liftoff,
    )
    stepped = [stepper.output()] + [stepper.step() for _ in range(round(3.0 / scenario.dt))]
    for signal in ("roll", "load_transfer_ratio", "tire_load"):
        expected = np.asarray(getattr(run, signal))
        got = np.array([getattr(out, signal) for out in stepped])
        np.testing.assert_allclose(got, expected.reshape(got.shape), rtol=1e-9, atol=1e-12)
    assert np.abs(run.load_transfer_ratio).max() > 0.1  # the turn is in it
