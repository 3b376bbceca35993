"""Conversions against SciPy's Rotation, for every representation and all 24 Euler conventions."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_quats, same_rotation
from scipy.spatial.transform import Rotation

from animcli import rotations as rot


def scipy_rot(q: np.ndarray) -> Rotation:
    return Rotation.from_quat(np.roll(q, -1, axis=-1))  # SciPy stores x, y, z, w


def wxyz(r: Rotation) -> np.ndarray:
    return np.roll(r.as_quat(), 1, axis=-1)


def test_matrix_both_ways(rng):
    q = random_quats(rng, 2000)
    np.testing.assert_allclose(rot.matrix_from_quat(q), scipy_rot(q).as_matrix(), atol=1e-14)
    assert same_rotation(rot.quat_from_matrix(scipy_rot(q).as_matrix()), q) < 1e-14


def test_matrix_half_turns_are_exact():
    for axis in np.eye(3):
        m = Rotation.from_rotvec(np.pi * axis).as_matrix()
        assert same_rotation(rot.quat_from_matrix(m), np.concatenate(([0.0], axis))) < 1e-15


def test_polar_projection_and_reflection():
    r = Rotation.from_euler("xyz", [0.3, -0.2, 1.1]).as_matrix()
    noisy = r + 1e-3 * np.random.default_rng(1).normal(size=(3, 3))
    projected = rot.nearest_rotation(noisy)
    np.testing.assert_allclose(projected.T @ projected, np.eye(3), atol=1e-14)
    assert np.linalg.det(projected) == pytest.approx(1.0)
    assert np.abs(projected - r).max() < 5e-3
    with pytest.raises(ValueError):
        rot.nearest_rotation(np.diag([1.0, 1.0, -1.0]))


def test_rotvec_and_axis_angle(rng):
    q = random_quats(rng, 2000)
    np.testing.assert_allclose(rot.rotvec_from_quat(q), scipy_rot(q).as_rotvec(), atol=1e-13)
    v = scipy_rot(q).as_rotvec()
    assert same_rotation(rot.quat_from_rotvec(v), q) < 1e-14
    axis, angle = rot.axis_angle_from_quat(q)
    np.testing.assert_allclose(axis * angle[:, None], v, atol=1e-13)
    assert same_rotation(rot.quat_from_axis_angle(axis, angle), q) < 1e-14


@pytest.mark.parametrize("theta", [0.0, 1e-12, 1e-8, 1e-5, np.pi - 1e-9, np.pi])
def test_exp_and_log_near_zero_and_pi(theta):
    v = np.array([0.6, -0.8, 0.0]) * theta
    q = rot.quat_from_rotvec(v)
    np.testing.assert_allclose(wxyz(Rotation.from_rotvec(v)), q * np.sign(q[0] or 1), atol=1e-15)
    np.testing.assert_allclose(rot.rotvec_from_quat(q), v, atol=1e-15 + 1e-12 * theta)


@pytest.mark.parametrize("order", rot.EULER_ORDERS)
def test_euler_all_24_against_scipy(order, rng):
    q = random_quats(rng, 500)
    ours = rot.euler_from_quat(q, order)
    np.testing.assert_allclose(ours, scipy_rot(q).as_euler(order), atol=1e-12)
    angles = rng.uniform(-np.pi, np.pi, (500, 3))
    assert same_rotation(rot.quat_from_euler(angles, order), wxyz(Rotation.from_euler(order, angles))) < 1e-14
    assert same_rotation(rot.quat_from_euler(ours, order), q) < 1e-14


@pytest.mark.parametrize("order", rot.EULER_ORDERS)
def test_euler_gimbal_lock_sets_third_angle_to_zero(order, rng):
    symmetric = order[0].lower() == order[2].lower()
    for middle in (0.0, np.pi) if symmetric else (np.pi / 2, -np.pi / 2):
        angles = rng.uniform(-np.pi, np.pi, (50, 3))
        angles[:, 1] = middle
        q = rot.quat_from_euler(angles, order)
        out, lock = rot.euler_from_quat_gimbal(q, order)
        assert lock.all()
        np.testing.assert_array_equal(out[:, 2], 0.0)
        # still the same rotation, as SciPy's conversion also says
        assert same_rotation(rot.quat_from_euler(out, order), q) < 1e-12
        assert same_rotation(wxyz(Rotation.from_euler(order, out)), q) < 1e-12


def test_rpy_is_z_yaw_y_pitch_x_roll():
    roll, pitch, yaw = 0.1, -0.4, 2.0
    m = Rotation.from_euler("z", yaw).as_matrix() @ Rotation.from_euler("y", pitch).as_matrix()
    m = m @ Rotation.from_euler("x", roll).as_matrix()
    np.testing.assert_allclose(rot.matrix_from_quat(rot.quat_from_rpy([roll, pitch, yaw])), m, atol=1e-15)
    np.testing.assert_allclose(rot.rpy_from_quat(rot.quat_from_rpy([roll, pitch, yaw])), [roll, pitch, yaw])


def test_multiply_conjugate_rotate(rng):
    a, b = random_quats(rng, 300), random_quats(rng, 300)
    assert same_rotation(rot.quat_multiply(a, b), wxyz(scipy_rot(a) * scipy_rot(b))) < 1e-14
    assert same_rotation(rot.quat_conjugate(a), wxyz(scipy_rot(a).inv())) < 1e-15
    v = rng.normal(size=(300, 3))
    np.testing.assert_allclose(rot.quat_rotate(a, v), scipy_rot(a).apply(v), atol=1e-13)


def test_slerp_function(rng):
    from scipy.spatial.transform import Slerp

    a, b = random_quats(rng, 2)
    u = np.linspace(0, 1, 11)
    ref = wxyz(Slerp([0, 1], scipy_rot(np.stack([a, b])))(u))
    assert same_rotation(rot.slerp(np.tile(a, (11, 1)), np.tile(b, (11, 1)), u), ref) < 1e-14
    # identical and antipodal keys stay finite and unit
    same = rot.slerp(np.tile(a, (11, 1)), np.tile(a, (11, 1)), u)
    np.testing.assert_allclose(same, np.tile(a, (11, 1)), atol=1e-15)
    opposite = rot.slerp(np.tile(a, (11, 1)), np.tile(-a, (11, 1)), u, shortest=False)
    assert np.all(np.isfinite(opposite))
    np.testing.assert_allclose(np.linalg.norm(opposite, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(opposite[-1], -a, atol=1e-15)


def test_shortest_path_breaks_half_turn_ties_the_same_way_for_either_sign():
    half_z = rot.quat_from_axis_angle([0, 0, 1], np.pi)  # dot 0 with the identity
    a = rot.quat_shortest_path(np.array([[1.0, 0, 0, 0], half_z]))
    b = rot.quat_shortest_path(np.array([[-1.0, 0, 0, 0], -half_z]))
    rel_a = rot.quat_multiply(a[1], rot.quat_conjugate(a[0]))
    rel_b = rot.quat_multiply(b[1], rot.quat_conjugate(b[0]))
    np.testing.assert_allclose(rel_a, rel_b, atol=1e-15)  # the same turn, not just the same end
    assert rel_a[3] > 0  # about +z
    np.testing.assert_allclose(rot.quat_shortest_path([[1.0, 0, 0, 0], [-0.9, 0.1, 0, 0]])[1], [0.9, -0.1, 0, 0])
