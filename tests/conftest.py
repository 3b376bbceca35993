"""Shared test helpers."""

from __future__ import annotations

import numpy as np
import pytest


def random_quats(rng: np.random.Generator, n: int) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def uneven_times(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.cumsum(rng.uniform(0.1, 2.0, n)) - 0.5


def same_rotation(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance between quaternion arrays, up to sign per row."""
    return float(np.max(np.minimum(np.abs(a - b).max(-1), np.abs(a + b).max(-1))))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)
