"""The clip loader: what it accepts, and a pointed ClipError for everything it refuses."""

from __future__ import annotations

import os
import textwrap

import numpy as np
import pytest
from conftest import same_rotation
from hypothesis import given, settings
from hypothesis import strategies as st

import animcli
from animcli import rotations as rot

# make fuzz raises this; make test keeps it short
FUZZ_EXAMPLES = int(os.environ.get("ANIMCLI_FUZZ_EXAMPLES", "150"))

GOOD = """\
animcli: 1
name: arm
fps: 24
units: degrees
channels:
  x:      {keys: [[0, 0], [2, 10]]}
  theta1: {interp: catmull-rom, keys: [[0, 0], [1, 45], [2, 0]], extrapolate: cycle}
  pos:    {keys: [[0, [0, 0, 0]], [1, [1, 2, 0]]]}
  head:
    interp: squad
    keys:
      - {t: 0, quat: [1, 0, 0, 0]}
      - {t: 1, euler: [90, 0, 0], order: ZYX}
      - {t: 2, axis: [0, 0, 1], angle: 180}
      - {t: 3, rotvec: [0, 90, 0]}
      - {t: 4, matrix: [[1, 0, 0], [0, 0, -1], [0, 1, 0]]}
      - {t: 5, rpy: [10, 20, 30]}
"""


def test_spec_example_loads():
    clip = animcli.loads(GOOD)
    assert (clip.name, clip.fps, clip.start, clip.end) == ("arm", 24, 0, 5)
    assert [c.kind for c in clip.channels.values()] == ["scalar", "scalar", "vector", "rotation"]
    table = clip.sample(np.array([0.0, 1.0, 4.0]))
    assert table["x"].shape == (3,) and table["pos"].shape == (3, 3) and table["head"].shape == (3, 4)
    d = np.deg2rad
    expected = np.stack([
        [1, 0, 0, 0],
        rot.quat_from_euler(d([90, 0, 0]), "ZYX"),
        rot.quat_from_axis_angle([1, 0, 0], d(90)),
    ])  # fmt: skip
    assert same_rotation(table["head"], expected) < 1e-12


def test_every_form_in_radians():
    clip = animcli.loads("units: radians\nchannels:\n  r: {keys: [{t: 0, rotvec: [0, 0, 1.5]}]}")
    assert same_rotation(clip.sample([0.0])["r"], rot.quat_from_rotvec([[0, 0, 1.5]])) < 1e-15


def test_public_api(tmp_path):
    path = tmp_path / "clip.yaml"
    path.write_text(GOOD)
    clip = animcli.load(path)
    assert set(clip.sample([0.5])) == {"x", "theta1", "pos", "head"}
    ch = animcli.ScalarChannel([0, 1], [[0, 0], [2, 4]], interp="linear")
    np.testing.assert_allclose(ch.sample([0.5]), [[1, 2]])


def error_of(text: str) -> animcli.ClipError:
    with pytest.raises(animcli.ClipError) as info:
        animcli.loads(textwrap.dedent(text), source="clip.yaml")
    return info.value


@pytest.mark.parametrize(
    "text, line, where, words",
    [
        ("channels:\n  x: {keys: [[0, 0], [1, 1]\n", None, "", "YAML syntax"),
        ("", 1, "", "empty clip"),
        ("animcli: 2\nchannels: {x: {keys: [[0, 1]]}}", 1, "animcli", "not supported"),
        ("fps: -3\nchannels: {x: {keys: [[0, 1]]}}", 1, "fps", "positive"),
        ("units: grads\nchannels: {x: {keys: [[0, 1]]}}", 1, "units", "unknown units"),
        ("chanels: {x: {keys: [[0, 1]]}}", 1, "chanels", "did you mean 'channels'"),
        (
            "channels:\n  x:\n    keys:\n      - [0, 0]\n      - [1, 1]\n      - [0.5, 2]\n",
            6,
            "channels.x.keys[2][0]",
            "must increase (0.5 after 1)",
        ),
        ("channels:\n  x: {keys: [[0, 0], [1, .nan]]}", 2, "channels.x.keys[1][1]", "finite"),
        ("channels:\n  x: {keys: [[0, 0], [.inf, 1]]}", 2, "channels.x.keys[1][0]", "finite"),
        ("channels:\n  x: {keys: [[0, 0], [1, hello]]}", 2, "channels.x.keys[1][1]", "expected a number"),
        ("channels:\n  x: {interp: cubic-spline, keys: [[0, 0]]}", 2, "channels.x.interp", "unknown interpolation"),
        (
            "channels:\n  x: {keys: [{t: 0, v: 1, tensoin: 2}]}",
            2,
            "channels.x.keys[0].tensoin",
            "did you mean 'tension'",
        ),
        ("channels:\n  x: {keys: [[0, [1, 2]], [1, [1, 2, 3]]]}", 2, "channels.x.keys[1][1]", "like the first key"),
        ("channels:\n  9x: {keys: [[0, 1]]}", 2, "channels.9x", "channel names"),
        ("channels:\n  x: {keys: []}", 2, "channels.x.keys", "at least one key"),
        ("channels:\n  x: {keys: [[0, 1]], extrapolate: loop}", 2, "channels.x.extrapolate", "unknown extrapolation"),
        ("start: 3\nend: 1\nchannels: {x: {keys: [[0, 1]]}}", 2, "end", "must not be after end"),
        (
            "channels:\n  x: {interp: bezier, keys: [{t: 0, v: 0, out: [-1, 0]}, [1, 1]]}",
            2,
            "channels.x.keys[0].out[0]",
            "forward in time",
        ),
        ("channels:\n  x: {interp: cubic-bezier, keys: [[0, 0], [1, 1]]}", None, "channels.x.keys[0]", "needs 'bezier"),
        ("!!python/object/apply:os.system [echo hi]", 1, "", "not allowed"),
        ("- 1\n- 2\n", 1, "", "expected a mapping"),
    ],
)
def test_bad_input_points_at_the_problem(text, line, where, words):
    err = error_of(text)
    assert words in err.message
    assert err.where == where
    if line is not None:
        assert err.line == line
    assert str(err).startswith("clip.yaml:")


@pytest.mark.parametrize(
    "key, words",
    [
        ("{t: 1, quat: [0, 0, 0, 0]}", "zero quaternion"),
        ("{t: 1, quat: [1, 0, 0]}", "expected 4 numbers"),
        ("{t: 1, axis: [0, 0, 0], angle: 30}", "zero axis"),
        ("{t: 1, axis: [0, 0, 1]}", "needs an 'angle'"),
        ("{t: 1, euler: [1, 2, 3], order: ZYZX}", "unknown Euler order"),
        ("{t: 1, matrix: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}", "det"),
        ("{t: 1, matrix: [[2, 0, 0], [0, 1, 0], [0, 0, 1]]}", "far from any rotation"),
        ("{t: 1, matrix: [[1, 0], [0, 1]]}", "3 rows"),
        ("{t: 1, quat: [1, 0, 0, 0], euler: [0, 0, 0]}", "more than one orientation"),
        ("{t: 1, interp: slurp, quat: [1, 0, 0, 0]}", "did you mean 'slerp'"),
        ("{t: 1, ease: sine-inout, quat: [1, 0, 0, 0]}", "unknown easing"),
    ],
)
def test_bad_rotation_keys(key, words):
    err = error_of(f"channels:\n  r:\n    keys:\n      - {{t: 0, quat: [1, 0, 0, 0]}}\n      - {key}\n")
    assert words in err.message
    assert err.line == 5
    assert err.where.startswith("channels.r.keys[1]")


def test_renormalised_and_projected_keys_warn():
    clip = animcli.loads(
        "channels:\n  r:\n    keys:\n      - {t: 0, quat: [2, 0, 0, 0]}\n"
        "      - {t: 1, matrix: [[1, 0.001, 0], [0, 1, 0], [0, 0, 1]]}\n"
    )
    messages = [w.message for w in clip.warnings]
    assert any("renormalised" in m for m in messages) and any("projected" in m for m in messages)
    assert [w.line for w in clip.warnings] == [4, 5]
    np.testing.assert_allclose(np.linalg.norm(clip.sample([0.0, 1.0])["r"], axis=1), 1.0)


def test_alias_bomb_is_refused_quickly():
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for i in range(1, 12):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    err = error_of("\n".join(lines) + "\nchannels: {x: {keys: [[0, 1]]}}\n")
    assert "nodes" in err.message


def test_deep_nesting_is_refused():
    err = error_of("channels: " + "[" * 500 + "]" * 500)
    assert "nesting" in err.message


@settings(max_examples=FUZZ_EXAMPLES, deadline=None)
@given(st.one_of(st.text(max_size=300), st.binary(max_size=300)))
def test_loader_raises_only_clip_error(data):
    try:
        animcli.loads(data)
    except animcli.ClipError:
        pass


def test_long_way_warning_with_shortest_false():
    clip = animcli.loads(
        "channels:\n  r:\n    shortest: false\n    keys:\n      - {t: 0, quat: [1, 0, 0, 0]}\n"
        "      - {t: 1, axis: [0, 0, 1], angle: 270}\n"
    )
    (w,) = clip.warnings
    assert "long way" in w.message and w.line == 6 and w.where == "channels.r.keys[1]"


def test_a_duplicate_joint_name_is_reported_at_both_joints() -> None:
    text = ("animcli: 1\nchannels:\n  a: {keys: [[0, 0], [1, 1]]}\nskeleton:\n  body:\n    rotate: a\n    children:\n"
            "      arm: {translate: [1, 0]}\n  leg:\n    children:\n      arm: {translate: [0, 1]}\n")  # fmt: skip
    with pytest.raises(animcli.ClipError) as info:
        animcli.loads(text, "dup.yaml")
    err = info.value
    assert (err.line, err.col, err.where) == (11, 12, "skeleton.leg.children.arm")
    assert "skeleton.body.children.arm at line 8:12" in err.message
