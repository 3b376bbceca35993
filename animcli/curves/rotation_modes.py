"""The math of one rotation segment, for each rotation mode of SPEC §1.

Every mode is built once from all keys (times ``(K,)``, unit quaternions ``(K, 4)`` w,x,y,z,
already made sign-continuous when ``shortest``), then evaluated for the samples' segments
``seg`` (see ``timeline.Segments``) and segment fractions ``u (M,)`` in ``[0, 1]``:

* ``value(seg, u)`` — quaternions ``(M, 4)``;
* ``rate(seg, u)`` — world-frame angular velocity per unit ``u`` ``(M, 3)`` (radians), i.e.
  ``dR/du · Rᵀ``; the channel turns it into per-second by ``du/dt``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot
from .rotation_spline import rotvec_dot_to_rate, spline_coefficients
from .timeline import Segments

Array = NDArray[np.float64]
TWO_PI = 2 * np.pi


def _col(u: Array) -> Array:
    return u[:, None]


def blend(p: Array, s: Array, h: Array) -> Array:
    """Great-arc blend of unit quaternions ``p`` to ``s`` (``(M, 4)``) by ``h (M,)``, along the arc
    the two quaternions span as they are (no sign flip, so the result moves continuously as
    ``p`` and ``s`` do; exactly opposite quaternions turn about an axis perpendicular in 4D)."""
    d = np.einsum("ij,ij->i", p, s)
    w = s - d[:, None] * p  # the part of s perpendicular to p
    n = np.sqrt(np.einsum("ij,ij->i", w, w))
    tiny = n < 1e-12
    if np.any(tiny & (d < 0)):
        _, perp = rot.great_arc(p, s)
        w = np.where((tiny & (d < 0))[:, None], perp, w)
        n = np.where(tiny & (d < 0), 1.0, n)
    phi = np.arctan2(n, d)
    cos, sin = rot.cos_sin_of_double(0.5 * h * phi)
    scale = np.where(n < 1e-300, 0.0, sin / np.where(n < 1e-300, 1.0, n))
    out = p * cos[:, None]
    out += w * scale[:, None]
    return out


class Mode:
    """Base: holds the keys; subclasses write one segment's math. A mode that ``uses_written_keys``
    is built from the keys with their written signs (not made sign-continuous) and per-key
    tangents."""

    uses_written_keys = False

    def __init__(self, times: Array, quats: Array, order: str = "ZYX", euler_keys: Array | None = None) -> None:
        self.times = times
        self.q = quats
        self.order = order
        self.euler_keys = euler_keys

    def value(self, seg: Segments, u: Array) -> Array:  # pragma: no cover - abstract
        """Unit quaternions ``(M, 4)`` w, x, y, z of the samples' segments at fractions ``u (M,)``."""
        raise NotImplementedError

    def rate(self, seg: Segments, u: Array) -> Array:  # pragma: no cover - abstract
        """World-frame angular velocity ``(M, 3)`` per unit ``u`` (radians)."""
        raise NotImplementedError


class Step(Mode):
    """Hold the left key of each segment."""

    def value(self, seg: Segments, u: Array) -> Array:
        """The segment's left key."""
        return seg.take(self.q[:-1])

    def rate(self, seg: Segments, u: Array) -> Array:
        """Zero: a held orientation does not turn."""
        return np.zeros((len(u), 3))


class Arcs:
    """Great arcs from ``q0[j]`` to ``q1[j]`` (``(S, 4)`` each), following the given signs.

    ``value = cos(uθ) q0 + sin(uθ) r`` with θ and the unit tangent ``r`` computed once; the
    world angular velocity per unit ``u`` is constant, the relative rotation vector.
    """

    def __init__(self, q0: Array, q1: Array) -> None:
        self.q0 = q0
        self.theta, self.perp = rot.great_arc(q0, q1)
        self.half_theta = 0.5 * self.theta
        self.omega = 2.0 * rot.half_rotvec_from_quat(rot.quat_multiply(q1, rot.quat_conjugate(q0)))

    def value(self, seg: Segments, u: Array) -> Array:
        """The arcs' quaternions ``(M, 4)`` at fractions ``u (M,)``."""
        cos, sin = rot.cos_sin_of_double(u * seg.take(self.half_theta))
        out = seg.take(self.q0)
        out *= cos[:, None]
        out += sin[:, None] * seg.take(self.perp)
        return out


class Slerp(Mode):
    """Great-arc interpolation between neighbouring keys."""

    def __init__(self, times: Array, quats: Array, order: str = "ZYX", euler_keys: Array | None = None) -> None:
        super().__init__(times, quats, order, euler_keys)
        self.arcs = Arcs(quats[:-1], quats[1:])
        self.omega = self.arcs.omega

    def value(self, seg: Segments, u: Array) -> Array:
        """Great-arc quaternions ``(M, 4)`` at fractions ``u (M,)``."""
        return self.arcs.value(seg, u)

    def rate(self, seg: Segments, u: Array) -> Array:
        """The constant relative rotation vector of each segment ``(M, 3)`` (radians per unit ``u``)."""
        return seg.take(self.omega)


class AxisAngle(Slerp):
    """``Rot(k, uθ) · R_i`` with ``Rot(k, θ) = R_{i+1} R_i⁻¹``: the same orientations as slerp."""

    def value(self, seg: Segments, u: Array) -> Array:
        """``Rot(k, uθ) · R_i`` as quaternions ``(M, 4)``."""
        return rot.quat_multiply(rot.quat_from_rotvec(_col(u) * seg.take(self.omega)), seg.take(self.q[:-1]))


class Nlerp(Mode):
    """``normalise((1 - u) q_i + u q_{i+1})``; exactly opposite keys fall back to slerp midway."""

    def __init__(self, times: Array, quats: Array, order: str = "ZYX", euler_keys: Array | None = None) -> None:
        super().__init__(times, quats, order, euler_keys)
        self._arcs = Arcs(quats[:-1], quats[1:])

    def _raw(self, seg: Segments, u: Array) -> tuple[Array, Array]:
        n = (1 - _col(u)) * seg.take(self.q[:-1]) + _col(u) * seg.take(self.q[1:])
        return n, np.linalg.norm(n, axis=-1)

    def value(self, seg: Segments, u: Array) -> Array:
        """Normalised component-wise lerp ``(M, 4)``."""
        n, norm = self._raw(seg, u)
        bad = norm < 1e-12
        out = n / np.where(bad, 1.0, norm)[:, None]
        if np.any(bad):
            rows = np.nonzero(bad)[0]
            out[bad] = self._arcs.value(seg.subset(rows), u[bad])
        return out

    def rate(self, seg: Segments, u: Array) -> Array:
        """The angular velocity ``(M, 3)`` of the normalised lerp (radians per unit ``u``)."""
        n, norm = self._raw(seg, u)
        norm = np.where(norm < 1e-12, np.inf, norm)
        q = n / norm[:, None]
        n_dot = seg.take(self.q[1:] - self.q[:-1])
        q_dot = (n_dot - q * np.sum(q * n_dot, axis=-1, keepdims=True)) / norm[:, None]
        return rot.angular_velocity_from_derivative(q, q_dot)


def unwrap_rotvecs(v: Array) -> Array:
    """Grassia's rule: each vector becomes the one of ``v + 2πk v̂`` nearest the previous one."""
    out = v.copy()
    for j in range(1, len(v)):
        prev = out[j - 1]
        theta = float(np.linalg.norm(v[j]))
        axis = v[j] / theta if theta > 0 else _unit_or_zero(prev)
        k = np.round((float(axis @ prev) - theta) / TWO_PI)
        out[j] = axis * (theta + TWO_PI * k)
    return out


def _unit_or_zero(x: Array) -> Array:
    n = float(np.linalg.norm(x))
    return x / n if n > 0 else np.zeros(3)


class Expmap(Mode):
    """Lerp of the keys' (unwrapped) rotation vectors, then the exponential map."""

    def __init__(self, times: Array, quats: Array, order: str = "ZYX", euler_keys: Array | None = None) -> None:
        super().__init__(times, quats, order, euler_keys)
        self.v = unwrap_rotvecs(rot.rotvec_from_quat(quats))
        self.dv = np.diff(self.v, axis=0)

    def value(self, seg: Segments, u: Array) -> Array:
        """``exp`` of the lerped rotation vectors ``(M, 4)``."""
        return rot.quat_from_rotvec(seg.take(self.v[:-1]) + _col(u) * seg.take(self.dv))

    def rate(self, seg: Segments, u: Array) -> Array:
        """``J_l(v) dv``: the angular velocity ``(M, 3)`` of the lerped rotation vector."""
        dv = seg.take(self.dv)
        return rot.left_jacobian_apply(seg.take(self.v[:-1]) + _col(u) * dv, dv)


def unwrap_angles(angles: Array, written: NDArray[np.bool_]) -> Array:
    """Shift each non-``written`` key's angles by multiples of 2π to lie within π of the previous key."""
    out = angles.copy()
    for j in range(1, len(out)):
        if not written[j]:
            out[j] = out[j] - TWO_PI * np.round((out[j] - out[j - 1]) / TWO_PI)
    return out


class Euler(Mode):
    """Lerp of Euler angles in the channel's order. Keys written as Euler angles in that order
    keep their written angles; the others take principal angles, unwrapped to the previous key."""

    def __init__(self, times: Array, quats: Array, order: str = "ZYX", euler_keys: Array | None = None) -> None:
        super().__init__(times, quats, order, euler_keys)
        principal = rot.euler_from_quat(quats, order)
        if euler_keys is None:
            written = np.zeros(len(quats), dtype=bool)
        else:
            written = np.all(np.isfinite(euler_keys), axis=1)
            principal = np.where(written[:, None], euler_keys, principal)
        self.e = unwrap_angles(principal, written)
        self.de = np.diff(self.e, axis=0)

    def angles(self, seg: Segments, u: Array) -> Array:
        """The interpolated angles ``(M, 3)`` (radians) themselves."""
        return seg.take(self.e[:-1]) + _col(u) * seg.take(self.de)

    def value(self, seg: Segments, u: Array) -> Array:
        """Quaternions ``(M, 4)`` of the lerped angles in the channel's order."""
        return rot.quat_from_euler(self.angles(seg, u), self.order)

    def rate(self, seg: Segments, u: Array) -> Array:
        """The angular velocity ``(M, 3)`` of the lerped angles, composed axis by axis."""
        rates = seg.take(self.de)
        angles = seg.take(self.e[:-1]) + _col(u) * rates
        n = len(u)
        axes = self.order.lower()
        factors = [rot.elementary_quat(axes[j], angles[:, j]) for j in range(3)]
        seq = [0, 1, 2] if self.order.isupper() else [2, 1, 0]
        # q = A ⊗ B ⊗ C: ω = ω_A + R_A ω_B + R_A R_B ω_C, each ω_X = rate × its axis
        omega = np.zeros((n, 3))
        prefix = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        for j in seq:
            axis = np.zeros((n, 3))
            axis[:, "xyz".index(axes[j])] = rates[:, j]
            omega += rot.quat_rotate(prefix, axis)
            prefix = rot.quat_multiply(prefix, factors[j])
        return omega


class Squad(Mode):
    """Shoemake's squad with per-side control points from time-weighted key rates (SPEC §1)::

        L_i = log(q_i⁻¹ q_{i+1})   (half rotation vectors),   Δ_i = t_{i+1} - t_i
        D_i = (L_{i-1} + L_i) / (Δ_{i-1} + Δ_i),   D_0 = L_0/Δ_0,   D_n = L_{n-1}/Δ_{n-1}
        a_i = q_i exp((Δ_i D_i - L_i)/2),   b_{i+1} = q_{i+1} exp((L_i - Δ_i D_{i+1})/2)
        squad(u) = slerp(slerp(q_i, q_{i+1}, u), slerp(a_i, b_{i+1}, u), 2u(1 - u))

    Every slerp follows its arc as given (no sign flips), so the curve moves continuously; the
    rate leaving and arriving at key i is ``2 D_i`` in the key's frame on both sides, so the curve
    is C1 at the keys for any spacing. On evenly spaced keys this is Shoemake's squad.
    """

    def __init__(self, times: Array, quats: Array, order: str = "ZYX", euler_keys: Array | None = None) -> None:
        super().__init__(times, quats, order, euler_keys)
        q = quats
        dt = np.diff(times)[:, None]
        logs = rot.half_rotvec_from_quat(rot.quat_multiply(rot.quat_conjugate(q[:-1]), q[1:]))  # (K-1, 3)
        rates = np.empty((len(q), 3))
        rates[0] = logs[0] / dt[0]
        rates[-1] = logs[-1] / dt[-1]
        rates[1:-1] = (logs[:-1] + logs[1:]) / (dt[:-1] + dt[1:])
        self.a = rot.quat_multiply(q[:-1], rot.quat_from_half_rotvec(0.5 * (dt * rates[:-1] - logs)))
        self.b = rot.quat_multiply(q[1:], rot.quat_from_half_rotvec(0.5 * (logs - dt * rates[1:])))
        self.outer = Arcs(q[:-1], q[1:])
        self.inner = Arcs(self.a, self.b)

    def value(self, seg: Segments, u: Array) -> Array:
        """The squad blend ``(M, 4)`` of the outer and inner arcs at ``2u(1 - u)``."""
        p = self.outer.value(seg, u)
        s = self.inner.value(seg, u)
        return blend(p, s, 2 * u * (1 - u))

    def rate(self, seg: Segments, u: Array) -> Array:
        # Q = D ⊗ P with D = exp(h e / 2), e = log-vector of E = S P⁻¹, h = 2u(1-u)
        """The analytic angular velocity ``(M, 3)`` of the squad blend (radians per unit ``u``)."""
        p = self.outer.value(seg, u)
        s = self.inner.value(seg, u)
        w_p = seg.take(self.outer.omega)
        w_s = seg.take(self.inner.omega)
        h = 2 * u * (1 - u)
        h_dot = 2 - 4 * u
        rel = rot.quat_multiply(s, rot.quat_conjugate(p))
        e = 2.0 * rot.half_rotvec_from_quat(rel)
        w_e = w_s - rot.quat_rotate(rel, w_p)
        e_dot = rot.left_jacobian_inverse_apply(e, w_e)
        d = rot.quat_from_rotvec(_col(h) * e)
        w_d = rot.left_jacobian_apply(_col(h) * e, _col(h_dot) * e + _col(h) * e_dot)
        return w_d + rot.quat_rotate(d, w_p)


class Spline(Mode):
    """C2 rotation spline (SciPy's ``RotationSpline``): ``R_i · exp(r_i(s))``, ``r_i`` cubic."""

    def __init__(self, times: Array, quats: Array, order: str = "ZYX", euler_keys: Array | None = None) -> None:
        super().__init__(times, quats, order, euler_keys)
        self.dt = np.diff(times)
        rel = rot.quat_multiply(rot.quat_conjugate(quats[:-1]), quats[1:])
        self.coef = spline_coefficients(self.dt, 2.0 * rot.half_rotvec_from_quat(rel))
        self.q_columns = [np.ascontiguousarray(quats[:-1, k]) for k in range(4)]

    def _r(self, seg: Segments, u: Array) -> Array:
        s = _col(u * seg.take(self.dt))
        r = seg.take(self.coef[:, 3])
        r *= s
        r += seg.take(self.coef[:, 2])
        r *= s
        r += seg.take(self.coef[:, 1])
        r *= s
        return r

    def value(self, seg: Segments, u: Array) -> Array:
        # q_i ⊗ exp(r), written out on separate contiguous components
        """``q_i ⊗ exp(r_i(s))`` ``(M, 4)`` on separate components."""
        r = self._r(seg, u)
        theta = np.sqrt(np.einsum("ij,ij->i", r, r))
        ew, sin = rot.cos_sin_of_double(0.25 * theta)  # cos and sin of θ/2
        small = theta < 1e-4
        k = np.where(small, 0.5 - theta * theta / 48.0, sin / np.where(small, 1.0, theta))
        ex, ey, ez = r[:, 0] * k, r[:, 1] * k, r[:, 2] * k
        qw, qx, qy, qz = (seg.take(c) for c in self.q_columns)
        out = np.empty((len(u), 4))
        out[:, 0] = qw * ew - qx * ex - qy * ey - qz * ez
        out[:, 1] = qw * ex + qx * ew + qy * ez - qz * ey
        out[:, 2] = qw * ey - qx * ez + qy * ew + qz * ex
        out[:, 3] = qw * ez + qx * ey - qy * ex + qz * ew
        return out

    def rate(self, seg: Segments, u: Array) -> Array:
        """The spline's analytic world-frame angular velocity ``(M, 3)`` per unit ``u``."""
        r = self._r(seg, u)
        s = _col(u * seg.take(self.dt))
        c1, c2, c3 = seg.take(self.coef[:, 1]), seg.take(self.coef[:, 2]), seg.take(self.coef[:, 3])
        r_dot = c1 + s * (2 * c2 + s * 3 * c3)
        body = np.einsum("ijk,ik->ij", rotvec_dot_to_rate(r), r_dot) * seg.take(self.dt)[:, None]
        return rot.quat_rotate(rot.quat_multiply(seg.take(self.q[:-1]), rot.quat_from_rotvec(r)), body)


class Hermite(Mode):
    """glTF's CUBICSPLINE for rotations: a cubic Hermite of the quaternions' components with
    per-key in and out tangents (``(K, 4)`` each, w, x, y, z per second), then normalised.
    The keys are used with their written signs (``written``), as the file stores them."""

    uses_written_keys = True

    def __init__(self, times: Array, quats: Array, order: str = "ZYX", euler_keys: Array | None = None,
                 tangents: tuple[Array, Array] | None = None) -> None:  # fmt: skip
        super().__init__(times, quats, order, euler_keys)
        h = np.diff(times)[:, None]
        tin, tout = tangents if tangents is not None else (catmull_rom_tangents(times, quats),) * 2
        self.m0 = tout[:-1] * h  # per unit u
        self.m1 = tin[1:] * h

    def _parts(self, seg: Segments, u: Array) -> tuple[Array, Array]:
        u2 = u * u
        u3 = u2 * u
        q0, q1, m0, m1 = seg.take(self.q[:-1]), seg.take(self.q[1:]), seg.take(self.m0), seg.take(self.m1)
        p = (
            _col(2 * u3 - 3 * u2 + 1) * q0
            + _col(u3 - 2 * u2 + u) * m0
            + _col(3 * u2 - 2 * u3) * q1
            + _col(u3 - u2) * m1
        )
        dp = (
            _col(6 * u2 - 6 * u) * q0
            + _col(3 * u2 - 4 * u + 1) * m0
            + _col(6 * u - 6 * u2) * q1
            + _col(3 * u2 - 2 * u) * m1
        )
        return p, dp

    def value(self, seg: Segments, u: Array) -> Array:
        """The normalised Hermite quaternions ``(M, 4)``."""
        p, _ = self._parts(seg, u)
        return rot.quat_normalize(p)

    def rate(self, seg: Segments, u: Array) -> Array:
        """``2 · vec(q̇ q*)`` of the normalised curve ``(M, 3)`` (radians per unit ``u``)."""
        p, dp = self._parts(seg, u)
        n = np.sqrt(np.einsum("ij,ij->i", p, p))[:, None]
        q = p / n
        dq = (dp - q * np.einsum("ij,ij->i", q, dp)[:, None]) / n
        return 2.0 * rot.quat_multiply(dq, rot.quat_conjugate(q))[:, 1:]


def catmull_rom_tangents(times: Array, values: Array) -> Array:
    """Per-key slopes ``(K, D)`` per second: central differences, one-sided at the ends."""
    k = len(times)
    if k < 2:
        return np.zeros_like(values)
    m = np.empty_like(values)
    m[1:-1] = (values[2:] - values[:-2]) / (times[2:] - times[:-2])[:, None]
    m[0] = (values[1] - values[0]) / (times[1] - times[0])
    m[-1] = (values[-1] - values[-2]) / (times[-1] - times[-2])
    return m


class RotationMode(NamedTuple):
    """One entry of the rotation mode table: the segment math and what the rest of animcli
    needs to know about it (plot marker, one-line help)."""

    name: str
    math: type[Mode]
    help: str
    marker: str = "o"
    on_arc: bool = False  # every orientation of a segment lies on the great arc between its keys


def _table(*entries: RotationMode) -> dict[str, RotationMode]:
    return {e.name: e for e in entries}


# The one place rotation mode names are listed: the loader, check, plot and help read it.
ROTATION_MODE_TABLE: dict[str, RotationMode] = _table(
    RotationMode("step", Step, "hold the left key", "s", on_arc=True),
    RotationMode("slerp", Slerp, "great-arc interpolation at constant angular speed (the default)", "o", on_arc=True),
    RotationMode("nlerp", Nlerp, "component-wise lerp, then normalise (not constant speed)", "v", on_arc=True),
    RotationMode("lerp", Nlerp, "the same as nlerp", "v", on_arc=True),
    RotationMode(
        "axis-angle", AxisAngle, "turn about the fixed axis of R_{i+1} R_i^-1 (slerp's orientations)", "d", on_arc=True
    ),
    RotationMode("expmap", Expmap, "lerp of the keys' rotation vectors (Grassia's rule), then exp", "<"),
    RotationMode("euler", Euler, "lerp of Euler angles in the channel's order (written angles kept)", ">"),
    RotationMode("squad", Squad, "Shoemake's spherical quadrangle: C1 at the keys", "D"),
    RotationMode("spline", Spline, "C2 rotation spline (SciPy's RotationSpline)", "^"),
    RotationMode(
        "hermite", Hermite, "glTF CUBICSPLINE: cubic Hermite of the quaternion with in/out tangents, normalised", "P"
    ),
)
ROTATION_MODES = tuple(ROTATION_MODE_TABLE)
DEFAULT_ROTATION_MODE = "slerp"
