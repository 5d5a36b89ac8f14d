"""Settings of the whole suite.

Hypothesis fails an example that takes longer than its deadline (200 ms by default): an
assertion on wall-clock time, which a loaded machine breaks. The suite's profile has none; a
hang is still caught by pytest's timeout (pyproject.toml).

A shell without job control starts a background command with SIGINT ignored, and every process
it starts inherits that: a tool under test that keeps Python's Ctrl-C handling (``ride_sweep``)
would then ignore the SIGINT a test sends it. The suite gives its processes the default action
back, so a test's signal means what it means in a terminal, however the suite was started.
"""

from __future__ import annotations

import signal

import pytest
from hypothesis import settings

settings.register_profile("suite", deadline=None)
settings.load_profile("suite")


def pytest_configure(config: pytest.Config) -> None:
    """Ctrl-C handled as Python does by default, in this process and the ones it starts."""
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
