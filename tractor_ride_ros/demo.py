"""``ride_demo``: the paper's story end to end, from two ``sim_node`` runs to ``ride_verify``.

1. ``sim_node`` runs the built-in paper scenario (``docs/model.md``, Scenarios) as a ROS 2
   process, as fast as it can, with the paper's setting (Heun, 0.01 s, every tire kept on the
   road), and records an MCAP log.
2. A second ``sim_node`` run records a high-fidelity reference of the same scenario: the exact
   discretization at 0.001 s.
3. The verifier compares them like the paper's Table 2 (reference: the exact run, candidate:
   the Heun run) and writes JSON, a Markdown report and one plot per signal (like the paper's
   Figures 6–8).
4. The paper's reported values are printed beside this run's: its Table 2 RMS values (whose
   units the paper does not state), the peaks from its text, and its percentage formula
   applied to its own Table 2 as a check.

``--vehicle tractor_semitrailer`` tells the same story for the tractor–semitrailer
(``config/tractor_semitrailer.yaml``): the same two runs of the combination, verified on both
units' Table 2 signals and the fifth-wheel load. The paper has no combination, so its values are
printed for the tractor alone only.

Both children get a private ROS graph: their own ``ROS_DOMAIN_ID``,
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and ``ROS_LOG_DIR`` inside the output folder; the
rest of the environment passes unchanged (the rclpy wheels need ``LD_LIBRARY_PATH``).

Exit status: the verifier's (0 pass, 1 fail, 2 bad input); 2 also when a run fails or leaves
no log.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from tractor_ride_ros.executables import ExecutableNotFoundError, package_executable
from tractor_ride_ros.model import default_config_dir
from tractor_ride_ros.ros.domain import DomainError, lease_domain, parse_domain_id
from tractor_ride_ros.verify import (
    DEFAULT_SIGNALS,
    SIGNALS,
    Verification,
    VerifyError,
    format_table,
    percentage_difference,
    read_signals,
    run_label,
    verify_series,
    write_json,
    write_markdown,
    write_plots,
)
from tractor_ride_ros.verify.report import columns

PROG = "ride_demo"
DEFAULT_OUTPUT = Path("out") / "demo"
TRACTOR = "tractor_3axle"
COMBINATION = "tractor_semitrailer"
VEHICLES = (TRACTOR, COMBINATION)
"""The vehicles of the package's ``config/`` folder the demo runs, by file name."""
COMBINATION_SIGNALS = (
    "semitrailer_roll",
    "semitrailer_pitch",
    "semitrailer_vertical_acceleration",
    "fifth_wheel_load",
)
"""What the combination adds to the paper's three signals (the tractor's)."""
RUN_TIMEOUT_S = 300.0
EXIT_BAD_INPUT = 2


@dataclass(frozen=True)
class Run:
    """One ``sim_node`` run of the paper scenario: its log's file name and its parameters."""

    title: str
    log_name: str
    parameters: tuple[str, ...]


CANDIDATE = Run("the paper's setting: Heun, dt 0.01 s", "paper_heun.mcap", ())
REFERENCE = Run(
    "high-fidelity reference: exact discretization, dt 0.001 s",
    "paper_exact_fine.mcap",
    ("integrator:=exact", "dt:=0.001"),
)
COMMON_PARAMETERS = ("realtime:=false", "duration:=10.0")


@dataclass(frozen=True)
class PaperSignal:
    """What the paper reports for one signal (peaks in the signal's display unit)."""

    name: str
    rms_proposed: float  # Table 2, "Proposed Model"; unit not stated
    rms_trucksim: float  # Table 2, "TruckSim"; unit not stated
    percent: float  # Table 2, "Percentage Difference (%)", as printed
    peak: float  # peak magnitude of the proposed model, from the text
    peak_trucksim: float | None  # TruckSim's peak magnitude, where the text gives it


PAPER = (
    PaperSignal("roll", 0.0231, 0.0239, 3.35, 3.4, None),
    PaperSignal("pitch", 0.1125, 0.1176, 4.34, 0.88, 1.03),
    PaperSignal("vertical_acceleration", 0.1176, 0.1227, 4.16, 11.5, 14.3),
)


@dataclass(frozen=True)
class Outputs:
    """Where the demo writes; these files in the output folder are replaced on every run."""

    folder: Path

    def log(self, run: Run) -> Path:
        """The MCAP log of ``run``."""
        return self.folder / run.log_name

    @property
    def plots(self) -> Path:
        """Folder of the PNG plots, one per signal."""
        return self.folder / "plots"

    @property
    def json(self) -> Path:
        """The verifier's JSON results."""
        return self.folder / "verification.json"

    @property
    def report(self) -> Path:
        """The verifier's Markdown report, linking the plots."""
        return self.folder / "report.md"

    @property
    def ros_log(self) -> Path:
        """``ROS_LOG_DIR`` of the children."""
        return self.folder / "ros_log"


class DemoError(RuntimeError):
    """A step of the demo could not run; the message says which and why."""


def _domain_id(text: str) -> int:
    try:
        return parse_domain_id(text, "the id")
    except DomainError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def build_parser() -> argparse.ArgumentParser:
    """Build the command-line parser of ``ride_demo``."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Run the paper scenario through sim_node twice (Heun 0.01 s; exact 0.001 s "
        "as the\nreference), compare the logs with ride_verify and print the result beside the "
        "paper's\nreported values.",
        epilog="The demo's own files in the output folder (the two logs, verification.json,\n"
        "report.md, plots/*.png) are replaced on every run; other files are left alone.\n\n"
        "examples:\n"
        "  ride_demo\n"
        "  ride_demo --vehicle tractor_semitrailer --output /tmp/combination\n"
        "  ride_demo --domain-id 42\n"
        "  ROS_DOMAIN_ID=42 ride_demo\n\n"
        "exit status: 0 pass, 1 fail, 2 bad input or a failed run",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--output",
        type=Path,
        metavar="DIR",
        help=f"output folder, created if missing (default: {DEFAULT_OUTPUT}, "
        f"{DEFAULT_OUTPUT}_{COMBINATION} for the combination)",
    )
    parser.add_argument(
        "--vehicle",
        choices=VEHICLES,
        default=TRACTOR,
        help="the package's vehicle to run: the paper's Table 1 tractor (default) or the "
        "tractor-semitrailer; its output folder defaults to out/demo_<vehicle> for the latter",
    )
    parser.add_argument(
        "--domain-id",
        type=_domain_id,
        metavar="ID",
        help="ROS_DOMAIN_ID of the runs, 0 to 232 (default: the caller's ROS_DOMAIN_ID if "
        "set, else a free id leased on this host, 1 to 101)",
    )
    return parser


def ros_environment(domain_id: int, log_dir: Path) -> dict[str, str]:
    """The environment of this process with a private ROS graph on this host."""
    env = dict(os.environ)
    env.update(
        ROS_DOMAIN_ID=str(domain_id),
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
        ROS_LOG_DIR=str(log_dir),
    )
    return env


def vehicle_file(vehicle: str) -> Path:
    """The package's file of ``vehicle`` (one of :data:`VEHICLES`)."""
    return default_config_dir() / f"{vehicle}.yaml"


def sim_node_command(executable: str, run: Run, log: Path, vehicle: str = TRACTOR) -> list[str]:
    """The command line of ``run`` of ``vehicle``, recording to ``log``."""
    command = [executable, "--ros-args"]
    parameters = [*COMMON_PARAMETERS, *run.parameters, f"bag_path:={log}"]
    if vehicle != TRACTOR:
        parameters.append(f"vehicle_file:={vehicle_file(vehicle)}")
    for parameter in parameters:
        command += ["-p", parameter]
    return command


def record_run(
    run: Run, log: Path, executable: str, env: dict[str, str], vehicle: str = TRACTOR
) -> float:
    """Run ``sim_node`` for ``run`` (its log lines go to this terminal); the wall time (s)."""
    log.unlink(missing_ok=True)  # sim_node never overwrites a log
    started = time.perf_counter()
    command = sim_node_command(executable, run, log, vehicle)
    try:
        result = subprocess.run(command, env=env, timeout=RUN_TIMEOUT_S, check=False)
    except subprocess.TimeoutExpired:
        raise DemoError(f"sim_node ({run.title}) did not finish in {RUN_TIMEOUT_S:g} s") from None
    if result.returncode != 0:
        raise DemoError(f"sim_node ({run.title}) exited with status {result.returncode}")
    if not log.is_file():
        raise DemoError(f"sim_node ({run.title}) finished but wrote no log at {log}")
    return time.perf_counter() - started


def demo_signals(vehicle: str) -> list[str]:
    """The signals the demo verifies: the paper's three, and the combination's own."""
    extra = COMBINATION_SIGNALS if vehicle == COMBINATION else ()
    return [*DEFAULT_SIGNALS, *extra]


def verify(outputs: Outputs, vehicle: str = TRACTOR) -> Verification:
    """Compare the two logs and write the verifier's JSON, plots and report."""
    names = demo_signals(vehicle)
    logs = (outputs.log(REFERENCE), outputs.log(CANDIDATE))
    verification = verify_series(
        read_signals(logs[0], names),
        read_signals(logs[1], names),
        names,
        labels=(run_label(logs[0]), run_label(logs[1])),
    )
    write_json(verification, outputs.json, overwrite=True)  # the demo's folder: its own files
    plots = write_plots(verification, outputs.plots, overwrite=True)
    write_markdown(verification, outputs.report, plots, overwrite=True)
    return verification


def paper_comparison(verification: Verification) -> str:
    """The paper's Table 2, its peaks and the check of its formula, beside this run's values."""
    metrics = {item.name: item for item in verification.signals}
    rms_rows, peak_rows, checks = [], [], []
    for paper in PAPER:
        signal, ours = SIGNALS[paper.name], metrics[paper.name]
        scale, unit = signal.display_scale, signal.display_unit
        percent = ours.percentage_difference
        rms_rows.append(
            [
                signal.label,
                unit,
                f"{paper.rms_proposed:.4f}",
                f"{paper.rms_trucksim:.4f}",
                f"{paper.percent:.2f}",
                f"{ours.rms_reference * scale:.4f}",
                f"{ours.rms_candidate * scale:.4f}",
                "undefined" if percent is None else f"{percent:.2f}",
            ]
        )
        peak_rows.append(
            [
                signal.label,
                unit,
                f"{paper.peak:g}",
                "not given" if paper.peak_trucksim is None else f"{paper.peak_trucksim:g}",
                f"{ours.peak_reference * scale:.3f} at {ours.peak_reference_time:.2f}",
                f"{ours.peak_candidate * scale:.3f} at {ours.peak_candidate_time:.2f}",
            ]
        )
        check = percentage_difference(paper.rms_trucksim, paper.rms_proposed)
        checks.append(
            f"  {signal.label}: |{paper.rms_trucksim} - {paper.rms_proposed}| / "
            f"{paper.rms_trucksim} x 100 = {check:.2f} % (Table 2 prints {paper.percent:.2f} %)"
        )
    paper_headers = ["Response", "Unit", "Paper: model", "Paper: TruckSim"]
    rms_headers = [*paper_headers, "Paper (%)", "Ref.", "Cand.", "Diff. (%)"]
    peak_headers = [*paper_headers, "Ref. (at s)", "Cand. (at s)"]
    return "\n".join(
        [
            "RMS values: the paper's Table 2 (the paper does not state their units) beside this",
            "run's (reference: exact 0.001 s, candidate: Heun 0.01 s; in the unit shown):",
            "",
            *columns(rms_headers, rms_rows),
            "",
            "Peak magnitudes from the paper's text beside this run's signed peaks:",
            "",
            *columns(peak_headers, peak_rows),
            "",
            "Check: the paper's formula |RMS_TruckSim - RMS_Proposed| / RMS_TruckSim x 100",
            "on its own Table 2 values:",
            *checks,
        ]
    )


def written(outputs: Outputs, verification: Verification) -> str:
    """Where the demo wrote its files."""
    plots = [str(outputs.plots / f"{item.name}.png") for item in verification.signals]
    lines = ["Written:", f"  logs (MCAP):          {outputs.log(CANDIDATE)}"]
    lines.append(f"                        {outputs.log(REFERENCE)}")
    lines.append(f"  plots (Figures 6-8):  {plots[0]}")
    lines += [f"                        {path}" for path in plots[1:]]
    lines += [
        f"  report (Markdown):    {outputs.report}",
        f"  results (JSON):       {outputs.json}",
        f"  sim_node's ROS logs:  {outputs.ros_log}",
    ]
    return "\n".join(lines)


def demo(outputs: Outputs, domain_id: int, vehicle: str = TRACTOR) -> int:
    """Run, verify and print; the verifier's exit status."""
    started = time.perf_counter()
    try:
        outputs.ros_log.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise DemoError(f"{outputs.folder}: cannot create: {error.strerror or error}") from None
    executable = package_executable("sim_node")
    env = ros_environment(domain_id, outputs.ros_log)
    who = "the tractor-semitrailer" if vehicle == COMBINATION else "the Table 1 tractor"
    print(
        "The paper scenario (90 km/h, the right-side tires over a 10 cm bump, 10 s) with "
        f"{who} ({vehicle_file(vehicle).name}) through sim_node, ROS_DOMAIN_ID {domain_id}, "
        "discovery on this host only.\n"
    )
    for step, run in enumerate((CANDIDATE, REFERENCE), start=1):
        log = outputs.log(run)
        print(f"[{step}/3] sim_node, {run.title} -> {log}", flush=True)
        print(f"      done in {record_run(run, log, executable, env, vehicle):.1f} s\n")
    print("[3/3] ride_verify: reference = the exact run, candidate = the Heun run\n")
    verification = verify(outputs, vehicle)
    print(format_table(verification))
    print()
    if vehicle == TRACTOR:
        print(paper_comparison(verification))
    else:
        print(
            "The paper models the tractor alone: its Table 2 and peaks are not this vehicle's "
            "(ride_demo without --vehicle prints them beside the tractor's)."
        )
    print()
    print(written(outputs, verification))
    status = 0 if verification.passed else 1
    print(
        f"\nVerdict {'PASS' if verification.passed else 'FAIL'}, exit status {status}; "
        f"the demo took {time.perf_counter() - started:.1f} s."
    )
    return status


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ride_demo``; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:
        return exit_.code if isinstance(exit_.code, int) else EXIT_BAD_INPUT
    try:
        output = args.output or (
            DEFAULT_OUTPUT
            if args.vehicle == TRACTOR
            else DEFAULT_OUTPUT.with_name(f"{DEFAULT_OUTPUT.name}_{args.vehicle}")
        )
        if args.domain_id is not None:
            return demo(Outputs(output), args.domain_id, args.vehicle)
        with lease_domain() as lease:
            return demo(Outputs(output), lease.domain_id, args.vehicle)
    except (DemoError, VerifyError, DomainError, ExecutableNotFoundError) as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
