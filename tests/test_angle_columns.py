"""Angle columns are continuous along the sampled times (SPEC §2, issue 10)."""

from __future__ import annotations

import io

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import random_quats

import animcli
from animcli import rotations as rot
from animcli.cli.main import cli
from animcli.output.angle_columns import continuous_rotvecs, continuous_triples, euler_twin

ORDERS = [o for o in rot.EULER_ORDERS]


def table(text: str, *args: str) -> tuple[list[str], np.ndarray]:
    r = CliRunner().invoke(cli, ["interpolate", "-", *args], input=text, catch_exceptions=False)
    assert r.exit_code == 0, r.output
    lines = r.output.strip().splitlines()
    return lines[0].split(","), np.loadtxt(io.StringIO("\n".join(lines[1:])), delimiter=",", ndmin=2)


SPIN = (
    "channels:\n  spin: {type: rotation, keys: ["
    + ", ".join(f"{{t: {i}, euler: [{120 * i}, 0, 0]}}" for i in range(4))
    + "]}\n"
)


def test_a_full_spin_prints_without_jumps():
    # keys at 0/120/240/360 degrees came out as ..., 180, -150, ...
    _, e = table(SPIN, "--fps", "8", "--rotations", "euler:ZYX")
    np.testing.assert_allclose(e[:, 1], 120 * e[:, 0], atol=1e-9)
    _, r = table(SPIN, "--fps", "8", "--rotations", "rpy")
    np.testing.assert_allclose(r[:, 3], 120 * r[:, 0], atol=1e-9)
    _, v = table(SPIN, "--fps", "8", "--rotations", "rotvec")
    np.testing.assert_allclose(v[:, 3], 120 * v[:, 0], atol=1e-9)
    _, a = table(SPIN, "--fps", "8", "--rotations", "axis-angle")
    np.testing.assert_allclose(a[:, 4], 120 * a[:, 0], atol=1e-9)
    np.testing.assert_allclose(a[1:, 1:4], np.tile([0, 0, 1], (len(a) - 1, 1)), atol=1e-12)


def test_euler_mode_past_ninety_degrees_keeps_its_written_branch():
    # (0, 60, 0) to (0, 120, 0) printed (180, 85.7, 180) where (0, 94.3, 0) was keyed
    clip = "channels:\n  tilt: {interp: euler, keys: [{t: 0, euler: [0, 60, 0]}, {t: 1, euler: [0, 120, 0]}]}\n"
    _, e = table(clip, "--times", "0,0.25,0.5717,0.75,1", "--rotations", "euler:ZYX")
    np.testing.assert_allclose(e[:, 2], [60, 75, 60 + 60 * 0.5717, 105, 120], atol=1e-9)
    np.testing.assert_allclose(e[:, [1, 3]], 0, atol=1e-9)
    assert e[0, 2] == 60.0 and e[-1, 2] == 120.0  # the written numbers, exactly


def test_euler_mode_gives_its_written_angles_at_keys_even_the_long_way():
    clip = ("channels:\n  r: {interp: euler, order: XYZ, keys: [{t: 0, euler: [10, 20, 30]}, "
            "{t: 0.5, euler: [370, -200, 95.5]}, {t: 1.25, euler: [-260, 33.3, 0.1]}]}\n")  # fmt: skip
    _, e = table(clip, "--fps", "4", "--rotations", "euler:XYZ")
    at = {float(t): row for t, *row in e}
    assert at[0.0] == [10, 20, 30] and at[0.5] == [370, -200, 95.5] and at[1.25] == [-260, 33.3, 0.1]


def reference_filter(principal, proper, previous=None):
    """The Euler filter written out one sample at a time."""
    out = []
    for j, p in enumerate(principal):
        if previous is None and j == 0:
            out.append(p.copy())
            continue
        before = out[-1] if out else previous
        best = None
        for c in (p, euler_twin(p, proper)):
            c = c + 2 * np.pi * np.round((before - c) / (2 * np.pi))
            d = float(np.sum((c - before) ** 2))
            if best is None or d < best[0]:
                best = (d, c)
        out.append(best[1])
    return np.array(out)


def reference_grassia(q):
    """Grassia's rule written out one sample at a time."""
    v = rot.rotvec_from_quat(q)
    out = [v[0]]
    for x in v[1:]:
        theta = np.linalg.norm(x)
        axis = x / theta if theta > 0 else out[-1] / np.linalg.norm(out[-1])
        k = np.round((axis @ out[-1] - theta) / (2 * np.pi))
        out.append(axis * (theta + 2 * np.pi * k))
    return np.array(out)


def tumbling(rng, n, step):
    steps = rot.quat_from_rotvec(rng.normal(size=(n, 3)) * step)
    q = np.empty((n, 4))
    q[0] = random_quats(rng, 1)[0]
    for j in range(1, n):
        q[j] = rot.quat_multiply(steps[j], q[j - 1])
    return q


@pytest.mark.parametrize("order", ORDERS)
def test_euler_filter_equals_the_rule_sample_by_sample(order, rng):
    proper = order[0].lower() == order[2].lower()
    for _ in range(5):
        q = tumbling(rng, 300, rng.uniform(0.02, 0.6))
        p = rot.euler_from_quat(q, order)
        ref = reference_filter(p, proper)
        np.testing.assert_allclose(continuous_triples(p, proper), ref, atol=1e-9)
        cut = int(rng.integers(1, 299))
        first = continuous_triples(p[:cut], proper)
        np.testing.assert_allclose(np.concatenate((first, continuous_triples(p[cut:], proper, first[-1]))), ref,
                                   atol=1e-9)  # fmt: skip


def test_grassia_rule_sample_by_sample(rng):
    for _ in range(30):
        q = tumbling(rng, 200, rng.uniform(0.02, 1.5))
        ref = reference_grassia(q)
        np.testing.assert_allclose(continuous_rotvecs(q), ref, atol=1e-9)
        cut = int(rng.integers(1, 199))
        first = continuous_rotvecs(q[:cut])
        np.testing.assert_allclose(np.concatenate((first, continuous_rotvecs(q[cut:], first[-1]))), ref, atol=1e-9)


@pytest.mark.parametrize("rep", ["euler:zxz", "euler:YXZ", "rpy", "rotvec", "axis-angle"])
def test_columns_across_output_blocks_equal_the_whole_filter(rep, rng):
    # more rows than one output block: the state carries from block to block
    keys = "\n".join(f"      - {{t: {i}, rotvec: [{a:.6f}, {b:.6f}, {c:.6f}]}}"
                     for i, (a, b, c) in enumerate(rng.normal(size=(8, 3)) * 150))  # fmt: skip
    clip = f"units: degrees\nchannels:\n  r:\n    interp: spline\n    keys:\n{keys}\n"
    _, data = table(clip, "--samples", "20001", "--rotations", rep)
    loaded = animcli.loads(clip)
    q = rot.quat_sign_continuous(loaded.sample(data[:, 0])["r"])
    if rep in ("rotvec", "axis-angle"):
        ref = np.degrees(reference_grassia(q))
        got = data[:, 1:4] if rep == "rotvec" else data[:, 1:4] * data[:, 4:5]
    else:
        order = rep.split(":")[1] if rep.startswith("euler") else None
        p = rot.euler_from_quat(q, order) if order else rot.rpy_from_quat(q)
        ref = np.degrees(reference_filter(p, order is not None and order[0].lower() == order[2].lower()))
        got = data[:, 1:4]
    np.testing.assert_allclose(got, ref, atol=1e-7)
    assert np.abs(np.diff(got, axis=0)).max() < 10  # no jumps between neighbouring samples


def test_plot_draws_the_continuous_angles():
    from animcli.output.plot_data import from_clip
    from animcli.output.table import Representation

    data = from_clip(animcli.loads(SPIN), ["spin"], Representation.parse("euler:ZYX"))
    curve = data.panels[0].curves[0]
    np.testing.assert_allclose(curve.y, np.clip(120 * curve.t, 0, 360), atol=1e-9)
    np.testing.assert_allclose(data.panels[0].keys.y[:, 0], [0, 120, 240, 360], atol=1e-9)
