"""When ``sim_node`` steps, and how it keeps reliable subscribers from losing states.

:class:`Pacer` schedules the steps of a run that is not in real time but paced by
``real_time_factor`` F: step ``k`` is due ``(k - k0) · dt / F`` of wall time after the moment
the pace was set. A run that falls behind (a loaded machine, a subscriber slow to acknowledge)
is not caught up in a burst: the schedule restarts from where the run is, so at most
:data:`MAX_BURST` steps are ever done back to back. Simulated time then lags the factor, which
is harmless without real time.

:class:`DeliveryGate` stands before every publication of a step's states. A reliable publisher
keeps its last ``depth`` messages until every reliable subscriber has acknowledged them; a
message published beyond that pushes out the oldest, acknowledged or not. So after each
``depth`` states the gate waits (up to a timeout) until the subscribers have acknowledged what
was published; only when that wait fails is a state published that a subscriber may miss, and
each such state is counted (``states_possibly_missed`` in ``/diagnostics``). An acknowledgement
means the subscriber's middleware has the message: a subscriber that takes its messages more
slowly than they come still loses the oldest from its own history, which no publisher can see.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Final

from rclpy.duration import Duration
from rclpy.publisher import Publisher
from rclpy.qos import ReliabilityPolicy

MAX_BURST: Final = 5
"""Most steps a paced run does back to back (half a default subscriber depth of 10)."""


class Pacer:
    """The wall-clock schedule of steps at a real-time factor (> 0)."""

    def __init__(self, dt: float, clock: Callable[[], float]) -> None:
        self._dt = dt
        self._clock = clock
        self._factor = 0.0
        self._anchor = (0, 0.0)  # (step, wall time) where the schedule starts

    @property
    def factor(self) -> float:
        """Simulated seconds per wall second; 0: not paced."""
        return self._factor

    def pace(self, factor: float, step: int) -> None:
        """Pace the run at ``factor`` from ``step`` (the current one) on."""
        self._factor = factor
        self._anchor = (step, self._clock())

    def due(self, step: int) -> int:
        """How many steps after ``step`` may be done now (at most :data:`MAX_BURST`)."""
        first, start = self._anchor
        elapsed = self._clock() - start
        behind = math.floor(elapsed * self._factor / self._dt + 1e-9) - (step - first)
        if behind > MAX_BURST:  # fell behind: restart the schedule rather than burst
            self._anchor = (step, self._clock())
            return MAX_BURST
        return max(0, behind)

    def wait(self, step: int) -> float:
        """Wall time (s) until the step after ``step`` is due (0 when it is due now)."""
        first, start = self._anchor
        due_at = start + (step + 1 - first) * self._dt / self._factor
        return max(0.0, due_at - self._clock())


def reliable(publisher: Publisher) -> bool:
    """Whether ``publisher`` offers reliable delivery (the only kind that is acknowledged)."""
    return bool(publisher.qos_profile.reliability == ReliabilityPolicy.RELIABLE)


class DeliveryGate:
    """Waits for acknowledgements so that a publisher's history never drops an unsent state.

    Parameters
    ----------
    publishers
        The publishers of a step's states; the best-effort ones are not waited for.
    timeout
        Longest wait (s) for the acknowledgements; after a wait that fails, the next waits are
        only checks (no waiting) until the subscribers have caught up.
    enabled
        False: never wait, only count what may be missed (a run as fast as possible).
    """

    def __init__(
        self, publishers: Sequence[Publisher], *, timeout: float, enabled: bool = True
    ) -> None:
        self._publishers = [p for p in publishers if reliable(p)]
        depths = [p.qos_profile.depth for p in self._publishers]
        self.depth = min(depths) if depths else 0
        self._timeout = Duration(nanoseconds=round(timeout * 1e9))
        self._enabled = enabled
        self._unconfirmed = 0
        self._saturated = False

    def before_publish(self) -> bool:
        """Call before publishing a step; whether that step may push out an unacknowledged one."""
        if not self._publishers or self._unconfirmed < self.depth:
            return False
        wait = Duration() if (self._saturated or not self._enabled) else self._timeout
        if self._acknowledged(wait):
            self._saturated = False
            return False
        self._saturated = True
        return True

    def confirm(self, timeout: float) -> bool:
        """Whether the reliable subscribers acknowledged every state within ``timeout`` s.

        This waits whether or not the gate is enabled. A subscriber's side can match the node's
        writers later than the node sees it: until then it acknowledges nothing, and a run as
        fast as possible would push its first states out of the writers' history.
        """
        return self._acknowledged(Duration(nanoseconds=round(timeout * 1e9)))

    def _acknowledged(self, wait: Duration) -> bool:
        if all(publisher.wait_for_all_acked(wait) for publisher in self._publishers):
            self._unconfirmed = 0
            return True
        return False

    def published(self) -> None:
        """A step's states were published."""
        self._unconfirmed += 1


__all__ = ["MAX_BURST", "DeliveryGate", "Pacer", "reliable"]
