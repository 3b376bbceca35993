"""animcli against externally authored files (the shared corpus, copied into tests/data/corpus)."""

from __future__ import annotations

import json

import numpy as np
from conftest import same_rotation
from corpus_readers import CORPUS, gltf_accessor, read_bvh, read_gltf
from scipy.interpolate import CubicHermiteSpline
from scipy.spatial.transform import Rotation, Slerp

from animcli import RotationChannel, ScalarChannel
from animcli.skeleton import Joint, Rotate, Skeleton

AXES = {"Xrotation": "X", "Yrotation": "Y", "Zrotation": "Z"}


def bvh_skeleton(bvh, root_rotate: Rotate, root_scale: float) -> Skeleton:
    """A BVH hierarchy as an animcli skeleton under an extra root joint (bvhio's set-up)."""
    joints = [Joint("Root", -1, translate=[0.0, 0.0, 0.0], rotate=root_rotate, scale=[root_scale])]
    for j in bvh.joints:
        pos = [c for c in j.channels if c.endswith("position")]
        rots = [c for c in j.channels if c.endswith("rotation")]
        if pos:
            translate = [f"{j.name}/{a}position" for a in "XYZ"]
            assert not np.any(j.offset)  # offset + position channels; zero offsets in this file
        else:
            translate = [float(v) for v in j.offset]
        rotate = Rotate("euler", values=[f"{j.name}/{c}" for c in rots], order="".join(AXES[c] for c in rots))
        joints.append(Joint(j.name, j.parent + 1, translate=translate, rotate=rotate))
    return Skeleton(joints, 3)


def test_bvh_forward_kinematics_against_bvhio():
    bvh = read_bvh(CORPUS / "bvh" / "bvhio_example.bvh")
    expected = json.loads((CORPUS / "bvh" / "bvhio_example.expected.json").read_text())
    assert len(bvh.joints) == 18 and bvh.frames.shape[0] == 2
    # world = RotY(180°) · Scale(0.0254) · FK(frame 0), as bvhio's README sets it up
    sk = bvh_skeleton(bvh, Rotate("euler", values=[0.0, 180.0, 0.0], order="XYZ"), 0.0254)
    samples = {k: np.array([v]) for k, v in bvh.channel_values(0).items()}
    poses = sk.poses(samples, 1, np.pi / 180)
    names = [j.name for j in sk.joints]
    for row in expected["frame0_world_positions_root_scale0.0254_rotY180"]:
        got = poses[names.index(row["joint"])].origin()[0]
        np.testing.assert_allclose(got, row["position"], atol=2e-5, err_msg=row["joint"])


def test_bvh_motion_between_frames_against_bvhio():
    bvh = read_bvh(CORPUS / "bvh" / "bvhio_example.bvh")
    expected = json.loads((CORPUS / "bvh" / "bvhio_example.expected.json").read_text())
    sk = bvh_skeleton(bvh, Rotate(), 2.54)
    both = [bvh.channel_values(f) for f in (0, 1)]
    samples = {k: np.array([both[0][k], both[1][k]]) for k in both[0]}
    poses = sk.poses(samples, 2, np.pi / 180)
    names = [j.name for j in sk.joints]
    for row in expected["delta_frame1_minus_frame0_root_scale2.54"]:
        origin = poses[names.index(row["joint"])].origin()
        np.testing.assert_allclose(origin[1] - origin[0], row["position"], atol=2e-4, err_msg=row["joint"])


def test_bvh_rest_pose_against_bvhio():
    bvh = read_bvh(CORPUS / "bvh" / "bvhio_example.bvh")
    expected = json.loads((CORPUS / "bvh" / "bvhio_example.expected.json").read_text())
    sk = bvh_skeleton(bvh, Rotate(), 1.0)
    samples = {k: np.zeros(1) for k in bvh.channel_values(0)}
    poses = sk.poses(samples, 1, np.pi / 180)
    names = [j.name for j in sk.joints]
    for row in expected["rest_pose_world_positions"]:
        np.testing.assert_allclose(poses[names.index(row["joint"])].origin()[0], row["position"], atol=1e-5)


def samplers(name: str):
    folder = CORPUS / "gltf" / name
    gltf = read_gltf(folder / f"{name}.gltf")
    for anim in gltf["animations"]:
        for ch in anim["channels"]:
            s = anim["samplers"][ch["sampler"]]
            yield (anim.get("name", ""), ch["target"]["path"], s.get("interpolation", "LINEAR"),
                   gltf_accessor(gltf, s["input"], folder)[:, 0], gltf_accessor(gltf, s["output"], folder))  # fmt: skip


def test_gltf_linear_rotations_are_shortest_path_slerp():
    seen = 0
    for name in ("AnimatedTriangle", "BoxAnimated", "AnimatedCube", "InterpolationTest", "SimpleSkin"):
        for _, path, interp, t, out in samplers(name):
            if path != "rotation" or interp != "LINEAR" or len(t) < 2:
                continue
            wxyz = np.roll(out, 1, axis=1)  # glTF stores x, y, z, w
            ours = RotationChannel(t, wxyz, interp="slerp")
            grid = np.linspace(t[0] - 0.5, t[-1] + 0.5, 997)
            unit = out / np.linalg.norm(out, axis=1, keepdims=True)
            ref = Slerp(t, Rotation.from_quat(unit))(np.clip(grid, t[0], t[-1]))  # outside: clamp
            assert same_rotation(ours.sample(grid), np.roll(ref.as_quat(), 1, axis=1)) < 1e-12, name
            seen += 1
    assert seen >= 4


def test_gltf_step_and_cubic_translations():
    seen = set()
    for anim, path, interp, t, out in samplers("InterpolationTest"):
        if path == "rotation":
            continue
        grid = np.concatenate((np.linspace(t[0] - 0.3, t[-1] + 0.3, 501), t))
        if interp == "CUBICSPLINE":
            # glTF stores in-tangent, value, out-tangent per key; tangents are per-second slopes
            a, v, b = out[0::3], out[1::3], out[2::3]
            ours = ScalarChannel(t, v, interp="hermite", options=[{"in": a[k], "out": b[k]} for k in range(len(t))])
            ref = np.empty((len(grid), v.shape[1]))
            tc = np.clip(grid, t[0], t[-1])
            i = np.clip(np.searchsorted(t, tc, side="right") - 1, 0, len(t) - 2)
            for k in range(len(t) - 1):
                sel = i == k
                ref[sel] = CubicHermiteSpline(t[k : k + 2], v[k : k + 2], np.stack([b[k], a[k + 1]]))(tc[sel])
        else:
            mode = "step" if interp == "STEP" else "linear"
            ours = ScalarChannel(t, out, interp=mode)
            tc = np.clip(grid, t[0], t[-1])
            if mode == "step":  # at a key's own time its own value, also for STEP
                ref = out[np.clip(np.searchsorted(t, tc, side="right") - 1, 0, len(t) - 1)]
            else:
                ref = np.stack([np.interp(tc, t, out[:, d]) for d in range(out.shape[1])], axis=1)
        np.testing.assert_allclose(ours.sample(grid), ref, atol=1e-12, err_msg=f"{anim} {path} {interp}")
        seen.add(interp)
    assert seen == {"STEP", "LINEAR", "CUBICSPLINE"}


def test_the_copied_corpus_is_the_one_its_manifest_describes() -> None:
    """Every file of the manifest is here, byte for byte (its SHA-256), with its provenance."""
    import hashlib

    manifest = json.loads((CORPUS / "MANIFEST.json").read_text())
    assert manifest["files"]
    for entry in manifest["files"]:
        data = (CORPUS / entry["path"]).read_bytes()
        assert hashlib.sha256(data).hexdigest() == entry["sha256"], entry["path"]
        origin = entry.get("copied_from")
        assert (origin and origin["repo"] and origin["snapshot_commit"]) or entry.get("generated"), entry["path"]
