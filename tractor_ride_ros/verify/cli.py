"""``ride_verify REFERENCE CANDIDATE``: the paper's RMS comparison of two ride logs.

Exit status 0 when every signal passes, 1 when one fails, 2 on bad input (with a message on
standard error that names the file, signal, line or time at fault).
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from tractor_ride_ros.interface import ExitStatus, default_vehicle_naming
from tractor_ride_ros.log import LogTruncatedWarning
from tractor_ride_ros.verify.alignment import DEFAULT_MIN_OVERLAP
from tractor_ride_ros.verify.csv_input import (
    ColumnMapping,
    available_signals,
    load_mapping,
    parse_mapping,
    read_csv_signals,
)
from tractor_ride_ros.verify.errors import VerifyError
from tractor_ride_ros.verify.evaluation import (
    EvaluationComparison,
    RunEvaluation,
    evaluate_run,
    evaluation_signals,
    shared_window,
    static_loads,
)
from tractor_ride_ros.verify.mcap_input import (
    Progress,
    log_vehicle,
    parse_topic_map,
    read_mcap_signals,
    run_label,
    run_settings,
)
from tractor_ride_ros.verify.metrics import (
    DEFAULT_MIN_CORRELATION,
    DEFAULT_NRMSE_THRESHOLD,
    DEFAULT_THRESHOLD,
    Criteria,
    Verification,
    verify_series,
)
from tractor_ride_ros.verify.output_files import check_outputs
from tractor_ride_ros.verify.plots import write_plots
from tractor_ride_ros.verify.report import format_table, write_json, write_markdown
from tractor_ride_ros.verify.signals import (
    DEFAULT_SIGNALS,
    SIGNALS,
    TIRE_LOAD_PREFIX,
    TimeSeries,
    signal_names,
)

PROG = "ride_verify"
MCAP_MAGIC = b"\x89MCAP0\r\n"

EPILOG = f"""\
signals (SI inside; angles shown in degrees):
  {", ".join(SIGNALS)}
  default: {",".join(DEFAULT_SIGNALS)} (the paper's Table 2)

inputs:
  An MCAP log of this package (recognised by its magic bytes) or a CSV file with a header
  row. MCAP times are header stamps counted from the first stamp of each topic. CSV times
  are used as written. Roll, pitch, their rates and the accelerations come from imu/data,
  bounce from body_pose, tire loads and load transfer ratios from wheel_states (found under
  the names the log's metadata gives, else by name in any one namespace, or as --topic-map
  says). Signals are named from the log's vehicle: tire_load_<wheel> and ltr_<axle> for
  each of its wheels and axles.

CSV column mapping (for --reference-... and --candidate-...):
  --reference-columns 'time=Time,roll=Roll_deg,vertical_acceleration=AAz'
      column per signal name or 'time'; default: a column named like the signal, 'time'
  --reference-units 'time=ms,roll=deg,pitch=-deg,vertical_acceleration=g'
      unit per key, converted to SI: rad deg | rad/s deg/s | m/s^2 g | m cm mm | N kN |
      1 % | s ms; a leading - flips the sign (pitch=-deg: SAE J670's pitch, nose up
      positive, against REP-103's nose down); or a numeric factor
  --reference-map FILE
      YAML file with the same two mappings, e.g.
        columns: {{time: Time, roll: Roll_deg}}
        units: {{roll: deg}}
      entries given on the command line override the file's.
  A load transfer ratio without its own column is computed from the six tire-load columns.

topic map (MCAP logs recorded under other names):
  --topic-map 'imu/data=/truck1/sensors/imu,wheel_states=/truck1/wheels'
      interface topic = the name the log holds it under, over the log's topics record;
      --reference-topic-map and --candidate-topic-map apply to one log (over --topic-map)

comparison:
  The candidate (time offset added) is interpolated linearly onto the reference's samples
  inside their overlap (and --window), which must cover --min-overlap (90 %) of the
  reference's span inside the window; the compared window is printed. A signal passes when
  it meets three criteria: the paper's percentage difference
  |RMS_ref - RMS_cand| / RMS_ref x 100 <= --threshold (5), NRMSE = RMS(cand - ref) / RMS_ref
  x 100 <= --nrmse-threshold (30) and the correlation >= --min-correlation (0.9). The last
  two fail a mirrored (sign) or shifted (phase) candidate that the first passes; 'off' turns
  one off. A zero-RMS reference leaves the percentages undefined and fails the signal unless
  the candidate's RMS is zero too; a constant series leaves the correlation undefined, and
  it is not judged.

ride evaluation (--metrics):
  ISO 2631-1 (seat, comfort: a_w, MTVV, VDV per axis, a_v, VDV total, MSDV) at the IMU
  point and road damage (DLC, peak load ratio, road-stress factor per axle) of both inputs
  over the compared window, beside the comparison in the table, JSON and report; not
  judged. Read from the log: accelerations, roll and pitch rates and tire loads, the
  static loads from its vehicle record (else each load's mean).

outputs:
  --json, --report and the PNG files of --plots are written whole or not at all; an existing
  file is refused unless --overwrite, an input always.

examples:
  ride_verify out/demo/paper_exact_fine.mcap out/demo/paper_heun.mcap
  ride_verify ref.mcap cand.mcap --signals roll,ltr --window 1 4 --json result.json
  ride_verify trucksim.csv run.mcap --reference-units 'roll=deg,vertical_acceleration=g'
  ride_verify ref.mcap cand.mcap --topic-map 'imu/data=/truck1/imu' --plots plots --metrics

exit status: 0 pass, 1 fail, 2 bad input
"""


def number(text: str, what: str = "a number") -> float:
    """The finite number ``text``; an ``ArgumentTypeError`` saying it is not ``what`` else."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not {what}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text}")
    return value


def _percent(text: str) -> float:
    value = number(text)
    if value < 0.0:
        raise argparse.ArgumentTypeError(f"must be a finite percentage >= 0, got {text}")
    return value


def _optional_percent(text: str) -> float | None:
    return None if text == "off" else _percent(text)


def _optional_correlation(text: str) -> float | None:
    if text == "off":
        return None
    value = number(text, "a number or 'off'")
    if not -1.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be a correlation from -1 to 1, got {text}")
    return value


def _share(text: str) -> float:
    value = _percent(text)
    if value > 100.0:
        raise argparse.ArgumentTypeError(f"must be a share of at most 100 %, got {text}")
    return value


def _seconds(text: str) -> float:
    return number(text, "a number of seconds")


def add_topic_map(parser: argparse.ArgumentParser, *names: str, text: str) -> None:
    """Add a topic map option (``--topic-map``, or ``names``) to ``parser``, ``text`` its help."""
    parser.add_argument(*(names or ("--topic-map",)), default="", metavar="MAP", help=text)


def build_parser() -> argparse.ArgumentParser:
    """Build the command-line parser of ``ride_verify``."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Compare a candidate ride log against a reference by the RMS criterion\n"
        "of the tractor ride model paper (its Table 2) and report per signal.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("reference", type=Path, help="reference log: MCAP or CSV")
    parser.add_argument("candidate", type=Path, help="candidate log: MCAP or CSV")
    parser.add_argument(
        "--threshold",
        type=_percent,
        default=DEFAULT_THRESHOLD,
        metavar="PERCENT",
        help="largest passing percentage difference of RMS values (default %(default)g)",
    )
    parser.add_argument(
        "--nrmse-threshold",
        type=_optional_percent,
        default=DEFAULT_NRMSE_THRESHOLD,
        metavar="PERCENT",
        help="largest passing NRMSE, or 'off' (default %(default)g)",
    )
    parser.add_argument(
        "--min-correlation",
        type=_optional_correlation,
        default=DEFAULT_MIN_CORRELATION,
        metavar="R",
        help="least passing correlation, or 'off' (default %(default)g)",
    )
    parser.add_argument(
        "--signals",
        default=",".join(DEFAULT_SIGNALS),
        metavar="LIST",
        help="comma-separated signal names (default %(default)s)",
    )
    parser.add_argument(
        "--time-offset",
        type=_seconds,
        default=0.0,
        metavar="SECONDS",
        help="added to the candidate's time before comparing (default 0)",
    )
    parser.add_argument(
        "--window",
        type=_seconds,
        nargs=2,
        metavar=("START", "END"),
        help="compare only START <= t <= END (s, reference time)",
    )
    for role in ("reference", "candidate"):
        parser.add_argument(
            f"--{role}-columns", default="", metavar="MAP", help=f"CSV columns of the {role}"
        )
        parser.add_argument(
            f"--{role}-units", default="", metavar="MAP", help=f"CSV units of the {role}"
        )
        parser.add_argument(
            f"--{role}-map", type=Path, metavar="FILE", help=f"YAML column mapping of the {role}"
        )
        add_topic_map(
            parser, f"--{role}-topic-map", text=f"topic names of the {role} log, over --topic-map"
        )
    add_topic_map(
        parser, text="topic names of MCAP logs recorded under other names: 'imu/data=/ns/imu,...'"
    )
    parser.add_argument(
        "--min-overlap",
        type=_share,
        default=DEFAULT_MIN_OVERLAP,
        metavar="PERCENT",
        help="least share of the reference's span (inside --window) that the compared window "
        "must cover (default %(default)g)",
    )
    parser.add_argument(
        "--metrics",
        action="store_true",
        help="add the ride evaluation (ISO 2631-1, road damage) of both inputs",
    )
    parser.add_argument("--json", type=Path, metavar="FILE", help="write the results as JSON")
    parser.add_argument("--plots", type=Path, metavar="DIR", help="write one PNG per signal")
    parser.add_argument(
        "--report", type=Path, metavar="FILE", help="write a Markdown report (links --plots)"
    )
    parser.add_argument(
        "--overwrite",
        action="store_true",
        help="replace existing --json, --report and --plots files (never an input)",
    )
    return parser


def _inputs(args: argparse.Namespace) -> list[Path]:
    """Every file ``ride_verify`` reads: the logs and the mapping files."""
    given = (args.reference, args.candidate, args.reference_map, args.candidate_map)
    return [path for path in given if path is not None]


def _outputs(args: argparse.Namespace, names: Sequence[str]) -> dict[str, Path]:
    """Every file ``ride_verify`` writes, by the option that names it."""
    outputs = {}
    if args.json is not None:
        outputs["--json"] = args.json
    if args.report is not None:
        outputs["--report"] = args.report
    if args.plots is not None:
        if args.plots.exists() and not args.plots.is_dir():
            raise VerifyError(f"--plots {args.plots}: not a folder")
        for name in names:
            outputs[f"--plots ({name}.png)"] = args.plots / f"{name}.png"
    return outputs


def _mapping(args: argparse.Namespace, role: str) -> ColumnMapping | None:
    columns, units = getattr(args, f"{role}_columns"), getattr(args, f"{role}_units")
    file = getattr(args, f"{role}_map")
    if not (columns or units or file):
        return None
    given = parse_mapping(columns, units, f"--{role}-columns/--{role}-units")
    if file is None:
        return given
    base = load_mapping(file)
    return ColumnMapping({**base.columns, **given.columns}, {**base.scales, **given.scales})


def is_mcap(path: Path) -> bool:
    """Whether ``path`` starts with the MCAP magic bytes; a :class:`VerifyError` if unreadable."""
    try:
        with path.open("rb") as stream:
            return stream.read(len(MCAP_MAGIC)) == MCAP_MAGIC
    except FileNotFoundError:
        raise VerifyError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise VerifyError(f"{path}: is a directory, expected an MCAP or CSV file") from None
    except OSError as error:
        raise VerifyError(f"{path}: cannot read: {error.strerror or error}") from None


def read_signals(
    path: str | Path,
    names: Sequence[str],
    *,
    mapping: ColumnMapping | None = None,
    progress: Progress | None = None,
    topic_map: Mapping[str, str] | None = None,
    at_imu_point: Collection[str] = (),
) -> dict[str, TimeSeries]:
    """Read ``names`` from an MCAP log or a CSV file, told apart by the MCAP magic bytes.

    ``topic_map`` and ``at_imu_point`` apply to MCAP logs
    (:func:`~tractor_ride_ros.verify.mcap_input.read_mcap_signals`), ``mapping`` to CSV files.
    """
    path = Path(path)
    if is_mcap(path):
        if mapping is not None:
            raise VerifyError(f"{path}: is an MCAP log; column mappings apply to CSV inputs only")
        return read_mcap_signals(
            path, names, progress=progress, topic_map=topic_map, at_imu_point=at_imu_point
        )
    return read_csv_signals(path, names, mapping)


def terminal_progress(prog: str, path: Path) -> Progress | None:
    """A progress line for reading ``path`` on a terminal (stderr); None when it is not one."""
    if not sys.stderr.isatty():
        return None

    def show(count: int) -> None:
        sys.stderr.write(f"\r{prog}: {path.name}: {count} messages read")
        sys.stderr.flush()

    return show


def _topic_map(args: argparse.Namespace, role: str) -> dict[str, str] | None:
    """The topic map of the ``role`` log: ``--topic-map``, then ``--<role>-topic-map`` over it.

    None for a CSV input (``--topic-map`` applies to MCAP logs; a role's own map is refused).
    """
    own = getattr(args, f"{role}_topic_map")
    path = getattr(args, role)
    if not is_mcap(path):
        if own:
            raise VerifyError(f"{path}: is not an MCAP log; --{role}-topic-map applies to logs")
        return None
    common = parse_topic_map(args.topic_map, "--topic-map")
    return {**common, **parse_topic_map(own, f"--{role}-topic-map")}


@dataclass(frozen=True)
class _Input:
    """One input as ``run`` reads it: path, mappings, and what the evaluation needs of it."""

    role: str
    path: Path
    mapping: ColumnMapping | None
    topic_map: dict[str, str] | None
    evaluation_names: tuple[str, ...] = ()
    static_loads: dict[str, float] | None = None
    body_point: str = ""

    @property
    def label(self) -> str:
        """What the run was (``exact, dt 0.001 s``) from a log's metadata; empty if not known."""
        return run_label(self.path) if self.is_log else ""

    @property
    def is_log(self) -> bool:
        """Whether the input is an MCAP log (it has a topic map, empty or not)."""
        return self.topic_map is not None


def _input(args: argparse.Namespace, role: str) -> _Input:
    path, mapping, topics = getattr(args, role), _mapping(args, role), _topic_map(args, role)
    if not args.metrics:
        return _Input(role, path, mapping, topics)
    if topics is None:  # a CSV file: the signals it has columns for, loads against their means
        wanted = evaluation_signals(default_vehicle_naming())
        if mapping is not None:
            wanted += [k for k in mapping.columns if k.startswith(TIRE_LOAD_PREFIX)]
        names = available_signals(path, dict.fromkeys(wanted), mapping)
        return _Input(role, path, mapping, topics, tuple(names), None, "point the file gives")
    naming, vehicle = log_vehicle(path, topic_map=topics)
    run = run_settings(path)
    point = (
        f"IMU point ({', '.join(f'{c:g}' for c in run.imu_point)}) m from the CG"
        if run is not None
        else "IMU (its log does not say where)"
    )
    wanted = evaluation_signals(naming)
    return _Input(role, path, mapping, topics, tuple(wanted), static_loads(vehicle), point)


def _evaluate(
    inputs: dict[str, _Input], series: dict[str, dict[str, TimeSeries]], verification: Verification
) -> EvaluationComparison:
    """The ride evaluation of both inputs over the window every compared signal covers."""
    pairs = [metrics.pair for metrics in verification.signals]
    window = shared_window([p.start for p in pairs], [p.end for p in pairs])
    runs: dict[str, RunEvaluation] = {}
    for role, item in inputs.items():
        runs[role] = evaluate_run(
            {name: series[role][name] for name in item.evaluation_names},
            window,
            time_offset=verification.time_offset if role == "candidate" else 0.0,
            loads=item.static_loads,
            body_point=item.body_point,
            source=str(item.path),
        )
    return EvaluationComparison(runs["reference"], runs["candidate"], window)


def run(args: argparse.Namespace) -> int:
    """Verify with parsed arguments; 0 pass, 1 fail. Raises :class:`VerifyError` on bad input."""
    names = signal_names(args.signals)
    window = (args.window[0], args.window[1]) if args.window is not None else None
    if window is not None and not window[0] < window[1]:
        raise VerifyError(f"--window: START must be before END, got {window[0]:g} {window[1]:g}")
    criteria = Criteria(args.threshold, args.nrmse_threshold, args.min_correlation)
    files = _inputs(args)
    check_outputs(_outputs(args, names), overwrite=args.overwrite, inputs=files)
    inputs = {role: _input(args, role) for role in ("reference", "candidate")}
    series = {}
    for role, item in inputs.items():
        progress = terminal_progress(PROG, item.path)
        wanted = list(dict.fromkeys([*names, *item.evaluation_names]))
        series[role] = read_signals(
            item.path,
            wanted,
            mapping=item.mapping,
            progress=progress,
            topic_map=item.topic_map,
            at_imu_point=set(item.evaluation_names) - set(names),
        )
        if progress is not None:
            sys.stderr.write("\n")
    verification = verify_series(
        series["reference"],
        series["candidate"],
        names,
        criteria=criteria,
        time_offset=args.time_offset,
        window=window,
        min_overlap=args.min_overlap,
        labels=(inputs["reference"].label, inputs["candidate"].label),
    )
    if args.metrics:
        verification = replace(verification, evaluation=_evaluate(inputs, series, verification))
    print(format_table(verification))
    options = {"overwrite": args.overwrite, "inputs": files}
    if args.json is not None:
        write_json(verification, args.json, **options)
    plots = write_plots(verification, args.plots, **options) if args.plots is not None else None
    if args.report is not None:
        write_markdown(verification, args.report, plots, **options)
    return ExitStatus.OK if verification.passed else ExitStatus.FAILED


def run_command(prog: str, work: Callable[[], int]) -> int:
    """Run ``work`` as the command ``prog``; its status, or 2 for bad input (its message).

    A warning (a truncated log, read more than once) is printed once, as one line without a
    source location; a :class:`VerifyError` as ``<prog>: error: <message>``.
    """
    shown: set[str] = set()

    def show_once(message: Any, *_: Any, **__: Any) -> None:
        if str(message) not in shown:
            shown.add(str(message))
            sys.stderr.write(f"{prog}: warning: {message}\n")

    with warnings.catch_warnings():
        warnings.simplefilter("always", LogTruncatedWarning)
        warnings.showwarning = show_once
        try:
            return work()
        except VerifyError as error:
            print(f"{prog}: error: {error}", file=sys.stderr)
            return ExitStatus.BAD_INPUT


def parse_args(parser: argparse.ArgumentParser, argv: Sequence[str] | None) -> Any:
    """Parsed arguments, or the exit status argparse chose (2 for bad usage, 0 for --help)."""
    try:
        return parser.parse_args(argv)
    except SystemExit as exit_:
        return exit_.code if isinstance(exit_.code, int) else ExitStatus.BAD_INPUT


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ride_verify``; returns the exit status."""
    args = parse_args(build_parser(), argv)
    if isinstance(args, int):
        return args
    return run_command(PROG, lambda: run(args))


if __name__ == "__main__":
    sys.exit(main())
