"""Per-key modes read only their own options (issue 10): a key's `out` belongs to the segment
leaving it, its `in` to the segment arriving at it; anything else is refused with its place."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

import animcli

MIXED = """\
channels:
  x:
    keys:
      - {t: 0, v: 0, interp: hermite, out: 1}
      - {t: 1, v: 2, interp: bezier, in: 0.5, out: [0.3, 1]}
      - {t: 2, v: 1, in: [-0.4, 0.2]}
"""
BEZIER_ONLY = """\
channels:
  x:
    interp: bezier
    keys:
      - {t: 1, v: 2, out: [0.3, 1]}
      - {t: 2, v: 1, in: [-0.4, 0.2]}
"""


def test_bezier_beside_hermite_loads_and_each_reads_its_own_options():
    clip = animcli.loads(MIXED)  # was: "could not broadcast input array from shape (2,) into shape (1,)"
    s = np.linspace(0, 1, 101)
    ref = CubicHermiteSpline([0, 1], [0, 2], [1, 0.5])(s)
    np.testing.assert_allclose(clip.sample(s)["x"], ref, atol=1e-12)
    s = np.linspace(1, 2, 101)
    np.testing.assert_allclose(clip.sample(s)["x"], animcli.loads(BEZIER_ONLY).sample(s)["x"], atol=1e-12)


def test_the_api_ignores_options_of_other_modes_beside_a_key():
    ch = animcli.ScalarChannel([0, 1, 2], [0, 2, 1], ["hermite", "bezier", "bezier"],
                               options=[{"out": 1.0}, {"in": 0.5, "out": (0.3, 1.0)}, {"in": (-0.4, 0.2)}])  # fmt: skip
    s = np.linspace(0, 1, 11)
    np.testing.assert_allclose(ch.sample(s), CubicHermiteSpline([0, 1], [0, 2], [1, 0.5])(s), atol=1e-12)


@pytest.mark.parametrize(
    ("key", "where", "words"),
    [
        ("{t: 1, v: 2, in: 0.5}", "keys[1].in", "linear"),  # the arriving segment is linear
        ("{t: 1, v: 2, out: 0.5}", "keys[1].out", "linear"),
        ("{t: 1, v: 2, tension: 0.5}", "keys[1].tension", "tcb"),
        ("{t: 1, v: 2, slope: 0.5}", "keys[1].slope", "hermite"),
        ("{t: 1, v: 2, bezier: [0.1, 0, 0.9, 1]}", "keys[1].bezier", "cubic-bezier"),
    ],
)
def test_an_option_no_governing_mode_takes_is_refused_with_its_location(key, where, words):
    text = f"channels:\n  x:\n    keys:\n      - [0, 0]\n      - {key}\n      - [2, 0]\n"
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads(text)
    assert err.value.line == 5 and err.value.col > 7
    assert where in str(err.value) and words in str(err.value)


def test_in_on_the_first_key_is_refused():
    with pytest.raises(animcli.ClipError, match="no segment is arriving"):
        animcli.loads("channels:\n  x: {interp: hermite, keys: [{t: 0, v: 0, in: 1}, [1, 1]]}\n")


def test_per_key_data_a_caller_can_reach_is_immutable() -> None:
    """Per-key lists were shared between unrelated curves: ``a.modes[0] = "step"`` changed ``b``'s
    and every later channel's modes (issue 25, 16)."""
    from animcli import RotationChannel, ScalarChannel

    a = ScalarChannel([0, 1, 2], [0, 1, 0], "linear")
    b = ScalarChannel([0, 1, 2], [5, 6, 7], "linear")
    r = RotationChannel([0, 1, 2], [[1, 0, 0, 0]] * 3, "slerp", options=[{"in": [1, 0, 0, 0]}] * 3)
    for per_key in (a.modes, a.options, r.modes, r.eases, r.options):
        with pytest.raises(TypeError):
            per_key[0] = "step"  # type: ignore[index]
    with pytest.raises(TypeError):
        r.options[0]["in"] = None  # type: ignore[index]
    assert b.modes == ("linear",) * 3 and ScalarChannel([0, 1, 2], [0, 0, 0]).modes == ("linear",) * 3
