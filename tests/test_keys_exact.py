"""At a key's own time the output is that key's value, exactly (issue 10)."""

from __future__ import annotations

import numpy as np
import pytest

import animcli
from animcli.curves.rotation_modes import ROTATION_MODES
from animcli.curves.scalar import SCALAR_MODES

CSS = {"bezier": (0.3, 0.1, 0.7, 1.2)}
EXTRAPOLATIONS = ["constant", "linear", "cycle", "pingpong", "cycle-offset"]


@pytest.fixture
def keys(rng):
    t = np.cumsum(rng.uniform(0.1, 2.0, 8))
    return t, np.round(rng.normal(size=8) * 5, 3)


@pytest.mark.parametrize("mode", SCALAR_MODES)
def test_every_scalar_mode_hits_its_keys_exactly(mode, keys):
    t, v = keys
    for ex in EXTRAPOLATIONS:
        ch = animcli.ScalarChannel(t, v, mode, extrapolate=ex, options=[CSS] * len(t))
        assert np.array_equal(ch.sample(t), v), (mode, ex)


def test_back_out_lands_on_three():
    clip = animcli.loads("channels:\n  x: {interp: back-out, keys: [[0, 3], [1, 5], [2, 3]]}\n")
    assert clip.sample([0.0, 1.0, 2.0])["x"].tolist() == [3.0, 5.0, 3.0]


@pytest.mark.parametrize("mode", ROTATION_MODES)
@pytest.mark.parametrize("ease", [None, "back-out", "sine-in-out", "elastic-in", "bounce-out", "cubic-bezier"])
def test_every_rotation_mode_and_ease_hits_its_keys_exactly(mode, ease, keys, rng):
    t, _ = keys
    q = rng.normal(size=(len(t), 4))
    rc = animcli.RotationChannel(t, q, mode, ease=ease, options=[CSS] * len(t))
    out = rc.sample(t)
    same = np.all(out == rc.quats, axis=1) | np.all(out == -rc.quats, axis=1)
    assert same.all(), np.abs(np.abs(out) - np.abs(rc.quats)).max()


@pytest.mark.parametrize("mode", ROTATION_MODES)
def test_runs_of_key_times_give_what_the_segment_search_gives(mode, rng):
    """A take sampled at its own frames block by block (runs of the key times) gives the same
    rows as the general search does for those times: for runs from the first key, mid-take and
    to the last key."""
    t = np.cumsum(rng.uniform(0.1, 1.0, 20))
    q = rng.normal(size=(len(t), 4))
    rc = animcli.RotationChannel(t, q, mode)
    general = np.concatenate([rc.sample(t[i : i + 1]) for i in range(len(t))])  # one time: no run to find
    for a, b in [(0, len(t)), (3, 9), (9, 15), (12, 13), (14, len(t))]:
        np.testing.assert_array_equal(rc.sample(t[a:b]), general[a:b])
