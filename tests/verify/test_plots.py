from __future__ import annotations

import numpy as np
from matplotlib.colors import to_rgb
from matplotlib.image import imread

from tractor_ride_ros.verify.alignment import align
from tractor_ride_ros.verify.metrics import Verification, signal_metrics
from tractor_ride_ros.verify.plots import (
    CANDIDATE_COLOUR,
    REFERENCE_COLOUR,
    signal_figure,
    write_plots,
)
from tractor_ride_ros.verify.signals import TimeSeries


def _verification():
    t = np.arange(0.0, 5.0, 0.01)
    reference = TimeSeries("roll", t, 0.05 * np.sin(2 * np.pi * t), "ref.mcap")
    candidate = TimeSeries("roll", t, 0.04 * np.sin(2 * np.pi * t), "cand.mcap")
    metrics = signal_metrics(align(reference, candidate))
    return Verification("ref.mcap", "cand.mcap", 5.0, None, 0.0, None, [metrics])


def test_the_figure_shows_reference_and_candidate_in_degrees_with_labels():
    verification = _verification()
    figure = signal_figure(verification.signals[0])
    axes = figure.axes[0]
    lines = axes.get_lines()
    assert [line.get_label() for line in lines] == ["Reference", "Candidate"]
    np.testing.assert_allclose(np.max(lines[0].get_ydata()), np.degrees(0.05), rtol=1e-3)
    np.testing.assert_allclose(np.max(lines[1].get_ydata()), np.degrees(0.04), rtol=1e-3)
    assert axes.get_xlabel() == "Time (s)"
    assert axes.get_ylabel() == "Roll angle (deg)"
    assert "roll angle" in axes.get_title()
    assert axes.get_legend() is not None


def test_the_png_shows_both_curves(tmp_path):
    paths = write_plots(_verification(), tmp_path / "plots")
    image = imread(paths["roll"])[:, :, :3]
    for colour in (REFERENCE_COLOUR, CANDIDATE_COLOUR):
        target = np.array(to_rgb(colour))
        close = np.all(np.abs(image - target) < 0.05, axis=2)
        assert close.sum() > 200
