"""LTR against time in a J-turn, with the rollover monitor's levels drawn on it.

Two runs of the model (no ROS graph: the model steps as ``sim_node`` steps it, the monitor
library grades the tire loads as ``rollover_monitor`` does, with its default settings):

- the shipped tractor in a J-turn peaking at 1.1 times its static rollover threshold, held
  0.5 s: the case ``tests/ros/test_rollover_monitor_on_j_turn.py`` drives through ``sim_node``;
- the tractor–semitrailer in the shipped ``config/scenarios/j_turn.yaml`` (4.5 m/s², below its
  SRT, whose roll overshoot lifts the trailer's inner wheels).

Each panel shows the overall LTR (and each unit's), the monitor's overall level as coloured
bands, its thresholds, the first WARNING and the first lifted wheel; the lead time between
the two is printed. Writes ``docs/images/j_turn_ltr.png``::

    .venv/bin/python benchmarks/j_turn_plot.py [--output docs/images/j_turn_ltr.png]
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from tractor_ride_ros.interface import VehicleNaming
from tractor_ride_ros.model import (
    RideSystem,
    Scenario,
    Stepper,
    default_config_dir,
    load_combination,
    load_scenario,
)
from tractor_ride_ros.model.lateral import JTurn
from tractor_ride_ros.model.rollover_threshold import rollover_thresholds
from tractor_ride_ros.monitor import MonitorSettings, grade_run

CONFIG = default_config_dir()
GRAVITY = 9.80665
LEVEL_COLOURS = ("white", "#fff3b0", "#ffc58a", "#ff8a8a")
LEVEL_NAMES = ("OK", "CAUTION", "WARNING", "CRITICAL")


@dataclasses.dataclass(frozen=True)
class Run:
    """A run's stamps (s), LTR (overall, per unit), lifted flags and its monitor levels."""

    title: str
    time: np.ndarray
    ltr: np.ndarray
    unit_ltr: dict[str, np.ndarray]
    lifted: np.ndarray
    levels: np.ndarray


def simulate(title: str, vehicle_file: Path, scenario: Scenario) -> Run:
    """Step ``scenario`` on the vehicle as ``sim_node`` does and grade it with the monitor."""
    vehicle = load_combination(vehicle_file)
    vehicle = vehicle if len(vehicle.units) > 1 else vehicle.units[0].vehicle
    system = RideSystem(vehicle)
    stepper = Stepper.for_scenario(system, scenario, tire_liftoff=True)
    steps = round(scenario.duration / scenario.dt)
    outputs = [stepper.output()] + [stepper.step() for _ in range(steps)]
    stamps = np.arange(steps + 1, dtype=np.int64) * round(scenario.dt * 1e9)
    loads = np.array([o.tire_load for o in outputs])
    naming = VehicleNaming.of(vehicle)
    graded = grade_run(naming, stamps, loads, MonitorSettings())
    units = list(getattr(vehicle, "unit_names", ()))
    unit_ltr = np.array([np.atleast_1d(o.load_transfer_ratio_unit) for o in outputs])
    return Run(
        title,
        stamps / 1e9,
        np.array([float(o.load_transfer_ratio) for o in outputs]),
        {name: unit_ltr[:, i] for i, name in enumerate(units)} if len(units) > 1 else {},
        np.array([bool(o.lifted.any()) for o in outputs]),
        graded.levels["overall"],
    )


def first(times: np.ndarray, mask: np.ndarray) -> float | None:
    """The first time at which ``mask`` holds, or None."""
    index = np.flatnonzero(mask)
    return float(times[index[0]]) if index.size else None


def draw(axis: plt.Axes, run: Run, settings: MonitorSettings) -> str:
    """One run's panel; its summary line."""
    for level in range(1, 4):
        inside = run.levels == level
        axis.fill_between(
            run.time,
            -1.05,
            1.05,
            where=inside,
            step="post",
            color=LEVEL_COLOURS[level],
            label=f"monitor: {LEVEL_NAMES[level]}",
            linewidth=0,
        )
    for value, name in (
        (settings.caution_ltr, "caution_ltr"),
        (settings.warn_ltr, "warn_ltr"),
        (settings.error_ltr, "error_ltr"),
    ):
        for sign in (1.0, -1.0):  # the monitor grades |LTR|
            axis.axhline(sign * value, color="grey", linestyle=":", linewidth=0.8)
        axis.text(run.time[-1], value, f" {name} {value:g}", va="center", fontsize=7)
    axis.plot(run.time, run.ltr, color="black", label="LTR overall")
    for (name, ltr), style in zip(run.unit_ltr.items(), ("--", "-."), strict=False):
        axis.plot(run.time, ltr, linestyle=style, linewidth=1.0, label=f"LTR {name}")
    warned = first(run.time, run.levels >= 2)
    lifted = first(run.time, run.lifted)
    if warned is not None:
        axis.axvline(
            warned, color="tab:orange", linewidth=1.2, label=f"first WARNING {warned:.2f} s"
        )
    if lifted is not None:
        axis.axvline(
            lifted, color="tab:red", linewidth=1.2, label=f"first wheel lift {lifted:.2f} s"
        )
    lead = "" if warned is None or lifted is None else f", lead {lifted - warned:.2f} s"
    axis.set_title(run.title + lead, fontsize=9)
    axis.set_ylim(-1.05, 1.05)
    axis.set_ylabel("load transfer ratio (-)")
    axis.legend(fontsize=7, loc="lower right", ncol=3)
    return f"{run.title}: first WARNING {warned} s, first lift {lifted} s{lead}"


def main() -> None:
    """Simulate both runs, plot them, print the lead times."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=Path("docs/images/j_turn_ltr.png"))
    args = parser.parse_args()
    tractor_file = CONFIG / "tractor_3axle.yaml"
    combination_file = CONFIG / "tractor_semitrailer.yaml"
    shipped = load_scenario(CONFIG / "scenarios" / "j_turn.yaml")
    (tractor, *_) = rollover_thresholds(load_combination(tractor_file).units[0].vehicle)
    a_y = 1.1 * tractor.srt_g * GRAVITY
    beyond = dataclasses.replace(
        shipped, duration=6.0, lateral=JTurn(start_s=1.0, rise_s=0.8, hold_s=0.5, a_y_m_per_s2=a_y)
    )
    runs = [
        simulate(
            f"tractor, J-turn to {a_y:.1f} m/s² (1.1 × SRT {tractor.srt_g:.3f} g), 25 m/s",
            tractor_file,
            beyond,
        ),
        simulate(
            "tractor–semitrailer, config/scenarios/j_turn.yaml (4.5 m/s²), 25 m/s",
            combination_file,
            shipped,
        ),
    ]
    settings = MonitorSettings()
    figure, axes = plt.subplots(len(runs), 1, figsize=(9, 7), constrained_layout=True)
    for axis, run in zip(axes, runs, strict=True):
        print(draw(axis, run, settings))
    axes[-1].set_xlabel("time (s)")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
