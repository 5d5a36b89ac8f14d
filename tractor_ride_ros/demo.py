"""``ride_demo``: the paper scenario run through the model, beside the paper's reported values.

Prints, for roll angle, pitch angle and CG vertical acceleration, the peak magnitude with its
time and the RMS over the 10 s run, next to what the paper reports (its peaks in the text, its
RMS values from Table 2, whose units the paper does not state).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tractor_ride_ros.model import default_config_dir, load_scenario, load_vehicle, simulate


@dataclass(frozen=True)
class PaperValue:
    """One signal as the paper reports it."""

    label: str
    field: str
    unit: str
    scale: float  # from SI to the displayed unit
    peak: float  # displayed unit, from the paper's text
    rms: float  # Table 2, "Proposed Model" column, unit not stated


PAPER = (
    PaperValue("roll angle", "roll", "deg", float(np.degrees(1.0)), 3.4, 0.0231),
    PaperValue("pitch angle", "pitch", "deg", float(np.degrees(1.0)), 0.88, 0.1125),
    PaperValue("CG vertical acceleration", "vertical_acceleration", "m/s^2", 1.0, 11.5, 0.1176),
)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the paper scenario and print the comparison table."""
    parser = argparse.ArgumentParser(prog="ride_demo", description=__doc__.splitlines()[0])
    parser.parse_args(argv)
    config = default_config_dir()
    vehicle = load_vehicle(config / "tractor_3axle.yaml")
    scenario = load_scenario(config / "scenarios" / "paper_bump.yaml")
    result = simulate(vehicle, scenario)
    print(f"Paper scenario ({scenario.name}): {scenario.description}")
    print(f"vehicle {vehicle.name}, integrator {result.integrator}, dt {result.dt} s\n")
    header = f"{'signal':<34}{'peak (this model)':>24}{'peak (paper)':>14}"
    print(f"{header}{'RMS (this model)':>18}{'RMS (paper, Table 2)':>22}")
    for value in PAPER:
        series = getattr(result.outputs, value.field) * value.scale
        index = int(np.argmax(np.abs(series)))
        rms = float(np.sqrt(np.mean(series**2)))
        label = f"{value.label} [{value.unit}]"
        peak = f"{abs(series[index]):.3f} at {result.time[index]:.2f} s"
        print(f"{label:<34}{peak:>24}{value.peak:>14.2f}{rms:>18.4f}{value.rms:>22.4f}")
    print(
        "\nThe paper does not give its bump's shape nor the units of Table 2; the default "
        "bump is the\nsimple 10 cm shape closest to its reported peaks (see "
        "config/scenarios/paper_bump.yaml)."
    )
    return 0
