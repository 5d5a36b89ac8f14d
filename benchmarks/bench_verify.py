"""Time and peak memory of ``ride_verify`` on a long synthetic log (default one hour at 100 Hz).

Writes a log with /imu/data, /body_pose and /wheel_states for every step (three messages per
step), then runs ``ride_verify LOG LOG`` in a child process, once with the default signals and
once with every signal, and prints wall time and the child's peak resident memory.

    python benchmarks/bench_verify.py [--steps 360000] [--keep DIR]
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.verify.builders import write_ride_log
from tractor_ride_ros.verify.signals import SIGNALS


def build_log(path: Path, steps: int) -> float:
    t = np.arange(steps) * 0.01
    roll = 0.05 * np.sin(2 * np.pi * 0.7 * t)
    pitch = 0.01 * np.sin(2 * np.pi * 1.3 * t)
    vertical = 2.0 * np.sin(2 * np.pi * 2.1 * t)
    loads = 16_000.0 + 2_000.0 * np.sin(np.outer(t, np.arange(1, 7)))
    start = time.perf_counter()
    write_ride_log(path, t, roll=roll, pitch=pitch, vertical=vertical, loads=loads)
    return time.perf_counter() - start


def run_verify(log: Path, signals: str) -> tuple[float, int, float]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    code = "import sys; from tractor_ride_ros.verify.cli import main; sys.exit(main(sys.argv[1:]))"
    start = time.perf_counter()
    result = subprocess.run(
        [sys.executable, "-c", code, str(log), str(log), "--signals", signals],
        capture_output=True,
        text=True,
        check=False,
    )
    elapsed = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    if result.returncode != 0:
        sys.stderr.write(result.stdout + result.stderr)
    return elapsed, result.returncode, max(peak, before) / 1024.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=360_000)
    parser.add_argument("--keep", type=Path, help="folder for the log (kept)")
    args = parser.parse_args()
    folder = args.keep or Path(tempfile.mkdtemp(prefix="bench_verify_"))
    folder.mkdir(parents=True, exist_ok=True)
    log = folder / f"synthetic_{args.steps}.mcap"
    if not log.exists():
        seconds = build_log(log, args.steps)
        size = log.stat().st_size / 2**20
        print(f"wrote {3 * args.steps} messages in {seconds:.1f} s ({size:.1f} MiB)")
    for label, signals in (
        ("default signals", "roll,pitch,vertical_acceleration"),
        ("every signal", ",".join(SIGNALS)),
    ):
        elapsed, status, peak_mb = run_verify(log, signals)
        print(f"{label}: {elapsed:.1f} s, exit {status}, peak RSS {peak_mb:.0f} MB (max so far)")


if __name__ == "__main__":
    main()
