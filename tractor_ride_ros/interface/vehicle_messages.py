"""Every per-step message of a vehicle's run, a tractor alone or a chain of units.

:class:`VehicleEncoder` is what ``sim_node`` packs a step with: each unit's ``body_pose``,
``imu/data`` and ``odom`` under its namespace (``semitrailer/body_pose``), one
``wheel_states``, ``wheel_loads`` and ``load_transfer`` with every wheel and axle (the tractor's
first), one ``fifth_wheel/wrench`` per coupling, and one ``markers``, ``/tf`` and
``/tf_static`` holding every unit's parts. A vehicle alone gives the same bytes as the tractor
always had. The pieces are the one-unit encoders (:class:`StepEncoder`, :class:`SceneEncoder`,
:class:`WheelLoadsEncoder`); here they are put together for a chain, as a table of
:class:`StepMessage` rows (topic and encoder; :meth:`VehicleEncoder.messages`) made from one
:class:`StepState` a step, so that a node publishes and records a table, not a list of calls.

Where a later unit is, in the shared ``odom`` frame: its CG at ``d + p`` along x (``d`` the
distance the tractor's CG travelled, ``p`` the unit's position behind it,
:attr:`~tractor_ride_ros.model.Combination.unit_positions`: straight running, no
articulation), its bounce on z, its own roll and pitch. Its IMU is at its own CG (the ``imu_*``
parameters place the tractor's).

The fifth wheel (``geometry_msgs/WrenchStamped`` on ``fifth_wheel/wrench``, frame
``fifth_wheel``): the wrench the tractor's fifth wheel applies to the semitrailer's kingpin,
in the frame ``fifth_wheel`` fixed to the tractor at the fifth-wheel point (``fifth_wheel_x_m``
ahead of its CG on the centreline, at the CG's height: the ride model has no heights), axes
parallel to the tractor's body. ``force.z`` is the vertical load the tractor carries (N,
positive: the semitrailer presses down on the tractor; static load included, 43.0 kN for
``config/tractor_semitrailer.yaml`` at rest), the model's ``fifth_wheel_load``; ``torque.x`` the
roll moment the coupling applies to the semitrailer about +x (N·m),
``k (φ_tractor − φ_semitrailer) + c (φ̇_tractor − φ̇_semitrailer)``, which is minus the model's
``fifth_wheel_roll_moment`` (the moment on the tractor). The model's pin carries no force along
x or y and no pitch or yaw moment: those are 0.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Final

from tractor_ride_ros.interface.compiled import SLOT, compile_packer, compile_reader
from tractor_ride_ros.interface.layouts import MARKER_ARRAY, TF_MESSAGE, WRENCH_STAMPED
from tractor_ride_ros.interface.naming import VehicleNaming
from tractor_ride_ros.interface.scene import DISPLAY, DisplayGeometry
from tractor_ride_ros.interface.scene_messages import SceneEncoder
from tractor_ride_ros.interface.stamps import split_stamp
from tractor_ride_ros.interface.step_messages import (
    DEFAULT_IMU_FRAME,
    DEFAULT_ODOM_FRAME,
    StepEncoder,
)
from tractor_ride_ros.interface.topics import (
    BODY_POSE,
    FIFTH_WHEEL_WRENCH,
    IMU_DATA,
    LOAD_TRANSFER,
    MARKERS,
    ODOM,
    ROAD_UNDER_WHEELS,
    SIM_NODE_TOPICS,
    TF,
    TF_STATIC,
    WHEEL_LOADS,
    WHEEL_STATES,
    Topic,
)
from tractor_ride_ros.interface.unit_state import UnitState, unit_views
from tractor_ride_ros.interface.wheel_loads import WheelLoadsEncoder
from tractor_ride_ros.model import RideOutputs, RoadProfile, Stepper, Vehicle, as_combination

FIFTH_WHEEL_FRAME: Final = "fifth_wheel"
"""The frame of a unit's fifth wheel (under the unit's namespace; the tractor's has none)."""

Payload = tuple[str, bytes]
"""A message of a step: the name of its topic (the unit's: ``semitrailer/odom``), its bytes."""


@dataclass(frozen=True)
class StepState:
    """What the messages of one step are made from."""

    outputs: RideOutputs
    units: Sequence[UnitState]
    """Each unit's state (:meth:`VehicleEncoder.units`)."""
    k: int
    """The step."""
    distance: float
    """m travelled by the tractor's CG since the start."""
    position: float
    """Road coordinate (m) of the tractor's front axle."""
    speed: float
    """m/s."""
    road: RoadProfile
    """The road in use (drawn by the markers)."""
    stamp_ns: int


@dataclass(frozen=True)
class StepMessage:
    """One per-step message of a vehicle: its topic (the unit's) and how a step makes it.

    ``encode`` gives the message's bytes for a step, or None when it has none at that step
    (``markers`` between their periods).
    """

    topic: Topic
    encode: Callable[[StepState], bytes | None]


_IDENTITY: Final = (0.0, 0.0, 0.0, 1.0)


def vehicle_topics(
    naming: VehicleNaming, topics: Sequence[Topic] = SIM_NODE_TOPICS
) -> list[Topic]:
    """``topics`` as a vehicle of ``naming`` has them: per-unit ones once per unit.

    A per-unit topic comes for every unit, the tractor's first, under its unit's name
    (:meth:`Topic.for_unit`); ``fifth_wheel/wrench`` once per coupling, under the namespace of
    the unit that carries the fifth wheel, and not at all for a vehicle alone.
    """
    found: list[Topic] = []
    for topic in topics:
        if topic is FIFTH_WHEEL_WRENCH:
            found += [topic.for_unit(unit) for unit in naming.units[:-1]]
        elif topic.per_unit:
            found += [topic.for_unit(unit) for unit in naming.units]
        else:
            found.append(topic)
    return found


class FifthWheelEncoder:
    """``geometry_msgs/WrenchStamped`` of one fifth wheel: load and roll moment on the kingpin.

    Parameters
    ----------
    frame
        ``header.frame_id``: the fifth-wheel frame of the unit that carries it.
    """

    def __init__(self, frame: str = FIFTH_WHEEL_FRAME) -> None:
        self.frame = frame
        self._pack = compile_packer(
            WRENCH_STAMPED, {"header": {"stamp": SLOT, "frame_id": frame}, "wrench": SLOT}
        ).pack

    def wrench(self, load: float, roll_moment: float, stamp_ns: int) -> bytes:
        """The wrench from the model's ``fifth_wheel_load`` (N) and ``fifth_wheel_roll_moment``.

        ``roll_moment`` is the moment on the unit ahead (the model's sign); the message carries
        the moment on the unit behind, its negative (module docstring).
        """
        return self._pack(
            *split_stamp(stamp_ns), 0.0, 0.0, float(load), 0.0 - roll_moment, 0.0, 0.0
        )


read_fifth_wheel_load: Final = compile_reader(WRENCH_STAMPED, ("header.stamp", "wrench.force.z"))
"""``(sec, nanosec, load)`` of a fifth wheel's ``geometry_msgs/WrenchStamped`` (N)."""


class VehicleEncoder:
    """CDR bytes of every per-step message of a vehicle, one unit or several.

    Parameters
    ----------
    vehicle
        A vehicle alone or a :class:`~tractor_ride_ros.model.Combination`.
    odom_frame, imu_frame
        The shared odometry frame and the IMU frame (each unit's under its namespace).
    imu_point
        The tractor's IMU point from its CG, body axes (m); later units' IMUs are at their CG.
    display
        Sizes the model does not have (markers and wheel frames only).
    """

    def __init__(
        self,
        vehicle: Vehicle,
        *,
        odom_frame: str = DEFAULT_ODOM_FRAME,
        imu_frame: str = DEFAULT_IMU_FRAME,
        imu_point: tuple[float, float, float] = (0.0, 0.0, 0.0),
        display: DisplayGeometry = DISPLAY,
    ) -> None:
        self.chain = chain = as_combination(vehicle)
        self.naming = naming = VehicleNaming.of(vehicle)
        units = naming.units
        self.topics = vehicle_topics(naming)
        """Every topic of ``sim_node`` for this vehicle, per-unit ones once per unit."""
        self.step = StepEncoder(naming.wheels, odom_frame=odom_frame, imu_frame=imu_frame)
        """The whole vehicle's ``wheel_states`` and ``road_under_wheels``, the clock."""
        self.loads = WheelLoadsEncoder(
            naming.wheels,
            naming.axles,
            [unit.kind.name for unit in units] if len(units) > 1 else (),
        )
        self._poses = [self.step] + [
            StepEncoder(naming.wheels, odom_frame=odom_frame, imu_frame=unit.frame(imu_frame))
            for unit in units[1:]
        ]
        self.scenes = [
            SceneEncoder(
                part.vehicle,
                unit,
                odom_frame=odom_frame,
                imu_frame=imu_frame,
                imu_point=imu_point if index == 0 else (0.0, 0.0, 0.0),
                display=display,
            )
            for index, (part, unit) in enumerate(zip(chain.units, units, strict=True))
        ]
        """One scene per unit: its ``odom``, its transforms and markers."""
        self.offsets = chain.unit_positions.tolist()
        """Each unit's CG behind the tractor's along ``odom`` x (m; 0 for the tractor)."""
        wheel_x = chain.wheel_x
        self.front_offsets = [
            float(wheel_x[wheels.start] - wheel_x[0]) for wheels in chain.unit_wheels
        ]
        """Each unit's front axle's road coordinate less the tractor's (m)."""
        self._couplings = [
            (
                FIFTH_WHEEL_WRENCH.name_for(leading),
                FifthWheelEncoder(leading.frame(FIFTH_WHEEL_FRAME)),
                chain.fifth_wheels[index].leading_x,
                self.scenes[index].frames.base,
            )
            for index, leading in enumerate(units[:-1])
        ]
        static_fills: list[Any] = [fill for scene in self.scenes for fill in scene.tf_static_fills]
        static_fills += [
            {
                "header": {"stamp": SLOT, "frame_id": base},
                "child_frame_id": encoder.frame,
                "transform": SLOT,
            }
            for _, encoder, _, base in self._couplings
        ]
        self._tf_static = compile_packer(TF_MESSAGE, {"transforms": static_fills}).pack
        self._tf = compile_packer(
            TF_MESSAGE, {"transforms": [fill for scene in self.scenes for fill in scene.tf_fills]}
        ).pack
        self._markers = compile_packer(
            MARKER_ARRAY,
            {"markers": [fill for scene in self.scenes for fill in scene.marker_fills]},
        ).pack

    def units(self, outputs: RideOutputs) -> list[UnitState]:
        """Each unit's state (the vehicle's own outputs for a vehicle alone)."""
        return unit_views(outputs, self.chain)

    def state(
        self,
        outputs: RideOutputs,
        *,
        k: int,
        distance: float,
        position: float,
        speed: float,
        road: RoadProfile,
        stamp_ns: int,
    ) -> StepState:
        """What the messages of step ``k`` are made from, the units' states split once."""
        return StepState(
            outputs, self.units(outputs), k, distance, position, speed, road, stamp_ns
        )

    def stepper_state(self, stepper: Stepper, outputs: RideOutputs, stamp_ns: int) -> StepState:
        """:meth:`state` of ``stepper``'s current step, whose outputs are ``outputs``."""
        return self.state(
            outputs,
            k=stepper.k,
            distance=stepper.distance,
            position=stepper.position,
            speed=stepper.speed,
            road=stepper.road,
            stamp_ns=stamp_ns,
        )

    def messages(self, marker_steps: int | None = None) -> list[StepMessage]:
        """Every per-step message but ``/clock``, in the order of :attr:`topics`.

        ``markers`` come every ``marker_steps`` steps from step 0 (None: never). Each row's
        topic has the unit's name (``semitrailer/odom``) and says, by its role, whether it is
        published or only recorded.
        """
        units = self.naming.units
        rows = [
            StepMessage(BODY_POSE.for_unit(unit), functools.partial(self._pose, index))
            for index, unit in enumerate(units)
        ]
        rows += [
            StepMessage(IMU_DATA.for_unit(unit), functools.partial(self._imu, index))
            for index, unit in enumerate(units)
        ]
        rows += [
            StepMessage(WHEEL_STATES, lambda s: self.step.wheel_states(s.outputs, s.stamp_ns)),
            StepMessage(WHEEL_LOADS, lambda s: self.loads.wheel_loads(s.outputs)),
            StepMessage(LOAD_TRANSFER, lambda s: self.loads.load_transfer(s.outputs)),
        ]
        rows += [
            StepMessage(ODOM.for_unit(unit), functools.partial(self._odom, index))
            for index, unit in enumerate(units)
        ]
        rows += [
            StepMessage(
                FIFTH_WHEEL_WRENCH.for_unit(leading), functools.partial(self._wrench, index)
            )
            for index, leading in enumerate(units[:-1])
        ]
        if marker_steps is not None:
            rows.append(StepMessage(MARKERS, functools.partial(self._markers_every, marker_steps)))
        rows += [
            StepMessage(ROAD_UNDER_WHEELS, lambda s: self.step.road_under_wheels(s.outputs)),
            StepMessage(TF, self._tf_of),
        ]
        return rows

    def _pose(self, index: int, s: StepState) -> bytes:
        at = s.distance + self.offsets[index]
        return self._poses[index].pose(s.units[index], at, s.stamp_ns)

    def _imu(self, index: int, s: StepState) -> bytes:
        return self._poses[index].imu(s.units[index], s.stamp_ns)

    def _odom(self, index: int, s: StepState) -> bytes:
        at = s.distance + self.offsets[index]
        return self.scenes[index].odom(s.units[index], at, s.speed, s.stamp_ns)

    def _wrench(self, index: int, s: StepState) -> bytes:
        encoder = self._couplings[index][1]
        load = float(s.outputs.fifth_wheel_load[index])
        return encoder.wrench(load, float(s.outputs.fifth_wheel_roll_moment[index]), s.stamp_ns)

    def _markers_every(self, steps: int, s: StepState) -> bytes | None:
        return None if s.k % steps else self.markers(s)

    def markers(self, s: StepState) -> bytes:
        """``markers``: every unit's body, wheels, road and tire loads in one message."""
        values: list[Any] = []
        for index, unit in enumerate(s.units):
            values += self.scenes[index].marker_values(
                unit,
                s.distance + self.offsets[index],
                s.position + self.front_offsets[index],
                s.road,
                s.stamp_ns,
            )
        return self._markers(*values)

    def _tf_of(self, s: StepState) -> bytes:
        values: list[Any] = []
        for index, unit in enumerate(s.units):
            values += self.scenes[index].tf_values(
                unit, s.distance + self.offsets[index], s.stamp_ns
            )
        return self._tf(*values)

    def encode_step(self, state: StepState, marker_steps: int | None = None) -> list[Payload]:
        """Every message of one step but ``/clock``: ``(topic name, bytes)`` in topic order."""
        payloads = []
        for row in self.messages(marker_steps):
            data = row.encode(state)
            if data is not None:
                payloads.append((row.topic.name, data))
        return payloads

    def tf_static(self, stamp_ns: int) -> Payload:
        """``/tf_static``: each unit's IMU frame, then each fifth-wheel frame on its unit."""
        values: list[Any] = []
        for scene in self.scenes:
            values += scene.tf_static_values(stamp_ns)
        for _, _, leading_x, _ in self._couplings:
            values += (*split_stamp(stamp_ns), leading_x, 0.0, 0.0, *_IDENTITY)
        return TF_STATIC.name, self._tf_static(*values)


__all__ = [
    "FIFTH_WHEEL_FRAME",
    "FifthWheelEncoder",
    "Payload",
    "StepMessage",
    "StepState",
    "VehicleEncoder",
    "read_fifth_wheel_load",
    "vehicle_topics",
]
