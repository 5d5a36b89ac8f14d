"""A tractor–semitrailer run recorded as ``sim_node`` records it, without a ROS graph.

The model steps the paper scenario; :class:`~tractor_ride_ros.interface.VehicleEncoder` packs
every step's messages and :class:`~tractor_ride_ros.log.RunRecorder` writes them with the run's
metadata, as the node does (the node's own log is tested over DDS in ``tests/ros``).
"""

from __future__ import annotations

from pathlib import Path

from tractor_ride_ros.interface import RunRecord, RunSettings, ScenarioRecord, VehicleEncoder
from tractor_ride_ros.log.run_recorder import RunRecorder
from tractor_ride_ros.model import (
    RideOutputs,
    RideSystem,
    Stepper,
    Vehicle,
    default_config_dir,
    load_combination,
    load_scenario,
)

CONFIG = default_config_dir()
COMBINATION = load_combination(CONFIG / "tractor_semitrailer.yaml")
DT = 0.01
MARKER_STEPS = 10


def paper_stepper(vehicle: Vehicle = COMBINATION) -> Stepper:
    """The paper bump as sim_node steps it with lift-off and the exact integrator."""
    scenario = load_scenario(CONFIG / "scenarios" / "paper_bump.yaml")
    return Stepper.for_scenario(
        RideSystem(vehicle), scenario, integrator="exact", dt=DT, tire_liftoff=True
    )


def write_combination_log(path: Path, duration: float = 4.0) -> list[RideOutputs]:
    """Record ``duration`` s of the paper bump (exact, lift-off); the outputs of every step."""
    scenario = load_scenario(CONFIG / "scenarios" / "paper_bump.yaml")
    stepper = paper_stepper()
    encoder = VehicleEncoder(COMBINATION)
    topics = [(t, t.name if t.name.startswith("/") else f"/{t.name}") for t in encoder.topics]
    recorder = RunRecorder(path, topics, fsync=False)
    run = RunSettings(
        integrator="exact",
        dt=DT,
        speed=scenario.speed,
        tire_liftoff=True,
        imu_x=0.0,
        imu_y=0.0,
        imu_z=0.0,
        odom_frame="odom",
        imu_frame="imu_link",
        duration=duration,
        realtime=False,
        start_position=scenario.start_position,
        start_stamp_ns=0,
        start_time="2026-01-02T03:04:05.678901+00:00",
        node="/sim_node",
        package_version="0.1.0",
        resimulated_from="",
    )
    recorder.write_metadata(
        RunRecord(
            COMBINATION, ScenarioRecord(scenario.name, scenario.source), run, recorder.topics
        )
    )
    name, static = encoder.tf_static(0)
    recorder.record(name, static, 0)
    seen = []
    for step in range(round(duration / DT) + 1):
        outputs = stepper.output() if step == 0 else stepper.step()
        stamp = step * round(DT * 1e9)
        state = encoder.stepper_state(stepper, outputs, stamp)
        assert recorder.record_step(stamp, encoder.encode_step(state, MARKER_STEPS))
        seen.append(outputs)
    recorder.close()
    return seen
