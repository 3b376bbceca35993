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


def reference_fold(s: np.ndarray, t0: float, tn: float, mode: str) -> tuple[np.ndarray, np.ndarray]:
    """SPEC §1's repeating extrapolation written out: the time inside the keys and the repetition k."""
    period = tn - t0
    k = np.floor((s - t0) / period)
    r = (s - t0) - k * period
    inner = np.where(k % 2 == 0, t0 + r, tn - r) if mode == "pingpong" else t0 + r
    return inner, k


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)
