"""The C2 rotation spline of SciPy's ``RotationSpline``, written in numpy.

Between keys ``R_i`` and ``R_{i+1}`` the orientation is ``R_i · exp(r(s))`` with ``r`` a cubic in
local time ``s`` (body-frame rotation vector), ``r(0) = 0`` and ``r(Δ_i) = log(R_i⁻¹ R_{i+1})``.
The angular rates at the inner keys are chosen so that angular rate and acceleration are
continuous; the conditions are non-linear in the rates, so they are solved by fixed-point
iteration, each step a block-tridiagonal (3×3 blocks) linear solve, as in the reference
paper (Smooth Attitude Interpolation, N. Mayorov). The end rates are the end chords' rates.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot

Array = NDArray[np.float64]

MAX_ITER = 10
TOL = 1e-9
DIVERGED = 20.0  # inner rates this many times the fastest chord's are taken as divergence


def _skew(x: Array) -> Array:
    s = np.zeros((*x.shape[:-1], 3, 3))
    s[..., 0, 1], s[..., 0, 2] = -x[..., 2], x[..., 1]
    s[..., 1, 0], s[..., 1, 2] = x[..., 2], -x[..., 0]
    s[..., 2, 0], s[..., 2, 1] = -x[..., 1], x[..., 0]
    return s


def _rate_to_rotvec_dot(r: Array) -> Array:
    """``J_r(r)⁻¹ (n, 3, 3)``: body angular rate to rotation-vector derivative."""
    k = rot.jacobian_inverse_coefficient(np.linalg.norm(r, axis=1))
    s = _skew(r)
    return np.eye(3) + 0.5 * s + k[:, None, None] * (s @ s)


def rotvec_dot_to_rate(r: Array) -> Array:
    """``J_r(r) (n, 3, 3)``: rotation-vector derivative to body angular rate."""
    k1, k2 = rot.jacobian_coefficients(np.linalg.norm(r, axis=1))
    s = _skew(r)
    return np.eye(3) - k1[:, None, None] * s + k2[:, None, None] * (s @ s)


def _nonlinear_term(r: Array, r_dot: Array) -> Array:
    """The part of the angular acceleration quadratic in ``ṙ``."""
    n = np.linalg.norm(r, axis=1)
    dp = np.sum(r * r_dot, axis=1)[:, None]
    cp = np.cross(r, r_dot)
    ccp = np.cross(r, cp)
    dccp = np.cross(r_dot, cp)
    small = n <= 1e-4
    nn = np.where(small, 1.0, n)
    k1 = np.where(small, 1 / 12 - n**2 / 180, (-nn * np.sin(nn) - 2 * (np.cos(nn) - 1)) / nn**4)
    k2 = np.where(small, -1 / 60 + n**2 / 12604, (-2 * nn + 3 * np.sin(nn) - nn * np.cos(nn)) / nn**5)
    k3 = np.where(small, 1 / 6 - n**2 / 120, (nn - np.sin(nn)) / nn**3)
    return dp * (k1[:, None] * cp + k2[:, None] * ccp) + k3[:, None] * dccp


class BlockTridiagonal:
    """A block-tridiagonal matrix with 3×3 blocks, factorised once and solved for many right sides.

    ``sub (n-1, 3, 3)`` below the diagonal, ``diag (n, 3, 3)``, ``sup (n-1, 3, 3)`` above. The
    block LU factorisation is a short loop over the blocks; each solve's two substitutions
    ``y_i = b_i - L_i y_{i-1}`` and ``x_i = v_i - U_i x_{i+1}`` are linear recurrences, evaluated
    as parallel prefix scans (``log2 n`` batched steps) with the matrix products precomputed.
    """

    def __init__(self, sub: Array, diag: Array, sup: Array) -> None:
        n = len(diag)
        self.n = n
        inv_pivot = np.empty((n, 3, 3))
        inv_pivot[0] = np.linalg.inv(diag[0])
        lower = np.zeros((n, 3, 3))  # L_i = sub_{i-1} · pivot_{i-1}⁻¹
        for i in range(1, n):
            lower[i] = sub[i - 1] @ inv_pivot[i - 1]
            inv_pivot[i] = np.linalg.inv(diag[i] - lower[i] @ sup[i - 1])
        upper = np.zeros((n, 3, 3))  # U_i = pivot_i⁻¹ · sup_i
        upper[:-1] = inv_pivot[:-1] @ sup
        self.inv_pivot = inv_pivot
        self.forward = _scan_factors(-lower)
        self.backward = _scan_factors(-upper[::-1].copy())

    def solve(self, b: Array) -> Array:
        """Solve for ``b (n, 3)``."""
        y = _scan(self.forward, b)
        v = np.einsum("ijk,ik->ij", self.inv_pivot, y)
        return _scan(self.backward, v[::-1].copy())[::-1]


def _scan_factors(a: Array) -> list[tuple[int, Array]]:
    """The matrices a Hillis–Steele scan of ``y_i = a_i y_{i-1} + c_i`` multiplies by, per level."""
    levels = []
    shift = 1
    a = a.copy()
    a[0] = 0.0
    while shift < len(a):
        levels.append((shift, a[shift:].copy()))
        a[shift:] = a[shift:] @ a[:-shift]
        shift *= 2
    return levels


def _scan(levels: list[tuple[int, Array]], c: Array) -> Array:
    c = c.copy()
    for shift, a in levels:
        c[shift:] = c[shift:] + np.einsum("ijk,ik->ij", a, c[:-shift])
    return c


def spline_coefficients(dt: Array, rotvecs: Array) -> Array:
    """Cubic coefficients ``(S, 4, 3)`` (``c0 + c1 s + c2 s² + c3 s³``) of each segment's ``r(s)``.

    ``dt (S,)`` are the segment lengths, ``rotvecs (S, 3)`` the body-frame rotation vectors
    ``log(R_i⁻¹ R_{i+1})``.
    """
    rates = rotvecs / dt[:, None]
    if len(dt) == 1:
        rotvecs_dot = rates.copy()
    else:
        rates, rotvecs_dot = _solve_rates(dt, rates, rotvecs)
    d = dt[:, None]
    coef = np.zeros((len(dt), 4, 3))
    coef[:, 1] = rates
    coef[:, 2] = (3 * rotvecs - 2 * d * rates - d * rotvecs_dot) / d**2
    coef[:, 3] = (-2 * rotvecs + d * rates + d * rotvecs_dot) / d**3
    return coef


def _solve_rates(dt: Array, rates: Array, rotvecs: Array) -> tuple[Array, Array]:
    # rates[j] holds the rate at key j+1 while iterating (the last row stays the end rate)
    first = rates[0].copy()
    to_dot = _rate_to_rotvec_dot(rotvecs)
    to_rate = rotvec_dot_to_rate(rotvecs)
    diag = 4 * (1 / dt[:-1] + 1 / dt[1:])[:, None, None] * np.eye(3)
    system = BlockTridiagonal(2 * to_rate[1:-1] / dt[1:-1, None, None], diag, 2 * to_dot[1:-1] / dt[1:-1, None, None])
    b0 = 6 * (rotvecs[:-1] * dt[:-1, None] ** -2 + rotvecs[1:] * dt[1:, None] ** -2)
    b0[0] -= 2 / dt[0] * to_rate[0] @ first
    b0[-1] -= 2 / dt[-1] * to_dot[-1] @ rates[-1]
    bound = DIVERGED * (1 + np.max(np.abs(rates)))
    with np.errstate(all="ignore"):
        for _ in range(MAX_ITER):
            rotvecs_dot = np.einsum("ijk,ik->ij", to_dot, rates)
            b = b0 - _nonlinear_term(rotvecs[:-1], rotvecs_dot[:-1])
            new = system.solve(b)
            if not np.all(np.isfinite(new)) or np.max(np.abs(new)) > bound:
                # keys about half a turn apart can make the fixed point diverge (SciPy's too):
                # fall back to the mean of the neighbouring chords' rates at each inner key, a
                # C1 curve that stays finite and calm, if not C2
                chords = rotvecs / dt[:, None]
                rates[:-1] = 0.5 * (chords[:-1] + chords[1:])
                break
            delta = np.abs(new - rates[:-1])
            rates[:-1] = new
            if np.all(delta < TOL * (1 + np.abs(new))):
                break
    rotvecs_dot = np.einsum("ijk,ik->ij", to_dot, rates)
    return np.vstack((first, rates[:-1])), rotvecs_dot
