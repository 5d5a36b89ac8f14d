"""recover and ride_recover: a truncated log becomes a complete, indexed one."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import pytest
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from tractor_ride_ros.log import (
    LogExistsError,
    LogTruncatedWarning,
    LogWriter,
    deserialize,
    qos_profile_yaml,
    read_messages,
    read_metadata,
    recover,
)
from tractor_ride_ros.log.recover import main

REPO = Path(__file__).resolve().parents[2]
STEPS = 50
# What the ride_recover console script runs.
CONSOLE_SCRIPT = (
    "import sys; from tractor_ride_ros.log.recover import main; sys.exit(main(sys.argv[1:]))"
)
RELIABLE = qos_profile_yaml(reliability="reliable", depth=10)
METADATA = {"vehicle": {"mass_kg": "14000"}, "scenario": {"speed_m_s": "25.0"}}


def write_log(path: Path) -> None:
    """JointState (every sequence filled) and Clock per step, a chunk every 5 steps."""
    with LogWriter(path, metadata=METADATA) as writer:
        wheels = writer.add_topic("/wheel_states", "sensor_msgs/msg/JointState", qos=RELIABLE)
        clock = writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        for k in range(STEPS):
            state = JointState(name=["a", "b"], position=[k, 1.0], velocity=[0.5, k])
            state.effort = [1000.0 + k, 2000.0]
            writer.write(wheels, serialize_message(state), 10 * k, publish_time_ns=10 * k + 3)
            tick = Clock()
            tick.clock.sec = k
            writer.write(clock, serialize_message(tick), 10 * k + 5)
            if k % 5 == 4:
                writer.flush()


@pytest.fixture
def damaged(tmp_path: Path) -> Path:
    """A log cut in the middle of its sixth chunk, as a killed writer leaves it."""
    complete = tmp_path / "complete.mcap"
    write_log(complete)
    with complete.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    sixth = summary.chunk_indexes[5]
    path = tmp_path / "damaged.mcap"
    path.write_bytes(complete.read_bytes()[: sixth.chunk_start_offset + sixth.chunk_length // 2])
    return path


def kept_before_damage(path: Path) -> list[tuple[str, int, int]]:
    with pytest.warns(LogTruncatedWarning):
        return [(m.topic, m.log_time_ns, m.publish_time_ns) for m in read_messages(path)]


def test_a_recovered_log_keeps_every_complete_message_and_is_indexed(
    damaged: Path, tmp_path: Path
) -> None:
    expected = kept_before_damage(damaged)
    output = tmp_path / "recovered.mcap"
    report = recover(damaged, output)
    assert report.truncated
    assert report.messages_kept == len(expected) == 5 * 5 * 2
    assert report.topics == {
        "/wheel_states": sum(t == "/wheel_states" for t, _, _ in expected),
        "/clock": sum(t == "/clock" for t, _, _ in expected),
    }
    assert report.metadata_kept == 2
    with output.open("rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None
        assert reader.get_header().profile == "ros2"
        indexed = [
            (channel.topic, message.log_time, message.publish_time)
            for _, channel, message in reader.iter_messages(log_time_order=False)
        ]
    assert indexed == expected
    assert {c.topic: c.metadata for c in summary.channels.values()} == {
        "/wheel_states": {"offered_qos_profiles": RELIABLE},
        "/clock": {"offered_qos_profiles": ""},
    }
    assert {s.name: s.encoding for s in summary.schemas.values()} == {
        "sensor_msgs/msg/JointState": "ros2msg",
        "rosgraph_msgs/msg/Clock": "ros2msg",
    }
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert read_metadata(output) == METADATA
        recovered = list(read_messages(output))
    efforts = [
        deserialize(m.msgtype, m.data).effort[0] for m in recovered if m.topic == "/wheel_states"
    ]
    assert efforts == [1000.0 + k for k in range(len(efforts))]


def test_rosbags_reads_every_message_of_a_recovered_log(damaged: Path, tmp_path: Path) -> None:
    output = tmp_path / "recovered.mcap"
    report = recover(damaged, output)
    with AnyReader([output]) as reader:
        decoded = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]
    assert len(decoded) == report.messages_kept
    positions = [list(m.position) for m in decoded if hasattr(m, "position")]
    assert positions == [[float(k), 1.0] for k in range(len(positions))]


def test_recovering_a_complete_log_reports_it_complete(tmp_path: Path) -> None:
    complete = tmp_path / "complete.mcap"
    write_log(complete)
    report = recover(complete, tmp_path / "copy.mcap")
    assert not report.truncated
    assert report.messages_kept == 2 * STEPS


def test_recover_refuses_an_existing_output(damaged: Path, tmp_path: Path) -> None:
    output = tmp_path / "taken.mcap"
    output.write_bytes(b"mine")
    with pytest.raises(LogExistsError, match=str(output)):
        recover(damaged, output)
    assert output.read_bytes() == b"mine"
    assert recover(damaged, output, overwrite=True).messages_kept > 0


def test_ride_recover_prints_the_messages_kept_per_topic(
    damaged: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    output = tmp_path / "recovered.mcap"
    expected = kept_before_damage(damaged)
    assert main([str(damaged), str(output)]) == 0
    printed = capsys.readouterr().out
    assert f"kept {len(expected)} messages" in printed
    clocks = sum(t == "/clock" for t, _, _ in expected)
    assert f"/clock: {clocks}" in printed
    assert "truncated at byte" in printed


@pytest.mark.parametrize(
    ("case", "reason"),
    [
        ("missing", "No such file"),
        ("not_mcap", "is not an MCAP file"),
        ("output_exists", "exists already, not overwriting"),
    ],
)
def test_ride_recover_exits_2_on_bad_input_with_a_message_and_no_traceback(
    damaged: Path, tmp_path: Path, case: str, reason: str
) -> None:
    source, output = damaged, tmp_path / "out.mcap"
    if case == "missing":
        source = tmp_path / "missing.mcap"
    elif case == "not_mcap":
        source = tmp_path / "text.mcap"
        source.write_text("not a log")
    else:
        output.write_bytes(b"taken")
    child = subprocess.run(
        [sys.executable, "-c", CONSOLE_SCRIPT, str(source), str(output)],
        check=False,
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert child.returncode == 2
    assert child.stderr.startswith("ride_recover: error: ")
    assert reason in child.stderr
    assert "Traceback" not in child.stderr
    assert case == "output_exists" or not output.exists()
