from __future__ import annotations

import math

import numpy as np
import pytest

from tractor_ride_ros.verify.alignment import align
from tractor_ride_ros.verify.metrics import (
    correlation,
    nrmse,
    peak,
    percentage_difference,
    rms,
    signal_metrics,
)
from tractor_ride_ros.verify.signals import TimeSeries

# Table 2 of the paper: (Proposed, TruckSim, percentage); TruckSim is the reference.
TABLE_2 = [
    ("roll", 0.0231, 0.0239, 3.35),
    ("pitch", 0.1125, 0.1176, 4.34),
    ("vertical_acceleration", 0.1176, 0.1227, 4.16),
]


@pytest.mark.parametrize(("name", "proposed", "trucksim", "expected"), TABLE_2)
def test_percentage_difference_reproduces_the_papers_table_2(name, proposed, trucksim, expected):
    assert round(percentage_difference(trucksim, proposed), 2) == expected


def test_percentage_difference_is_undefined_for_a_zero_reference_unless_both_are_zero():
    assert percentage_difference(0.0, 0.1) is None
    assert percentage_difference(0.0, 0.0) == 0.0


def test_rms_of_a_sine_of_amplitude_a_is_a_over_root_two():
    t = np.linspace(0.0, 10.0, 100_001)
    assert rms(2.5 * np.sin(2 * np.pi * t)) == pytest.approx(2.5 / math.sqrt(2), rel=1e-4)


def test_rms_of_a_sine_with_an_offset_includes_the_offset():
    t = np.linspace(0.0, 10.0, 100_001)
    assert rms(1.0 + np.sin(2 * np.pi * t)) == pytest.approx(math.sqrt(1.5), rel=1e-4)


def test_peak_is_the_signed_sample_of_largest_magnitude_and_its_time():
    t = np.linspace(0.0, 4.0, 4001)
    value, at = peak(t, 0.5 * np.exp(-((t - 1.2) ** 2)) - 0.8 * np.exp(-((t - 3.1) ** 2) * 50))
    assert value == pytest.approx(-0.8 + 0.5 * math.exp(-(1.9**2)), abs=1e-4)
    assert at == pytest.approx(3.1, abs=2e-3)
    value, at = peak(t, -3.0 * np.sin(2 * np.pi * t))
    assert value == pytest.approx(-3.0)
    assert at == pytest.approx(0.25)


def test_correlation_of_a_sine_with_itself_is_one_and_with_its_negative_minus_one():
    t = np.linspace(0.0, 5.0, 5001)
    x = np.sin(2 * np.pi * t)
    assert correlation(x, x) == pytest.approx(1.0)
    assert correlation(x, -x) == pytest.approx(-1.0)
    assert correlation(x, np.ones_like(x)) is None


def test_nrmse_of_a_candidate_in_antiphase_is_two_hundred_percent():
    t = np.linspace(0.0, 5.0, 5001)
    x = np.sin(2 * np.pi * t)
    assert nrmse(x, x) == 0.0
    assert nrmse(x, -x) == pytest.approx(200.0)


def _series(name, time, values, source):
    return TimeSeries(name, time, values, source)


def test_a_phase_shifted_candidate_passes_the_papers_criterion_but_not_the_nrmse():
    t = np.arange(0.0, 10.0 + 1e-9, 0.01)
    reference = _series("roll", t, 0.05 * np.sin(2 * np.pi * 0.5 * t), "ref")
    candidate = _series("roll", t, 0.05 * np.sin(2 * np.pi * 0.5 * t - np.pi / 2), "cand")
    pair = align(reference, candidate)
    loose = signal_metrics(pair, threshold=5.0)
    assert loose.percentage_difference < 1.0
    assert loose.passed
    assert loose.nrmse > 100.0
    assert abs(loose.correlation) < 0.05
    strict = signal_metrics(pair, threshold=5.0, nrmse_threshold=10.0)
    assert not strict.passed


def test_a_zero_reference_fails_a_nonzero_candidate_without_dividing_by_zero():
    t = np.arange(0.0, 1.0, 0.01)
    pair = align(_series("roll", t, np.zeros_like(t), "r"), _series("roll", t, 0.01 + 0 * t, "c"))
    metrics = signal_metrics(pair)
    assert metrics.percentage_difference is None
    assert metrics.nrmse is None
    assert not metrics.passed
