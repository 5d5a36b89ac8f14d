"""Benchmark of sim_node's recording: CPU in real time, free-running throughput, log size.

    .venv/bin/python benchmarks/bench_recording.py [--seconds 30] [--free-runs 3]

Runs in a private DDS domain with discovery on this host, logs in a temporary folder.

1. Real time: two ``sim_node`` processes side by side for ``--seconds`` s, one recording
   (namespace ``/on``) and one not (``/off``); the CPU of each from ``/proc/<pid>/stat``, per
   second after a 2 s settling time (median and p90, % of one core).
2. Without real time: ``sim_node`` for 60 s simulated, recording on and off in turn,
   ``--free-runs`` times each; steps per second from its ``finished:`` line.
3. Log size: bytes per hour of simulated time, extrapolated from the size of each log.
4. Where a recorded step's time goes, in this process (no subscriber).

Figures are medians unless labelled.
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SIM_NODE = str(Path(sys.executable).parent / "sim_node")
DT = 0.01
FREE_RUN_S = 60.0
SETTLE_S = 2.0


def cpu_seconds(pid: int) -> float:
    """CPU time (utime + stime) of a process (s)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def log_bytes_per_hour(path: Path, simulated_s: float) -> float:
    return path.stat().st_size / simulated_s * 3600.0


def real_time_cpu(seconds: float, folder: Path, env: dict[str, str]) -> list[float]:
    """Side-by-side real-time runs; prints CPU; returns bytes per hour of the recorded log."""
    log = folder / "realtime.mcap"
    runs = {
        "recording on": ["-r", "__ns:=/on", "-p", f"bag_path:={log}"],
        "recording off": ["-r", "__ns:=/off", "-p", "record:=false"],
    }
    processes = {
        name: subprocess.Popen(
            [SIM_NODE, "--ros-args", *args],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        for name, args in runs.items()
    }
    time.sleep(SETTLE_S)
    samples: dict[str, list[float]] = {name: [] for name in runs}
    last = {name: cpu_seconds(p.pid) for name, p in processes.items()}
    last_wall = time.monotonic()
    end = last_wall + seconds
    while time.monotonic() < end:
        time.sleep(1.0)
        wall = time.monotonic()
        for name, process in processes.items():
            now = cpu_seconds(process.pid)
            samples[name].append(100.0 * (now - last[name]) / (wall - last_wall))
            last[name] = now
        last_wall = wall
    steps = 0
    for name, process in processes.items():
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=30)
        if process.returncode != 0:
            raise SystemExit(f"sim_node ({name}) exited {process.returncode}:\n{stderr}")
        if name == "recording on":
            found = re.search(r"finished: (\d+) steps", stderr)
            steps = int(found.group(1)) if found else 0
    print(f"real time, {seconds:g} s side by side, CPU per second (% of one core):")
    for name, values in samples.items():
        p50, p90 = np.percentile(values, [50, 90])
        print(f"  {name:14s} median {p50:5.1f} %  p90 {p90:5.1f} %")
    from tractor_ride_ros.log import message_counts

    states = message_counts(log)["/on/body_pose"]
    simulated = (steps or states - 1) * DT
    return [log_bytes_per_hour(log, simulated)]


def free_runs(count: int, folder: Path, env: dict[str, str]) -> list[float]:
    """Runs without real time, on and off in turn; prints steps/s; bytes per hour of the logs."""
    rates: dict[str, list[float]] = {"recording on": [], "recording off": []}
    sizes = []
    base = ["-p", "realtime:=false", "-p", f"duration:={FREE_RUN_S}"]
    for run in range(count):
        for name, values in rates.items():
            log = folder / f"free_{run}.mcap"
            record = (
                ["-p", f"bag_path:={log}"] if name == "recording on" else ["-p", "record:=false"]
            )
            result = subprocess.run(
                [SIM_NODE, "--ros-args", *base, *record],
                env=env,
                capture_output=True,
                text=True,
                timeout=600,
                check=False,
            )
            found = re.search(r"finished: (\d+) steps .* in ([\d.]+) s", result.stderr)
            if result.returncode != 0 or found is None:
                raise SystemExit(f"sim_node failed ({name}):\n{result.stderr}")
            values.append(int(found.group(1)) / float(found.group(2)))
            if name == "recording on":
                sizes.append(log_bytes_per_hour(log, FREE_RUN_S))
    print(f"without real time, {FREE_RUN_S:g} s simulated, {count} runs each:")
    for name, values in rates.items():
        runs = ", ".join(f"{v:.0f}" for v in values)
        print(f"  {name:14s} median {np.median(values):6.0f} steps/s  (runs: {runs})")
    return sizes


def step_breakdown(folder: Path, count: int = 3000) -> None:
    """Time each part of a recorded step in this process (no subscriber)."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState

    from tractor_ride_ros.interface import SIM_NODE_TOPICS, StepEncoder
    from tractor_ride_ros.log.run_recorder import RunRecorder
    from tractor_ride_ros.model import (
        RideSystem,
        Stepper,
        default_config_dir,
        load_scenario,
        load_vehicle,
    )
    from tractor_ride_ros.ros.qos import STATE_QOS

    config = default_config_dir()
    vehicle = load_vehicle(config / "tractor_3axle.yaml")
    scenario = load_scenario(config / "scenarios" / "paper_bump.yaml")
    stepper = Stepper.for_scenario(RideSystem(vehicle), scenario, integrator="exact", dt=DT)
    encoder = StepEncoder(vehicle.wheel_names)
    rclpy.init()
    node = rclpy.create_node("bench_recording_breakdown")
    resolved = [(t, "/" + t.name.lstrip("/")) for t in SIM_NODE_TOPICS]
    recorder = RunRecorder(folder / "breakdown.mcap", resolved)
    publishers = [
        node.create_publisher(kind, topic, STATE_QOS)
        for kind, topic in (
            (Clock, "/clock"),
            (PoseStamped, "body_pose"),
            (Imu, "imu/data"),
            (JointState, "wheel_states"),
        )
    ]
    names = ("/clock", "body_pose", "imu/data", "wheel_states", "road_under_wheels")
    totals = dict.fromkeys(("model step", "encode x5", "write x5", "publish x4"), 0.0)
    for k in range(1, count + 1):
        t0 = time.perf_counter()
        outputs = stepper.step()
        t1 = time.perf_counter()
        stamp_ns = k * 10_000_000
        data = [
            encoder.clock(stamp_ns),
            encoder.pose(outputs, stepper.distance, stamp_ns),
            encoder.imu(outputs, stamp_ns),
            encoder.wheel_states(outputs, stamp_ns),
            encoder.road_under_wheels(outputs),
        ]
        t2 = time.perf_counter()
        recorder.record_step(stamp_ns, zip(names, data, strict=True))
        t3 = time.perf_counter()
        for publisher, raw in zip(publishers, data, strict=False):
            publisher.publish(raw)
        t4 = time.perf_counter()
        for name, elapsed in zip(totals, (t1 - t0, t2 - t1, t3 - t2, t4 - t3), strict=True):
            totals[name] += elapsed
    recorder.close()
    node.destroy_node()
    rclpy.try_shutdown()
    parts = ", ".join(f"{name} {1e6 * total / count:.0f} us" for name, total in totals.items())
    print(f"one recorded step in process (mean of {count}): {parts}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=30.0, help="real-time run length (s)")
    parser.add_argument("--free-runs", type=int, default=3, help="runs without real time, each")
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="bench_recording_"))
    os.environ.update(
        ROS_DOMAIN_ID=str(150 + os.getpid() % 50),
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
        ROS_LOG_DIR=str(folder / "ros_log"),
    )
    env = dict(os.environ)
    print(f"cores: {os.cpu_count()}; load average at start: {os.getloadavg()[0]:.2f}")
    sizes = real_time_cpu(args.seconds, folder, env)
    sizes += free_runs(args.free_runs, folder, env)
    print(
        f"log size: {np.median(sizes) / 1e6:.1f} MB per hour simulated "
        f"(median of {len(sizes)} logs, zstd chunks)"
    )
    step_breakdown(folder)
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
