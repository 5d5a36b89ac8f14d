"""Reference and candidate of one signal on a common time base.

The candidate's time is shifted by ``time_offset`` (added), then both are cut to their overlap,
further limited by an optional ``window``. The common time base is the reference's own samples
inside that interval, and the candidate is linearly interpolated onto them: the reference is
never resampled, so its RMS is the one its owner would compute. The original samples inside
the interval are kept as well, for peaks and plots.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tractor_ride_ros.verify.errors import VerifyError
from tractor_ride_ros.verify.signals import TimeSeries, check_series


@dataclass(frozen=True)
class AlignedPair:
    """One signal on the reference's time base, plus the original samples inside the interval."""

    name: str
    time: NDArray[np.float64]
    reference: NDArray[np.float64]
    candidate: NDArray[np.float64]
    reference_series: TimeSeries
    candidate_series: TimeSeries

    @property
    def start(self) -> float:
        """First compared time (s)."""
        return float(self.time[0])

    @property
    def end(self) -> float:
        """Last compared time (s)."""
        return float(self.time[-1])


def _clip(series: TimeSeries, start: float, end: float, offset: float) -> TimeSeries:
    time = series.time + offset
    inside = (time >= start) & (time <= end)
    return TimeSeries(series.name, time[inside], series.values[inside], series.source)


def align(
    reference: TimeSeries,
    candidate: TimeSeries,
    *,
    time_offset: float = 0.0,
    window: tuple[float, float] | None = None,
) -> AlignedPair:
    """Bring ``candidate`` onto the time base of ``reference``.

    Raises :class:`VerifyError` if they do not overlap (inside ``window``, when given) in at
    least two reference samples.
    """
    if reference.name != candidate.name:
        raise VerifyError(f"cannot align {reference.name!r} with {candidate.name!r}")
    check_series(reference)
    check_series(candidate)
    name = reference.name
    shifted = candidate.time + time_offset
    start = max(reference.time[0], shifted[0])
    end = min(reference.time[-1], shifted[-1])
    spans = (
        f"reference {reference.source} covers {reference.time[0]:.6g} to "
        f"{reference.time[-1]:.6g} s, candidate {candidate.source} covers {shifted[0]:.6g} to "
        f"{shifted[-1]:.6g} s (after a time offset of {time_offset:g} s)"
    )
    if window is not None:
        start, end = max(start, window[0]), min(end, window[1])
        spans += f", window {window[0]:g} to {window[1]:g} s"
    ref = _clip(reference, start, end, 0.0)
    if end <= start or ref.time.size < 2:
        raise VerifyError(f"signal {name!r} has no overlap to compare: {spans}")
    cand = _clip(candidate, start, end, time_offset)
    values = np.interp(ref.time, shifted, candidate.values)
    return AlignedPair(name, ref.time, ref.values, values, ref, cand)
