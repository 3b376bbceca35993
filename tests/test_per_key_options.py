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


def test_in_on_the_first_key_is_kept_and_noted_where_the_segment_beside_it_takes_it():
    """What exporters write (in and out on every key) loads: the first key's in and the last
    key's out belong to no segment and are kept (issue 26); beside a mode that has no such option
    they are still refused."""
    clip = animcli.loads("channels:\n  x: {interp: hermite, keys: [{t: 0, v: 0, in: 1}, [1, 1]]}\n")
    assert clip.channels["x"].curve.options[0]["in"] == 1.0
    notes = [w for w in clip.warnings if w.code == "end-tangent"]
    assert len(notes) == 1 and notes[0].level == "info" and "keys[0].in" in notes[0].message
    with pytest.raises(animcli.ClipError, match="no segment is arriving"):
        animcli.loads("channels:\n  x: {interp: linear, keys: [{t: 0, v: 0, in: 1}, [1, 1]]}\n")


def test_a_uniform_key_list_with_in_and_out_on_every_key_loads_and_round_trips() -> None:
    from animcli.formats.yaml_clip import dump

    text = """channels:
  h: {interp: hermite, keys: [{t: 0, v: 0, in: 2, out: 1}, {t: 1, v: 1, in: 0, out: 0}, {t: 2, v: 0, in: -1, out: -3}]}
  b:
    interp: bezier
    keys: [{t: 0, v: 0, in: [-0.2, -0.1], out: [0.3, 0.5]}, {t: 1, v: 1, in: [-0.3, 0], out: [0.3, 0]}]
  r:
    type: rotation
    interp: hermite
    keys: [{t: 0, quat: [1, 0, 0, 0], in: [0, 0, 0, 0.1], out: [0, 0, 0, 0.5]},
           {t: 1, quat: [0.7071, 0, 0, 0.7071], in: [0, 0, 0, 0.2], out: [0, 0, 0, 0.3]}]
"""
    clip = animcli.loads(text)
    assert sorted(w.where for w in clip.warnings if w.code == "end-tangent") == [
        "channels.b",
        "channels.h",
        "channels.r",
    ]
    back = animcli.loads(dump(clip))
    t = np.linspace(-1, 3, 81)
    for name in ("h", "b", "r"):
        assert np.array_equal(back.sample(t)[name], clip.sample(t)[name])
        assert back.channels[name].curve.options[0].get("in") is not None  # kept as written


def test_under_linear_extrapolation_the_end_tangents_set_the_slope_beyond_the_keys() -> None:
    """As Blender's end handles do: before the first key along its in, after the last along its out."""
    clip = animcli.loads("""channels:
  h: {interp: hermite, extrapolate: linear, keys: [{t: 0, v: 0, in: 2, out: 1}, {t: 1, v: 1}, {t: 2, v: 0, out: -3}]}
  b: {interp: bezier, extrapolate: linear, keys: [{t: 0, v: 0, in: [-0.2, -0.1], out: [0.3, 0.5]}, {t: 1, v: 1}]}
  plain: {interp: hermite, extrapolate: linear, keys: [{t: 0, v: 0, out: 1}, {t: 1, v: 1, in: 0.5}]}
""")
    got = clip.sample(np.array([-1.0, 3.0]))
    assert np.allclose(got["h"], [-2.0, -3.0])
    assert np.isclose(got["b"][0], -0.5)  # the handle's dv / dt = -0.1 / -0.2
    assert np.allclose(got["plain"], [-1.0, 1.0 + 2 * 0.5])  # no outer tangents: the curve's own end slopes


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
