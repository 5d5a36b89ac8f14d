"""ROS domain ids leased on this host, so that private graphs never meet.

Tests, the demo and the benchmarks start nodes in a graph of their own. A graph takes a
:class:`DomainLease`: an exclusive ``flock`` on ``<tmp>/tractor_ride_ros-domains/<id>.lock``,
held until it is released (or its process ends, which the kernel does for it). Two leases on
one id cannot coexist, whether they are in one process, in two xdist workers or in two runs.

When the caller sets ``ROS_DOMAIN_ID``, that id is honoured: every lease takes it, waiting for
the one before to be released, so the graphs that share it run one after another. Otherwise the
first free id of :data:`DOMAIN_IDS` is leased. Nothing here imports rclpy.

One rule decides which ids a caller may choose (``ROS_DOMAIN_ID``, ``ride_demo --domain-id``):
:func:`parse_domain_id`, over :data:`VALID_DOMAIN_IDS`. ROS 2's "The ROS_DOMAIN_ID" (Concepts,
About Domain ID) derives 0–232 from the DDS port formula (``7400 + 250 * id + ...`` must stay
below 65536), and calls 0–101 the safe choice: on Linux the kernel hands out ephemeral ports
32768–60999 by default, which ids 102–214 overlap (215–232 are above them again). Ids of that
overlap work (Fast DDS discovers and delivers on them here) but may meet a port another program
holds, and the higher the id the fewer participants fit below 65536 (about 60 processes per host
at 232). So a caller's explicit id is honoured across the whole valid range, and only the ids
this module chooses by itself keep to the safe range, without 0, everyone's default.
"""

from __future__ import annotations

import fcntl
import os
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import IO, Self

VALID_DOMAIN_IDS = range(0, 233)
"""Ids a caller may choose: 0–232, every id whose DDS ports fit in 16 bits."""

DOMAIN_IDS = range(1, 102)
"""Ids chosen from when the caller sets none: 1–101, clear of Linux's ephemeral ports and of 0."""

LOCK_DIR = Path(tempfile.gettempdir()) / "tractor_ride_ros-domains"
"""Where the lease files live (one per id)."""


class DomainError(RuntimeError):
    """No domain id could be leased (all busy past the wait, or a bad ``ROS_DOMAIN_ID``)."""


class DomainLease:
    """An exclusive claim on one ROS domain id on this host; a context manager."""

    def __init__(self, domain_id: int, handle: IO[bytes]) -> None:
        self.domain_id = domain_id
        self._handle: IO[bytes] | None = handle

    def release(self) -> None:
        """Give the id back; safe to call twice."""
        if self._handle is not None:
            self._handle.close()  # closing the file drops its flock
            self._handle = None

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.release()


def _try_lock(domain_id: int, *, block: bool) -> IO[bytes] | None:
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    handle = (LOCK_DIR / f"{domain_id}.lock").open("ab")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | (0 if block else fcntl.LOCK_NB))
    except BlockingIOError:
        handle.close()
        return None
    return handle


def parse_domain_id(text: str, what: str = "ROS_DOMAIN_ID") -> int:
    """The domain id ``text`` names, one of :data:`VALID_DOMAIN_IDS`.

    Raises
    ------
    DomainError
        ``text`` is not a whole number in that range; the message names ``what``.
    """
    stripped = text.strip()
    if not (stripped.isascii() and stripped.isdigit()) or int(stripped) not in VALID_DOMAIN_IDS:
        raise DomainError(
            f"{what} must be a whole number from {VALID_DOMAIN_IDS[0]} to "
            f"{VALID_DOMAIN_IDS[-1]}, got {text!r}"
        )
    return int(stripped)


def requested_domain(environ: Mapping[str, str] | None = None) -> int | None:
    """The caller's ``ROS_DOMAIN_ID`` (see :func:`parse_domain_id`), or None if unset or empty."""
    text = (os.environ if environ is None else environ).get("ROS_DOMAIN_ID", "").strip()
    return parse_domain_id(text) if text else None


def lease_domain(
    environ: Mapping[str, str] | None = None, *, timeout: float = 600.0
) -> DomainLease:
    """Lease the caller's ``ROS_DOMAIN_ID`` (waiting for it) or else the first free id.

    Raises
    ------
    DomainError
        ``ROS_DOMAIN_ID`` is malformed, or every id stayed busy for ``timeout`` seconds.
    """
    requested = requested_domain(environ)
    candidates = list(DOMAIN_IDS) if requested is None else [requested]
    start = os.getpid() % len(candidates)  # concurrent processes start their scans apart
    order = candidates[start:] + candidates[:start]
    deadline = time.monotonic() + timeout
    while True:
        for domain_id in order:
            handle = _try_lock(domain_id, block=False)
            if handle is not None:
                return DomainLease(domain_id, handle)
        if time.monotonic() > deadline:
            raise DomainError(
                f"no ROS domain id free in {timeout:g} s among {candidates[0]}–{candidates[-1]}"
            )
        time.sleep(0.05)


__all__ = [
    "DOMAIN_IDS",
    "LOCK_DIR",
    "VALID_DOMAIN_IDS",
    "DomainError",
    "DomainLease",
    "lease_domain",
    "parse_domain_id",
    "requested_domain",
]
