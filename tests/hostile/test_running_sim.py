"""A running sim_node under attack: floods, roads behind it, random changes, stalled subscribers.

The node keeps stepping, publishes nothing non-finite, says what it refused and why, counts what
a subscriber may have missed, and never lets a flood grow its log faster than one road per
``road_min_interval``.
"""

from __future__ import annotations

import itertools
import math
import os
import signal
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from std_msgs.msg import Float64MultiArray

from tests.hostile.nodes import executable, finish, ros_args, set_parameters
from tests.ros.graph import PATIENCE_S, RosGraph
from tests.ros.probe import probe
from tests.ros.test_sim_node import Diagnostics, States
from tests.ros.test_sim_recording import DT_NS, by_topic, decoded
from tests.ros.test_sim_start import Received, call_start
from tractor_ride_ros.interface import encode_road_profile
from tractor_ride_ros.model import INTEGRATORS, SampledRoad
from tractor_ride_ros.ros.qos import ROAD_QOS
from tractor_ride_ros.ros.sim_parameters import SPECS


def _sim(graph: RosGraph, *params: str) -> Any:
    return graph.start([executable("sim_node"), *ros_args(*params)])


def _road(start: float, samples: int, height: float = 0.05, seed: int = 0) -> SampledRoad:
    rng = np.random.default_rng(seed)
    x = start + np.cumsum(rng.uniform(0.05, 0.5, samples))
    right = np.clip(np.cumsum(rng.normal(0.0, 0.002, samples)), -height, height)
    return SampledRoad(x, np.zeros(samples), right)


def _values(states: States) -> list[float]:
    values = [
        value
        for m in states.pose
        for value in (m.pose.position.x, m.pose.position.z, m.pose.orientation.x)
    ]
    values += [v for m in states.wheels for v in (*m.position, *m.velocity, *m.effort)]
    values += [
        v
        for m in states.imu
        for v in (
            m.linear_acceleration.x,
            m.linear_acceleration.z,
            m.angular_velocity.x,
            m.angular_velocity.z,
        )
    ]
    return values


def _last_diagnostics(log: Path) -> dict[str, str]:
    """The values of every status of the last /diagnostics message in ``log``."""
    _, _, last = by_topic(decoded(log))["/diagnostics"][-1]
    return {kv["key"]: kv["value"] for status in last["status"] for kv in status["values"]}


def test_a_road_flood_costs_one_road_per_interval_and_a_repeated_road_nothing(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    log = tmp_path / "run.mcap"
    with probe(ros_graph) as listener:
        publisher = listener.node.create_publisher(Float64MultiArray, "road_profile", ROAD_QOS)
        diagnostics = Diagnostics(listener)
        sim = _sim(
            ros_graph,
            "realtime:=false",
            "real_time_factor:=1.0",
            "duration:=3.0",
            f"bag_path:={log}",
            "diagnostics_period:=0.1",
            "road_min_interval:=1.0",
            "max_road_samples:=100000",
            "start_paused:=true",
        )
        assert listener.spin_until(lambda: diagnostics.count > 0, PATIENCE_S), "no /diagnostics"
        # The road topic keeps one message: each repeat is sent once the node has taken the last.
        repeated = encode_road_profile(_road(0.0, 1000))
        publisher.publish(repeated)
        assert listener.spin_until(lambda: diagnostics.number("road_updates") >= 1, PATIENCE_S)
        for repeat in range(1, 6):
            publisher.publish(repeated)
            assert listener.spin_until(
                lambda n=repeat: diagnostics.number("unchanged_road_messages") >= n, PATIENCE_S
            ), f"repeat {repeat} not counted"
        assert call_start(listener).success
        for seed in range(40):  # valid 100k-sample roads, each different, at full rate
            publisher.publish(encode_road_profile(_road(0.0, 100_000, seed=seed)))
            listener.spin_until(lambda: False, 0.0)
        status, stderr = finish(sim, PATIENCE_S)
    assert status == 0, stderr
    roads = by_topic(decoded(log))["/road_profile"]
    # the road taken before step 0, then at most one road per simulated second of the 3
    assert 2 <= len(roads) <= 1 + 3
    steps = [log_time // 10_000_000 for log_time, _, _ in roads]
    assert all(b - a >= 100 for a, b in itertools.pairwise(steps[1:]))
    final = _last_diagnostics(log)
    assert int(final["unchanged_road_messages"]) == 5  # the repeats after the first
    assert int(final["superseded_road_messages"]) >= 1
    assert int(final["rejected_road_messages"]) == 0
    assert log.stat().st_size < 3 * 2.5e6 + 1e6  # about 2.4 MB per 100k-sample road at most


def test_a_road_behind_the_vehicle_is_refused_with_that_reason(ros_graph: RosGraph) -> None:
    with probe(ros_graph) as listener:
        publisher = listener.node.create_publisher(Float64MultiArray, "road_profile", ROAD_QOS)
        diagnostics = Diagnostics(listener)
        states = States(listener)
        sim = _sim(ros_graph, "record:=false", "diagnostics_period:=0.1")
        # 25 m/s: after 40 steps the rear axle (4.77 m behind the front) is past x = 5 m
        assert listener.spin_until(
            lambda: bool(states.pose) and states.pose[-1].pose.position.x > 11.0, PATIENCE_S
        )
        publisher.publish(
            encode_road_profile(SampledRoad.from_rows(np.array([[0.0, 0, 0], [5.0, 0, 0.1]])))
        )
        refused = listener.spin_until(
            lambda: diagnostics.number("rejected_road_messages") >= 1, PATIENCE_S
        )
        sim.send_signal(signal.SIGINT)
        status, stderr = finish(sim, PATIENCE_S)
    assert refused
    assert "behind the vehicle" in diagnostics.values["last_rejection_reason"]
    assert "the road ends at x = 5 m, behind the vehicle" in stderr
    assert status == 0


def test_the_end_of_the_road_is_reported_once_per_road(ros_graph: RosGraph) -> None:
    process = _sim(ros_graph, "record:=false", "realtime:=false", "duration:=10.0")
    status, stderr = finish(process, PATIENCE_S)
    assert status == 0, stderr
    assert stderr.count("passed the end of the road in use") == 1
    assert (
        "x = 48.9 m at step 196" in stderr
    )  # the paper bump ends at 48.9 m: front axle at 1.96 s


def test_two_nodes_of_each_kind_in_two_namespaces_name_their_diagnostics_apart(
    ros_graph: RosGraph,
) -> None:
    names: set[tuple[str, str]] = set()

    def on_diagnostics(message: DiagnosticArray) -> None:
        names.update((status.name, status.hardware_id) for status in message.status)

    expected = {
        (f"/{truck}/{node}: {part}", f"/{truck}/{node}")
        for truck in ("truck1", "truck2")
        for node, part in (("sim_node", "model"), ("rollover_monitor", "rollover overall"))
    }
    with probe(ros_graph) as listener:
        listener.node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 100)
        for truck in ("truck1", "truck2"):
            remap = ("-r", f"__ns:=/{truck}")
            sim = [executable("sim_node"), *ros_args("record:=false", "diagnostics_period:=0.1")]
            ros_graph.start([*sim, *remap])
            ros_graph.start([executable("rollover_monitor"), "--ros-args", *remap])
        seen = listener.spin_until(lambda: expected <= names, PATIENCE_S)
    assert seen, sorted(expected - names)
    assert not any(name.startswith(("sim_node:", "rollover:")) for name, _ in names)


@pytest.mark.parametrize("integrator", sorted(INTEGRATORS))
def test_an_output_that_becomes_non_finite_stops_the_run_before_it_is_published(
    ros_graph: RosGraph, tmp_path: Path, integrator: str
) -> None:
    # The defect differed by integrator: heun stopped with an overflow in the model, exact
    # published NaN/inf in every message while /diagnostics said OK.
    road, scenario, log = tmp_path / "huge.csv", tmp_path / "huge.yaml", tmp_path / "run.mcap"
    road.write_text("x,z_left,z_right\n0,0,0\n5,0,0\n5.01,1e306,0\n100,1e306,0\n")
    scenario.write_text(
        f"name: huge\nspeed_m_per_s: 10.0\nduration_s: 5.0\nroad: {{type: csv, file: {road}}}\n"
    )
    status, stderr = finish(
        _sim(
            ros_graph,
            "realtime:=false",
            f"integrator:={integrator}",
            f"scenario_file:={scenario}",
            f"bag_path:={log}",
        ),
        PATIENCE_S,
    )
    assert status == 1, stderr
    assert "model stopped: " in stderr and "non-finite" in stderr
    assert "Traceback" not in stderr and "RuntimeWarning" not in stderr
    assert "log complete" in stderr
    with log.open("rb") as stream:
        run = next(r for r in make_reader(stream).iter_metadata() if r.name == "run")
    assert run.metadata["integrator"] == integrator
    rows = decoded(log)  # complete and indexed, and read by rosbags
    numbers = [n for _, _, _, value in rows for n in _numbers(value)]
    assert numbers and all(math.isfinite(n) for n in numbers)
    errors = [s for _, _, _, v in rows if "status" in v for s in v["status"] if s["level"] == 2]
    assert errors and "non-finite" in errors[-1]["message"]


def _numbers(value: Any) -> list[float]:
    if isinstance(value, dict):
        return [n for item in value.values() for n in _numbers(item)]
    if isinstance(value, (list, tuple)):
        return [n for item in value for n in _numbers(item)]
    if isinstance(value, float):
        return [value]
    return []


def test_a_stalled_reliable_subscriber_is_counted_as_possibly_missing_states(
    ros_graph: RosGraph,
) -> None:
    with probe(ros_graph) as listener:
        diagnostics = Diagnostics(listener)
        sim = _sim(ros_graph, "record:=false", "diagnostics_period:=0.1")
        monitor = ros_graph.start([executable("rollover_monitor")])
        # The monitor grades what it receives: the node has matched it before it is stopped.
        assert listener.spin_until(
            lambda: "load_transfer_ratio" in diagnostics.values, PATIENCE_S
        ), "the monitor graded nothing"
        listener.spin_until(lambda: diagnostics.number("steps") > 100, PATIENCE_S)
        os.kill(monitor.pid, signal.SIGSTOP)  # matched, reliable, and acknowledging nothing
        try:
            counted = listener.spin_until(
                lambda: diagnostics.number("states_possibly_missed") > 0, PATIENCE_S
            )
            steps = diagnostics.number("steps")
            still = listener.spin_until(
                lambda: diagnostics.number("steps") > steps + 50, PATIENCE_S
            )
        finally:
            os.kill(monitor.pid, signal.SIGCONT)
        sim.send_signal(signal.SIGINT)
        status, stderr = finish(sim, PATIENCE_S)
    assert counted, "a subscriber that acknowledges nothing was not counted"
    assert still, "the node stopped stepping for a stalled subscriber"
    assert status == 0, stderr


def test_a_catch_up_burst_is_caught_up_its_size_reported_and_nothing_lost_by_a_subscriber(
    ros_graph: RosGraph, tmp_path: Path
) -> None:
    # The burst is the node's (30 steps at once), not the subscriber's: the probe is healthy,
    # reliable and depth 10, and receives every state of it. states_possibly_missed is not
    # asserted: on a loaded machine an acknowledgement later than the gate's 50 ms timeout is
    # counted though nothing was lost.
    log = tmp_path / "run.mcap"
    with probe(ros_graph) as listener:
        diagnostics = Diagnostics(listener)
        received = Received(listener)
        sim = _sim(ros_graph, f"bag_path:={log}", "diagnostics_period:=0.1")
        assert listener.spin_until(lambda: received.count() > 20, PATIENCE_S), "no states"
        before = max(max(stamps) for stamps in received.stamps.values())
        os.kill(sim.pid, signal.SIGSTOP)  # 0.3 s without a tick: 30 steps due at once
        listener.spin_until(lambda: False, 0.3)
        os.kill(sim.pid, signal.SIGCONT)
        listener.spin_until(lambda: diagnostics.number("max_steps_per_tick") >= 25, PATIENCE_S)
        after = before + 100 * DT_NS  # the burst and the steps that follow it
        assert listener.spin_until(
            lambda: all(stamps[-1:] >= [after] for stamps in received.stamps.values()),
            PATIENCE_S,
        ), "the states after the burst did not come"
        sim.send_signal(signal.SIGINT)
        status, stderr = finish(sim, PATIENCE_S)
    assert status == 0, stderr
    assert diagnostics.number("max_steps_per_tick") >= 25
    assert diagnostics.number("overruns") >= 1
    stamps = [stamp for _, stamp, _ in by_topic(decoded(log))["/body_pose"]]
    assert np.all(np.diff(stamps) == DT_NS)  # the log keeps every state of the burst
    for topic, got in received.stamps.items():  # and so does the subscriber, from its first
        expected = [s for s in stamps if got[0] <= s <= got[-1]]
        assert got == expected, f"{topic}: {len(expected) - len(got)} of {len(expected)} lost"
        assert got[0] <= before and got[-1] >= after


PARAMETER_NAMES = [
    *sorted(SPECS),
    "use_sim_time",
    "not_a_parameter",
    "qos_overrides./x.publisher.depth",
]
VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(2**63), 2**63 - 1),
    st.booleans(),
    st.text(st.characters(exclude_characters="\0"), max_size=300),
    st.lists(st.text(max_size=10), max_size=3),
)
ROADS = st.one_of(
    st.binary(max_size=200),  # bytes that are not a road
    st.lists(  # rows sorted by x: valid roads, and roads refused for a value or their place
        st.tuples(
            st.one_of(st.floats(-1e3, 1e6), st.sampled_from([math.nan, math.inf, -math.inf])),
            st.one_of(st.floats(-2.0, 2.0), st.just(math.nan)),
            st.floats(-2.0, 2.0),
        ),
        max_size=40,
    ),
)


def _road_bytes(road: Any) -> bytes:
    if isinstance(road, bytes):
        return road
    rows = np.array(road, dtype=float).reshape(-1, 3)
    rows = rows[np.argsort(rows[:, 0], kind="stable")] if rows.size else rows
    from tractor_ride_ros.interface import encode  # noqa: PLC0415
    from tractor_ride_ros.interface.layouts import FLOAT64_MULTI_ARRAY  # noqa: PLC0415

    count = rows.shape[0]
    layout = {
        "dim": [
            {"label": "samples", "size": count, "stride": 3 * count},
            {"label": "x,z_left,z_right", "size": 3, "stride": 3},
        ],
        "data_offset": 0,
    }
    return encode(FLOAT64_MULTI_ARRAY, {"layout": layout, "data": rows.ravel()})


def test_random_parameter_changes_and_roads_never_stop_the_stepping_nor_make_it_non_finite(
    ros_graph: RosGraph,
) -> None:
    with probe(ros_graph) as listener:
        states = States(listener)
        publisher = listener.node.create_publisher(Float64MultiArray, "road_profile", ROAD_QOS)
        sim = _sim(ros_graph, "record:=false", "road_min_interval:=0.0")
        assert listener.spin_until(lambda: len(states.pose) > 10, PATIENCE_S), "no body_pose"

        @settings(
            max_examples=40,
            deadline=None,
            suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
        )
        @given(
            changes=st.lists(st.tuples(st.sampled_from(PARAMETER_NAMES), VALUES), max_size=3),
            roads=st.lists(ROADS, max_size=3),
        )
        def attack(changes: list[tuple[str, Any]], roads: list[Any]) -> None:
            for name, value in changes:
                set_parameters(listener, "/sim_node", **{name: value})
            for road in roads:
                publisher.publish(_road_bytes(road))
            seen = states.pose[-1].header.stamp
            last = seen.sec * 10**9 + seen.nanosec
            stepped = listener.spin_until(
                lambda: _stamp(states.pose[-1]) > last + 5 * 10_000_000, PATIENCE_S
            )
            assert sim.poll() is None, finish(sim, 5)
            assert stepped, "the node stopped stepping"

        attack()
        assert all(math.isfinite(v) for v in _values(states))
        sim.send_signal(signal.SIGINT)
        status, stderr = finish(sim, PATIENCE_S)
    assert status == 0, stderr
    assert "Traceback" not in stderr


def _stamp(message: Any) -> int:
    return message.header.stamp.sec * 10**9 + message.header.stamp.nanosec
