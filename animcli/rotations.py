"""Rotation representations and conversions, pure numpy, vectorised over leading axes.

Conventions used everywhere in animcli:

* Quaternions are arrays of shape ``(..., 4)`` in the order **w, x, y, z** (scalar first).
  They act on vectors as ``v' = q v q*``.
* Rotation matrices are ``(..., 3, 3)`` and act on column vectors, ``v' = R @ v``.
* Euler sequences are spelt as in SciPy's ``Rotation.from_euler``: upper case letters are
  intrinsic (rotating axes), lower case extrinsic (fixed axes). ``"ZYX"`` means
  ``R = Rz(a) Ry(b) Rx(c)``; ``"xyz"`` means ``R = Rz(c) Ry(b) Rx(a)``.
* Roll-pitch-yaw ``(roll, pitch, yaw)`` is ``Rz(yaw) Ry(pitch) Rx(roll)``.
* Angles are radians unless ``degrees=True`` is passed.

Example::

    >>> q = quat_from_euler([90, 0, 0], "ZYX", degrees=True)
    >>> quat_rotate(q, [1.0, 0.0, 0.0]).round(12)
    array([0., 1., 0.])
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

EULER_SEQUENCES = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ")
EULER_ORDERS = EULER_SEQUENCES + tuple(s.lower() for s in EULER_SEQUENCES)
GIMBAL_EPS = 1e-6
_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


def _f(a: ArrayLike) -> Array:
    return np.asarray(a, dtype=np.float64)


def vector_norm(v: ArrayLike) -> Array:
    """Euclidean norms ``(...)`` of ``v (..., N)`` without overflow or underflow: each vector is
    scaled by its largest component first (``|(1e200, 0)| = 1e200``, ``|(1e-200, 0)| = 1e-200``)."""
    v = _f(v)
    big = np.max(np.abs(v), axis=-1)
    safe = np.where((big > 0) & np.isfinite(big), big, 1.0)
    return np.where(np.isfinite(big), np.linalg.norm(v / safe[..., None], axis=-1) * safe, np.inf)


def quat_normalize(q: ArrayLike) -> Array:
    """Unit quaternions ``(..., 4)`` (scaled first, so huge and tiny components are fine);
    raises ``ValueError`` for a zero or non-finite quaternion."""
    q = _f(q)
    if not np.all(np.isfinite(q)):
        raise ValueError("a non-finite quaternion has no orientation")
    big = np.max(np.abs(q), axis=-1, keepdims=True)
    if np.any(big == 0):
        raise ValueError("a zero quaternion has no orientation")
    q = q / big
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_multiply(a: ArrayLike, b: ArrayLike) -> Array:
    """Hamilton product ``a ⊗ b`` of ``(..., 4)`` w,x,y,z quaternions (broadcasting)."""
    a, b = _f(a), _f(b)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        (
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ),
        axis=-1,
    )


def quat_conjugate(q: ArrayLike) -> Array:
    """Conjugate ``(w, -x, -y, -z)``; the inverse of a unit quaternion."""
    q = _f(q).copy()
    q[..., 1:] *= -1
    return q


def quat_rotate(q: ArrayLike, v: ArrayLike) -> Array:
    """Rotate vectors ``v (..., 3)`` by unit quaternions ``q (..., 4)``: ``q v q*``."""
    q, v = _f(q), _f(v)
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def quat_sign_continuous(q: ArrayLike, axis: int = 0) -> Array:
    """Flip signs along ``axis`` so each quaternion has a non-negative dot with the previous one."""
    q = np.moveaxis(_f(q).copy(), axis, 0)
    if len(q) > 1:
        d = np.sum(q[1:] * q[:-1], axis=-1)
        flips = np.cumprod(np.where(d < 0, -1.0, 1.0), axis=0)
        q[1:] *= flips[..., None]
    return np.moveaxis(q, 0, axis)


def quat_shortest_path(q: ArrayLike, tie: float = 1e-12) -> Array:
    """Key quaternions ``(K, 4)`` with signs chosen so each turns the short way from the previous.

    Keys exactly half a turn apart (dot 0) have two equally short ways; the tie is broken the
    same way whatever the keys' signs, turning about the axis whose first non-zero component is
    positive, so ``q`` and ``-q`` keys always give the same motion.
    """
    q = _f(q).copy()
    if len(q) < 2:
        return q
    # key i is flipped when it points away from key i-1 as already flipped: its sign is the
    # previous key's times the sign of their dot (or, at a tie, of the first non-zero component
    # of the turn's axis), so all the signs are one running product
    d = np.einsum("ij,ij->i", q[1:], q[:-1])
    step = np.where(d < 0, -1.0, 1.0)
    ties = np.flatnonzero(np.abs(d) <= tie)
    if len(ties):
        axis = quat_multiply(q[ties + 1], quat_conjugate(q[ties]))[:, 1:]
        big = np.abs(axis) > tie
        if not np.all(big.any(axis=1)):
            raise ValueError("keys must be unit quaternions")
        first = axis[np.arange(len(ties)), np.argmax(big, axis=1)]
        step[ties] = np.where(first < 0, -1.0, 1.0)
    q[1:] *= np.cumprod(step)[:, None]
    return q


# --- matrices -----------------------------------------------------------------------------


def matrix_from_quat(q: ArrayLike) -> Array:
    """Rotation matrices ``(..., 3, 3)`` from quaternions ``(..., 4)`` w,x,y,z (normalised first)."""
    q = _f(q)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    m = np.stack(
        (
            1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy),
            2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx),
            2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy),
        ),
        axis=-1,
    )  # fmt: skip
    return m.reshape((*q.shape[:-1], 3, 3))


def nearest_rotation(m: ArrayLike) -> Array:
    """Project ``(..., 3, 3)`` matrices onto the nearest rotation (polar decomposition).

    ``R = U Vᵀ`` from the SVD ``M = U S Vᵀ``; raises ``ValueError`` where ``det M <= 0``
    (a reflection or a singular matrix is not near any rotation).
    """
    m = _f(m)
    if np.any(np.linalg.det(m) <= 0):
        raise ValueError("matrix has det <= 0: it is a reflection or singular, not a rotation")
    u, _, vt = np.linalg.svd(m)
    return u @ vt


def orthonormality_error(m: ArrayLike) -> Array:
    """``max |RᵀR - I|`` per matrix, shape ``(...)``."""
    m = _f(m)
    e = np.swapaxes(m, -1, -2) @ m - np.eye(3)
    return np.max(np.abs(e), axis=(-2, -1))


def quat_from_matrix(m: ArrayLike) -> Array:
    """Unit quaternions ``(..., 4)`` w,x,y,z from rotation matrices ``(..., 3, 3)``.

    Uses the largest of the four diagonal combinations (Shepperd's method), so it is
    accurate for every rotation, including 180°. The result has ``w >= 0``.
    """
    m = _f(m)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    tr = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    cand = np.stack((m[:, 0, 0], m[:, 1, 1], m[:, 2, 2], tr), axis=-1)
    choice = np.argmax(cand, axis=-1)
    q = np.empty((len(m), 4))
    # i is the component to be computed from the diagonal (x, y, z, or w).
    for i in range(3):
        sel = choice == i
        if not np.any(sel):
            continue
        j, k = (i + 1) % 3, (i + 2) % 3
        mm = m[sel]
        qi = 1 + 2 * mm[:, i, i] - tr[sel]
        q[sel, 1 + i] = qi
        q[sel, 1 + j] = mm[:, j, i] + mm[:, i, j]
        q[sel, 1 + k] = mm[:, k, i] + mm[:, i, k]
        q[sel, 0] = mm[:, k, j] - mm[:, j, k]
    sel = choice == 3
    if np.any(sel):
        mm = m[sel]
        q[sel, 0] = 1 + tr[sel]
        q[sel, 1] = mm[:, 2, 1] - mm[:, 1, 2]
        q[sel, 2] = mm[:, 0, 2] - mm[:, 2, 0]
        q[sel, 3] = mm[:, 1, 0] - mm[:, 0, 1]
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    q[q[:, 0] < 0] *= -1
    return q.reshape((*shape, 4))


# --- rotation vector, axis-angle, log/exp ----------------------------------------------------


def _sinc_half(theta: Array) -> Array:
    """``sin(θ/2)/θ``, accurate near 0."""
    small = np.abs(theta) < 1e-4
    safe = np.where(small, 1.0, theta)
    tiny = np.where(small, theta, 0.0)
    return np.where(small, 0.5 - tiny * tiny / 48.0, np.sin(0.5 * safe) / safe)


def quat_from_rotvec(v: ArrayLike, degrees: bool = False) -> Array:
    """Exponential map: rotation vectors ``(..., 3)`` (axis × angle) to quaternions ``(..., 4)``."""
    v = _f(v)
    if degrees:
        v = np.deg2rad(v)
    theta = vector_norm(v)
    s = _sinc_half(theta)
    return np.concatenate((np.cos(0.5 * theta)[..., None], v * s[..., None]), axis=-1)


def rotvec_from_quat(q: ArrayLike, degrees: bool = False) -> Array:
    """Log map: principal rotation vectors ``(..., 3)``, ``|v| <= π``, from quaternions ``(..., 4)``.

    ``θ = 2·atan2(|xyz|, |w|)`` stays accurate near 0 and near π.
    """
    q = _f(q)
    q = np.where(q[..., :1] < 0, -q, q)
    n = np.linalg.norm(q[..., 1:], axis=-1)
    theta = 2.0 * np.arctan2(n, q[..., 0])
    scale = 1.0 / _sinc_half(theta) / np.linalg.norm(q, axis=-1)
    v = q[..., 1:] * scale[..., None]
    return np.rad2deg(v) if degrees else v


def quat_from_axis_angle(axis: ArrayLike, angle: ArrayLike, degrees: bool = False) -> Array:
    """Quaternions ``(..., 4)`` from axes ``(..., 3)`` (any non-zero length) and angles ``(...)``.

    A zero axis is allowed only with a zero angle (identity); otherwise ``ValueError``.
    """
    axis, angle = _f(axis), _f(angle)
    if degrees:
        angle = np.deg2rad(angle)
    n = vector_norm(axis)
    if np.any((n == 0) & (angle != 0)):
        raise ValueError("a zero axis has no direction to turn about")
    unit = axis / np.where(n == 0, 1.0, n)[..., None]
    half = 0.5 * angle
    return np.concatenate((np.cos(half)[..., None], unit * np.sin(half)[..., None]), axis=-1)


def axis_angle_from_quat(q: ArrayLike, degrees: bool = False) -> tuple[Array, Array]:
    """Unit axes ``(..., 3)`` and angles ``(...)`` in ``[0, π]``; the identity gets axis ``(1, 0, 0)``."""
    v = rotvec_from_quat(q)
    angle = np.linalg.norm(v, axis=-1)
    zero = angle == 0
    axis = v / np.where(zero, 1.0, angle)[..., None]
    axis = np.where(zero[..., None], np.array([1.0, 0.0, 0.0]), axis)
    return axis, (np.rad2deg(angle) if degrees else angle)


def half_rotvec_from_quat(q: ArrayLike) -> Array:
    """Half rotation vectors ``(..., 3)`` (the quaternion logarithm's vector part, radians) of
    unit quaternions ``(..., 4)`` w, x, y, z, **without** choosing a sign.

    ``q = (cos φ, û sin φ)`` gives ``û φ`` with ``φ = atan2(|xyz|, w) ∈ [0, π]``; for ``w < 0``
    this is the long way round, as numpy-quaternion's ``np.log``.
    """
    q = _f(q)
    n = np.linalg.norm(q[..., 1:], axis=-1)
    phi = np.arctan2(n, q[..., 0])
    small = n < 1e-300
    scale = np.where(small, 1.0, phi / np.where(small, 1.0, n))
    return q[..., 1:] * scale[..., None]


def quat_from_half_rotvec(h: ArrayLike) -> Array:
    """Unit quaternions ``(..., 4)`` w, x, y, z from half rotation vectors ``(..., 3)``
    (radians): the quaternion exponential ``exp((0, h))``."""
    return quat_from_rotvec(2.0 * _f(h))


# --- Euler angles -------------------------------------------------------------------------


def check_euler_order(order: str) -> str:
    """Return ``order`` if it is one of the 24 conventions, else raise ``ValueError``."""
    if order not in EULER_ORDERS:
        raise ValueError(f"unknown Euler order {order!r}; expected one of {', '.join(EULER_SEQUENCES)} or lower case")
    return order


def elementary_quat(axis: str, angle: Array) -> Array:
    """Quaternions ``angle.shape + (4,)`` of turns by ``angle`` (radians) about ``axis`` ('x', 'y' or 'z')."""
    q = np.zeros((*angle.shape, 4))
    q[..., 0] = np.cos(0.5 * angle)
    q[..., 1 + _AXIS_INDEX[axis]] = np.sin(0.5 * angle)
    return q


def quat_from_euler(angles: ArrayLike, order: str, degrees: bool = False) -> Array:
    """Quaternions ``(..., 4)`` from Euler angles ``(..., 3)`` in ``order`` (SciPy's spelling).

    The product of the three elementary turns is written out term by term, so only the
    non-zero components are multiplied (about a dozen array products in all); the half-angle
    cosines and sines come from one tangent each (a fraction of numpy's cosine and sine)."""
    check_euler_order(order)
    a = _f(angles)
    # each turn's half-angle cosine and sine from one tangent of its quarter angle, wrapped
    # into [-π/2, π/2] (a whole turn more leaves the half-angle's cosine and sine as they are)
    quarter = np.moveaxis(a, -1, 0) * (np.pi / 720.0 if degrees else 0.25)
    if quarter.size and np.max(np.abs(quarter)) > 0.5 * np.pi:
        quarter = np.remainder(quarter + 0.5 * np.pi, np.pi) - 0.5 * np.pi
    cos, sin = cos_sin_of_double(quarter)
    axes = [_AXIS_INDEX[ch] for ch in order.lower()]
    turns = (0, 1, 2) if order.isupper() else (2, 1, 0)  # intrinsic: left to right
    first = turns[0]
    q: list[Array | None] = [cos[first], None, None, None]
    q[1 + axes[first]] = sin[first]
    for n in turns[1:]:
        q = _times_turn(q, axes[n], cos[n], sin[n])
    out = np.empty((*a.shape[:-1], 4))
    for k in range(4):
        out[..., k] = 0.0 if q[k] is None else q[k]
    return out


def _times_turn(p: list[Array | None], i: int, c: Array, s: Array) -> list[Array | None]:
    """``p ⊗ (c, s·e_i)``: a quaternion given by components (``None`` where zero) times the turn
    about axis ``i`` whose half-angle has cosine ``c`` and sine ``s``."""
    j, k = (i + 1) % 3, (i + 2) % 3
    pw, pi, pj, pk = p[0], p[1 + i], p[1 + j], p[1 + k]
    out: list[Array | None] = [None] * 4
    out[0] = _lin(c, pw, -1.0, s, pi)
    out[1 + i] = _lin(c, pi, 1.0, s, pw)
    out[1 + j] = _lin(c, pj, 1.0, s, pk)
    out[1 + k] = _lin(c, pk, -1.0, s, pj)
    return out


def _lin(c: Array, a: Array | None, sign: float, s: Array, b: Array | None) -> Array | None:
    """``c·a + sign·s·b`` where ``None`` stands for zero."""
    if b is None:
        return None if a is None else c * a
    if a is None:
        return s * b if sign > 0 else -(s * b)
    return c * a + s * b if sign > 0 else c * a - s * b


def euler_from_quat_gimbal(q: ArrayLike, order: str, degrees: bool = False) -> tuple[Array, NDArray[np.bool_]]:
    """Euler angles ``(..., 3)`` and a gimbal-lock flag ``(...)``.

    The direct method of Bernardes & Viollet (2022). The first and third angles lie in
    ``[-π, π]``; the middle one in ``[0, π]`` for symmetric sequences and ``[-π/2, π/2]`` for
    Tait–Bryan ones. Where the middle angle is within ``GIMBAL_EPS`` of a singularity the
    rotation is still represented exactly by setting the third angle to 0, and the flag is set.
    """
    extrinsic, symmetric, sign, (a, b, c, d) = _bernardes_viollet_terms(q, order)
    mid = _angle_of_terms(a, b, c, d)
    lock0 = np.abs(mid) <= GIMBAL_EPS
    lock_pi = np.abs(mid - np.pi) <= GIMBAL_EPS
    half_sum = np.arctan2(b, a)
    half_diff = np.arctan2(d, c)
    first = half_sum - half_diff
    third = half_sum + half_diff
    # At a lock only first ± third is defined. The *output* third angle is set to 0; for an
    # intrinsic order the output is reversed, so the computed first angle is the one zeroed.
    if extrinsic:
        first = np.where(lock0, 2 * half_sum, np.where(lock_pi, -2 * half_diff, first))
        third = np.where(lock0 | lock_pi, 0.0, third)
    else:
        third = np.where(lock0, 2 * half_sum, np.where(lock_pi, 2 * half_diff, third))
        first = np.where(lock0 | lock_pi, 0.0, first)
    if not symmetric:
        third = third * sign
        mid = mid - np.pi / 2
    if not extrinsic:
        first, third = third, first
    out = np.stack((first, mid, third), axis=-1)
    out = np.where(out < -np.pi, out + 2 * np.pi, out)
    out = np.where(out > np.pi, out - 2 * np.pi, out)
    if degrees:
        out = np.rad2deg(out)
    return out, lock0 | lock_pi


def _bernardes_viollet_terms(q: ArrayLike, order: str) -> tuple[bool, bool, int, tuple[Array, Array, Array, Array]]:
    """Whether ``order`` is extrinsic and symmetric, its axis permutation's sign, and the four
    quaternion terms ``a, b, c, d`` of Bernardes & Viollet's method (each ``q.shape[:-1]``)."""
    check_euler_order(order)
    q = _f(q)
    extrinsic = order.islower()
    seq = order.lower() if extrinsic else order.lower()[::-1]
    i, j, k = (_AXIS_INDEX[c] for c in seq)
    symmetric = i == k
    if symmetric:
        k = 3 - i - j
    sign = (i - j) * (j - k) * (k - i) // 2
    w = q[..., 0]
    qi, qj, qk = q[..., 1 + i], q[..., 1 + j], q[..., 1 + k] * sign
    if symmetric:
        return extrinsic, symmetric, sign, (w, qi, qj, qk)
    return extrinsic, symmetric, sign, (w - qj, qi + qk, qj + w, qk - qi)


def euler_middle_from_quat(q: ArrayLike, order: str) -> Array:
    """The middle Euler angle ``(...)`` (radians) of quaternions ``(..., 4)`` in ``order``, as
    ``euler_from_quat`` gives it (``[0, π]`` symmetric, ``[-π/2, π/2]`` Tait–Bryan), without
    the other two."""
    _, symmetric, _, (a, b, c, d) = _bernardes_viollet_terms(q, order)
    mid = _angle_of_terms(a, b, c, d)
    return mid if symmetric else mid - np.pi / 2


def _angle_of_terms(a: Array, b: Array, c: Array, d: Array) -> Array:
    """The middle angle in ``[0, π]`` of Bernardes & Viollet's terms (before the Tait–Bryan shift)."""
    return 2.0 * np.arctan2(np.hypot(c, d), np.hypot(a, b))  # type: ignore[no-any-return]


def euler_from_quat(q: ArrayLike, order: str, degrees: bool = False) -> Array:
    """Euler angles ``(..., 3)`` of quaternions ``(..., 4)`` in ``order``; see ``euler_from_quat_gimbal``."""
    return euler_from_quat_gimbal(q, order, degrees)[0]


def quat_from_rpy(rpy: ArrayLike, degrees: bool = False) -> Array:
    """Quaternions from roll, pitch, yaw ``(..., 3)``: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    return quat_from_euler(rpy, "xyz", degrees)


def rpy_from_quat(q: ArrayLike, degrees: bool = False) -> Array:
    """Roll, pitch, yaw ``(..., 3)`` of quaternions ``(..., 4)``."""
    return euler_from_quat(q, "xyz", degrees)


# --- interpolation primitives ----------------------------------------------------------------


def slerp(q0: ArrayLike, q1: ArrayLike, u: ArrayLike, shortest: bool = True) -> Array:
    """Great-arc interpolation from ``q0`` to ``q1`` (``(..., 4)``) at fractions ``u`` (broadcast).

    With ``shortest`` the sign of ``q1`` is chosen so the arc is at most 90° on the 4D sphere
    (180° of rotation). Identical keys give a constant; exactly opposite keys with
    ``shortest=False`` turn a full 360° about an axis perpendicular in 4D.
    """
    q0, q1 = _f(q0), _f(q1)
    u = _f(u)
    q0, q1 = np.broadcast_arrays(q0, q1)
    d = np.sum(q0 * q1, axis=-1)
    if shortest:
        q1 = np.where(d[..., None] < 0, -q1, q1)
    theta, perp = great_arc(q0, q1)
    ang = u * theta
    return np.cos(ang)[..., None] * q0 + np.sin(ang)[..., None] * perp


def great_arc(q0: Array, q1: Array) -> tuple[Array, Array]:
    """Angle ``θ`` on the 4D sphere between unit quaternions and the unit tangent at ``q0``.

    Then ``slerp(u) = cos(uθ) q0 + sin(uθ) perp``. ``θ = 2 atan2(|q1-q0|, |q1+q0|)`` is accurate
    at both ends; for nearly equal keys the tangent is the normalised difference.
    """
    theta = 2.0 * np.arctan2(np.linalg.norm(q1 - q0, axis=-1), np.linalg.norm(q1 + q0, axis=-1))
    d = np.sum(q0 * q1, axis=-1)
    raw = q1 - d[..., None] * q0
    n = np.linalg.norm(raw, axis=-1)
    # antipodal keys: any direction perpendicular to q0 in 4D; take q0 ⊗ (0, 1, 0, 0)
    w, x, y, z = np.moveaxis(q0, -1, 0)
    fallback = np.stack((-x, w, z, -y), axis=-1)
    degenerate = n < 1e-12
    perp = np.where(degenerate[..., None], fallback, raw / np.where(degenerate, 1.0, n)[..., None])
    perp = np.where(((theta < 1e-12) & degenerate)[..., None], 0.0, perp)
    return theta, perp


# --- angular velocity helpers ----------------------------------------------------------------


def jacobian_coefficients(theta: Array) -> tuple[Array, Array]:
    """``(1 - cos θ)/θ²`` and ``(θ - sin θ)/θ³`` of the left/right Jacobians of the exponential
    map, with their series below θ = 1e-4 (radians)."""
    small = theta < 1e-4
    th = np.where(small, 1.0, theta)
    a = np.where(small, 0.5 - theta**2 / 24, (1 - np.cos(th)) / th**2)
    b = np.where(small, 1 / 6 - theta**2 / 120, (th - np.sin(th)) / th**3)
    return a, b


def left_jacobian_apply(v: ArrayLike, x: ArrayLike) -> Array:
    """``J_l(v) x``: the world-frame angular velocity of ``exp(v)`` when ``v`` moves at ``x``.

    ``J_l(v) = I + (1 - cos θ)/θ² [v]× + (θ - sin θ)/θ³ [v]×²`` with ``θ = |v|``; shapes ``(..., 3)``.
    """
    v, x = _f(v), _f(x)
    a, b = jacobian_coefficients(np.linalg.norm(v, axis=-1))
    vx = np.cross(v, x)
    return x + a[..., None] * vx + b[..., None] * np.cross(v, vx)


def jacobian_inverse_coefficient(theta: Array) -> Array:
    """``(1 - (θ/2) cot(θ/2))/θ²`` of the inverse Jacobians, with its series below θ = 1e-4."""
    small = theta < 1e-4
    th = np.where(small, 1.0, theta)
    return np.where(small, 1 / 12 + theta**2 / 720, (1 - 0.5 * th / np.tan(0.5 * th)) / th**2)


def cos_sin_of_double(half: ArrayLike) -> tuple[Array, Array]:
    """``cos a`` and ``sin a`` from ``half = a/2`` with one tangent: ``x = tan(a/2)``,
    ``cos a = (1 - x²)/(1 + x²)``, ``sin a = 2x/(1 + x²)`` (exact to rounding for |a| < π, and a
    tangent costs a fraction of a sine and a cosine)."""
    x = np.tan(_f(half))
    x2 = x * x
    inv = 1.0 / (1.0 + x2)
    return (1.0 - x2) * inv, 2.0 * x * inv


def left_jacobian_inverse_apply(v: ArrayLike, w: ArrayLike) -> Array:
    """``J_l(v)⁻¹ w``: the rate of the rotation vector ``v`` whose rotation turns at ``w`` (world)."""
    v, w = _f(v), _f(w)
    c = jacobian_inverse_coefficient(np.linalg.norm(v, axis=-1))
    vw = np.cross(v, w)
    return w - 0.5 * vw + c[..., None] * np.cross(v, vw)


def angular_velocity_from_derivative(q: ArrayLike, q_dot: ArrayLike) -> Array:
    """World-frame angular velocity ``(..., 3)`` of unit quaternions: vector part of ``2 q̇ q*``."""
    return 2.0 * quat_multiply(q_dot, quat_conjugate(q))[..., 1:]
