"""Numerically delicate cases stay finite and right."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import same_rotation

import animcli
from animcli import RotationChannel, ScalarChannel
from animcli import rotations as rot

MODES = ["step", "slerp", "nlerp", "axis-angle", "expmap", "euler", "squad", "spline"]


def test_squad_and_spline_with_repeated_keys():
    q = rot.quat_from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 1], [0, 0, 1], [1, 0, 0]])
    t = np.arange(5.0)
    s = np.linspace(0, 4, 401)
    for mode in MODES:
        ch = RotationChannel(t, q, interp=mode)
        out, w = ch.sample(s), ch.angular_velocity(s)
        assert np.all(np.isfinite(out)) and np.all(np.isfinite(w))
        # they pass through the equal keys exactly
        assert same_rotation(ch.sample(t[1:4]), q[1:4]) == 0.0
        inside = (s > 1) & (s < 3)
        if mode in ("squad", "spline"):
            # smooth modes swing a little between equal keys (their rates carry on through the
            # keys), but stay within a few degrees of them: far less than the 57-degree steps beside
            away = 2 * np.degrees(np.arccos(np.clip(np.abs(out[inside] @ q[1]), 0, 1)))
            assert 1.0 < away.max() < 10.0
        else:  # the others hold between equal keys
            assert same_rotation(out[inside], np.broadcast_to(q[1], out[inside].shape)) < 1e-12


def test_expmap_near_two_pi():
    # a spin whose keys' rotation vectors pass near |v| = 2π: unwrapped, the motion stays steady
    angles = np.deg2rad([0, 170, 340, 359.999, 520])  # steps under 180 degrees
    q = rot.quat_from_axis_angle(np.tile([0, 0, 1.0], (5, 1)), angles)
    t = np.cumsum([0, 1, 1, 1, 1.0])
    ch = RotationChannel(t, q, interp="expmap", shortest=False)
    s = np.linspace(0, 4, 2001)
    out = ch.sample(s)
    assert np.all(np.isfinite(out))
    w = ch.angular_velocity(s)
    assert np.all(np.isfinite(w)) and np.all(w[:, 2] > 0)  # always turning the same way


def test_euler_output_at_gimbal_lock():
    clip = animcli.loads("channels:\n  r: {keys: [{t: 0, euler: [10, 90, 30]}, {t: 1, euler: [10, 90, 30]}]}")
    q = clip.sample([0.5])["r"]
    angles, lock = rot.euler_from_quat_gimbal(q, "ZYX")
    assert lock.all() and angles[0, 2] == 0.0
    assert np.all(np.isfinite(angles))
    assert same_rotation(rot.quat_from_euler(angles, "ZYX"), q) < 1e-12


def test_bezier_handles_reaching_past_their_segment():
    t = np.array([0.0, 1.0, 2.0])
    p = np.array([0.0, 1.0, 0.0])
    opts = [{"out": (5.0, 4.0)}, {"in": (-7.0, 2.0), "out": (9.0, -3.0)}, {"in": (-3.0, 1.0)}]
    ch = ScalarChannel(t, p, interp="bezier", options=opts)
    s = np.linspace(0, 2, 2001)
    v = ch.sample(s)
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(ch.sample(s, derivative=True)))
    np.testing.assert_allclose(ch.sample(t), p, atol=1e-12)
    # each segment's handles reach 12 s in time over a 1 s segment: both are scaled by 1/12
    scaled = [{"out": (5 / 12, 4 / 12)}, {"in": (-7 / 12, 2 / 12), "out": (9 / 12, -3 / 12)}, {"in": (-3 / 12, 1 / 12)}]
    np.testing.assert_allclose(v, ScalarChannel(t, p, interp="bezier", options=scaled).sample(s), atol=1e-12)


def test_keys_a_nanosecond_apart():
    t = np.array([0.0, 1e-9, 2e-9, 1.0])
    p = np.array([0.0, 1.0, 0.0, 5.0])
    for mode in ["linear", "catmull-rom", "natural", "pchip", "akima", "tcb", "bezier", "quad-in-out"]:
        ch = ScalarChannel(t, p, interp=mode)
        s = np.concatenate((np.linspace(0, 3e-9, 31), np.linspace(0, 1, 31)))
        assert np.all(np.isfinite(ch.sample(s))), mode
        np.testing.assert_allclose(ch.sample(t), p, atol=1e-9)
    q = rot.quat_from_rotvec([[0, 0, 0], [0, 0, 0.1], [0, 0.1, 0], [1, 0, 0]])
    for mode in MODES:
        out = RotationChannel(t, q, interp=mode).sample(np.linspace(0, 1, 101))
        assert np.all(np.isfinite(out)), mode


@pytest.mark.parametrize("offset", [1e9, -1e9, 3.2e9])
def test_times_around_a_billion_seconds(offset):
    t = offset + np.array([0.0, 0.5, 1.5, 2.0])
    p = np.array([0.0, 2.0, -1.0, 1.0])
    ch = ScalarChannel(t, p, interp="natural")
    base = ScalarChannel(t - offset, p, interp="natural")
    s = np.linspace(0, 2, 201)
    # the local-time polynomial keeps precision: only the sample times' own rounding remains
    np.testing.assert_allclose(ch.sample(offset + s), base.sample((offset + s) - offset), atol=1e-9)
    q = rot.quat_from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 0], [1, 0, 0]])
    rc = RotationChannel(t, q, interp="squad")
    rb = RotationChannel(t - offset, q, interp="squad")
    assert same_rotation(rc.sample(offset + s), rb.sample((offset + s) - offset)) < 1e-9


def test_slerp_of_identical_and_antipodal_keys():
    a = rot.quat_from_rotvec([0.3, -0.2, 0.1])
    t = np.array([0.0, 1.0])
    same = RotationChannel(t, np.stack([a, a])).sample(np.linspace(0, 1, 11))
    assert same_rotation(same, np.tile(a, (11, 1))) < 1e-15
    shortest = RotationChannel(t, np.stack([a, -a])).sample(np.linspace(0, 1, 11))
    assert same_rotation(shortest, np.tile(a, (11, 1))) < 1e-15
    full_turn = RotationChannel(t, np.stack([a, -a]), shortest=False)
    out = full_turn.sample(np.linspace(0, 1, 11))
    assert np.all(np.isfinite(out))
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-15)
    speed = np.linalg.norm(full_turn.angular_velocity(np.linspace(0.05, 0.95, 10)), axis=1)
    np.testing.assert_allclose(speed, 2 * np.pi, rtol=1e-12)  # a full turn in one second


def test_overflowing_values_do_not_crash(tmp_path, capsys):
    from animcli.cli.main import main

    p = tmp_path / "huge.yaml"
    p.write_text("channels:\n  x: {interp: natural, keys: [[0, 1e308], [1, -1e308], [2, 1e308]]}\n"
                 "skeleton: {a: {translate: [x, 0], draw: [[0, 0], [1, 1]]}}\n")  # fmt: skip
    for args in (["interpolate", str(p), "--samples", "5"], ["render", str(p), "-o", str(tmp_path / "a.gif")],
                 ["plot", str(p), "-o", str(tmp_path / "a.png")]):  # fmt: skip
        code = 0
        try:
            main(args)
        except SystemExit as exc:
            code = exc.code
        err = capsys.readouterr().err
        assert code in (0, 1) and "internal error" not in err and "Traceback" not in err, err


def test_spline_with_half_turns_between_keys_stays_finite():
    # keys half a turn apart made the rate iteration diverge (SciPy's RotationSpline as well)
    t = np.array([0.0, 1.0, 3.0, 4.0, 4.0625, 5.0625])
    q = np.array([[1.0, 0, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [1, 0, 0, 0], [0, 0, 0, 1], [1, 0, 0, 0]])
    ch = RotationChannel(t, q, interp="spline")
    s = np.linspace(0, 5.0625, 2001)
    out = ch.sample(s)
    assert np.all(np.isfinite(out)) and np.all(np.isfinite(ch.angular_velocity(s)))
    assert same_rotation(ch.sample(t), q) < 1e-12
    steps = np.linalg.norm(np.diff(rot.quat_sign_continuous(out), axis=0), axis=1)
    assert steps.max() < 0.1  # continuous


@pytest.mark.parametrize("order", rot.EULER_ORDERS)
def test_middle_euler_angle_alone_is_euler_from_quats_middle(order: str) -> None:
    """check's gimbal-lock prefilter takes only the keys' middle angles: the same numbers as the
    full conversion's, at and near the singular angles too."""
    rng = np.random.default_rng(sum(map(ord, order)))
    q = rot.quat_normalize(rng.normal(size=(500, 4)))
    lock = rot.quat_from_euler(np.column_stack([rng.uniform(-3, 3, 50), np.full(50, 90.0), rng.uniform(-3, 3, 50)]),
                               order, degrees=True)  # fmt: skip
    q = np.concatenate((q, lock, -lock))
    np.testing.assert_array_equal(rot.euler_middle_from_quat(q, order), rot.euler_from_quat(q, order)[:, 1])


@pytest.mark.parametrize(
    ("order", "middle", "near"),
    [("ZYX", 89.5, 0.5), ("ZYX", -89.7, 0.3), ("ZYX", 85.0, None), ("ZXZ", 0.6, 0.6), ("ZXZ", 179.2, 0.8),
     ("zxz", 90.0, None)],
)  # fmt: skip
def test_check_says_how_near_gimbal_lock_a_channel_comes(order: str, middle: float, near: float | None) -> None:
    """Within a degree of the singular middle angle (±90° Tait–Bryan, 0° or 180° symmetric) check
    says how near, at the key that comes nearest; farther away it says nothing."""
    from animcli.checks import clip_warnings

    keys = "".join(f"      - {{t: {i}, euler: [{10 * i}, {m}, {5 * i}]}}\n" for i, m in enumerate([30, middle, 40]))
    clip = animcli.loads(f"channels:\n  r:\n    order: {order}\n    interp: slerp\n    keys:\n{keys}")
    found = [w for w in clip_warnings(clip) if w.code == "near-gimbal-lock"]
    if near is None:
        assert not found
    else:
        assert len(found) == 1 and f"within {near:.3g} degrees" in found[0].message and "t=1" in found[0].message
