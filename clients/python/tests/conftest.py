"""Shared helpers of the tests of the `reprise` module (run: `pytest clients/python/tests`)."""

import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture
def root():
    """The repository's root."""
    return ROOT


def demos(n_demos=6, n_steps=51, n_dims=3, seed=0):
    """Smooth demonstrations: (T, Y) of shapes (n_demos, n_steps) and (n_demos, n_steps, n_dims)."""
    rs = np.random.RandomState(seed)
    t = np.linspace(0.0, 1.0, n_steps)
    T = np.tile(t, (n_demos, 1))
    Y = np.empty((n_demos, n_steps, n_dims))
    for i in range(n_demos):
        for j in range(n_dims):
            a, b, c = rs.randn(3)
            Y[i, :, j] = a * np.sin(2 * np.pi * t + b) + c * t * t + 0.1 * j
    return T, Y
