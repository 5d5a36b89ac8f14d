"""Fixtures of the ROS tests: a private graph per test."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.ros.graph import RosGraph


@pytest.fixture
def ros_graph(tmp_path: Path) -> Iterator[RosGraph]:
    """A private ROS graph; every process started in it is stopped after the test."""
    graph = RosGraph(tmp_path)
    try:
        yield graph
    finally:
        graph.stop_all()
