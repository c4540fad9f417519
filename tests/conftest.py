"""Shared fixtures. Simulated durations stay short unless a test needs more."""

from __future__ import annotations

import pytest

from dropsim.params import load_params


@pytest.fixture(scope="session")
def baseline():
    return load_params()
