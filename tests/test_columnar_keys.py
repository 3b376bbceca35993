"""The columnar key form (issue 12): the same samples as the mapping form, the same checks and
error locations."""

from __future__ import annotations

import numpy as np
import pytest

import animcli

MAPPING = """\
channels:
  x:
    keys:
      - {t: 0, v: 0, interp: catmull-rom}
      - {t: 1, v: 2}
      - {t: 2, v: 1, interp: hermite, out: 0.5}
      - {t: 3, v: 3, in: -1}
  p: {keys: [[0, [0, 0]], [1, [1, 2]], [2, [3, 1]]]}
  r:
    interp: euler
    order: XYZ
    keys:
      - {t: 0, euler: [0, 10, 20], order: XYZ}
      - {t: 1, euler: [30, 40, 50], order: XYZ, ease: sine-in-out}
      - {t: 2, euler: [60, 100, 80], order: XYZ}
  q: {keys: [{t: 0, quat: [1, 0, 0, 0]}, {t: 1, xyzw: [0, 0, 1, 1]}, {t: 2, rotvec: [0, 90, 0]}]}
"""
COLUMNAR = """\
channels:
  x:
    keys:
      t: [0, 1, 2, 3]
      v: [0, 2, 1, 3]
      interp: [catmull-rom, null, hermite, null]
      out: [null, null, 0.5, null]
      in: [null, null, null, -1]
  p: {keys: {t: [0, 1, 2], v: [[0, 0], [1, 2], [3, 1]]}}
  r:
    interp: euler
    order: XYZ
    keys: {t: [0, 1, 2], euler: [[0, 10, 20], [30, 40, 50], [60, 100, 80]], order: XYZ,
           ease: [null, sine-in-out, null]}
  q: {keys: [{t: 0, quat: [1, 0, 0, 0]}, {t: 1, xyzw: [0, 0, 1, 1]}, {t: 2, rotvec: [0, 90, 0]}]}
"""


def test_columnar_keys_give_exactly_the_samples_of_the_mapping_form():
    a, b = animcli.loads(MAPPING), animcli.loads(COLUMNAR)
    t = np.linspace(-0.5, 3.5, 161)
    for name in a.channels:
        assert np.array_equal(a.sample(t)[name], b.sample(t)[name]), name
        assert a.channels[name].modes == b.channels[name].modes
    assert np.array_equal(a.channels["r"].written_angles, b.channels["r"].written_angles)


def test_a_bad_number_is_reported_at_its_own_place():
    text = "channels:\n  x:\n    keys:\n      t: [0, 1, 2]\n      v: [0, oops, 2]\n"
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads(text)
    assert (err.value.line, err.value.col) == (5, 14) and "keys[1].v" in str(err.value)
    text = "channels:\n  x: {keys: {t: [0, 2, 1], v: [0, 1, 2]}}\n"
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads(text)
    assert (err.value.line, err.value.col) == (2, 24) and "must increase" in str(err.value)


def test_lists_of_unequal_length_point_at_the_list():
    text = "channels:\n  x:\n    keys:\n      t: [0, 1, 2]\n      v: [0, 1]\n"
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads(text)
    assert (err.value.line, err.value.col) == (5, 10) and "'v' has 2 entries and 't' has 3" in str(err.value)


def test_a_wrong_vector_width_points_at_the_value():
    text = "channels:\n  p: {keys: {t: [0, 1], v: [[0, 0], [1, 2, 3]]}}\n"
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads(text)
    assert (err.value.line, err.value.col) == (2, 37)


def test_options_no_mode_takes_are_refused_in_columns_too():
    text = "channels:\n  x: {keys: {t: [0, 1, 2], v: [0, 1, 2], tension: [null, 0.5, null]}}\n"
    with pytest.raises(animcli.ClipError, match="tension"):
        animcli.loads(text)
