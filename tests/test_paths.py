"""Path channels (issue 16): curves, arc length and timing against independent oracles (Barry and
Goldman's pyramid, de Casteljau, SciPy's CubicSpline, ``quad`` and ``brentq``), frames, and the
channel through every command."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from animcli import load
from animcli.cli.main import cli
from animcli.curves.path import PathChannel
from animcli.curves.scalar import ScalarChannel
from animcli.loader import loads

ROOT = Path(__file__).resolve().parent.parent
POINTS = np.array([[0.0, 0.0, 0.0], [2.0, 1.0, 0.0], [4.0, 0.0, 1.0], [6.0, 1.0, 1.0], [6.5, 3.0, 0.5]])
SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _timing(t0: float = 0.0, t1: float = 5.0, interp: str = "linear") -> ScalarChannel:
    return ScalarChannel([t0, t1], [0.0, 1.0], interp)


# -- independent oracles: the exact curve as a function of a global parameter -------------------


def _barry_goldman(points: np.ndarray, alpha: float, closed: bool):  # type: ignore[no-untyped-def]
    """Catmull–Rom by Barry and Goldman's pyramid of lerps, for a parameter in [0, segments]."""
    p = np.asarray(points, dtype=complex)
    if closed:
        ext = np.vstack([p[-1:], p, p[:2]])
    else:
        ext = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    seg = len(p) if closed else len(p) - 1

    def at(x: complex) -> np.ndarray:
        i = int(min(max(np.floor(x.real), 0), seg - 1))
        u = x - i
        p0, p1, p2, p3 = ext[i], ext[i + 1], ext[i + 2], ext[i + 3]
        k0 = 0.0
        k1 = k0 + np.linalg.norm((p1 - p0).real) ** alpha
        k2 = k1 + np.linalg.norm((p2 - p1).real) ** alpha
        k3 = k2 + np.linalg.norm((p3 - p2).real) ** alpha
        tt = k1 + u * (k2 - k1)
        a1 = (k1 - tt) / (k1 - k0) * p0 + (tt - k0) / (k1 - k0) * p1
        a2 = (k2 - tt) / (k2 - k1) * p1 + (tt - k1) / (k2 - k1) * p2
        a3 = (k3 - tt) / (k3 - k2) * p2 + (tt - k2) / (k3 - k2) * p3
        b1 = (k2 - tt) / (k2 - k0) * a1 + (tt - k0) / (k2 - k0) * a2
        b2 = (k3 - tt) / (k3 - k1) * a2 + (tt - k1) / (k3 - k1) * a3
        return (k2 - tt) / (k2 - k1) * b1 + (tt - k1) / (k2 - k1) * b2  # type: ignore[no-any-return]

    def speed(x: float) -> float:  # complex-step derivative: exact to rounding
        h = 1e-30
        return float(np.linalg.norm(at(x + 1j * h).imag / h))

    return (lambda x: at(complex(x)).real), speed, seg


def _de_casteljau(points: np.ndarray, ins: np.ndarray, outs: np.ndarray):  # type: ignore[no-untyped-def]
    seg = len(points) - 1

    def ctrl(i: int) -> np.ndarray:
        return np.array([points[i], points[i] + outs[i], points[i + 1] + ins[i + 1], points[i + 1]])

    def at(x: float) -> np.ndarray:
        i = int(min(max(np.floor(x), 0), seg - 1))
        c, u = ctrl(i), x - i
        while len(c) > 1:
            c = (1 - u) * c[:-1] + u * c[1:]
        return c[0]  # type: ignore[no-any-return]

    def speed(x: float) -> float:
        i = int(min(max(np.floor(x), 0), seg - 1))
        c, u = ctrl(i), x - i
        d = 3 * np.diff(c, axis=0)
        while len(d) > 1:
            d = (1 - u) * d[:-1] + u * d[1:]
        return float(np.linalg.norm(d[0]))

    return at, speed, seg


def _natural(points: np.ndarray, closed: bool):  # type: ignore[no-untyped-def]
    p = np.vstack([points, points[:1]]) if closed else points
    tau = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    cs = CubicSpline(tau, p, bc_type="periodic" if closed else "natural")
    d = cs.derivative()
    return (lambda x: cs(x)), (lambda x: float(np.linalg.norm(d(x)))), tau


def _oracle(interp: str, closed: bool, points: np.ndarray = POINTS, alpha: float = 0.5):  # type: ignore[no-untyped-def]
    """(position, speed, breakpoints) of the exact curve, by another construction."""
    if interp == "natural":
        return _natural(points, closed)
    if interp == "bezier":
        from animcli.curves.path import default_handles

        ins, outs = default_handles(points, False)
        at, speed, seg = _de_casteljau(points, ins, outs)
        return at, speed, np.arange(seg + 1.0)
    if interp == "linear":
        p = np.vstack([points, points[:1]]) if closed else points
        seg = len(p) - 1

        def line(x: float) -> np.ndarray:
            i = int(min(np.floor(x), seg - 1))
            return p[i] + (x - i) * (p[i + 1] - p[i])  # type: ignore[no-any-return]

        def chord(x: float) -> float:
            i = int(min(np.floor(x), seg - 1))
            return float(np.linalg.norm(p[i + 1] - p[i]))

        return line, chord, np.arange(seg + 1.0)
    at, speed, seg = _barry_goldman(points, alpha, closed)
    return at, speed, np.arange(seg + 1.0)


def _length(speed, knots) -> float:  # type: ignore[no-untyped-def]
    return sum(quad(speed, a, b, epsabs=0, epsrel=1e-13, limit=200)[0] for a, b in itertools.pairwise(knots))


CASES = [
    (i, c) for i in ("linear", "catmull-rom", "natural", "bezier") for c in (False, True) if not (i == "bezier" and c)
]


@pytest.mark.parametrize("interp, closed", CASES)
def test_arc_length_equals_quad_on_the_exact_curve(interp: str, closed: bool) -> None:
    path = PathChannel(POINTS, _timing(), interp, closed)
    at, speed, knots = _oracle(interp, closed)
    exact = _length(speed, knots)
    assert abs(path.length - exact) <= 1e-10 * exact
    # and it is the same curve: ours at (segment, u) is the oracle's at that parameter
    from animcli.curves.path import _poly

    for k in range(len(knots) - 1):
        for u in (0.0, 0.3, 0.77, 1.0):
            ours = _poly(path.coef, np.array([k]), np.array([u]), 0)[0]
            assert np.allclose(ours, at(knots[k] + u * (knots[k + 1] - knots[k])), atol=1e-12), (k, u)


@pytest.mark.parametrize("interp, closed", CASES)
def test_positions_at_uneven_times_sit_at_the_timed_arc_length(interp: str, closed: bool) -> None:
    rng = np.random.default_rng(3)
    path = PathChannel(POINTS, _timing(interp="sine-in-out"), interp, closed)
    at, speed, knots = _oracle(interp, closed)
    lengths = np.array([_length(speed, knots[: k + 2]) for k in range(len(knots) - 1)])
    total = lengths[-1]
    t = np.sort(rng.uniform(0, 5, 12))
    got = path.sample(t)
    for ti, p in zip(t, got, strict=True):
        s = path.timing.sample(ti) * total
        k = int(np.searchsorted(lengths, s))
        k = min(k, len(lengths) - 1)
        before = lengths[k - 1] if k else 0.0
        a, b = knots[k], knots[k + 1]

        def missing(y: float, a: float = a, before: float = before, s: float = s) -> float:
            return before + quad(speed, a, y, epsabs=0, epsrel=1e-13)[0] - s

        x = brentq(missing, a, b, xtol=1e-15)
        assert np.linalg.norm(p - at(x)) <= 1e-9 * total, (interp, closed, ti)


def test_linear_timing_gives_constant_speed_whatever_the_spacing() -> None:
    pts = np.array([[0.0, 0.0], [0.01, 0.005], [1.0, 0.3], [1.01, 0.31], [2.0, -0.5]])  # spacing ~100:1
    for interp in ("catmull-rom", "natural", "bezier"):
        path = PathChannel(pts, _timing(0, 4), interp)
        t = np.linspace(0.05, 3.95, 400)
        h = 1e-5
        speed = np.linalg.norm(path.sample(t + h) - path.sample(t - h), axis=1) / (2 * h)
        assert np.max(np.abs(speed / (path.length / 4) - 1)) <= 1e-6, interp


def test_centripetal_catmull_rom_has_no_cusp_or_loop_where_uniform_does() -> None:
    # Yuksel, Schaefer and Keyser's case: a short segment between far neighbours
    pts = np.array([[0.0, 0.0], [1.0, 1.0], [1.1, 1.0], [2.1, 0.0]])

    def loops(alpha: float) -> bool:
        path = PathChannel(pts, _timing(), "catmull-rom", alpha=alpha)
        xy = path.at_distance(np.linspace(0, path.length, 3001))[:, :2]
        xy = np.hstack([xy, np.zeros((len(xy), 1))])
        a, b = xy[:-1], xy[1:]
        for i in range(len(a) - 2):
            c, d = a[i + 2 :], b[i + 2 :]
            d1 = np.cross(b[i] - a[i], c - a[i])
            d2 = np.cross(b[i] - a[i], d - a[i])
            d3 = np.cross(d - c, a[i] - c)
            d4 = np.cross(d - c, b[i] - c)
            if np.any((d1[:, 2] * d2[:, 2] < 0) & (d3[:, 2] * d4[:, 2] < 0)):
                return True
        return False

    assert loops(0.0)  # uniform crosses itself here
    assert not loops(0.5)
    central = PathChannel(pts, _timing(), "catmull-rom", alpha=0.5)
    s = np.linspace(0, central.length, 4001)
    assert np.linalg.norm(central.at_distance(s, 1), axis=1).min() > 1e-3  # no cusp


@pytest.mark.parametrize("interp", ["catmull-rom", "natural"])
def test_closed_paths_are_smooth_across_the_seam(interp: str) -> None:
    path = PathChannel(POINTS, _timing(), interp, closed=True)
    last, first = path.coef[-1], path.coef[0]
    assert np.allclose(last.sum(axis=0), first[0], atol=1e-12)  # C0: the loop closes
    d_end, d_start = last[1] + 2 * last[2] + 3 * last[3], first[1]
    assert np.allclose(d_end / np.linalg.norm(d_end), d_start / np.linalg.norm(d_start), atol=1e-12)  # C1 (as a curve)
    if interp == "natural":  # C2 in the chord-length parameter
        h_end, h_start = np.linalg.norm(POINTS[0] - POINTS[-1]), np.linalg.norm(POINTS[1] - POINTS[0])
        assert np.allclose(d_end / h_end, d_start / h_start, atol=1e-9)
        assert np.allclose((2 * last[2] + 6 * last[3]) / h_end**2, 2 * first[2] / h_start**2, atol=1e-9)
    s = np.array([0.0, path.length])
    assert np.allclose(*path.at_distance(s), atol=1e-12)


# -- frames ---------------------------------------------------------------------------------


def _helix(orient: str, closed: bool = False) -> PathChannel:
    a = np.linspace(0, 4 * np.pi, 33)
    pts = np.stack([np.cos(a), np.sin(a), 0.3 * a], axis=1)
    return PathChannel(pts, _timing(0, 10), "catmull-rom", closed, orient=orient)


def _matrices(q: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()  # type: ignore[no-any-return]


@pytest.mark.parametrize("orient", ["tangent", "frenet", "rmf"])
def test_frames_are_orthonormal_and_point_forward_along_the_tangent(orient: str) -> None:
    path = _helix(orient)
    t = np.linspace(0, 10, 301)
    m = _matrices(path.orientation(t))
    assert np.abs(np.einsum("nij,nkj->nik", m, m) - np.eye(3)).max() <= 1e-12
    assert np.abs(m[:, :, 0] - path.tangent(t)).max() <= 1e-9  # forward: x


def test_the_tangent_frame_keeps_up_in_the_plane_of_up_and_tangent() -> None:
    path = _helix("tangent")
    t = np.linspace(0, 10, 301)
    m = _matrices(path.orientation(t))
    up_axis = m[:, :, 2]  # the body's z is its up (forward x, up [0, 0, 1])
    tangent = path.tangent(t)
    assert np.abs(np.einsum("ij,ij->i", np.cross(tangent, [0.0, 0.0, 1.0]), up_axis)).max() <= 1e-9
    assert np.all(up_axis[:, 2] > 0)


def test_rmf_does_not_twist_about_the_tangent_and_frenet_does() -> None:
    t = np.linspace(0.5, 9.5, 200)
    rmf, frenet = _helix("rmf"), _helix("frenet")
    along_rmf = np.einsum("ij,ij->i", rmf.angular_velocity(t), rmf.tangent(t))
    along_frenet = np.einsum("ij,ij->i", frenet.angular_velocity(t), frenet.tangent(t))
    assert np.abs(along_rmf).max() < 1e-6
    assert np.abs(along_frenet).min() > 1e-2  # a helix's torsion turns Frenet's frame about it


def test_rmf_on_a_planar_curve_is_the_tangent_frame_with_the_plane_normal_up() -> None:
    pts = np.array([[0.0, 0.0, 0.0], [2.0, 1.0, 0.0], [4.0, -1.0, 0.0], [6.0, 0.5, 0.0]])
    t = np.linspace(0, 5, 101)
    a = PathChannel(pts, _timing(), orient="rmf").orientation(t)
    b = PathChannel(pts, _timing(), orient="tangent").orientation(t)
    assert np.abs(np.abs(np.einsum("ij,ij->i", a, b)) - 1).max() < 1e-10


def test_a_closed_rmf_loop_closes() -> None:
    path = _helix("rmf", closed=True)
    q0, q1 = path.orientation(np.array([0.0])), path.orientation(np.array([10.0 - 1e-9]))
    assert abs(abs(float(q0[0] @ q1[0])) - 1) < 1e-9


# -- timing properties -------------------------------------------------------------------------


@SETTINGS
@given(seed=st.integers(0, 10_000), interp=st.sampled_from(["linear", "catmull-rom", "natural", "bezier"]))
def test_monotone_timing_means_monotone_distance_and_reversed_timing_retraces(seed: int, interp: str) -> None:
    rng = np.random.default_rng(seed)
    pts = np.cumsum(rng.normal(size=(int(rng.integers(2, 8)), 3)), axis=0)
    keys = np.sort(rng.uniform(0, 1, 4))
    forward = ScalarChannel([0, 1, 2, 3], keys, "pchip")
    backward = ScalarChannel([0, 1, 2, 3], keys[::-1], "pchip")
    a = PathChannel(pts, forward, interp)
    b = PathChannel(pts, backward, interp)
    t = np.linspace(0, 3, 301)
    s = a.distance(t)
    assert np.all(np.diff(s) >= -1e-12 * a.length)
    assert np.allclose(a.sample(t), b.sample(3 - t), atol=1e-9 * (1 + a.length))


# -- through the commands ----------------------------------------------------------------------


CLIP = """
fps: 10
channels:
  cart:
    type: path
    points: [[0, 0, 0], [2, 1, 0], [4, 0, 1], [6, 1, 1]]
    timing: {keys: [[0, 0], [5, 1]], interp: sine-in-out}
    orient: tangent
skeleton:
  body: {translate: cart, rotate: cart, draw: [{box: [1, 0.5, 0.5]}]}
"""


def test_interpolate_columns_and_derivatives(tmp_path: Path) -> None:
    f = tmp_path / "c.yaml"
    f.write_text(CLIP)
    result = CliRunner().invoke(cli, ["interpolate", str(f), "--samples", "11", "--derivative", "--joints"])
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines[0].split(",") == ["t", "cart.0", "cart.1", "cart.2", "cart.w", "cart.x", "cart.y", "cart.z",
                                   "body.px", "body.py", "body.pz", "cart.0.d", "cart.1.d", "cart.2.d", "cart.wx",
                                   "cart.wy", "cart.wz", "cart.s", "cart.speed"]  # fmt: skip
    table = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    clip = loads(CLIP)
    path = clip.channels["cart"].curve
    assert np.allclose(table[:, 1:4], table[:, 8:11])  # the joint rides the path
    assert np.allclose(table[-1, 17], path.length) and np.allclose(table[0, 17], 0)  # type: ignore[union-attr]
    speed = np.linalg.norm(table[:, 11:14], axis=1)
    assert np.allclose(speed, table[:, 18])


def test_a_2d_skeleton_turns_by_the_heading(tmp_path: Path) -> None:
    clip = load(str(ROOT / "examples" / "cart.yaml"))
    path = clip.channels["track"].curve
    t = np.linspace(0.1, 5.9, 50)
    heading = clip.sample(t, ["track.heading"])["track.heading"]
    tangent = path.tangent(t)  # type: ignore[union-attr]
    assert np.allclose(np.deg2rad(heading), np.arctan2(tangent[:, 1], tangent[:, 0]))


@pytest.mark.parametrize("example", ["cart", "flythrough"])
def test_examples_check_plot_and_render(example: str, tmp_path: Path) -> None:
    path = ROOT / "examples" / f"{example}.yaml"
    runner = CliRunner()
    assert runner.invoke(cli, ["check", str(path)]).exit_code == 0
    check = runner.invoke(cli, ["check", str(path)]).stdout
    assert "length" in check and "speed" in check and "cusps" in check
    assert runner.invoke(cli, ["plot", str(path), "-o", str(tmp_path / "p.png")]).exit_code == 0
    out = tmp_path / "r.gif"
    result = runner.invoke(cli, ["render", str(path), "-o", str(out), "--max-frames", "400"])
    assert result.exit_code == 0, result.output
    import imageio.v3 as iio

    frames = iio.imread(out)
    assert frames.shape[0] > 10


def test_render_draws_the_path_unless_told_not_to(tmp_path: Path) -> None:
    from animcli.output.posed import pose_figure

    clip = loads(CLIP)
    t = np.linspace(0, 5, 5)
    roles = [it.role for it in pose_figure(clip, t).items]
    clip.render["paths"] = False
    assert roles.count("grid") == len([it for it in pose_figure(clip, t).items if it.role == "grid"]) + 1


def test_import_writes_paths_back_and_export_bakes_them(tmp_path: Path) -> None:
    f = tmp_path / "c.yaml"
    f.write_text(CLIP)
    runner = CliRunner()
    back = tmp_path / "back.yaml"
    assert runner.invoke(cli, ["import", str(f), "-o", str(back)]).exit_code == 0
    a, b = loads(CLIP), load(str(back))
    t = np.linspace(0, 5, 61)
    assert np.abs(a.joint_positions(t)["body"] - b.joint_positions(t)["body"]).max() <= 1e-12
    glb = tmp_path / "c.glb"
    result = runner.invoke(cli, ["export", str(f), "-o", str(glb), "--up", "keep"])  # the clip's own axes
    assert result.exit_code == 0, result.output
    assert np.abs(a.joint_positions(t)["body"] - load(str(glb)).joint_positions(t)["body"]).max() <= 2e-4


@pytest.mark.parametrize("change, text", [
    ("    points: [[0, 0, 0], [0, 0, 0], [4, 0, 1]]", "are the same point"),
    ("    points: [[0, 0, 0]]", "at least 2 points"),
    ("    points: [[0, 0, 0], [1, 2]]", "same number of coordinates"),
    ("    alpha: 0.5\n    interp: natural", "'alpha' applies to catmull-rom"),
    ("    orient: sideways", "orient"),
    ("    up: [1, 0, 0]", "is along the forward axis"),
    ("    points: [[1e308, 0, 0], [-1e308, 0, 0]]", "its length overflows"),
])  # fmt: skip
def test_bad_paths_are_refused_at_their_line(change: str, text: str) -> None:
    key = change.split(":")[0].strip()
    lines = [line for line in CLIP.splitlines() if not line.strip().startswith(f"{key}:")]
    i = next(k for k, line in enumerate(lines) if line.strip() == "type: path")
    bad = "\n".join([*lines[: i + 1], change, *lines[i + 1 :]])
    from animcli.errors import ClipError

    with pytest.raises(ClipError) as exc:
        loads(bad, "bad.yaml")
    assert text in str(exc.value) and "bad.yaml:" in str(exc.value)


def test_rotating_a_joint_by_a_path_without_a_frame_is_refused() -> None:
    from animcli.errors import ClipError

    with pytest.raises(ClipError, match="has no frame"):
        loads(CLIP.replace("    orient: tangent\n", ""))


def test_a_tangent_passing_near_up_is_warned_about() -> None:
    upright = "[[0, 0, 0], [0.001, 0, 2], [0.002, 0, 4]]"
    clip = loads(CLIP.replace("[[0, 0, 0], [2, 1, 0], [4, 0, 1], [6, 1, 1]]", upright), "up.yaml")
    assert any("within" in w.message and "of up" in w.message for w in clip.warnings)


def test_timing_in_length_units() -> None:
    clip = loads(CLIP.replace("timing: {keys: [[0, 0], [5, 1]], interp: sine-in-out}",
                              "timing: {keys: [[0, 0], [5, 2.5]], units: length}"))  # fmt: skip
    path = clip.channels["cart"].curve
    assert np.isclose(path.distance(np.array([5.0]))[0], 2.5)  # type: ignore[union-attr]
