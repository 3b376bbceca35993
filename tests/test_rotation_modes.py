"""Rotation channels against SciPy's Slerp and RotationSpline, numpy-quaternion's squad, and
the SPEC's definitions of the other modes; and the properties each mode promises."""

from __future__ import annotations

import numpy as np
import pytest
import quaternion as npq
from conftest import random_quats, reference_fold, same_rotation, uneven_times
from scipy.spatial.transform import Rotation, RotationSpline, Slerp

from animcli import RotationChannel
from animcli import rotations as rot

MODES = ["step", "slerp", "nlerp", "axis-angle", "expmap", "euler", "squad", "spline"]


def scipy_rot(q):
    return Rotation.from_quat(np.roll(q, -1, axis=-1))


def wxyz(r):
    return np.roll(r.as_quat(), 1, axis=-1)


@pytest.fixture
def keys(rng):
    t = uneven_times(rng, 12)
    return t, rot.quat_sign_continuous(random_quats(rng, 12))


@pytest.fixture
def grid(keys):
    t, _ = keys
    return np.linspace(t[0], t[-1], 5001)


def finite_difference_rate(ch, s, h=1e-6):
    qa, qb, qm = ch.sample(s - h), ch.sample(s + h), ch.sample(s)
    qb = np.where(np.sum(qa * qb, -1, keepdims=True) < 0, -qb, qb)
    qm = np.where(np.sum(qa * qm, -1, keepdims=True) < 0, -qm, qm)
    return rot.angular_velocity_from_derivative(qm, (qb - qa) / (2 * h))


def test_slerp_equals_scipy(keys, grid):
    t, q = keys
    assert same_rotation(RotationChannel(t, q).sample(grid), wxyz(Slerp(t, scipy_rot(q))(grid))) < 1e-14


def test_spline_equals_scipy(keys, grid):
    t, q = keys
    ch = RotationChannel(t, q, interp="spline")
    ref = RotationSpline(t, scipy_rot(q))
    assert same_rotation(ch.sample(grid), wxyz(ref(grid))) < 1e-12
    # SciPy's rate is body-frame; ours world-frame
    body = ref(grid, 1)
    np.testing.assert_allclose(ch.angular_velocity(grid), scipy_rot(ch.sample(grid)).apply(body), atol=1e-9)


def random_walk(rng, n, step=0.7):
    """Keys that turn up to about ``step`` radians from one to the next, as animation keys do."""
    steps = rot.quat_from_rotvec(rng.normal(size=(n, 3)) * step / np.sqrt(3))
    q = np.empty_like(steps)
    q[0] = steps[0]
    for j in range(1, n):
        q[j] = rot.quat_multiply(steps[j], q[j - 1])
    return rot.quat_sign_continuous(q)


def test_squad_equals_numpy_quaternion_on_even_keys(rng):
    # SPEC §1: on evenly spaced keys squad is Shoemake's, as numpy-quaternion computes it
    for start, dt in ((0.0, 1.0), (-0.4, 1 / 30), (2.0, 0.37)):
        t = start + dt * np.arange(12)
        q = random_walk(rng, len(t))
        grid = np.linspace(t[0], t[-1], 3001)
        ref = npq.as_float_array(npq.squad(npq.as_quat_array(q), t, grid))
        assert same_rotation(RotationChannel(t, q, interp="squad").sample(grid), ref) < 1e-13


def squad_by_formula(t, q, s):
    """SPEC §1's squad written out with numpy-quaternion's own log, exp and slerp."""
    Q = npq.as_quat_array(q)
    dt = np.diff(t)
    L = [np.log(Q[i].inverse() * Q[i + 1]) for i in range(len(t) - 1)]  # half-angle (pure) quaternions
    D = [L[0] / dt[0]] + [(L[i - 1] + L[i]) / (dt[i - 1] + dt[i]) for i in range(1, len(t) - 1)] + [L[-1] / dt[-1]]
    out = []
    for x in s:
        i = min(max(int(np.searchsorted(t, x, side="right")) - 1, 0), len(t) - 2)
        u = (x - t[i]) / dt[i]
        a = Q[i] * np.exp((dt[i] * D[i] - L[i]) / 2)
        b = Q[i + 1] * np.exp((L[i] - dt[i] * D[i + 1]) / 2)
        p = npq.slerp_evaluate(Q[i], Q[i + 1], u)
        r = npq.slerp_evaluate(a, b, u)
        out.append(npq.as_float_array(npq.slerp_evaluate(p, r, 2 * u * (1 - u))))
    return np.array(out)


def frame_like_times(rng, n):
    """Key times on a 30 fps grid with gaps from one frame to two seconds, as real keys are."""
    return np.cumsum(rng.choice([1, 1, 2, 5, 15, 60], size=n)) / 30.0


def test_squad_on_uneven_keys_equals_the_formula(rng):
    for _ in range(4):
        t = frame_like_times(rng, 9)
        q = random_walk(rng, len(t), 1.0)
        s = rng.uniform(t[0], t[-1], 200)
        assert same_rotation(RotationChannel(t, q, interp="squad").sample(s), squad_by_formula(t, q, s)) < 1e-12


def test_squad_stays_near_keys_one_frame_apart():
    # issue 10: keys at 0, 1/30 and 2 s only 15-25 degrees apart swung ~160 degrees away
    t = np.array([0.0, 1 / 30, 2.0])
    q = rot.quat_from_rotvec(np.deg2rad([[0, 0, 0], [0, 0, 15], [25, 0, 25]]))
    s = np.linspace(0, 2, 4001)
    out = RotationChannel(t, q, interp="squad").sample(s)
    away = np.min([np.degrees(2 * np.arccos(np.clip(np.abs(out @ k), 0, 1))) for k in q], axis=0)
    assert away.max() < 30


def test_squad_is_continuous_and_c1_on_random_uneven_keys(rng):
    # frame-like spacing and steps up to ~170 degrees: no jumps, and the analytic angular
    # velocity left and right of every key agrees
    for _ in range(5):
        t = frame_like_times(rng, 10)
        steps = rng.normal(size=(len(t), 3))
        steps *= (rng.uniform(0.05, np.deg2rad(170), len(t)) / np.linalg.norm(steps, axis=1))[:, None]
        q = np.empty((len(t), 4))
        q[0] = rot.quat_from_rotvec(steps[0])
        for j in range(1, len(t)):
            q[j] = rot.quat_multiply(rot.quat_from_rotvec(steps[j]), q[j - 1])
        ch = RotationChannel(t, q, interp="squad")
        inner = t[1:-1]
        h = 1e-9 * (1 + np.abs(inner))
        left, right = ch.angular_velocity(inner - h), ch.angular_velocity(inner + h)
        np.testing.assert_allclose(left, right, atol=1e-4 * (1 + np.abs(left).max()))
        for i in range(len(t) - 1):  # within each segment: steps shrink with the sample spacing
            coarse = np.linspace(t[i], t[i + 1], 201)
            fine = np.linspace(t[i], t[i + 1], 2001)

            def biggest_step(x, ch=ch):
                return np.max(np.linalg.norm(np.diff(rot.quat_sign_continuous(ch.sample(x)), axis=0), axis=1))

            assert biggest_step(fine) < 0.2 * biggest_step(coarse) + 1e-12


def test_nlerp_definition(keys, rng):
    t, q = keys
    s = rng.uniform(t[0], t[-1], 300)
    i = np.clip(np.searchsorted(t, s, side="right") - 1, 0, len(t) - 2)
    u = (s - t[i]) / (t[i + 1] - t[i])
    n = (1 - u)[:, None] * q[i] + u[:, None] * q[i + 1]
    expected = n / np.linalg.norm(n, axis=1, keepdims=True)
    for name in ("nlerp", "lerp"):
        assert same_rotation(RotationChannel(t, q, interp=name).sample(s), expected) < 1e-14


def test_axis_angle_equals_slerp(keys, grid):
    t, q = keys
    a = RotationChannel(t, q, interp="axis-angle").sample(grid)
    assert same_rotation(a, RotationChannel(t, q).sample(grid)) < 1e-13


def test_expmap_definition_and_grassia_rule():
    # a steady spin about z by 120 degrees per key: principal vectors would jump at 180
    t = np.arange(5.0)
    q = rot.quat_from_rotvec(np.outer(np.arange(5) * np.deg2rad(120), [0, 0, 1]))
    ch = RotationChannel(t, q, interp="expmap", shortest=False)
    s = np.linspace(0, 4, 401)
    expected = rot.quat_from_rotvec(np.outer(s * np.deg2rad(120), [0, 0, 1]))
    assert same_rotation(ch.sample(s), expected) < 1e-12


def test_euler_mode_keeps_written_angles():
    t = np.array([0.0, 1.0])
    for spin in (100.0, -260.0):
        angles = np.deg2rad([[0.0, 0, 0], [spin, 0, 0]])
        q = rot.quat_from_euler(angles, "ZYX")
        ch = RotationChannel(t, q, interp="euler", order="ZYX", euler_keys=angles, shortest=False)
        mid = ch.sample(0.5)
        expected = rot.quat_from_euler(np.deg2rad([spin / 2, 0, 0]), "ZYX")
        assert same_rotation(mid, expected) < 1e-14


def test_euler_mode_lerps_principal_angles_unwrapped(keys, rng):
    t, q = keys
    ch = RotationChannel(t, q, interp="euler", order="XYZ")
    e = rot.euler_from_quat(q, "XYZ")
    for j in range(1, len(e)):
        e[j] -= 2 * np.pi * np.round((e[j] - e[j - 1]) / (2 * np.pi))
    s = rng.uniform(t[0], t[-1], 300)
    i = np.clip(np.searchsorted(t, s, side="right") - 1, 0, len(t) - 2)
    u = ((s - t[i]) / (t[i + 1] - t[i]))[:, None]
    expected = rot.quat_from_euler(e[i] + u * (e[i + 1] - e[i]), "XYZ")
    assert same_rotation(ch.sample(s), expected) < 1e-13


@pytest.mark.parametrize("mode", MODES)
def test_unit_norm_and_keys(mode, keys, grid):
    t, q = keys
    ch = RotationChannel(t, q, interp=mode)
    np.testing.assert_allclose(np.linalg.norm(ch.sample(grid), axis=1), 1.0, atol=1e-14)
    assert same_rotation(ch.sample(t), q) < 1e-12


@pytest.mark.parametrize("mode", MODES)
def test_angular_velocity_is_analytic(mode, keys, rng):
    t, q = keys
    ch = RotationChannel(t, q, interp=mode)
    s = np.sort(rng.uniform(t[0], t[-1], 300))
    s = s[np.min(np.abs(s[:, None] - t[None]), axis=1) > 1e-4]
    np.testing.assert_allclose(ch.angular_velocity(s), finite_difference_rate(ch, s), atol=5e-7)


def test_slerp_constant_angular_speed(keys):
    t, q = keys
    ch = RotationChannel(t, q)
    for i in range(len(t) - 1):
        s = np.linspace(t[i], t[i + 1], 50)[1:-1]
        w = ch.angular_velocity(s)
        np.testing.assert_allclose(w, np.broadcast_to(w[0], w.shape), atol=1e-12)


def test_squad_is_c1_and_spline_c2_at_keys(keys, rng):
    # keys a random walk of up to ~70 degrees a step, as animation keys are
    t, _ = keys
    q = random_walk(rng, len(t), 1.2)
    h = 1e-7
    inner = t[1:-1]
    squad = RotationChannel(t, q, interp="squad")
    left, right = squad.angular_velocity(inner - h), squad.angular_velocity(inner + h)
    np.testing.assert_allclose(left, right, atol=1e-4)
    spline = RotationChannel(t, q, interp="spline")
    left, right = spline.angular_velocity(inner - h), spline.angular_velocity(inner + h)
    np.testing.assert_allclose(left, right, atol=1e-4)
    d = 1e-4  # angular acceleration from differences on each side
    acc_l = (spline.angular_velocity(inner - h) - spline.angular_velocity(inner - d)) / (d - h)
    acc_r = (spline.angular_velocity(inner + d) - spline.angular_velocity(inner + h)) / (d - h)
    np.testing.assert_allclose(acc_l, acc_r, atol=2e-2 * (1 + np.abs(acc_l).max()))
    # and slerp is visibly not C1 there
    slerp = RotationChannel(t, q)
    assert np.abs(slerp.angular_velocity(inner - h) - slerp.angular_velocity(inner + h)).max() > 1e-2


@pytest.mark.parametrize("mode", MODES)
def test_q_and_minus_q_give_the_same_motion(mode, keys, grid, rng):
    t, q = keys
    flipped = q * rng.choice([-1.0, 1.0], size=(len(q), 1))
    a = RotationChannel(t, q, interp=mode).sample(grid)
    b = RotationChannel(t, flipped, interp=mode).sample(grid)
    assert same_rotation(a, b) < 1e-12


def test_shortest_false_takes_the_long_way():
    t = np.array([0.0, 1.0])
    q = np.array([[1.0, 0, 0, 0], rot.quat_from_axis_angle([0, 0, 1], np.deg2rad(-90)) * -1])
    short = RotationChannel(t, q).sample(0.5)
    long = RotationChannel(t, q, shortest=False).sample(0.5)
    assert same_rotation(short, rot.quat_from_axis_angle([0, 0, 1], np.deg2rad(-45))) < 1e-14
    assert same_rotation(long, rot.quat_from_axis_angle([0, 0, 1], np.deg2rad(135))) < 1e-14


def test_ease_retimes_a_segment():
    t = np.array([0.0, 2.0])
    q = np.array([[1.0, 0, 0, 0], rot.quat_from_axis_angle([0, 0, 1], 1.0)])
    ch = RotationChannel(t, q, ease="quad-in")
    assert same_rotation(ch.sample(1.0), rot.quat_from_axis_angle([0, 0, 1], 0.25)) < 1e-14
    np.testing.assert_allclose(ch.angular_velocity([1.0]), [[0, 0, 2 * 0.5 * 1.0 / 2]], atol=1e-14)


@pytest.mark.parametrize("mode", ["cycle", "pingpong", "cycle-offset"])
def test_rotation_extrapolation(mode, keys, rng):
    t, q = keys
    ch = RotationChannel(t, q, interp="squad", extrapolate=mode)
    base = RotationChannel(t, q, interp="squad")
    period = t[-1] - t[0]
    s = rng.uniform(t[0] - 3 * period, t[-1] + 3 * period, 400)
    s = s[(s < t[0]) | (s > t[-1])]
    inner, k = reference_fold(s, t[0], t[-1], mode)
    expected = base.sample(inner)
    if mode == "cycle-offset":
        turn = scipy_rot(rot.quat_multiply(q[-1], rot.quat_conjugate(q[0])))
        powers = Rotation.from_rotvec(k[:, None] * turn.as_rotvec())
        expected = wxyz(powers * scipy_rot(expected))
    assert same_rotation(ch.sample(s), expected) < 1e-10


def test_constant_extrapolation_holds_ends(keys):
    t, q = keys
    ch = RotationChannel(t, q, interp="spline")
    assert same_rotation(ch.sample([t[0] - 5, t[-1] + 5]), q[[0, -1]]) < 1e-15
    np.testing.assert_array_equal(ch.angular_velocity([t[0] - 5, t[-1] + 5]), 0.0)


def test_antipodal_and_identical_keys_stay_finite():
    t = np.array([0.0, 1.0, 2.0])
    q = np.array([[1.0, 0, 0, 0], [1.0, 0, 0, 0], [-1.0, 0, 0, 0]])
    for mode in MODES:
        for shortest in (True, False):
            out = RotationChannel(t, q, interp=mode, shortest=shortest).sample(np.linspace(0, 2, 41))
            assert np.all(np.isfinite(out))
            np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-12)


def test_block_tridiagonal_solve_against_dense(rng):
    from animcli.curves.rotation_spline import BlockTridiagonal

    n = 37
    sub, sup = rng.normal(size=(n - 1, 3, 3)) * 0.3, rng.normal(size=(n - 1, 3, 3)) * 0.3
    diag = np.eye(3) * 4 + rng.normal(size=(n, 3, 3)) * 0.1
    dense = np.zeros((3 * n, 3 * n))
    for i in range(n):
        dense[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = diag[i]
        if i < n - 1:
            dense[3 * i : 3 * i + 3, 3 * i + 3 : 3 * i + 6] = sup[i]
            dense[3 * i + 3 : 3 * i + 6, 3 * i : 3 * i + 3] = sub[i]
    b = rng.normal(size=(n, 3))
    x = BlockTridiagonal(sub, diag, sup).solve(b)
    np.testing.assert_allclose(x.ravel(), np.linalg.solve(dense, b.ravel()), atol=1e-13)


@pytest.mark.parametrize("mode", MODES)
def test_sorted_grid_fast_path_equals_general_path(mode, keys):
    t, q = keys
    ch = RotationChannel(t, q, interp=mode, ease="sine-in-out" if mode == "slerp" else None)
    grid = np.linspace(t[0] - 1, t[-1] + 1, 100_001)  # sorted: one search per key
    perm = np.random.default_rng(1).permutation(len(grid))  # unsorted: a search per sample
    np.testing.assert_allclose(ch.sample(grid)[perm], ch.sample(grid[perm]), atol=1e-15)
    np.testing.assert_allclose(ch.angular_velocity(grid)[perm], ch.angular_velocity(grid[perm]), atol=1e-12)


# --- properties, by hypothesis -------------------------------------------------------------

from hypothesis import assume, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@st.composite
def rotation_keys(draw):
    n = draw(st.integers(2, 8))
    gaps = draw(st.lists(st.floats(0.01, 5), min_size=n - 1, max_size=n - 1))
    t = np.concatenate(([draw(st.floats(-50, 50))], gaps)).cumsum()
    raw = draw(st.lists(st.lists(st.floats(-1, 1), min_size=4, max_size=4), min_size=n, max_size=n))
    q = np.array(raw)
    q[np.linalg.norm(q, axis=1) < 1e-3] = [1, 0, 0, 0]
    return t, q / np.linalg.norm(q, axis=1, keepdims=True)


@settings(max_examples=80, deadline=None)
@given(rotation_keys(), st.sampled_from(MODES), st.sampled_from(["constant", "cycle", "pingpong", "cycle-offset"]))
def test_rotation_properties(keys, mode, extrapolate):
    t, q = keys
    # keys exactly half a turn apart are a tie between two short ways; it is broken the same way
    # for q and -q, so only near-ties (where rounding decides) are left out
    dots = np.abs(np.sum(q[1:] * q[:-1], axis=1))
    assume(np.all((dots == 0) | (dots > 1e-6)))
    ch = RotationChannel(t, q, interp=mode, extrapolate=extrapolate)
    span = t[-1] - t[0]
    s = np.linspace(t[0] - span, t[-1] + span, 301)
    out = ch.sample(s)
    assert np.all(np.isfinite(out))
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-12)
    assert same_rotation(ch.sample(t), q) < 1e-9  # through the keys
    signs = (-1.0) ** np.arange(len(t))[:, None]  # q and -q are the same orientation: the same motion
    flipped = RotationChannel(t, q * signs, interp=mode, extrapolate=extrapolate)
    assert same_rotation(flipped.sample(s), out) < 1e-9
    assert np.all(np.isfinite(ch.angular_velocity(s)))


@settings(max_examples=60, deadline=None)
@given(rotation_keys())
def test_slerp_speed_is_constant_in_each_segment(keys):
    t, q = keys
    ch = RotationChannel(t, q)
    for i in range(len(t) - 1):
        s = np.linspace(t[i], t[i + 1], 12)[1:-1]
        speed = np.linalg.norm(ch.angular_velocity(s), axis=1)
        np.testing.assert_allclose(speed, speed[0], rtol=1e-9, atol=1e-9)


def test_cubic_bezier_ease_on_rotations():
    from animcli.curves.easing import css_cubic_bezier

    t = np.array([0.0, 2.0])
    q = np.array([[1.0, 0, 0, 0], rot.quat_from_axis_angle([0, 1, 0], 1.2)])
    ch = RotationChannel(t, q, ease="cubic-bezier", options=[{"bezier": (0.42, 0.0, 0.58, 1.0)}, {}])
    s = np.linspace(0, 2, 21)
    e, _ = css_cubic_bezier(0.42, 0.0, 0.58, 1.0, s / 2)
    expected = rot.quat_from_axis_angle(np.tile([0, 1, 0.0], (21, 1)), 1.2 * e)
    assert same_rotation(ch.sample(s), expected) < 1e-12
