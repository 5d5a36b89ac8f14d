"""Road elevation and velocity under each wheel, from the front axle's road coordinate.

The front axle is at road coordinate ``s``; wheel ``i`` is at ``s − (x_1 − x_i)``, so the rear
axles meet every feature later by their spacing over the speed. Left wheels run on the left
track, right wheels on the right track.
"""

from __future__ import annotations

import numpy as np

from tractor_ride_ros.model.params import VehicleParams
from tractor_ride_ros.model.road import RoadProfile


class WheelRoad:
    """Samples a road under the wheels of one vehicle: ``u = [zr, żr]`` per wheel."""

    def __init__(self, vehicle: VehicleParams) -> None:
        self.offsets = vehicle.wheel_x[0] - vehicle.wheel_x
        self.track = np.tile([0, 1], len(vehicle.axles))

    def positions(self, front: np.ndarray) -> np.ndarray:
        """Road coordinates of the wheels ``(..., n_wheels)`` for front positions ``(...)``."""
        return np.asarray(front, dtype=float)[..., None] - self.offsets

    def __call__(
        self, road: RoadProfile, front: np.ndarray, speed: np.ndarray | float
    ) -> np.ndarray:
        """``[zr, żr]`` of shape ``(..., 2 n_wheels)``; ``żr = speed · dz/dx`` (m/s)."""
        elevation, slope = road.on_tracks(self.positions(front), self.track)
        velocity = np.asarray(speed, dtype=float)[..., None] * slope
        return np.concatenate([elevation, velocity], axis=-1)
