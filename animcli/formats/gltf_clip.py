"""One glTF animation as a clip: its channels as curves, the scene's nodes as a 3D skeleton."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import rotations as rot
from ..clip import Clip
from ..curves.rotation import RotationChannel
from ..curves.scalar import ScalarChannel
from ..errors import ClipError, ClipWarning
from ..skeleton import Joint, Rotate, Shape, Skeleton
from .gltf import PATHS, Document, animation_list, channel_names, sampler_keys, unit_keys

MODES = {"STEP": ("step", "step"), "LINEAR": ("linear", "slerp"), "CUBICSPLINE": ("hermite", "hermite")}
SHEAR_TOLERANCE = 1e-5


def clip_of(doc: Document, a: int) -> Clip:
    """The clip of animation ``a``: channels ``<node>_<path>``, timeline 0 to its last key, 30 fps."""
    anim = doc.json["animations"][a]
    names = channel_names(doc)
    nodes = doc.items("nodes")
    curves: dict[str, ScalarChannel | RotationChannel] = {}
    warnings: list[ClipWarning] = []
    skipped: list[str] = []
    bound: dict[tuple[int, str], str] = {}
    for c, channel in enumerate(anim.get("channels", [])):
        where = f"animations[{a}].channels[{c}]"
        target = channel.get("target", {}) if isinstance(channel, dict) else {}
        node, path = target.get("node"), target.get("path")
        if not isinstance(node, int) or path not in PATHS:
            skipped.append(f"{where} ({path or 'no path'}{'' if isinstance(node, int) else ', no node'})")
            continue
        if not 0 <= node < len(nodes):
            raise doc.error(f"{where}.target.node", f"node {node} out of range (the file has {len(nodes)})")
        path, interp, t, v, tangents = sampler_keys(doc, a, c, channel, _morph_count(doc, nodes[node]))
        name = f"{names[node]}_{path}"
        scalar_mode, rotation_mode = MODES[interp]
        options = None
        if tangents is not None:
            options = [{"in": tangents[0][k], "out": tangents[1][k]} for k in range(len(t))]
        if path == "rotation":
            q, note = unit_keys(v, name, doc.source, f"{where}")
            if note is not None:
                warnings.append(note)
            curves[name] = RotationChannel(t, q, rotation_mode, options=options)
        else:
            curves[name] = ScalarChannel(t, v, scalar_mode, options=options)
        bound[(node, path)] = name
    if skipped:
        warnings.append(ClipWarning(f"skipped channels that target no node transform: {', '.join(skipped)}",
                                    doc.source, code="skipped-channels"))  # fmt: skip
    if not curves:
        raise doc.error(f"animations[{a}]", "no channel of this animation animates a node's transform or weights")
    end = max(float(ch.times[-1]) for ch in curves.values())
    skeleton = _skeleton(doc, names, bound, curves)
    name = str(anim.get("name", "")) or f"animation{a}"
    end = end if end > 0 else 1.0 / 30.0  # a single key at 0: one frame
    clip = Clip.from_channels(curves, name=name, fps=30.0, start=0.0, end=end, skeleton=skeleton, source=doc.source)
    clip.warnings.extend(warnings)
    clip.contents = [f"animation {i}: {n!r}, {k} channel(s), {d:g} s" + (" (this one)" if i == a else "")
                     for i, (n, k, d) in enumerate(animation_list(doc))]  # fmt: skip
    return clip


def _morph_count(doc: Document, node: dict[str, Any]) -> int:
    mesh = node.get("mesh")
    if isinstance(mesh, int) and 0 <= mesh < len(doc.items("meshes")):
        prims = doc.items("meshes")[mesh].get("primitives", [])
        if prims and isinstance(prims[0], dict):
            return len(prims[0].get("targets", []))
    return len(node.get("weights", []))


def _skeleton(doc: Document, names: list[str], bound: dict[tuple[int, str], str],
              curves: dict[str, Any]) -> Skeleton | None:  # fmt: skip
    """Every node of the scene (the default scene, else all root nodes) as a joint in
    parent-before-child order: its static T, R, S, or the channels that animate them."""
    nodes = doc.items("nodes")
    if not nodes:
        return None
    parent = [-1] * len(nodes)
    for i, node in enumerate(nodes):
        for child in node.get("children", []):
            if not isinstance(child, int) or not 0 <= child < len(nodes) or parent[child] != -1 or child == i:
                raise doc.error(f"nodes[{i}].children", f"child {child!r} is out of range or has two parents")
            parent[child] = i
    scenes = doc.items("scenes")
    scene = doc.json.get("scene", 0)
    if scenes and isinstance(scene, int) and 0 <= scene < len(scenes):
        roots = [r for r in scenes[scene].get("nodes", []) if isinstance(r, int) and 0 <= r < len(nodes)]
    else:
        roots = [i for i in range(len(nodes)) if parent[i] == -1]
    order: list[int] = []
    stack = list(reversed(roots))
    while stack:
        i = stack.pop()
        if i in order:
            raise doc.error(f"nodes[{i}]", "the node hierarchy has a cycle")
        order.append(i)
        stack.extend(reversed([c for c in nodes[i].get("children", [])]))
    index = {n: k for k, n in enumerate(order)}
    static = {i: _trs(doc, i, nodes[i]) for i in order}
    extent = max([float(np.linalg.norm(static[i][0])) for i in order] + [1e-3])
    joints: list[Joint] = []
    for i in order:
        t, q, s = static[i]
        translate: Any = bound.get((i, "translation")) or t.tolist()
        rotate = Rotate(kind="channel", channel=bound[(i, "rotation")]) if (i, "rotation") in bound \
            else Rotate(kind="quat", values=q.tolist())  # fmt: skip
        scale: Any = bound.get((i, "scale")) or s.tolist()
        shapes = [Shape("circle", radius=0.02 * extent)]
        for child in nodes[i].get("children", []):
            tip = _rest_translation(static[child][0], bound.get((child, "translation")), curves)
            shapes.append(Shape("polyline", points=np.array([[0.0, 0.0, 0.0], tip])))
        joints.append(Joint(names[i], index[parent[i]] if parent[i] in index else -1, translate, rotate, scale,
                            shapes))  # fmt: skip
    return Skeleton(joints, 3)


def _rest_translation(static: np.ndarray, channel: str | None, curves: dict[str, Any]) -> np.ndarray:
    if channel is None:
        return static
    return np.asarray(curves[channel].sample(np.array([0.0]))[0], dtype=np.float64)


def _trs(doc: Document, i: int, node: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A node's static translation, rotation (w, x, y, z) and scale; a ``matrix`` decomposed."""
    where = f"nodes[{i}]"
    if "matrix" in node:
        m = np.asarray(node["matrix"], dtype=np.float64)
        if m.shape != (16,) or not np.all(np.isfinite(m)):
            raise doc.error(f"{where}.matrix", "a node matrix is 16 finite numbers")
        m = m.reshape(4, 4).T  # column-major in the file
        cols = m[:3, :3]
        s = np.linalg.norm(cols, axis=0)
        if np.any(s == 0):
            raise doc.error(f"{where}.matrix", "a node matrix with a zero scale cannot be decomposed")
        r = cols / s
        if np.linalg.det(r) < 0:
            s[0], r[:, 0] = -s[0], -r[:, 0]
        if np.max(np.abs(r.T @ r - np.eye(3))) > SHEAR_TOLERANCE:
            raise doc.error(f"{where}.matrix", f"node {node.get('name', i)!r} has a matrix with shear, which is "
                            "no translation, rotation and scale")  # fmt: skip
        return m[:3, 3].copy(), rot.quat_from_matrix(r[None])[0], s
    t = np.asarray(node.get("translation", [0.0, 0.0, 0.0]), dtype=np.float64)
    xyzw = np.asarray(node.get("rotation", [0.0, 0.0, 0.0, 1.0]), dtype=np.float64)
    s = np.asarray(node.get("scale", [1.0, 1.0, 1.0]), dtype=np.float64)
    if t.shape != (3,) or xyzw.shape != (4,) or s.shape != (3,):
        raise doc.error(where, "translation and scale are 3 numbers, rotation 4 (x, y, z, w)")
    n = float(np.linalg.norm(xyzw))
    if not n > 0:
        raise ClipError("a zero rotation quaternion", file=doc.source, where=f"{where}.rotation")
    return t, xyzw[[3, 0, 1, 2]] / n, s
