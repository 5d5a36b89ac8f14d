"""``ride_srt VEHICLE_FILE [--json FILE]``: the static rollover threshold of a vehicle, in g.

Prints, per unit and for the whole combination, the steady lateral acceleration at which all
wheels of one side carry nothing (the model's statics with tire lift-off,
:func:`~tractor_ride_ros.model.rollover_threshold.rollover_thresholds`) beside the rigid
vehicle's bound ``T / (2 h)``. ``--json`` writes the same, per unit name and ``combination``:
``srt_g``, ``rigid_bound_g``, ``cg_height_m``, ``track_m``.

Exit status 0 when printed (and written), 2 on bad input: a message on standard error names
the file and the key at fault; an existing ``--json`` file is refused unless ``--overwrite``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from tractor_ride_ros.interface import ExitStatus
from tractor_ride_ros.log import LogError, check_destination, new_file
from tractor_ride_ros.model import ConfigError, ModelError, load_combination
from tractor_ride_ros.model.rollover_threshold import (
    COMBINATION,
    RolloverThreshold,
    rollover_thresholds,
)

PROG = "ride_srt"


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser of ``ride_srt``."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Static rollover threshold (g) of a vehicle or combination, per unit and\n"
        "overall, beside the rigid vehicle's bound T/(2h).",
        epilog="The vehicle file must give its heights (cg_height_m, roll_axis_height_m,\n"
        "wheel_center_height_m).\n\n"
        "examples:\n"
        "  ride_srt config/tractor_3axle.yaml\n"
        "  ride_srt config/tractor_semitrailer.yaml --json srt.json\n\n"
        "exit status: 0 done, 2 bad input",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("vehicle_file", type=Path, help="vehicle or combination YAML file")
    parser.add_argument("--json", type=Path, metavar="FILE", help="also write the figures here")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing --json")
    return parser


def table(name: str, thresholds: Sequence[RolloverThreshold]) -> str:
    """The thresholds as a table for a terminal."""
    lines = [
        f"{name}: static rollover threshold (steady turn, tires lift off)",
        f"  {'':<16}{'SRT [g]':>10}{'rigid T/(2h) [g]':>19}{'h [m]':>9}{'T [m]':>9}",
    ]
    for found in thresholds:
        lines.append(
            f"  {found.name:<16}{found.srt_g:>10.3f}{found.rigid_bound_g:>19.3f}"
            f"{found.cg_height_m:>9.3f}{found.track_m:>9.3f}"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Compute, print and write; raises ConfigError, ModelError or LogError on bad input."""
    if args.json is not None:
        check_destination(
            args.json, overwrite=args.overwrite, inputs=[args.vehicle_file], create_folder=False
        )
    vehicle = load_combination(args.vehicle_file)
    if COMBINATION in vehicle.unit_names:
        raise ConfigError(
            f"{args.vehicle_file}: a unit is named {COMBINATION!r}, the name of the whole "
            "vehicle's entry; rename it"
        )
    try:
        thresholds = rollover_thresholds(vehicle)
    except ModelError as error:
        raise ModelError(f"{args.vehicle_file}: {error}") from None
    print(table(vehicle.name, thresholds))
    if args.json is not None:
        data = {found.name: found.as_dict() for found in thresholds}
        text = json.dumps(data, indent=2) + "\n"
        with new_file(args.json, overwrite=args.overwrite, inputs=[args.vehicle_file]) as out:
            out.write(text.encode())
        print(f"wrote {args.json}")
    return ExitStatus.OK


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ride_srt``; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:
        return exit_.code if isinstance(exit_.code, int) else ExitStatus.BAD_INPUT
    try:
        return run(args)
    except (ConfigError, ModelError, LogError) as error:
        hint = "; --overwrite replaces it" if "exists already" in str(error) else ""
        print(f"{PROG}: error: {error}{hint}", file=sys.stderr)
        return ExitStatus.BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
