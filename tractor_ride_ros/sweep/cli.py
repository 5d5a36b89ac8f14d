"""``ride_sweep SPEC.yaml``: a parameter sweep of the ride model, on Dask, into one Parquet table.

Exit status 0 when the table is written, 2 for bad input (the spec entry, file, scheduler or
output at fault is named on standard error), 1 when a run fails otherwise, 130 when
interrupted (finished chunks are kept: the same command resumes).
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager, nullcontext
from pathlib import Path
from types import FrameType
from typing import Any

from tractor_ride_ros.log import LogError
from tractor_ride_ros.model import ModelError
from tractor_ride_ros.sweep.engine import dask_client
from tractor_ride_ros.sweep.errors import EngineError, SweepError
from tractor_ride_ros.sweep.runner import DEFAULT_CHUNK_SIZE, run_sweep
from tractor_ride_ros.sweep.spec import load_spec
from tractor_ride_ros.sweep.store import chunk_folder

PROG = "ride_sweep"
EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


def parser() -> argparse.ArgumentParser:
    """The command line."""
    parse = argparse.ArgumentParser(
        prog=PROG,
        description="Run a sweep spec (docs/sweeps.md) and write one Parquet table, a row per\n"
        "case, with MCAP logs of the cases it names and its plots beside it.",
        epilog="examples:\n"
        "  ride_sweep config/sweeps/tractor_speed_iso_class.yaml\n"
        "  ride_sweep config/sweeps/tractor_monte_carlo.yaml --output mc.parquet --workers 2\n"
        "  ride_sweep spec.yaml --scheduler tcp://10.0.0.5:8786\n"
        "  ride_sweep spec.yaml --in-process --overwrite\n\n"
        "exit status: 0 written, 1 a run, the file system or the local engine failed,\n"
        "2 bad input (spec, options, an unreachable --scheduler), 130 interrupted (finished\n"
        "chunks are kept: the same command resumes)",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parse.add_argument("spec", type=Path, help="sweep spec (YAML)")
    parse.add_argument(
        "--output",
        type=Path,
        help="Parquet table to write (default: sweeps/<spec name>.parquet); its chunks, logs "
        "and plots go beside it",
    )
    engine = parse.add_mutually_exclusive_group()
    engine.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="run on this existing dask.distributed scheduler (default: a LocalCluster here)",
    )
    engine.add_argument(
        "--in-process", action="store_true", help="run every chunk in this process, no Dask"
    )
    parse.add_argument(
        "--workers", type=int, help="LocalCluster worker processes (default: one per core)"
    )
    parse.add_argument(
        "--chunk-size",
        type=int,
        default=DEFAULT_CHUNK_SIZE,
        help=f"cases per task and per simulate_batch call (default {DEFAULT_CHUNK_SIZE}); "
        "results do not depend on it",
    )
    parse.add_argument(
        "--overwrite", action="store_true", help="replace an existing table, logs and plots"
    )
    return parse


@contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM ends the sweep as Ctrl-C does, keeping its finished chunks."""

    def interrupt(signum: int, frame: FrameType | None) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class _Bar:
    """A progress bar on a terminal (tqdm on standard error); nothing when output is not one."""

    def __init__(self) -> None:
        self.shown = sys.stdout.isatty() and sys.stderr.isatty()
        self._bar: Any = None

    def start(self, kept: int, remaining: int) -> None:
        if kept:
            print(f"{PROG}: resuming: {kept} cases kept from finished chunks, {remaining} to run")
        if self.shown:
            from tqdm import tqdm

            self._bar = tqdm(total=remaining, unit="case", file=sys.stderr, dynamic_ncols=True)

    def update(self, cases: int) -> None:
        if self._bar is not None:
            self._bar.update(cases)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; the exit status."""
    args = parser().parse_args(argv)
    if args.workers is not None and args.workers < 1:
        return _refuse(f"--workers must be at least 1, got {args.workers}")
    if args.chunk_size < 1:
        return _refuse(f"--chunk-size must be at least 1, got {args.chunk_size}")
    try:
        spec = load_spec(args.spec)
    except (SweepError, ModelError) as error:
        return _refuse(str(error))
    output = args.output or Path("sweeps") / f"{spec.name}.parquet"
    bar = _Bar()
    try:
        with _terminate_as_interrupt():
            engine = (
                nullcontext(None)
                if args.in_process
                else dask_client(args.scheduler, workers=args.workers)
            )
            with engine as client:
                outcome = run_sweep(
                    spec,
                    output,
                    client=client,
                    chunk_size=args.chunk_size,
                    overwrite=args.overwrite,
                    progress=bar.update,
                    on_start=bar.start,
                )
    except KeyboardInterrupt:
        bar.close()
        print(
            f"{PROG}: interrupted; finished chunks are kept in {chunk_folder(output)}: run the "
            "same command again to resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    except EngineError as error:
        bar.close()
        return _refuse(str(error), EXIT_BAD_INPUT if args.scheduler else EXIT_FAILED)
    except (SweepError, ModelError) as error:
        bar.close()
        return _refuse(str(error))
    except (OSError, LogError) as error:
        bar.close()
        return _refuse(str(error), EXIT_FAILED)
    bar.close()
    print(
        f"{PROG}: {outcome.output}: {spec.cases} cases ({outcome.computed_cases} computed now, "
        f"{outcome.kept_cases} kept), {outcome.table.num_columns} columns"
    )
    for path in [*outcome.logs, *outcome.plots]:
        print(f"{PROG}: wrote {path}")
    return EXIT_OK


def _refuse(message: str, status: int = EXIT_BAD_INPUT) -> int:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
