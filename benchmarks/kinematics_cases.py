"""Forward kinematics of a 20-joint chain over 100,000 frames, 2D and 3D."""

from __future__ import annotations

import math

import numpy as np

from animcli import rotations as rot
from animcli.skeleton import Joint, Rotate, Skeleton

from .harness import Case

JOINTS = 20
FRAMES = 100_000


def per_frame_2d(angles: np.ndarray, length: float = 1.0) -> list[np.ndarray]:
    """For every frame, each joint's local T·R as a 4×4 matrix, multiplied down the chain."""
    out = []
    for f in range(angles.shape[1]):
        world = np.eye(4)
        for j in range(angles.shape[0]):
            c, s = math.cos(angles[j, f]), math.sin(angles[j, f])
            tx = length if j else 0.0
            world = world @ np.array([[c, -s, 0, tx], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
        out.append(world)
    return out


def per_frame_3d(quats: np.ndarray, length: float = 1.0) -> list[np.ndarray]:
    out = []
    for f in range(quats.shape[1]):
        world = np.eye(4)
        for j in range(quats.shape[0]):
            w, x, y, z = quats[j, f].tolist()
            tz = length if j else 0.0
            local = np.array([
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 0],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x), 0],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y), tz],
                [0, 0, 0, 1.0],
            ])  # fmt: skip
            world = world @ local
        out.append(world)
    return out


def cases(rng: np.random.Generator) -> list[Case]:
    angles = rng.uniform(-3, 3, (JOINTS, FRAMES))
    quats = rot.quat_normalize(rng.normal(size=(JOINTS, FRAMES, 4)))
    chain2 = Skeleton([Joint(f"j{k}", k - 1, translate=[1.0 if k else 0.0, 0.0],
                             rotate=Rotate("angle", angle=f"a{k}")) for k in range(JOINTS)], 2)  # fmt: skip
    chain3 = Skeleton([Joint(f"j{k}", k - 1, translate=[0.0, 0.0, 1.0 if k else 0.0],
                             rotate=Rotate("channel", channel=f"q{k}")) for k in range(JOINTS)], 3)  # fmt: skip
    s2 = {f"a{k}": angles[k] for k in range(JOINTS)}
    s3 = {f"q{k}": quats[k] for k in range(JOINTS)}
    # the same answer first
    tip2 = chain2.poses({k: v[:50] for k, v in s2.items()}, 50, 1.0)[-1].matrices()
    np.testing.assert_allclose(tip2, np.stack(per_frame_2d(angles[:, :50])), atol=1e-12)
    tip3 = chain3.poses({k: v[:50] for k, v in s3.items()}, 50, 1.0)[-1].matrices()
    np.testing.assert_allclose(tip3, np.stack(per_frame_3d(quats[:, :50])), atol=1e-12)
    return [
        Case("forward kinematics 2D, 20 joints", "per-frame loop of 4x4 matrix products",
             lambda: chain2.poses(s2, FRAMES, 1.0), lambda: per_frame_2d(angles), 40.0,
             warmup_theirs=lambda: per_frame_2d(angles[:, :100])),
        Case("forward kinematics 3D, 20 joints", "per-frame loop of 4x4 matrix products",
             lambda: chain3.poses(s3, FRAMES, 1.0), lambda: per_frame_3d(quats), 40.0,
             warmup_theirs=lambda: per_frame_3d(quats[:, :100])),
    ]  # fmt: skip
