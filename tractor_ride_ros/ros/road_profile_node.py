"""``road_profile_node``: publish a spatial road on the latched ``road_profile`` topic.

The road comes from exactly one source, chosen by parameters:

- ``scenario_file``: the road of a scenario YAML, sampled as the scenario says;
- ``csv_file``: a CSV profile with columns ``x, z_left, z_right`` (m);
- ``iso_class``: a seeded ISO 8608 random road (``iso_length`` m, ``iso_seed``, ``iso_spacing``
  m, ``iso_correlation`` between the tracks in [0, 1]).

With none of them set it publishes the paper scenario's road. The road is built while the node
starts (a bad one ends it with exit status 2) and published once the node runs, latched
(reliable, transient local); a change of the parameters at run time builds and publishes
the new road, or is refused with the reason (the road in use stays). A road is never built with
more than :data:`MAX_SAMPLES` samples (the most ``sim_node`` takes): the count is checked
before anything is allocated. The node keeps running so that late subscribers get the road,
until SIGINT or SIGTERM. Its one timer (the first publication) runs on the steady clock, so
``use_sim_time`` changes nothing.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any, Final

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from tractor_ride_ros.interface import ROAD_PROFILE, encode_road_profile
from tractor_ride_ros.log import message_class
from tractor_ride_ros.model import (
    ModelError,
    SampledRoad,
    default_config_dir,
    load_road_csv,
    load_scenario,
)
from tractor_ride_ros.model.iso8608 import iso8608_road
from tractor_ride_ros.ros.errors import RoadSourceError, SimParameterError
from tractor_ride_ros.ros.parameters import CHECK_FAILURES, NodeHelp, ParameterSpec, ParameterTable
from tractor_ride_ros.ros.qos import topic_qos
from tractor_ride_ros.ros.sim_parameters import (
    DEFAULT_SCENARIO_FILE,
    MAX_SCENARIO_SAMPLES,
    sampled_road,
)
from tractor_ride_ros.ros.spin import run_node

NODE_NAME = "road_profile_node"
DEFAULT_SCENARIO = Path(DEFAULT_SCENARIO_FILE)
MAX_SAMPLES: Final = MAX_SCENARIO_SAMPLES
"""Most samples of a road this node builds (``sim_node`` takes up to ``max_road_samples``)."""
ISO_CLASSES: Final = ("", "A", "B", "C", "D", "E", "F", "G", "H")

SPECS: Final[dict[str, ParameterSpec]] = {
    "scenario_file": ParameterSpec(
        "", "scenario YAML whose road to publish; empty: see csv_file, iso_class", runtime=True
    ),
    "csv_file": ParameterSpec(
        "", "CSV road profile with columns x, z_left, z_right (m)", runtime=True
    ),
    "iso_class": ParameterSpec(
        "", "ISO 8608 class of a random road (empty: none)", choices=ISO_CLASSES, runtime=True
    ),
    "iso_length": ParameterSpec(
        500.0, "length of the ISO 8608 road", low=1.0, high=50_000.0, unit="m", runtime=True
    ),
    "iso_seed": ParameterSpec(0, "seed of the ISO 8608 road", low=0, high=2**31 - 1, runtime=True),
    "iso_spacing": ParameterSpec(
        0.05, "sample spacing of the ISO 8608 road", low=0.001, high=1.0, unit="m", runtime=True
    ),
    "iso_correlation": ParameterSpec(
        0.0,
        "coherence of the ISO 8608 road's two tracks, the same at every wavelength",
        low=0.0,
        high=1.0,
        runtime=True,
    ),
}
"""Every parameter with its type, default, range and meaning, in declaration order."""


@dataclass(frozen=True)
class RoadSource:
    """The road parameters of the node (SI units); empty strings mean "not chosen"."""

    scenario_file: str = ""
    csv_file: str = ""
    iso_class: str = ""
    iso_length: float = 500.0
    iso_seed: int = 0
    iso_spacing: float = 0.05
    iso_correlation: float = 0.0

    def describe(self) -> str:
        """Say where the road comes from, for the log."""
        if self.csv_file:
            return f"csv_file {self.csv_file}"
        if self.iso_class:
            return (
                f"ISO 8608 class {self.iso_class}, {self.iso_length} m, seed {self.iso_seed}, "
                f"spacing {self.iso_spacing} m, correlation {self.iso_correlation}"
            )
        return f"scenario_file {self.scenario_file or default_config_dir() / DEFAULT_SCENARIO}"

    def build(self) -> SampledRoad:
        """Build the road; raise :class:`RoadSourceError` naming the parameter at fault."""
        chosen = [
            name for name in ("scenario_file", "csv_file", "iso_class") if getattr(self, name)
        ]
        if len(chosen) > 1:
            raise RoadSourceError(
                f"set only one of scenario_file, csv_file, iso_class; got {chosen}"
            )
        if self.csv_file:
            return _built("csv_file", self.csv_file, load_road_csv)
        if self.iso_class:
            count = math.ceil(self.iso_length / self.iso_spacing) + 1
            if count > MAX_SAMPLES:
                raise RoadSourceError(
                    f"iso_* parameters: {self.iso_length:g} m every {self.iso_spacing:g} m would "
                    f"be {count} samples, more than {MAX_SAMPLES}"
                )
            try:
                return iso8608_road(
                    self.iso_class,
                    length_m=self.iso_length,
                    spacing_m=self.iso_spacing,
                    seed=self.iso_seed,
                    track_correlation=self.iso_correlation,
                )
            except ModelError as error:
                raise RoadSourceError(f"iso_* parameters: {error}") from None
        path = str(self.scenario_file or default_config_dir() / DEFAULT_SCENARIO)
        scenario = _built("scenario_file", path, load_scenario)
        try:
            return sampled_road(scenario, MAX_SAMPLES)
        except SimParameterError as error:
            raise RoadSourceError(str(error)) from None


def _built(name: str, path: str, loader: Any) -> Any:
    try:
        return loader(path)
    except ModelError as error:
        raise RoadSourceError(f"parameter {name}: {error}") from None
    except (*CHECK_FAILURES, MemoryError, RecursionError) as error:
        raise RoadSourceError(f"parameter {name}: {path}: {error}") from None


_PARAMETERS = {field.name: field.default for field in fields(RoadSource)}


class RoadProfileNode(Node):
    """Publishes the road chosen by its parameters on ``road_profile``, latched."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        self._table = ParameterTable(SPECS, RoadSourceError)
        values = self._table.declare(self)
        self._publisher = self.create_publisher(
            message_class(ROAD_PROFILE.msgtype), ROAD_PROFILE.name, topic_qos(ROAD_PROFILE)
        )
        self._source = RoadSource(**{name: values[name] for name in _PARAMETERS})
        self._initial: SampledRoad | None = self._source.build()
        # Published once the node runs, not while it is being made: a node refused or stopped
        # while starting has published nothing. The steady clock fires with use_sim_time too.
        self._first = self.create_timer(
            0.0, self._publish_initial, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        self._table.attach(self, refuse=self._refusal)

    def _publish_initial(self) -> None:
        self.destroy_timer(self._first)
        if self._initial is not None:
            self._publish(self._source, self._initial)
            self._initial = None

    def _publish(self, source: RoadSource, road: SampledRoad) -> None:
        self._publisher.publish(encode_road_profile(road))
        start, end = road.extent
        self.get_logger().info(
            f"published {road.x.size} samples over {start:g}..{end:g} m from {source.describe()}"
        )

    def _refusal(self, changes: dict[str, Any]) -> str | None:
        """Build the road of ``changes`` and publish it; the reason if it cannot be built."""
        ours = {name: value for name, value in changes.items() if name in _PARAMETERS}
        if not ours:
            return None
        source = replace(self._source, **ours)
        try:
            road = source.build()
        except RoadSourceError as error:
            return str(error)
        self._source = source
        self._initial = None  # superseded before it went out
        self._publish(source, road)
        return None


HELP = NodeHelp(
    name=NODE_NAME,
    summary=(
        "Publishes a spatial road on the latched road_profile topic, from a scenario file, a "
        "CSV profile or an ISO 8608 class (the paper scenario's road when none is set); a "
        "parameter change publishes the new road."
    ),
    topics=(
        ("publishes", ROAD_PROFILE.name, "std_msgs/Float64MultiArray rows [x, z_left, z_right]"),
    ),
    parameters=ParameterTable(SPECS),
    examples=(
        "road_profile_node --ros-args -p csv_file:=road.csv",
        "road_profile_node --ros-args -p iso_class:=C -p iso_length:=1000.0 -p iso_seed:=3",
    ),
)


def main(args: list[str] | None = None) -> int:
    """Run the node until SIGINT/SIGTERM; exit status 2 when its parameters are refused."""
    return run_node(NODE_NAME, RoadProfileNode, args, HELP.text())


if __name__ == "__main__":
    sys.exit(main())
