"""Scalar and vector modes against SciPy and against their definitions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import reference_fold, uneven_times
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import Akima1DInterpolator, CubicHermiteSpline, CubicSpline, PchipInterpolator

from animcli import ScalarChannel
from animcli.curves.easing import EASING_NAMES, css_cubic_bezier, ease


@pytest.fixture
def keys(rng):
    t = uneven_times(rng, 14)
    return t, rng.normal(size=(14, 3)) * 5


def catmull_rom_reference(t, p):
    m = np.empty_like(p)
    dt = (t[2:] - t[:-2]).reshape((-1,) + (1,) * (p.ndim - 1))
    m[1:-1] = (p[2:] - p[:-2]) / dt
    m[0] = (p[1] - p[0]) / (t[1] - t[0])
    m[-1] = (p[-1] - p[-2]) / (t[-1] - t[-2])
    return CubicHermiteSpline(t, p, m)


@pytest.mark.parametrize(
    "mode, reference",
    [
        ("natural", lambda t, p: CubicSpline(t, p, bc_type="natural")),
        ("pchip", PchipInterpolator),
        ("akima", Akima1DInterpolator),
        ("catmull-rom", catmull_rom_reference),
        ("hermite", catmull_rom_reference),  # no slopes given: the catmull-rom slopes
        ("tcb", catmull_rom_reference),  # T = C = B = 0
        ("bezier", catmull_rom_reference),  # no handles: third-length handles
    ],
)
def test_against_scipy(mode, reference, keys):
    t, p = keys
    ref = reference(t, p)
    ch = ScalarChannel(t, p, interp=mode)
    s = np.linspace(t[0], t[-1], 4001)
    np.testing.assert_allclose(ch.sample(s), ref(s), atol=1e-11)
    np.testing.assert_allclose(ch.sample(s, derivative=True), ref(s, 1), atol=1e-9)
    # the second derivative analytically, to rounding (a forward difference was 2.6e-6 off): issue 25
    scale = float(np.max(np.abs(ref(s, 2))))
    np.testing.assert_allclose(ch.sample(s, order=2), ref(s, 2), rtol=0, atol=1e-11 * scale if mode != "bezier"
                               else 1e-8 * scale)  # fmt: skip
    # scalar channels too
    ch1 = ScalarChannel(t, p[:, 1], interp=mode)
    np.testing.assert_allclose(ch1.sample(s), reference(t, p[:, 1])(s), atol=1e-11)


def test_hermite_explicit_slopes(keys, rng):
    t, p = keys
    p = p[:, 0]
    m_in, m_out = rng.normal(size=len(t)), rng.normal(size=len(t))
    opts = [{"in": a, "out": b} for a, b in zip(m_in, m_out, strict=False)]
    ch = ScalarChannel(t, p, interp="hermite", options=opts)
    s = np.linspace(t[0], t[-1], 3001)
    got = ch.sample(s)
    for i in range(len(t) - 1):
        seg = CubicHermiteSpline(t[i : i + 2], p[i : i + 2], [m_out[i], m_in[i + 1]])
        inside = (s >= t[i]) & (s < t[i + 1])
        np.testing.assert_allclose(got[inside], seg(s[inside]), atol=1e-11)


def test_tcb_tension_one_gives_flat_tangents(keys):
    t, p = keys
    ch = ScalarChannel(t, p[:, 0], interp="tcb", options=[{"tension": 1.0}] * len(t))
    np.testing.assert_allclose(ch.sample(t, derivative=True), 0.0, atol=1e-12)


def test_tcb_bias_and_uneven_spacing_formula():
    t = np.array([0.0, 1.0, 3.0])
    p = np.array([0.0, 2.0, 3.0])
    ch = ScalarChannel(t, p, interp="tcb", options=[{}, {"tension": 0.2, "continuity": -0.3, "bias": 0.4}, {}])
    T, C, B = 0.2, -0.3, 0.4
    back, fwd = 2.0, 1.0
    out_tangent = ((1 - T) * (1 + C) * (1 + B) / 2) * back + ((1 - T) * (1 - C) * (1 - B) / 2) * fwd
    in_tangent = ((1 - T) * (1 - C) * (1 + B) / 2) * back + ((1 - T) * (1 + C) * (1 - B) / 2) * fwd
    d0, d1 = 1.0, 2.0  # segment lengths before and after key 1
    out_slope = out_tangent * (2 * d1 / (d0 + d1)) / d1
    in_slope = in_tangent * (2 * d0 / (d0 + d1)) / d0
    assert ch.sample(1.0 + 1e-9, derivative=True) == pytest.approx(out_slope, rel=1e-6)
    assert ch.sample(1.0 - 1e-9, derivative=True) == pytest.approx(in_slope, rel=1e-6)


def test_step_holds_left_key():
    ch = ScalarChannel([0, 1, 2], [5.0, 7.0, 9.0], interp="step")
    np.testing.assert_array_equal(ch.sample([0, 0.5, 0.999, 1, 1.5, 2, 3]), [5, 5, 5, 7, 7, 9, 9])
    lin = ScalarChannel([0, 1, 2], [5.0, 7.0, 9.0], interp="step", extrapolate="linear")
    assert lin.sample(3.0) == 9.0  # the slope of a step is 0


def test_per_key_modes():
    ch = ScalarChannel([0, 1, 2, 3], [0.0, 1.0, 0.0, 1.0], interp=["step", "linear", "quad-in", "linear"])
    np.testing.assert_allclose(ch.sample([0.5, 1.5, 2.5]), [0.0, 0.5, 0.25])


# --- bezier handles -------------------------------------------------------------------------


def test_bezier_solves_x_of_s(rng):
    t = np.array([0.0, 2.0])
    p = np.array([0.0, 1.0])
    opts = [{"out": (1.5, 2.0)}, {"in": (-0.2, -0.5)}]
    ch = ScalarChannel(t, p, interp="bezier", options=opts)
    s = np.linspace(0, 1, 1001)
    # the curve's own parametrisation: points (x(s), y(s)); sampling at x(s) must give y(s)
    x = 3 * (1 - s) ** 2 * s * 1.5 + 3 * (1 - s) * s**2 * 1.8 + s**3 * 2.0
    y = 3 * (1 - s) ** 2 * s * 2.0 + 3 * (1 - s) * s**2 * 0.5 + s**3 * 1.0
    np.testing.assert_allclose(ch.sample(x), y, atol=1e-12)


def test_bezier_overlapping_handles_are_scaled():
    t = np.array([0.0, 1.0])
    p = np.array([0.0, 1.0])
    big = ScalarChannel(t, p, interp="bezier", options=[{"out": (1.5, 3.0)}, {"in": (-0.5, -1.0)}])
    scaled = ScalarChannel(t, p, interp="bezier", options=[{"out": (0.75, 1.5)}, {"in": (-0.25, -0.5)}])
    s = np.linspace(0, 1, 501)
    np.testing.assert_allclose(big.sample(s), scaled.sample(s), atol=1e-12)


# --- easings --------------------------------------------------------------------------------


def easings_net(name: str, x: float) -> float:
    """The formulas as published at easings.net, written out one by one."""
    c1 = 1.70158
    c2 = c1 * 1.525
    c3 = c1 + 1
    c4 = 2 * math.pi / 3
    c5 = 2 * math.pi / 4.5

    def bounce_out(x):
        n1, d1 = 7.5625, 2.75
        if x < 1 / d1:
            return n1 * x * x
        if x < 2 / d1:
            x -= 1.5 / d1
            return n1 * x * x + 0.75
        if x < 2.5 / d1:
            x -= 2.25 / d1
            return n1 * x * x + 0.9375
        x -= 2.625 / d1
        return n1 * x * x + 0.984375

    f = {
        "sine-in": lambda x: 1 - math.cos(x * math.pi / 2),
        "sine-out": lambda x: math.sin(x * math.pi / 2),
        "sine-in-out": lambda x: -(math.cos(math.pi * x) - 1) / 2,
        "quad-in": lambda x: x * x,
        "quad-out": lambda x: 1 - (1 - x) * (1 - x),
        "quad-in-out": lambda x: 2 * x * x if x < 0.5 else 1 - (-2 * x + 2) ** 2 / 2,
        "cubic-in": lambda x: x**3,
        "cubic-out": lambda x: 1 - (1 - x) ** 3,
        "cubic-in-out": lambda x: 4 * x**3 if x < 0.5 else 1 - (-2 * x + 2) ** 3 / 2,
        "quart-in": lambda x: x**4,
        "quart-out": lambda x: 1 - (1 - x) ** 4,
        "quart-in-out": lambda x: 8 * x**4 if x < 0.5 else 1 - (-2 * x + 2) ** 4 / 2,
        "quint-in": lambda x: x**5,
        "quint-out": lambda x: 1 - (1 - x) ** 5,
        "quint-in-out": lambda x: 16 * x**5 if x < 0.5 else 1 - (-2 * x + 2) ** 5 / 2,
        "expo-in": lambda x: 0 if x == 0 else 2 ** (10 * x - 10),
        "expo-out": lambda x: 1 if x == 1 else 1 - 2 ** (-10 * x),
        "expo-in-out": lambda x: (
            0 if x == 0 else 1 if x == 1 else 2 ** (20 * x - 10) / 2 if x < 0.5 else (2 - 2 ** (-20 * x + 10)) / 2
        ),
        "circ-in": lambda x: 1 - math.sqrt(1 - x**2),
        "circ-out": lambda x: math.sqrt(1 - (x - 1) ** 2),
        "circ-in-out": lambda x: (
            (1 - math.sqrt(1 - (2 * x) ** 2)) / 2 if x < 0.5 else (math.sqrt(1 - (-2 * x + 2) ** 2) + 1) / 2
        ),
        "back-in": lambda x: c3 * x**3 - c1 * x**2,
        "back-out": lambda x: 1 + c3 * (x - 1) ** 3 + c1 * (x - 1) ** 2,
        "back-in-out": lambda x: (
            ((2 * x) ** 2 * ((c2 + 1) * 2 * x - c2)) / 2
            if x < 0.5
            else ((2 * x - 2) ** 2 * ((c2 + 1) * (x * 2 - 2) + c2) + 2) / 2
        ),
        "elastic-in": lambda x: (
            0 if x == 0 else 1 if x == 1 else -(2 ** (10 * x - 10)) * math.sin((x * 10 - 10.75) * c4)
        ),
        "elastic-out": lambda x: 0 if x == 0 else 1 if x == 1 else 2 ** (-10 * x) * math.sin((x * 10 - 0.75) * c4) + 1,
        "elastic-in-out": lambda x: (
            0
            if x == 0
            else 1
            if x == 1
            else -(2 ** (20 * x - 10) * math.sin((20 * x - 11.125) * c5)) / 2
            if x < 0.5
            else (2 ** (-20 * x + 10) * math.sin((20 * x - 11.125) * c5)) / 2 + 1
        ),
        "bounce-in": lambda x: 1 - bounce_out(1 - x),
        "bounce-out": bounce_out,
        "bounce-in-out": lambda x: (1 - bounce_out(1 - 2 * x)) / 2 if x < 0.5 else (1 + bounce_out(2 * x - 1)) / 2,
    }[name]
    return f(x)


@pytest.mark.parametrize("name", EASING_NAMES)
def test_easings_match_easings_net(name):
    assert len(EASING_NAMES) == 30
    u = np.linspace(0, 1, 401)
    got, _slope = ease(name, u)
    np.testing.assert_allclose(got, [easings_net(name, x) for x in u], atol=1e-12)
    assert got[0] == pytest.approx(0.0, abs=1e-15) and got[-1] == pytest.approx(1.0, abs=1e-15)
    # the analytic derivative agrees with a central difference away from kinks
    inner = u[5:-5]
    fd = (ease(name, inner + 1e-7)[0] - ease(name, inner - 1e-7)[0]) / 2e-7
    smooth = np.abs(fd - ease(name, inner)[1]) < 1e-4 * np.maximum(1, np.abs(fd))
    assert smooth.mean() > 0.97


def test_known_midpoints():
    assert ease("quad-in", np.array(0.5))[0] == 0.25
    assert ease("cubic-out", np.array(0.5))[0] == 0.875
    assert ease("sine-in-out", np.array(0.5))[0] == pytest.approx(0.5)
    assert ease("bounce-out", np.array(0.5))[0] == pytest.approx(0.765625)
    assert ease("back-in", np.array(0.5))[0] == pytest.approx(-0.0876975)


def test_css_cubic_bezier():
    u = np.linspace(0, 1, 101)
    linear, _ = css_cubic_bezier(0.0, 0.0, 1.0, 1.0, u)
    np.testing.assert_allclose(linear, u, atol=1e-12)
    # CSS 'ease' at x = 0.5 (reference value from solving the Bezier to high precision)
    s = np.linspace(0, 1, 2_000_001)
    x = 3 * (1 - s) ** 2 * s * 0.25 + 3 * (1 - s) * s**2 * 0.25 + s**3
    y = 3 * (1 - s) ** 2 * s * 0.1 + 3 * (1 - s) * s**2 * 1.0 + s**3
    got, _ = css_cubic_bezier(0.25, 0.1, 0.25, 1.0, x[::20000])
    np.testing.assert_allclose(got, y[::20000], atol=1e-12)


def test_easing_channel_between_keys():
    ch = ScalarChannel([0, 2], [10.0, 20.0], interp="quad-in")
    assert ch.sample(1.0) == pytest.approx(12.5)
    assert ch.sample(1.0, derivative=True) == pytest.approx(10 * 2 * 0.5 / 2)


# --- extrapolation --------------------------------------------------------------------------


@pytest.fixture
def ex_keys():
    return np.array([1.0, 2.0, 4.0]), np.array([0.0, 3.0, 1.0])


def test_extrapolate_constant(ex_keys):
    t, p = ex_keys
    ch = ScalarChannel(t, p, interp="catmull-rom")
    np.testing.assert_array_equal(ch.sample([-5, 0.5, 4.5, 100]), [0, 0, 1, 1])
    np.testing.assert_array_equal(ch.sample([-5, 100], derivative=True), [0, 0])


def test_extrapolate_linear(ex_keys):
    t, p = ex_keys
    ch = ScalarChannel(t, p, interp="catmull-rom", extrapolate="linear")
    d0 = ch.sample(t[0] + 1e-9, derivative=True)
    d1 = ch.sample(t[-1] - 1e-9, derivative=True)
    assert ch.sample(0.0) == pytest.approx(p[0] - d0, rel=1e-6)
    assert ch.sample(6.0) == pytest.approx(p[-1] + 2 * d1, rel=1e-6)


@pytest.mark.parametrize("mode", ["cycle", "cycle-offset", "pingpong"])
def test_extrapolate_repeating(mode, ex_keys, rng):
    t, p = ex_keys
    ch = ScalarChannel(t, p, interp="natural", extrapolate=mode)
    base = ScalarChannel(t, p, interp="natural")
    s = rng.uniform(-10, 15, 500)
    s = s[(s < t[0]) | (s > t[-1])]
    inner, k = reference_fold(s, t[0], t[-1], mode)
    expected = base.sample(inner)
    if mode == "cycle-offset":
        expected = expected + k * (p[-1] - p[0])
    np.testing.assert_allclose(ch.sample(s), expected, atol=1e-12)


# --- properties -----------------------------------------------------------------------------

MODES = ["step", "linear", "catmull-rom", "natural", "pchip", "akima", "hermite", "bezier", "tcb",
         "sine-in-out", "elastic-out", "bounce-in", "cubic-bezier"]  # fmt: skip


@st.composite
def key_sets(draw):
    n = draw(st.integers(2, 12))
    gaps = draw(st.lists(st.floats(0.01, 10), min_size=n - 1, max_size=n - 1))
    t = np.concatenate(([draw(st.floats(-100, 100))], np.array(gaps))).cumsum()
    p = np.array(draw(st.lists(st.floats(-1e3, 1e3), min_size=n, max_size=n)))
    return t, p


@settings(max_examples=60, deadline=None)
@given(key_sets(), st.sampled_from(MODES))
def test_every_mode_passes_through_its_keys(keys, mode):
    t, p = keys
    opts = [{"bezier": (0.3, 0.0, 0.6, 1.0)}] * len(t)
    ch = ScalarChannel(t, p, interp=mode, options=opts)
    np.testing.assert_allclose(ch.sample(t), p, atol=1e-9 * (1 + np.abs(p).max()))


@settings(max_examples=60, deadline=None)
@given(key_sets())
def test_linear_stays_within_its_keys(keys):
    t, p = keys
    s = np.linspace(t[0] - 1, t[-1] + 1, 997)
    v = ScalarChannel(t, p).sample(s)
    assert np.all(v >= p.min() - 1e-9) and np.all(v <= p.max() + 1e-9)


@settings(max_examples=60, deadline=None)
@given(key_sets())
def test_pchip_never_overshoots(keys):
    t, p = keys
    v = ScalarChannel(t, p, interp="pchip").sample(np.linspace(t[0], t[-1], 2001))
    tol = 1e-9 * (1 + np.abs(p).max())
    i = np.clip(np.searchsorted(t, np.linspace(t[0], t[-1], 2001), side="right") - 1, 0, len(t) - 2)
    lo = np.minimum(p[i], p[i + 1])
    hi = np.maximum(p[i], p[i + 1])
    assert np.all(v >= lo - tol) and np.all(v <= hi + tol)


def test_derivatives_are_analytic(keys):
    t, p = keys
    s = np.linspace(t[0] + 0.01, t[-1] - 0.01, 301)
    s = s[np.min(np.abs(s[:, None] - t[None]), axis=1) > 1e-4]
    for mode in ["natural", "bezier", "quart-in-out", "cubic-bezier"]:
        ch = ScalarChannel(t, p, interp=mode, options=[{"bezier": (0.2, 0.3, 0.7, 0.9)}] * len(t))
        fd = (ch.sample(s + 1e-6) - ch.sample(s - 1e-6)) / 2e-6
        np.testing.assert_allclose(ch.sample(s, derivative=True), fd, rtol=1e-5, atol=1e-5)


def test_sorted_grid_fast_path_equals_search(keys):
    t, p = keys
    grid = np.linspace(t[0] - 1, t[-1] + 1, 50_000)
    ch = ScalarChannel(t, p, interp="akima")
    shuffled = np.random.default_rng(0).permutation(grid)
    order = np.argsort(shuffled)
    np.testing.assert_array_equal(ch.sample(grid), ch.sample(shuffled)[order])


def test_a_sorted_grid_is_split_with_one_search_per_key(keys, monkeypatch):
    from animcli.curves import timeline

    t, p = keys
    grid = np.linspace(t[0], t[-1], 100_000)
    seg = timeline.segments(t, grid)
    assert seg.counts is not None and seg.counts.sum() == len(grid)  # no per-sample index was made
    np.testing.assert_array_equal(seg.index, timeline.locate(t, grid))
    calls = []
    real = timeline.search

    def counting(a, v, *args, **kwargs):
        calls.append(np.size(v))
        return real(a, v, *args, **kwargs)

    monkeypatch.setattr(timeline, "search", counting)  # the module's own seam, not numpy's function
    ScalarChannel(t, p, interp="natural").sample(grid)
    assert calls and max(calls) < len(t)  # key times searched in the grid, never the grid in the keys


def test_turning_times_are_the_splines_own_turning_points() -> None:
    """Where check looks for overshoot: each cubic's turning points in closed form, against SciPy's
    roots of the same natural spline's derivative; an eased segment has none to give."""
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.1, 1.0, 40))
    v = rng.normal(0.0, 1.0, 40)
    ours = np.sort(ScalarChannel(t, v, "natural").turning_times())
    theirs = CubicSpline(t, v, bc_type="natural").derivative().roots(extrapolate=False)
    theirs = theirs[np.min(np.abs(theirs[:, None] - t[None, :]), axis=1) > 1e-9]  # not at keys
    np.testing.assert_allclose(ours, np.sort(theirs), atol=1e-9)
    assert ScalarChannel(t, v, "linear").turning_times().size == 0
    assert ScalarChannel(t, v, "back-in").turning_times() is None


@pytest.mark.parametrize("extrapolate", ["constant", "linear", "cycle", "pingpong", "cycle-offset"])
def test_second_derivative_outside_the_keys_follows_the_extrapolation(extrapolate: str, keys) -> None:  # type: ignore[no-untyped-def]
    t, p = keys
    ch = ScalarChannel(t, p, interp="natural", extrapolate=extrapolate)
    period = t[-1] - t[0]
    before, inside = t[0] - 0.3 * period, t[0] + 0.7 * period
    got = ch.sample(np.array([before, t[-1] + 0.3 * period]), order=2)
    if extrapolate in ("constant", "linear"):
        assert np.all(got == 0.0)
    else:  # a repetition (forth or back) has the same curvature as the span it repeats
        inner = inside if extrapolate != "pingpong" else t[0] + 0.3 * period
        assert np.allclose(got[0], ch.sample(np.array([inner]), order=2)[0], atol=1e-9)


def test_second_derivative_of_easings_and_handles_is_their_curvature(rng) -> None:  # type: ignore[no-untyped-def]
    t = np.array([0.0, 0.7, 2.0, 2.5])
    p = np.array([0.0, 3.0, -1.0, 2.0])
    opts = [{}, {"in": [-0.2, 1.0], "out": [0.3, -2.0]}, {"in": [-0.4, 0.5], "out": [0.1, 0.0]}, {}]
    for interp, options in (("sine-in-out", None), ("back-out", None), ("bezier", opts)):
        ch = ScalarChannel(t, p, interp=interp, options=options)
        s = np.sort(rng.uniform(0.01, 2.49, 400))
        s = s[np.min(np.abs(s[:, None] - t[None]), axis=1) > 1e-3]
        h = 1e-5
        rate = (ch.sample(s + h, order=1) - ch.sample(s - h, order=1)) / (2 * h)
        assert np.allclose(ch.sample(s, order=2), rate, rtol=1e-5, atol=1e-5 * np.abs(rate).max()), interp
