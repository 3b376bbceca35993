"""One glTF animation as a clip: its channels as curves, the scene's nodes as a 3D skeleton."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import rotations as rot
from ..clip import Clip
from ..curves.rotation import RotationChannel
from ..curves.scalar import ScalarChannel
from ..errors import ClipError, ClipWarning, counted
from ..skeleton import Joint, Rotate, Shape, Skeleton
from .gltf import PATHS, Document, animation, animation_list, animation_name, channel_names, sampler_keys, unit_keys

MODES = {"STEP": ("step", "step"), "LINEAR": ("linear", "slerp"), "CUBICSPLINE": ("hermite", "hermite")}
SHEAR_TOLERANCE = 1e-5
NUMBER_TYPES = {int, float}


def clip_of(doc: Document, a: int) -> Clip:
    """The clip of animation ``a``: channels ``<node>_<path>``, timeline 0 to its last key, 30 fps."""
    _, _, channels = animation(doc, a)
    names = channel_names(doc)
    nodes = doc.objects(doc.json.get("nodes", []), "nodes")
    curves: dict[str, ScalarChannel | RotationChannel] = {}
    warnings: list[ClipWarning] = []
    skipped: list[str] = []
    bound: dict[tuple[int, str], str] = {}
    for c, channel in enumerate(channels):
        where = f"animations[{a}].channels[{c}]"
        target = doc.obj(channel.get("target"), f"{where}.target")
        node, path = target.get("node"), target.get("path")
        if path is not None and not isinstance(path, str):
            raise doc.error(f"{where}.target.path", f"expected a string, found {type(path).__name__}")
        if node is None or path not in PATHS:  # an extension's target (KHR_animation_pointer): not ours
            skipped.append(f"{where} ({path or 'no path'}{'' if node is not None else ', no node'})")
            continue
        node = doc.index(node, "nodes", f"{where}.target.node")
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
    name = animation_name(doc, a) or f"animation{a}"
    end = max(end, 0.0)  # a single key at 0: one instant, one sample
    clip = Clip.from_channels(
        curves, name=name, fps=30.0, start=0.0, end=end, skeleton=skeleton, source=doc.source, up="y"
    )  # glTF is y up (its specification)
    clip.warnings.extend(warnings)
    clip.contents = [f"animation {i}: {n!r}, {counted(k, 'channel')}, {d:g} s" + (" (this one)" if i == a else "")
                     for i, (n, k, d) in enumerate(animation_list(doc))]  # fmt: skip
    return clip


def _morph_count(doc: Document, node: dict[str, Any]) -> int:
    """How many morph weights a node has: its mesh's first primitive's targets, else its ``weights``."""
    mesh = node.get("mesh")
    if mesh is not None:
        m = doc.item("meshes", mesh, "node.mesh")
        prims = doc.objects(m.get("primitives", []), f"meshes[{mesh}].primitives")
        if prims:
            return len(doc.array(prims[0].get("targets", []), f"meshes[{mesh}].primitives[0].targets"))
    return len(doc.array(node.get("weights", []), "node.weights"))


def _skeleton(doc: Document, names: list[str], bound: dict[tuple[int, str], str],
              curves: dict[str, Any]) -> Skeleton | None:  # fmt: skip
    """Every node of the scene (the default scene, else all root nodes) as a joint in
    parent-before-child order: its static T, R, S, or the channels that animate them."""
    nodes = doc.objects(doc.json.get("nodes", []), "nodes")
    if not nodes:
        return None
    parent = [-1] * len(nodes)
    children: list[list[int]] = []
    count = len(nodes)
    for i, node in enumerate(nodes):
        kids = node.get("children", ())
        if type(kids) is not list:
            kids = doc.array(kids, f"nodes[{i}].children") if kids != () else []
        for k, child in enumerate(kids):
            here = f"nodes[{i}].children[{k}]"
            if type(child) is not int or not 0 <= child < count:
                doc.index(child, "nodes", here)  # raises, saying what is wrong
            if child == i:
                raise doc.error(here, f"node {i} lists itself as its child")
            if parent[child] != -1:
                raise doc.error(here, f"node {child} has two parents: nodes {parent[child]} and {i}")
            parent[child] = i
        children.append(kids)
    scenes = doc.objects(doc.json.get("scenes", []), "scenes")
    scene = doc.json.get("scene")
    if scene is not None:
        scene = doc.index(scene, "scenes", "scene")
    elif scenes:
        scene = 0
    if scene is not None:
        listed = doc.array(scenes[scene].get("nodes", []), f"scenes[{scene}].nodes")
        roots = [doc.index(r, "nodes", f"scenes[{scene}].nodes[{k}]") for k, r in enumerate(listed)]
        seen_root: set[int] = set()
        for k, r in enumerate(roots):
            if r in seen_root:
                raise doc.error(f"scenes[{scene}].nodes[{k}]", f"node {r} is listed twice as a root")
            if parent[r] != -1:
                raise doc.error(f"scenes[{scene}].nodes[{k}]", f"node {r} is a root here and a child of node "
                                f"{parent[r]}")  # fmt: skip
            seen_root.add(r)
    else:
        roots = [i for i in range(len(nodes)) if parent[i] == -1]
    order: list[int] = []
    placed: set[int] = set()
    stack = list(reversed(roots))
    while stack:
        i = stack.pop()
        if i in placed:  # with one parent per node and roots that are no children, only a cycle gets here
            raise doc.error(f"nodes[{i}]", "the node hierarchy has a cycle")
        placed.add(i)
        order.append(i)
        stack.extend(reversed(children[i]))
    if not order:
        return None  # a scene of no nodes: nothing to draw
    index = {n: k for k, n in enumerate(order)}
    ts, qs, ss = _static_trs(doc, nodes)
    extent = max(float(np.max(np.linalg.norm(ts[order], axis=1))), 1e-3)
    t_lists, q_lists, s_lists = ts.tolist(), qs.tolist(), ss.tolist()
    joints: list[Joint] = []
    dot = Shape("circle", radius=0.02 * extent)  # one shape object serves every joint (shapes are not changed)
    for i in order:
        translate: Any = bound.get((i, "translation")) or t_lists[i]
        rotate = Rotate(kind="channel", channel=bound[(i, "rotation")]) if (i, "rotation") in bound \
            else Rotate(kind="quat", values=q_lists[i])  # fmt: skip
        scale: Any = bound.get((i, "scale")) or s_lists[i]
        shapes = [dot]
        for child in children[i]:
            bone = np.zeros((2, 3))
            bone[1] = _rest_translation(ts[child], bound.get((child, "translation")), curves)
            shapes.append(Shape("polyline", points=bone))
        joints.append(Joint(names[i], index[parent[i]] if parent[i] in index else -1, translate, rotate, scale,
                            shapes))  # fmt: skip
    return Skeleton(joints, 3)


def _rest_translation(static: np.ndarray, channel: str | None, curves: dict[str, Any]) -> np.ndarray:
    if channel is None:
        return static
    return np.asarray(curves[channel].sample(np.array([0.0]))[0], dtype=np.float64)


def _static_trs(doc: Document, nodes: list[dict[str, Any]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every node's static translation ``(N, 3)``, rotation ``(N, 4)`` (w, x, y, z, unit) and scale
    ``(N, 3)``, each checked finite: a ``matrix`` decomposed, absent fields their defaults. Checked
    in one pass of plain Python and converted to arrays once (a file may have 10⁵ nodes)."""
    rows: dict[str, list[Any]] = {"translation": [], "rotation": [], "scale": []}
    defaults = {"translation": [0.0, 0.0, 0.0], "rotation": [0.0, 0.0, 0.0, 1.0], "scale": [1.0, 1.0, 1.0]}
    matrices: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    for i, node in enumerate(nodes):
        if "matrix" in node:
            matrices[i] = _matrix_trs(doc, i, node)
        for field, default in defaults.items():
            value = node.get(field, default) if i not in matrices else default
            if type(value) is not list or len(value) != len(default) or not _plain_numbers(value):
                doc.numbers(value, f"nodes[{i}].{field}", len(default))  # raises, naming what is wrong
            rows[field].append(value)
    try:
        t, xyzw, s = (np.array(rows[f], dtype=np.float64).reshape(-1, len(defaults[f])) for f in defaults)
    except OverflowError:  # an integer beyond a double
        t = xyzw = s = np.full((len(nodes), 4), np.inf)
    for field, values in zip(defaults, (t, xyzw, s), strict=True):
        bad = ~np.all(np.isfinite(values), axis=1)
        if np.any(bad):
            i = int(np.argmax(bad))
            doc.numbers(rows[field][i] if i < len(rows[field]) else [np.inf], f"nodes[{i}].{field}")
            raise doc.error(f"nodes[{i}].{field}", "holds a number that is not finite")
    length = np.linalg.norm(xyzw, axis=1)
    if np.any(length == 0):
        i = int(np.argmax(length == 0))
        raise ClipError("a zero rotation quaternion", file=doc.source, where=f"nodes[{i}].rotation")
    q = xyzw[:, [3, 0, 1, 2]] / length[:, None]
    for i, (mt, mq, ms) in matrices.items():
        t[i], q[i], s[i] = mt, mq, ms
    return t, q, s


def _plain_numbers(values: list[Any]) -> bool:
    """Whether every item is an int or a float (not a boolean): the common case, checked cheaply."""
    return set(map(type, values)) <= NUMBER_TYPES


def _matrix_trs(doc: Document, i: int, node: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A node ``matrix`` as translation, rotation (w, x, y, z) and scale; one with shear refused."""
    where = f"nodes[{i}]"
    m = doc.numbers(node["matrix"], f"{where}.matrix", 16)
    m = m.reshape(4, 4).T  # column-major in the file
    cols = m[:3, :3]
    s = np.linalg.norm(cols, axis=0)
    if np.any(s == 0) or not np.all(np.isfinite(s)):
        raise doc.error(f"{where}.matrix", "a node matrix with a zero scale cannot be decomposed")
    r = cols / s
    if np.linalg.det(r) < 0:
        s[0], r[:, 0] = -s[0], -r[:, 0]
    if np.max(np.abs(r.T @ r - np.eye(3))) > SHEAR_TOLERANCE:
        raise doc.error(f"{where}.matrix", f"node {names_of_node(node, i)} has a matrix with shear, which is "
                        "no translation, rotation and scale")  # fmt: skip
    return m[:3, 3].copy(), rot.quat_from_matrix(r[None])[0], s


def names_of_node(node: dict[str, Any], i: int) -> str:
    """A node's name for messages: its ``name`` quoted, else its index."""
    name = node.get("name")
    return repr(name) if isinstance(name, str) else str(i)
