from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import welch

from tractor_ride_ros.model.errors import RoadError
from tractor_ride_ros.model.iso8608 import (
    BAND,
    CLASSES,
    N0,
    class_limits,
    displacement_psd,
    iso8608_road,
)

SPACING = 0.05


def _estimated_gd_n0(z: np.ndarray) -> float:
    """Welch PSD, referred to n0 by (n/n0)^2 and averaged over the inner part of the band."""
    n, psd = welch(z, fs=1.0 / SPACING, nperseg=4096)
    inner = (n >= 0.05) & (n <= 2.0)
    return float(np.mean(psd[inner] * (n[inner] / N0) ** 2))


def test_class_means_follow_the_standard() -> None:
    assert CLASSES["A"] == pytest.approx(16e-6)
    assert CLASSES["C"] == pytest.approx(256e-6)
    assert CLASSES["G"] == pytest.approx(65536e-6)
    assert CLASSES["H"] == pytest.approx(262144e-6)
    assert class_limits("B") == pytest.approx((32e-6, 128e-6))


def test_displacement_psd_falls_with_the_square_of_frequency() -> None:
    np.testing.assert_allclose(
        displacement_psd(np.array([0.1, 0.2, 1.0]), "C"), [256e-6, 64e-6, 2.56e-6]
    )


@pytest.mark.parametrize("road_class", ["A", "C", "E", "H"])
@pytest.mark.parametrize("seed", [0, 7])
def test_estimated_psd_lies_inside_the_class(road_class: str, seed: int) -> None:
    road = iso8608_road(
        road_class, length_m=2000.0, spacing_m=SPACING, seed=seed, track_correlation=0.5
    )
    lower, upper = class_limits(road_class)
    for z in (road.z_left, road.z_right):
        estimate = _estimated_gd_n0(z)
        assert lower < estimate < upper
        assert estimate == pytest.approx(CLASSES[road_class], rel=0.1)


def test_frequencies_outside_the_band_carry_no_energy() -> None:
    road = iso8608_road("D", length_m=2000.0, spacing_m=SPACING, seed=3)
    spectrum = np.abs(np.fft.rfft(road.z_left - road.z_left.mean()))
    n = np.fft.rfftfreq(road.z_left.size, d=SPACING)
    outside = (n > 0) & ((n < BAND[0]) | (n > BAND[1]))
    inside = (n >= BAND[0]) & (n <= BAND[1])
    assert spectrum[outside].max() < 1e-9 * spectrum[inside].max()


def test_same_seed_gives_the_same_road_and_another_seed_another() -> None:
    first = iso8608_road("C", length_m=100.0, spacing_m=SPACING, seed=42, track_correlation=0.3)
    again = iso8608_road("C", length_m=100.0, spacing_m=SPACING, seed=42, track_correlation=0.3)
    other = iso8608_road("C", length_m=100.0, spacing_m=SPACING, seed=43, track_correlation=0.3)
    np.testing.assert_array_equal(first.to_rows(), again.to_rows())
    assert not np.allclose(first.z_left, other.z_left)


def test_road_covers_its_length_from_its_start_and_starts_level() -> None:
    road = iso8608_road("C", length_m=260.0, spacing_m=SPACING, seed=1, start_m=-5.0)
    assert road.extent[0] == -5.0
    assert road.extent[1] >= 255.0
    np.testing.assert_allclose(np.diff(road.x), SPACING)
    assert road.z_left[0] == 0.0
    assert road.z_right[0] == 0.0


def _slope_correlation(correlation: float, seed: int) -> float:
    road = iso8608_road(
        "C", length_m=1000.0, spacing_m=SPACING, seed=seed, track_correlation=correlation
    )
    return float(np.corrcoef(np.diff(road.z_left), np.diff(road.z_right))[0, 1])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_zero_correlation_gives_nearly_uncorrelated_tracks(seed: int) -> None:
    assert abs(_slope_correlation(0.0, seed)) < 0.05


@pytest.mark.parametrize("correlation", [0.3, 0.5, 0.9])
def test_partial_correlation_is_met(correlation: float) -> None:
    assert _slope_correlation(correlation, 5) == pytest.approx(correlation, abs=0.05)


def test_full_correlation_gives_identical_tracks() -> None:
    road = iso8608_road("E", length_m=200.0, spacing_m=SPACING, seed=9, track_correlation=1.0)
    np.testing.assert_array_equal(road.z_left, road.z_right)


def test_left_track_does_not_depend_on_the_correlation() -> None:
    a = iso8608_road("C", length_m=50.0, spacing_m=SPACING, seed=4, track_correlation=0.0)
    b = iso8608_road("C", length_m=50.0, spacing_m=SPACING, seed=4, track_correlation=0.8)
    np.testing.assert_array_equal(a.z_left, b.z_left)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"road_class": "I"}, "unknown ISO 8608 class 'I'"),
        ({"road_class": "c"}, "unknown ISO 8608 class 'c'"),
        ({"length_m": 0.0}, "length_m must be positive"),
        ({"spacing_m": -0.1}, "spacing_m must be positive"),
        ({"track_correlation": 1.5}, r"track_correlation must be in \[0, 1\]"),
        ({"length_m": 0.1}, "must span several samples"),
    ],
)
def test_bad_arguments_are_refused(kwargs: dict, message: str) -> None:
    arguments = {"road_class": "C", "length_m": 10.0, "spacing_m": SPACING, "seed": 0} | kwargs
    with pytest.raises(RoadError, match=message):
        iso8608_road(arguments.pop("road_class"), **arguments)
