"""ride_demo end to end: two real sim_node processes, their logs, the verifier's outputs."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import rclpy
from matplotlib.image import imread
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import Imu

from tractor_ride_ros.demo import build_parser, main
from tractor_ride_ros.ros.domain import lease_domain, requested_domain

EXECUTABLE = str(Path(sys.executable).parent / "ride_demo")
SIGNALS = ("roll", "pitch", "vertical_acceleration")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
DEMO_PATIENCE_S = 240.0
"""How long a demo may take before the test calls it a hang."""
LISTENER_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
"""Best effort matches any publisher; the depth keeps up with a run as fast as it can go."""


STALE = ("paper_heun.mcap", "paper_exact_fine.mcap", "verification.json", "plots/roll.png")


@dataclass(frozen=True)
class DemoRun:
    """One finished ``ride_demo``: its folder, its outcome, its domain, what a listener heard."""

    output: Path
    result: subprocess.CompletedProcess[str]
    domain_id: int
    imu_stamps: list[float]  # /imu/data stamps (s) received on ``domain_id`` while it ran


def _listen_while_running(
    process: subprocess.Popen[str], domain_id: int, log_dir: Path
) -> list[float]:
    """Stamps of the ``/imu/data`` messages on ``domain_id`` until ``process`` ends."""
    stamps: list[float] = []
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        patch.setenv("ROS_LOG_DIR", str(log_dir))
        context = Context()
        rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node("demo_listener", context=context)
    node.create_subscription(
        Imu,
        "/imu/data",
        lambda msg: stamps.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9),
        LISTENER_QOS,
    )
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    deadline = time.monotonic() + DEMO_PATIENCE_S
    try:
        while process.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    return stamps


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> DemoRun:
    """``ride_demo`` as ``make demo`` starts it, under the caller's ``ROS_DOMAIN_ID``.

    It writes into a folder holding an earlier run's files and a foreign one. The id is one no
    other graph on this host holds when it is handed over; the demo leases it itself (waiting
    its turn should another graph take it first). Once the demo says it runs on that domain, a
    listener there counts what its ``sim_node`` runs publish: a demo that left the caller's
    domain would be heard by no one.
    """
    folder = tmp_path_factory.mktemp("demo")
    output = folder / "out"
    (output / "plots").mkdir(parents=True)
    for name in STALE:
        (output / name).write_bytes(b"stale\n")
    (output / "notes.txt").write_text("mine\n", encoding="utf-8")
    with lease_domain() as lease:
        domain_id = lease.domain_id
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain_id), "PYTHONUNBUFFERED": "1"}
    with (folder / "stderr.txt").open("w+", encoding="utf-8") as stderr:
        process = subprocess.Popen(
            [EXECUTABLE, "--output", str(output)],
            env=env,
            stdout=subprocess.PIPE,
            stderr=stderr,
            text=True,
        )
        assert process.stdout is not None
        first = process.stdout.readline()  # the demo holds its domain once it says which
        stamps = _listen_while_running(process, domain_id, folder / "ros_log")
        try:
            rest, _ = process.communicate(timeout=DEMO_PATIENCE_S)
        except subprocess.TimeoutExpired:
            process.kill()
            process.communicate()
            raise AssertionError("ride_demo did not finish") from None
        stderr.seek(0)
        result = subprocess.CompletedProcess(
            process.args, process.returncode, first + rest, stderr.read()
        )
    return DemoRun(output, result, domain_id, stamps)


def test_the_demo_runs_on_the_callers_ros_domain_id(demo_run: DemoRun) -> None:
    assert demo_run.result.returncode == 0, demo_run.result.stderr
    assert f"ROS_DOMAIN_ID {demo_run.domain_id}," in demo_run.result.stdout
    stamps = demo_run.imu_stamps  # discovery takes a moment: the short Heun run may pass unheard
    assert stamps, f"nothing heard on /imu/data in domain {demo_run.domain_id}"
    assert all(0.0 <= stamp <= 10.0 for stamp in stamps)  # the paper scenario's 10 s


def test_the_demo_passes_and_prints_the_papers_values_beside_its_own(
    demo_run: DemoRun,
) -> None:
    result = demo_run.result
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Traceback" not in result.stderr
    text = result.stdout
    assert "Verdict: PASS" in text
    assert "the paper does not state their units" in text
    for printed in ("0.0231", "0.1227", "3.4", "0.88", "1.03", "11.5", "14.3"):
        assert printed in text
    for check in ("= 3.35 %", "= 4.34 %", "= 4.16 %"):
        assert check in text


def test_the_demo_writes_a_valid_png_plot_per_signal(
    demo_run: DemoRun,
) -> None:
    output = demo_run.output
    for name in SIGNALS:
        path = output / "plots" / f"{name}.png"
        assert path.read_bytes().startswith(PNG_MAGIC)
        image = imread(path)
        assert image.shape[0] > 100 and image.shape[1] > 100
        assert float(np.ptp(image)) > 0.0  # something is drawn


def test_the_json_holds_the_three_signals_each_within_five_percent(
    demo_run: DemoRun,
) -> None:
    output = demo_run.output
    results = json.loads((output / "verification.json").read_text(encoding="utf-8"))
    assert results["passed"] is True
    assert results["reference"].endswith("paper_exact_fine.mcap")
    assert results["candidate"].endswith("paper_heun.mcap")
    assert [signal["name"] for signal in results["signals"]] == list(SIGNALS)
    for signal in results["signals"]:
        assert 0.0 <= signal["percentage_difference_percent"] < 5.0
        assert signal["rms_reference"] > 0.0
    assert "![Roll angle](plots/roll.png)" in (output / "report.md").read_text(encoding="utf-8")


@pytest.mark.parametrize(
    ("log", "messages", "dt"),
    [("paper_heun.mcap", 1001, 0.01), ("paper_exact_fine.mcap", 10001, 0.001)],
)
def test_rosbags_reads_every_imu_message_of_both_logs(
    demo_run: DemoRun, log: str, messages: int, dt: float
) -> None:
    output = demo_run.output
    with AnyReader([output / log]) as reader:
        connections = [c for c in reader.connections if c.topic == "/imu/data"]
        stamps = [
            reader.deserialize(raw, c.msgtype).header.stamp
            for c, _, raw in reader.messages(connections=connections)
        ]
    assert len(stamps) == messages
    last = stamps[-1].sec + stamps[-1].nanosec * 1e-9
    assert last == pytest.approx((messages - 1) * dt, abs=1e-9)


def test_the_demo_replaces_its_own_files_and_leaves_others_alone(
    demo_run: DemoRun,
) -> None:
    output = demo_run.output
    for name in STALE:
        assert (output / name).read_bytes() != b"stale\n"
    assert (output / "notes.txt").read_text(encoding="utf-8") == "mine\n"


def test_an_output_path_that_is_a_file_is_refused_with_its_name(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    taken = tmp_path / "taken"
    taken.write_text("not a folder\n", encoding="utf-8")
    assert main(["--output", str(taken)]) == 2
    assert str(taken) in capsys.readouterr().err


@pytest.mark.parametrize("domain_id", ["-1", "233", "seven", "1.5", "\u00b2"])
def test_a_domain_id_outside_ros_2s_range_is_refused(
    domain_id: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["--domain-id", domain_id]) == 2
    assert "argument --domain-id: the id must be a whole number from 0 to 232" in (
        capsys.readouterr().err
    )


@pytest.mark.parametrize("domain_id", ["0", "101", "102", "214", "215", "232"])
def test_an_explicit_domain_id_is_taken_as_ros_domain_id_would_be(domain_id: str) -> None:
    chosen = build_parser().parse_args(["--domain-id", domain_id]).domain_id
    assert chosen == requested_domain({"ROS_DOMAIN_ID": domain_id}) == int(domain_id)


def test_the_combinations_demo_verifies_both_units_and_the_fifth_wheel(tmp_path: Path) -> None:
    output = tmp_path / "combination"
    with lease_domain() as lease:
        arguments = ["--vehicle", "tractor_semitrailer", "--domain-id", str(lease.domain_id)]
        result = subprocess.run(
            [EXECUTABLE, *arguments, "--output", str(output)],
            capture_output=True,
            text=True,
            timeout=480,
            check=False,
        )
    assert result.returncode == 0, result.stderr
    assert "tractor_semitrailer.yaml" in result.stdout
    assert "The paper models the tractor alone" in result.stdout
    signals = json.loads((output / "verification.json").read_text(encoding="utf-8"))["signals"]
    assert [s["name"] for s in signals] == [
        "roll",
        "pitch",
        "vertical_acceleration",
        "semitrailer_roll",
        "semitrailer_pitch",
        "semitrailer_vertical_acceleration",
        "fifth_wheel_load",
    ]
    assert all(s["passed"] for s in signals)
    with AnyReader([output / "paper_heun.mcap"]) as reader:
        topics = {c.topic for c in reader.connections}
    assert {"/semitrailer/imu/data", "/fifth_wheel/wrench"} <= topics
    assert (output / "plots" / "semitrailer_roll.png").read_bytes()[:8] == PNG_MAGIC
