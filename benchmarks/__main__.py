"""animcli against its peers, measured in the same run; ratios are peer time / our time.

Each case: one warm-up, then the median of ``REPEATS`` runs. Peers are test-only dependencies.
"""

from __future__ import annotations

import platform
import statistics
import sys
import time
from collections.abc import Callable

import numpy as np

from animcli import RotationChannel, ScalarChannel
from animcli import rotations as rot

REPEATS = 7
KEYS = 1_000
SAMPLES = 1_000_000


def timed(fn: Callable[[], object]) -> float:
    fn()
    runs = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - t0)
    return statistics.median(runs)


def scalar_cases(rng: np.random.Generator) -> list[tuple[str, str, Callable[[], object], Callable[[], object]]]:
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
    cases = []
    lin = ScalarChannel(t, p)
    cases.append(("linear", "numpy.interp", lambda: lin.sample(grid), lambda: np.interp(grid, t, p)))
    for mode, peer in peers.items():
        ours = ScalarChannel(t, p, interp=mode)
        cases.append((mode, "SciPy PPoly", lambda ours=ours: ours.sample(grid), lambda peer=peer: peer(grid)))
    return cases


def rotation_cases(rng: np.random.Generator) -> list[tuple[str, str, Callable[[], object], Callable[[], object]]]:
    import quaternion as npq
    from scipy.spatial.transform import Rotation, RotationSpline, Slerp

    t = np.cumsum(rng.uniform(0.1, 1.0, KEYS))
    q = rot.quat_sign_continuous(rot.quat_from_rotvec(np.cumsum(rng.normal(size=(KEYS, 3)) * 0.3, axis=0)))
    grid = np.linspace(t[0], t[-1], SAMPLES)
    r = Rotation.from_quat(np.roll(q, -1, axis=1))
    qa = npq.as_quat_array(q)
    slerp, squad, spline = (RotationChannel(t, q, interp=m) for m in ("slerp", "squad", "spline"))
    prebuilt = RotationSpline(t, r)

    def ours_spline() -> object:
        return RotationChannel(t, q, interp="spline").sample(grid)

    def their_spline() -> object:
        return RotationSpline(t, r)(grid).as_quat()

    return [
        ("slerp", "SciPy Slerp + as_quat", lambda: slerp.sample(grid), lambda: Slerp(t, r)(grid).as_quat()),
        ("squad", "numpy-quaternion squad", lambda: squad.sample(grid), lambda: npq.squad(qa, t, grid)),
        ("spline", "SciPy RotationSpline + as_quat", ours_spline, their_spline),
        ("spline (prebuilt)", "RotationSpline prebuilt", lambda: spline.sample(grid), lambda: prebuilt(grid).as_quat()),
    ]


def main() -> None:
    import scipy

    rng = np.random.default_rng(0)
    print(f"# animcli benchmarks, {time.strftime('%Y-%m-%d')}, {platform.machine()} {platform.processor() or ''},")
    print(f"# Python {sys.version.split()[0]}, numpy {np.__version__}, scipy {scipy.__version__}; "
          f"{KEYS:,} keys -> {SAMPLES:,} samples, median of {REPEATS}")  # fmt: skip
    print(f"| {'case':<18} | {'peer':<31} | {'ours (ms)':>9} | {'peer (ms)':>9} | {'ratio':>6} |")
    print(f"|{'-' * 20}|{'-' * 33}|{'-' * 11}|{'-' * 11}|{'-' * 8}|")
    for name, peer, ours, theirs in scalar_cases(rng) + rotation_cases(rng):
        a, b = timed(ours), timed(theirs)
        print(f"| {name:<18} | {peer:<31} | {a * 1e3:9.1f} | {b * 1e3:9.1f} | {b / a:5.2f}x |", flush=True)


if __name__ == "__main__":
    main()
