"""Log throughput, file size and the cost of a periodic flush with and without fsync."""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu

from tractor_ride_ros.log import LogWriter, read_messages

COUNT = 30_000


def write(path: Path, *, fsync: bool, flush_period: float) -> float:
    data = serialize_message(Imu())
    start = time.perf_counter()
    with LogWriter(path, fsync=fsync, flush_period=flush_period) as writer:
        channel = writer.add_topic("/imu/data", "sensor_msgs/msg/Imu")
        for k in range(COUNT):
            writer.write(channel, data, k * 10_000_000)
    return time.perf_counter() - start


def flush_cost_ms(path: Path, *, fsync: bool, per_flush: int = 300, rounds: int = 20) -> float:
    """Mean time of one periodic flush after ``per_flush`` messages (one second at 300/s)."""
    data = serialize_message(Imu())
    spent = 0.0
    with LogWriter(path, fsync=fsync, flush_period=3600.0) as writer:
        channel = writer.add_topic("/imu/data", "sensor_msgs/msg/Imu")
        for k in range(rounds * per_flush):
            writer.write(channel, data, k)
            if k % per_flush == per_flush - 1:
                start = time.perf_counter()
                writer.flush()
                spent += time.perf_counter() - start
    return 1000 * spent / rounds


def main() -> int:
    with tempfile.TemporaryDirectory() as folder:
        for fsync, period in ((False, 1.0), (True, 1.0), (True, 0.01)):
            path = Path(folder) / f"bench_{fsync}_{period}.mcap"
            seconds = write(path, fsync=fsync, flush_period=period)
            print(
                f"write fsync={fsync!s:5} flush_period={period:5.2f} s: "
                f"{COUNT / seconds:9.0f} msg/s, {path.stat().st_size / COUNT:6.1f} B/msg"
            )
        for fsync in (False, True):
            cost = flush_cost_ms(Path(folder) / f"flush_{fsync}.mcap", fsync=fsync)
            print(f"one flush of 300 messages, fsync={fsync!s:5}: {cost:6.2f} ms")
        start = time.perf_counter()
        count = sum(1 for _ in read_messages(path))
        print(f"read: {count / (time.perf_counter() - start):9.0f} msg/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
