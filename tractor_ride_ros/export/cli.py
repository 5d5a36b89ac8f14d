"""``ride_export LOG OUT.csv|OUT.parquet``: a ride log's signals as one table.

Exit status 0 when the table is written, 2 on bad input (a message on standard error naming the
file, signal, option or value at fault; nothing written).
"""

from __future__ import annotations

import argparse
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path

from tractor_ride_ros.export.table import build_table, output_format, parse_units, write_table
from tractor_ride_ros.interface import ExitStatus
from tractor_ride_ros.verify.cli import (
    add_topic_map,
    is_mcap,
    number,
    parse_args,
    run_command,
    terminal_progress,
)
from tractor_ride_ros.verify.errors import VerifyError
from tractor_ride_ros.verify.mcap_input import log_signals, parse_topic_map, read_mcap_signals
from tractor_ride_ros.verify.output_files import check_outputs
from tractor_ride_ros.verify.signals import signal_names

PROG = "ride_export"

EPILOG = """\
signals:
  The verifier's names (ride_verify --help), for the log's vehicle: roll, pitch,
  vertical_acceleration, bounce, roll_rate, pitch_rate, longitudinal_acceleration,
  lateral_acceleration, tire_load_<wheel>, ltr, ltr_<axle>. Default: every one the log
  has (the accelerations only when its IMU was at the CG).

table:
  One header row, each column named with its unit: time [s], roll [rad], ...; the same
  names in Parquet, whose field metadata also hold unit, label and SI unit. Time is in
  seconds from the log's first step, on the log's step stamps, or with --rate on a uniform
  grid (linear interpolation, no low-pass filter).

units (--units):
  SI by default. A unit alone applies to every column of its kind, NAME=UNIT to one:
  --units deg,deg/s,kN   --units 'pitch=-deg,time=ms'
  rad deg | rad/s deg/s | m/s^2 g | m cm mm | N kN | 1 % | s ms; a leading - flips the
  sign (the column is then named -pitch [deg]).

An existing output is refused unless --overwrite; the log itself never is the output.

examples:
  ride_export out/demo/paper_heun.mcap paper_heun.csv
  ride_export run.mcap run.parquet --signals roll,pitch,ltr --rate 100 --units deg
  ride_export run.mcap run.csv --topic-map 'imu/data=/truck1/imu' --overwrite

exit status: 0 written, 2 bad input
"""


def _rate(text: str) -> float:
    value = number(text, "a number of Hz")
    if value <= 0.0:
        raise argparse.ArgumentTypeError(f"must be a positive number of Hz, got {text}")
    return value


def build_parser() -> argparse.ArgumentParser:
    """Build the command-line parser of ``ride_export``."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Write a ride log's signals as one CSV or Parquet table, on one time base,\n"
        "with units in the column names.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("log", type=Path, help="MCAP log of this package (sim_node, ride_sweep)")
    parser.add_argument("output", type=Path, help="table to write: .csv or .parquet")
    parser.add_argument(
        "--signals", metavar="LIST", help="comma-separated signal names (default: every one)"
    )
    parser.add_argument(
        "--rate", type=_rate, metavar="HZ", help="uniform time base at HZ (default: log steps)"
    )
    parser.add_argument("--units", default="", metavar="MAP", help="display units (see below)")
    add_topic_map(
        parser, text="topic names of a log recorded under other names: 'imu/data=/ns/imu'"
    )
    parser.add_argument("--overwrite", action="store_true", help="replace an existing output")
    return parser


def run(args: argparse.Namespace) -> int:
    """Export with parsed arguments; 0 when written. Raises :class:`VerifyError` on bad input."""
    output_format(args.output)
    names = signal_names(args.signals) if args.signals is not None else None
    check_outputs({"output": args.output}, overwrite=args.overwrite, inputs=[args.log])
    if not is_mcap(args.log):
        raise VerifyError(f"{args.log}: not an MCAP log; {PROG} reads this package's logs")
    topics = parse_topic_map(args.topic_map)
    if names is None:
        names, left_out = log_signals(args.log, topic_map=topics)
        if left_out:
            print(f"{PROG}: left out: {', '.join(left_out)}", file=sys.stderr)
    units = parse_units(args.units, names)
    progress = terminal_progress(PROG, args.log)
    series = read_mcap_signals(args.log, names, progress=progress, topic_map=topics)
    if progress is not None:
        sys.stderr.write("\n")
    table = build_table(series, names, rate=args.rate, units=units)
    write_table(table, args.output, overwrite=args.overwrite, inputs=[args.log])
    names_line = ", ".join(column.name for column in table.columns)
    print(f"{args.output}: {table.rows} rows ({table.time_base}), {len(table.columns)} columns:")
    print(textwrap.fill(names_line, 99, initial_indent="  ", subsequent_indent="  "))
    return ExitStatus.OK


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ride_export``; returns the exit status."""
    args = parse_args(build_parser(), argv)
    if isinstance(args, int):
        return args
    return run_command(PROG, lambda: run(args))


if __name__ == "__main__":
    sys.exit(main())
