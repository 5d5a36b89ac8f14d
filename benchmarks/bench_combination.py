"""The tractor–semitrailer beside the tractor alone in ``sim_node``: CPU, lost steps, speed.

    .venv/bin/python benchmarks/bench_combination.py [--seconds 60] [--free-runs 3]

Runs in a private DDS domain (leased, discovery on this host). Three measures, each taken side
by side so that both vehicles meet the same machine:

1. Real time at 100 Hz: two ``sim_node`` processes, the tractor alone (namespace ``/tractor``)
   and the combination (``/combination``, ``vehicle_file`` the package's
   ``tractor_semitrailer.yaml``), run at the same time for ``--seconds`` s with the paper
   scenario, recording on (to a temporary folder). A subscriber in this process counts each
   node's ``body_pose`` states and the gaps in their stamps (a lost step), ``/proc/<pid>/stat``
   gives each process's CPU over the measured window, and each node's own overrun count is read
   from its last line.
2. Without real time, recording on: 60 s simulated (6001 states), the two vehicles alternating,
   ``--free-runs`` runs each; steps/s from the node's own report (its steps over its wall time).
3. One step in process (no ROS graph): the model's step and the encoding of every message of
   the step (``VehicleEncoder``: published, recorded, markers at their 10 Hz), mean over
   3000 steps of the paper road with lift-off, median of 5 rounds, alternating the vehicles.

Figures are medians; the machine is shared, so they are upper bounds.
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped
from rclpy.executors import SingleThreadedExecutor

from tractor_ride_ros.interface import VehicleEncoder
from tractor_ride_ros.model import (
    RideSystem,
    Stepper,
    default_config_dir,
    load_combination,
    load_scenario,
)
from tractor_ride_ros.ros.domain import lease_domain
from tractor_ride_ros.ros.qos import STATE_QOS

SIM_NODE = str(Path(sys.executable).parent / "sim_node")
DT = 0.01
VEHICLES = {"tractor": "tractor_3axle.yaml", "combination": "tractor_semitrailer.yaml"}


def cpu_seconds(pid: int) -> float:
    """CPU time (utime + stime) of a process (s)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def vehicle_parameter(name: str) -> list[str]:
    return ["-p", f"vehicle_file:={default_config_dir() / VEHICLES[name]}"]


def real_time(seconds: float, env: dict[str, str], folder: Path) -> None:
    processes = {
        name: subprocess.Popen(
            [
                SIM_NODE,
                "--ros-args",
                "-r",
                f"__ns:=/{name}",
                *vehicle_parameter(name),
                "-p",
                f"bag_path:={folder / f'realtime_{name}.mcap'}",
            ],
            env=env,
            stderr=subprocess.PIPE,
            text=True,
        )
        for name in VEHICLES
    }
    rclpy.init()
    node = rclpy.create_node("bench_combination")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    stamps: dict[str, list[int]] = {name: [] for name in VEHICLES}
    topics = {"tractor": "/tractor/body_pose", "combination": "/combination/body_pose"}
    for name, topic in topics.items():
        node.create_subscription(
            PoseStamped,
            topic,
            lambda m, n=name: stamps[n].append(
                m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
            ),
            STATE_QOS,
        )
    trailer: list[int] = []
    node.create_subscription(
        PoseStamped,
        "/combination/semitrailer/body_pose",
        lambda m: trailer.append(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec),
        STATE_QOS,
    )
    deadline = time.monotonic() + 60
    while not all(len(s) > 100 for s in stamps.values()) and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    first = {name: len(s) for name, s in stamps.items()}
    trailer_first = len(trailer)
    cpu0 = {name: cpu_seconds(p.pid) for name, p in processes.items()}
    started = time.monotonic()
    while time.monotonic() - started < seconds:
        executor.spin_once(timeout_sec=0.01)
    elapsed = time.monotonic() - started
    cpu = {name: cpu_seconds(p.pid) - cpu0[name] for name, p in processes.items()}
    for process in processes.values():
        process.send_signal(signal.SIGINT)
    logs = {name: p.communicate(timeout=30)[1] or "" for name, p in processes.items()}
    node.destroy_node()
    rclpy.try_shutdown()
    print(f"1. real time at 100 Hz, side by side, recording on, {elapsed:.1f} s measured")
    for name in VEHICLES:
        window = np.array(stamps[name][first[name] :], dtype=np.int64)
        span = (window[-1] - window[0]) * 1e-9
        gaps = int(np.sum(np.diff(np.sort(window)) > 1.5 * DT * 1e9))
        overruns = re.findall(r"(\d+) overruns", logs[name])
        print(
            f"   {name:12} CPU {100 * cpu[name] / elapsed:5.1f} % of a core; {window.size} "
            f"states over {span:.2f} s of stamps (due {span / DT + 1:.0f}), {gaps} gaps; "
            f"overruns {overruns[-1] if overruns else '?'}"
        )
    window = np.array(trailer[trailer_first:], dtype=np.int64)
    print(
        f"   semitrailer/body_pose: {window.size} states, "
        f"{int(np.sum(np.diff(np.sort(window)) > 1.5 * DT * 1e9))} gaps"
    )
    print(f"   CPU ratio combination / tractor: {cpu['combination'] / cpu['tractor']:.2f}")


def free_runs(runs: int, env: dict[str, str], folder: Path) -> None:
    rates: dict[str, list[float]] = {name: [] for name in VEHICLES}
    for index in range(runs):
        for name in VEHICLES:
            bag = folder / f"free_{name}_{index}.mcap"
            result = subprocess.run(
                [
                    SIM_NODE,
                    "--ros-args",
                    *vehicle_parameter(name),
                    "-p",
                    "realtime:=false",
                    "-p",
                    "duration:=60.0",
                    "-p",
                    f"bag_path:={bag}",
                ],
                env=env,
                capture_output=True,
                text=True,
                timeout=600,
                check=True,
            )
            found = re.search(r"finished: (\d+) steps .* in ([\d.]+) s", result.stderr)
            if found is None:
                raise RuntimeError(f"sim_node did not report its run: {result.stderr}")
            rates[name].append(int(found.group(1)) / float(found.group(2)))
            bag.unlink()
    print("2. without real time, recording on, 60 s simulated, steps/s (median; runs)")
    for name, values in rates.items():
        runs_text = ", ".join(f"{v:.0f}" for v in values)
        print(f"   {name:12} {statistics.median(values):6.0f}  ({runs_text})")


def in_process(count: int = 3000, rounds: int = 5) -> None:
    config = default_config_dir()
    scenario = load_scenario(config / "scenarios" / "paper_bump.yaml")
    figures: dict[str, dict[str, list[float]]] = {name: {} for name in VEHICLES}
    for _ in range(rounds):
        for name, file in VEHICLES.items():
            vehicle = load_combination(config / file)
            stepper = Stepper.for_scenario(
                RideSystem(vehicle), scenario, integrator="exact", dt=DT, tire_liftoff=True
            )
            encoder = VehicleEncoder(vehicle.units[0].vehicle if name == "tractor" else vehicle)
            model = encode = 0.0
            for k in range(count):
                t0 = time.process_time()
                outputs = stepper.step()
                t1 = time.process_time()
                state = encoder.stepper_state(stepper, outputs, k * 10_000_000)
                encoder.encode_step(state, marker_steps=10)
                t2 = time.process_time()
                model, encode = model + t1 - t0, encode + t2 - t1
            for part, total in (("model step", model), ("encoding", encode)):
                figures[name].setdefault(part, []).append(1e6 * total / count)
    print(f"3. one step in process, CPU µs (mean of {count} steps, median of {rounds} rounds)")
    for name, parts in figures.items():
        text = ", ".join(f"{part} {statistics.median(v):.1f}" for part, v in parts.items())
        print(f"   {name:12} {text}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="real-time run length (s)")
    parser.add_argument("--free-runs", type=int, default=3, help="runs without real time, each")
    args = parser.parse_args()
    print(f"cores: {os.cpu_count()}; load average at start: {os.getloadavg()[0]:.2f}")
    with lease_domain() as lease, tempfile.TemporaryDirectory(prefix="bench_combo_") as folder:
        env = dict(os.environ)
        env.update(
            ROS_DOMAIN_ID=str(lease.domain_id),
            ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
            ROS_LOG_DIR=str(Path(folder) / "ros_log"),
            OPENBLAS_NUM_THREADS="1",
        )
        os.environ.update(env)
        in_process()
        real_time(args.seconds, env, Path(folder))
        free_runs(args.free_runs, env, Path(folder))
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
