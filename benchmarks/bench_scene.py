"""What the viewer's messages cost per step: encoding CPU, bytes, and the log of a real run.

    .venv/bin/python benchmarks/bench_scene.py [--rounds 7] [--steps 20000]

1. Encoding, µs of CPU time per step (``time.process_time``, mean over ``--steps`` steps of the
   paper run in each round, median over ``--rounds``): the five messages a step had before
   (clock, pose, IMU, wheel states, road under wheels) beside each new one (``wheel_loads``,
   ``load_transfer``, ``odom``, ``/tf`` every step; ``markers`` per message and per step at the
   default ``marker_period`` of 0.1 s, one message every 10 steps), in the same process.
2. Bytes per step of each new message (CDR, before the log's zstd).
3. A real ``sim_node`` run of 60 s simulated without real time, ``marker_period`` 0.1 and 0 in
   turn (private DDS domain, logs in a temporary folder): steps per second from its
   ``finished:`` line and the log's size per simulated hour.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from tractor_ride_ros.interface import (
    SceneEncoder,
    StepEncoder,
    WheelLoadsEncoder,
    default_vehicle_naming,
)
from tractor_ride_ros.model import (
    RideOutputs,
    RideSystem,
    Stepper,
    default_config_dir,
    load_scenario,
    load_vehicle,
)
from tractor_ride_ros.ros.domain import lease_domain

MARKER_STEPS = 10  # marker_period 0.1 s at dt 0.01 s
SIM_SECONDS = 60.0


def paper_steps(count: int) -> tuple[Stepper, list[tuple[RideOutputs, float, float]]]:
    """The paper run's outputs, distance and front position at each of ``count`` steps."""
    config = default_config_dir()
    scenario = load_scenario(config / "scenarios" / "paper_bump.yaml")
    stepper = Stepper.for_scenario(
        RideSystem(load_vehicle(config / "tractor_3axle.yaml")),
        scenario,
        integrator="exact",
        tire_liftoff=True,
    )
    steps = []
    for _ in range(count):
        outputs = stepper.step()
        steps.append((outputs, stepper.distance, stepper.position))
    return stepper, steps


def cpu_per_step(encode: Callable[[RideOutputs, float, float, int], object], steps: list) -> float:
    """Mean CPU time (µs) of ``encode`` over ``steps``."""
    start = time.process_time()
    for k, (outputs, distance, front) in enumerate(steps):
        encode(outputs, distance, front, k * 10_000_000)
    return (time.process_time() - start) / len(steps) * 1e6


def encoding(rounds: int, count: int) -> None:
    stepper, steps = paper_steps(count)
    vehicle, naming = stepper.system.vehicle, default_vehicle_naming()
    step = StepEncoder(naming.wheels)
    loads = WheelLoadsEncoder(naming.wheels, naming.axles)
    scene = SceneEncoder(
        vehicle, naming.units[0], odom_frame="odom", imu_frame="imu_link", imu_point=(0, 0, 0)
    )
    road = stepper.road

    def before(o: RideOutputs, d: float, f: float, t: int) -> None:
        step.clock(t), step.pose(o, d, t), step.imu(o, t), step.wheel_states(o, t)
        step.road_under_wheels(o)

    cases: dict[str, Callable[[RideOutputs, float, float, int], object]] = {
        "the five messages a step had before": before,
        "wheel_loads": lambda o, d, f, t: loads.wheel_loads(o),
        "load_transfer": lambda o, d, f, t: loads.load_transfer(o),
        "odom": lambda o, d, f, t: scene.odom(o, d, 25.0, t),
        "/tf": lambda o, d, f, t: scene.tf(o, d, t),
        "markers (one message)": lambda o, d, f, t: scene.markers(o, d, f, road, t),
    }
    figures: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(rounds):
        for name, encode in cases.items():
            figures[name].append(cpu_per_step(encode, steps))
    medians = {name: statistics.median(values) for name, values in figures.items()}
    medians["markers per step at marker_period 0.1 s"] = (
        medians["markers (one message)"] / MARKER_STEPS
    )
    added = sum(medians[n] for n in ("wheel_loads", "load_transfer", "odom", "/tf"))
    medians["added per step (new topics, markers at 0.1 s)"] = (
        added + medians["markers per step at marker_period 0.1 s"]
    )
    print(f"encoding, CPU µs per step (median of {rounds} rounds of {count} steps):")
    for name, value in medians.items():
        print(f"  {name:48s} {value:8.2f}")
    outputs, distance, front = steps[len(steps) // 2]
    sizes = {
        "wheel_loads": loads.wheel_loads(outputs),
        "load_transfer": loads.load_transfer(outputs),
        "odom": scene.odom(outputs, distance, 25.0, 0),
        "/tf": scene.tf(outputs, distance, 0),
        "markers": scene.markers(outputs, distance, front, road, 0),
    }
    print("bytes per message (CDR):")
    for name, data in sizes.items():
        print(f"  {name:48s} {len(data):8d}")


def sim_run(folder: Path, marker_period: float, domain_id: int) -> tuple[float, float]:
    """Steps per second and log MB per simulated hour of a ``sim_node`` run."""
    log = folder / f"run_{marker_period}.mcap"
    log.unlink(missing_ok=True)
    env = {
        **os.environ,
        "ROS_DOMAIN_ID": str(domain_id),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
        "ROS_LOG_DIR": str(folder / "ros_log"),
    }
    command = [str(Path(sys.executable).parent / "sim_node"), "--ros-args"]
    for param in (
        "realtime:=false",
        f"duration:={SIM_SECONDS}",
        f"marker_period:={marker_period}",
        f"bag_path:={log}",
    ):
        command += ["-p", param]
    done = subprocess.run(command, env=env, capture_output=True, text=True, check=True)
    match = re.search(r"finished: (\d+) steps \([^)]*\) in ([\d.]+) s", done.stderr)
    if match is None:
        raise RuntimeError(f"no finished: line in {done.stderr}")
    steps_per_s = int(match.group(1)) / float(match.group(2))
    return steps_per_s, log.stat().st_size / 1e6 * 3600.0 / SIM_SECONDS


def real_runs(rounds: int) -> None:
    results: dict[float, list[tuple[float, float]]] = {0.1: [], 0.0: []}
    with tempfile.TemporaryDirectory() as temp, lease_domain() as lease:
        for _ in range(rounds):
            for period, runs in results.items():
                runs.append(sim_run(Path(temp), period, lease.domain_id))
    print(f"sim_node, {SIM_SECONDS:g} s simulated without real time (median of {rounds}):")
    for period, runs in results.items():
        speed = statistics.median(r[0] for r in runs)
        size = statistics.median(r[1] for r in runs)
        print(f"  marker_period {period:3g} s: {speed:8.0f} steps/s, {size:6.1f} MB per hour")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--sim-rounds", type=int, default=3)
    args = parser.parse_args()
    encoding(args.rounds, args.steps)
    real_runs(args.sim_rounds)


if __name__ == "__main__":
    main()
