"""One rule for each kind of input, wherever it is written (issue 10): names that would break
tables, a skeleton's dimension, orientations at the float limits, matrices and axes."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

import animcli
from animcli.cli.main import cli


def convert(*args: str):
    return CliRunner().invoke(cli, ["convert", *args])


PENDULUM = """\
channels:
  swing: {keys: [[0, -30], [1, 30]]}
skeleton:
  rod: {rotate: swing, draw: [[0, 0], [0, -5]]}
"""


def test_the_simplest_pendulum_is_2d():
    clip = animcli.loads(PENDULUM)
    assert clip.skeleton.dim == 2


def test_a_joint_without_translate_does_not_make_a_skeleton_3d():
    text = """\
channels:
  x: {keys: [[0, 0], [1, 2]]}
  a: {keys: [[0, 0], [1, 90]]}
skeleton:
  body:
    translate: [x, 0]
    children:
      arm: {rotate: a, draw: [[0, 0], [1, 0]]}
"""
    assert animcli.loads(text).skeleton.dim == 2


def test_the_error_names_the_joint_that_made_it_3d():
    text = """\
channels:
  a: {keys: [[0, 0], [1, 90]]}
skeleton:
  base:
    translate: [0, 0, 1]
    children:
      arm: {rotate: a}
"""
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads(text)
    msg = str(err.value)
    assert "skeleton.base.children.arm.rotate" in msg and "'base' has a 3-component translate" in msg
    assert err.value.line == 7


def test_a_channel_named_t_is_refused_with_its_location():
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads("channels:\n  x: {keys: [[0, 0]]}\n  t: {keys: [[0, 1], [1, 2]]}\n")
    assert (err.value.line, err.value.col) == (3, 3) and "time column" in str(err.value)


@pytest.mark.parametrize("name", ['"x,y"', '""', '"a.b"', '"1st"', '"with space"'])
def test_joint_names_follow_the_channel_name_grammar(name):
    text = (
        f"channels:\n  a: {{keys: [[0, 0], [1, 9]]}}\nskeleton:\n  body:\n    children:\n      {name}: {{rotate: a}}\n"
    )
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads(text)
    assert err.value.line == 6 and "joint names" in str(err.value)


def test_a_good_clip_keeps_one_column_per_name_in_json():
    text = PENDULUM.replace("swing", "t_swing")
    r = CliRunner().invoke(cli, ["interpolate", "-", "--joints", "--samples", "3", "--format", "json"], input=text)
    import json

    data = json.loads(r.output)
    assert list(data) == ["t", "t_swing", "rod.px", "rod.py"] and data["t"] == [0.0, 0.5, 1.0]


@pytest.mark.parametrize(
    ("values", "expected"),
    [
        (("1e200", "0", "0", "0"), [1.0, 0.0, 0.0, 0.0]),
        (("1e-200", "0", "0", "0"), [1.0, 0.0, 0.0, 0.0]),
        (("0", "1e300", "1e300", "0"), [0.0, 2**-0.5, 2**-0.5, 0.0]),
        (("0", "0", "5e-324", "0"), [0.0, 0.0, 1.0, 0.0]),
    ],
)
def test_quaternions_at_the_float_limits(values, expected):
    r = convert("quat", "quat", *values)
    assert r.exit_code == 0, r.output
    np.testing.assert_allclose([float(x) for x in r.stdout.split()], expected, atol=1e-15)
    clip = animcli.loads(f"channels:\n  r: {{keys: [{{t: 0, quat: [{', '.join(values)}]}}]}}\n")
    np.testing.assert_allclose(np.abs(clip.sample([0.0])["r"][0]), np.abs(expected), atol=1e-15)


def test_only_true_zeros_are_refused():
    r = convert("quat", "quat", "0", "0", "0", "0")
    assert r.exit_code == 1
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads("channels:\n  r: {keys: [{t: 0, quat: [0, 0, 0, 0]}]}\n")
    assert err.value.line == 2 and "zero quaternion" in str(err.value)


def test_a_huge_rotation_vector_is_a_rotation_not_a_crash():
    clip = animcli.loads("channels:\n  r: {keys: [{t: 0, rotvec: [1e300, 1e300, 0]}, {t: 1, rotvec: [0, 0, 1e200]}]}\n")
    q = clip.sample(np.linspace(0, 1, 5))["r"]
    assert np.all(np.isfinite(q)) and np.allclose(np.linalg.norm(q, axis=1), 1)


def test_a_non_finite_number_is_refused_with_its_location():
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads("channels:\n  r: {keys: [{t: 0, rotvec: [1e400, 0, 0]}]}\n")
    assert err.value.line == 2


def test_convert_and_the_loader_refuse_the_same_matrix():
    r = convert("matrix", "quat", "2", "0", "0", "0", "2", "0", "0", "0", "2")
    assert r.exit_code == 1 and "far from any rotation" in r.output
    with pytest.raises(animcli.ClipError, match="far from any rotation"):
        animcli.loads("channels:\n  r: {keys: [{t: 0, matrix: [[2, 0, 0], [0, 2, 0], [0, 0, 2]]}]}\n")
    # and both project a nearly orthonormal one with a warning
    r = convert("matrix", "quat", "1.001", "0", "0", "0", "1", "0", "0", "0", "1")
    assert r.exit_code == 0 and "projected" in r.output


def test_a_zero_axis_is_refused_in_a_skeleton_as_in_keys():
    text = "channels:\n  x: {keys: [[0, 0], [1, 1]]}\nskeleton:\n  body: {rotate: {axis: [0, 0, 0], angle: 90}}\n"
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads(text)
    assert err.value.line == 4 and "zero axis" in str(err.value)
    r = convert("axis-angle", "quat", "0", "0", "0", "90")
    assert r.exit_code == 1 and "zero axis" in r.output
    # the identity with a zero axis is fine everywhere
    assert convert("axis-angle", "quat", "0", "0", "0", "0").exit_code == 0


def test_render_draws_the_pendulum(tmp_path):
    p = tmp_path / "p.yaml"
    p.write_text(PENDULUM)
    out = str(tmp_path / "p.gif")
    cmd = [sys.executable, "-c", "from animcli.cli import main; main()", "render", str(p), "-o", out, "--size", "40x40"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("rep", ["quat", "xyzw", "matrix", "rotvec", "axis-angle", "euler:ZYX", "rpy"])
def test_no_two_output_columns_share_a_name(rep):
    # SPEC §2: channels and joints may share names; their columns never clash, in any form
    text = """\
channels:
  arm: {keys: [[0, [0, 0]], [1, [1, 2]]]}
  r: {keys: [{t: 0, quat: [1, 0, 0, 0]}, {t: 1, rpy: [0, 0, 90]}]}
  x: {keys: [[0, 0], [1, 90]]}
skeleton:
  arm: {translate: arm, rotate: x, children: {r: {translate: [1, 0]}, x: {translate: [0, 1]}}}
"""
    r = CliRunner().invoke(cli, ["interpolate", "-", "--samples", "2", "--joints", "--derivative", "--rotations", rep],
                           input=text)  # fmt: skip
    assert r.exit_code == 0, r.output
    header = r.output.splitlines()[0].split(",")
    assert len(header) == len(set(header)) and header.count("t") == 1
