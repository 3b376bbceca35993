"""Scalar, Bezier and rotation channels: 1,000 keys to 1,000,000 samples."""

from __future__ import annotations

import numpy as np

from animcli import RotationChannel, ScalarChannel
from animcli import rotations as rot

from .harness import Case

KEYS = 1_000
SAMPLES = 1_000_000


def scalar_cases(rng: np.random.Generator) -> list[Case]:
    from scipy.interpolate import Akima1DInterpolator, CubicHermiteSpline, CubicSpline, PchipInterpolator

    t = np.cumsum(rng.uniform(0.1, 1.0, KEYS))
    p = rng.normal(size=KEYS)
    grid = np.linspace(t[0], t[-1], SAMPLES)
    m = np.empty_like(p)
    m[1:-1] = (p[2:] - p[:-2]) / (t[2:] - t[:-2])
    m[0], m[-1] = (p[1] - p[0]) / (t[1] - t[0]), (p[-1] - p[-2]) / (t[-1] - t[-2])
    peers = {
        "natural": CubicSpline(t, p, bc_type="natural"),
        "pchip": PchipInterpolator(t, p),
        "akima": Akima1DInterpolator(t, p),
        "catmull-rom": CubicHermiteSpline(t, p, m),
    }
    lin = ScalarChannel(t, p)
    cases = [Case("linear", "numpy.interp", lambda: lin.sample(grid), lambda: np.interp(grid, t, p), 0.9)]
    for mode, peer in peers.items():
        ours = ScalarChannel(t, p, interp=mode)
        np.testing.assert_allclose(ours.sample(grid), peer(grid), atol=1e-9)
        cases.append(Case(mode, "SciPy PPoly of the same spline", lambda o=ours: o.sample(grid),
                          lambda q=peer: q(grid), 1.0))  # fmt: skip
    return cases


def naive_bezier(times: np.ndarray, x1: np.ndarray, x2: np.ndarray, y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The Bezier solve as one would first write it: per-sample gathers and a plain Newton
    iteration from s = u, repeated until every sample has converged."""
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    length = times[i + 1] - times[i]
    u = (t - times[i]) / length
    a, b = x1[i], x2[i]
    s = u.copy()
    for _ in range(100):
        r = 1 - s
        x = 3 * r * r * s * a + 3 * r * s * s * b + s**3 - u
        dx = 3 * r * r * a + 6 * r * s * (b - a) + 3 * s * s * (1 - b)
        step = np.where(dx != 0, x / np.where(dx != 0, dx, 1), 0)
        s = np.clip(s - step, 0, 1)
        if np.max(np.abs(step)) < 1e-13:
            break
    r = 1 - s
    yi = y[i]
    return r**3 * yi[:, 0] + 3 * r * r * s * yi[:, 1] + 3 * r * s * s * yi[:, 2] + s**3 * yi[:, 3]


def bezier_case(rng: np.random.Generator) -> Case:
    t = np.cumsum(rng.uniform(0.1, 1.0, KEYS))
    p = rng.normal(size=KEYS)
    h = np.diff(t)
    out_dt = np.concatenate((h * rng.uniform(0.05, 0.6, KEYS - 1), [0.1]))
    in_dt = -np.concatenate(([0.1], h * rng.uniform(0.05, 0.6, KEYS - 1)))
    opts = [{"in": (in_dt[k], rng.normal()), "out": (out_dt[k], rng.normal())} for k in range(KEYS)]
    ch = ScalarChannel(t, p, interp="bezier", options=opts)
    bz = ch._bezier
    assert bz is not None
    grid = np.linspace(t[0], t[-1], SAMPLES)
    ours, ref = ch.sample(grid), naive_bezier(t, bz.x1, bz.x2, bz.y[:, :, 0], grid)
    err = float(np.max(np.abs(ours - ref)))
    assert err <= 1e-12 * max(1.0, float(np.abs(ref).max())), f"bezier differs from the naive solve by {err}"
    return Case("bezier, time handles (exact 1e-12)", "per-sample Newton in plain numpy", lambda: ch.sample(grid),
                lambda: naive_bezier(t, bz.x1, bz.x2, bz.y[:, :, 0], grid), 2.0)  # fmt: skip


def rotation_cases(rng: np.random.Generator) -> list[Case]:
    import quaternion as npq
    from scipy.spatial.transform import Rotation, RotationSpline, Slerp

    t = np.cumsum(rng.uniform(0.1, 1.0, KEYS))
    q = rot.quat_sign_continuous(rot.quat_from_rotvec(np.cumsum(rng.normal(size=(KEYS, 3)) * 0.3, axis=0)))
    grid = np.linspace(t[0], t[-1], SAMPLES)
    r = Rotation.from_quat(np.roll(q, -1, axis=1))
    qa = npq.as_quat_array(q)
    slerp, squad = RotationChannel(t, q, interp="slerp"), RotationChannel(t, q, interp="squad")
    prebuilt = Slerp(t, r)

    def ours_slerp() -> object:
        return RotationChannel(t, q, interp="slerp").sample(grid)

    def ours_spline() -> object:
        return RotationChannel(t, q, interp="spline").sample(grid)

    return [
        Case("slerp", "SciPy Slerp + as_quat", ours_slerp, lambda: Slerp(t, r)(grid).as_quat(), 15.0),
        Case("squad", "numpy-quaternion squad", lambda: squad.sample(grid), lambda: npq.squad(qa, t, grid), 4.0),
        Case(
            "spline (built and sampled)",
            "SciPy RotationSpline + as_quat",
            ours_spline,
            lambda: RotationSpline(t, r)(grid).as_quat(),
            5.0,
        ),
        Case(
            "slerp (prebuilt)",
            "SciPy Slerp prebuilt + as_quat",
            lambda: slerp.sample(grid),
            lambda: prebuilt(grid).as_quat(),
            15.0,
        ),
    ]
