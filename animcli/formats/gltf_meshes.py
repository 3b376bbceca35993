"""A skeleton's ``draw:`` shapes as glTF meshes on their joints' nodes, so a viewer shows the figure.

Each shape becomes primitives in its joint's own frame (a 2D shape in the node's XY plane):

- a polyline: a LINE_STRIP; a ``line``: LINES; a closed polyline with ``fill``: a triangle fan of
  its points (filled in its fill colour) and its outline;
- a box: in 3D twelve triangles with a normal per face (``faces: distinct`` gives each face its
  colour); in 2D its rectangle, filled where it has ``fill``, outlined;
- a circle: in 3D a sphere of that radius (16 × 8 quads; animcli draws it as a disc facing the
  camera), in 2D a 48-sided disc (filled where it has ``fill``) and its ring.

Colours become materials (``baseColorFactor`` in linear light, unlit-looking: no metal, full
roughness); 2D fills are double-sided. Vertices are float32 with their bounds, as the
specification asks.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..clip import Clip
from ..output.posed import BOX_FACES, FACE_COLORS, hex_rgb
from ..skeleton import Joint, Shape, Skeleton

Array = NDArray[np.float64]
LINES, LINE_LOOP, LINE_STRIP, TRIANGLES = 1, 2, 3, 4
VERTICES = 34962  # ARRAY_BUFFER: a buffer view of vertex attributes
DISC_SIDES = 48
SPHERE = (16, 8)  # around, from pole to pole

Primitive = tuple[int, Array, Array | None, str, bool]  # mode, positions (N, 3), normals, colour, double-sided


def linear_color(color: str) -> list[float]:
    """``#rrggbb`` (sRGB) as glTF's linear ``baseColorFactor`` (r, g, b, 1)."""
    c = np.array(hex_rgb(color), dtype=np.float64) / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return [*np.round(lin, 6).tolist(), 1.0]


def _flat(points: Array) -> Array:
    out = np.zeros((len(points), 3))
    out[:, : points.shape[1]] = points[:, :3]
    return out


def _fan(polygon: Array) -> Array:
    """A convex (or star-shaped about its first point) polygon ``(K, 3)`` as triangles ``(3(K-2), 3)``."""
    k = len(polygon)
    index = np.stack([np.zeros(k - 2, dtype=np.intp), np.arange(1, k - 1), np.arange(2, k)], axis=1).ravel()
    return polygon[index]  # type: ignore[no-any-return]


def _box(shape: Shape, color: str) -> list[Primitive]:
    w, h, d = shape.size / 2
    corners = shape.at + np.array([[x, y, z] for x in (-w, w) for y in (-h, h) for z in (-d, d)])
    out: list[Primitive] = []
    if d == 0:  # a 2D box: its rectangle
        rect = corners[[0, 2, 6, 4]]
        if shape.fill:
            out.append((TRIANGLES, _fan(rect), None, shape.fill, True))
        out.append((LINE_LOOP, rect, None, color, False))
        return out
    centre = corners.mean(axis=0)
    for f, face in enumerate(BOX_FACES):
        quad = corners[list(face)]
        normal = quad.mean(axis=0) - centre
        normal /= np.linalg.norm(normal)
        tri = quad[[0, 1, 2, 0, 2, 3]]
        if np.dot(np.cross(tri[1] - tri[0], tri[2] - tri[0]), normal) < 0:  # counter-clockwise seen from outside
            tri = tri[[0, 2, 1, 3, 5, 4]]
        face_color = FACE_COLORS[f] if shape.faces == "distinct" else (shape.fill or color)
        out.append((TRIANGLES, tri, np.tile(normal, (6, 1)), face_color, False))
    return out


def _sphere(centre: Array, radius: float, color: str) -> list[Primitive]:
    around, rings = SPHERE
    theta = np.linspace(0.0, np.pi, rings + 1)
    phi = np.linspace(0.0, 2 * np.pi, around + 1)
    grid = np.stack(np.meshgrid(theta, phi, indexing="ij"), axis=-1)  # (rings+1, around+1, 2)
    unit = np.stack([np.sin(grid[..., 0]) * np.cos(grid[..., 1]), np.sin(grid[..., 0]) * np.sin(grid[..., 1]),
                     np.cos(grid[..., 0])], axis=-1)  # fmt: skip
    a, b = unit[:-1, :-1], unit[:-1, 1:]
    c, e = unit[1:, 1:], unit[1:, :-1]
    normals = np.stack([a, e, c, a, c, b], axis=2).reshape(-1, 3)  # two triangles a quad, outward winding
    return [(TRIANGLES, centre + radius * normals, normals, color, False)]


def _circle(shape: Shape, color: str, dim: int) -> list[Primitive]:
    if dim == 3:
        return _sphere(shape.at, shape.radius, shape.fill or color)
    angle = np.linspace(0.0, 2 * np.pi, DISC_SIDES, endpoint=False)
    ring = shape.at + shape.radius * np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], axis=1)
    out: list[Primitive] = []
    if shape.fill:
        out.append((TRIANGLES, _fan(ring), None, shape.fill, True))
    out.append((LINE_LOOP, ring, None, color, False))
    return out


def shape_primitives(joint: Joint, dim: int) -> list[Primitive]:
    """Every primitive of a joint's shapes, in its frame."""
    out: list[Primitive] = []
    for shape in joint.shapes:
        if shape.kind == "box":
            out += _box(shape, joint.color)
        elif shape.kind == "circle":
            out += _circle(shape, joint.color, dim)
        elif len(shape.points) >= 2:
            points = _flat(shape.points)
            if shape.fill is not None and len(points) >= 4:  # closed: its last point is its first
                out.append((TRIANGLES, _fan(points[:-1]), None, shape.fill, True))
            out.append((LINES if len(points) == 2 else LINE_STRIP, points, None, joint.color, False))
    return out


def add_meshes(doc: dict[str, Any], clip: Clip, add: Any) -> int:
    """Give every joint node that draws something a mesh of its shapes (``add(array, type, bounds,
    target)`` stores an accessor and returns its index); a clip without a skeleton gives each
    rotation channel's node the box render draws for it. The count of meshes made."""
    from ..output.posed import orientation_skeleton

    skeleton: Skeleton | None = clip.skeleton
    nodes = {n["name"]: i for i, n in enumerate(doc["nodes"])}
    if skeleton is None:
        if not any(c.kind == "rotation" for c in clip.channels.values()):
            return 0
        boxes = orientation_skeleton(clip)
        for joint in boxes.joints:
            joint.translate = [0.0, 0.0, 0.0]  # each node is its channel's own, where it is
        skeleton = boxes
    meshes: list[dict[str, Any]] = []
    materials: list[dict[str, Any]] = []
    known: dict[tuple[str, bool], int] = {}
    for joint in skeleton.joints:
        i = nodes.get(joint.name)
        if i is None:
            continue
        primitives = []
        for mode, positions, normals, color, double in shape_primitives(joint, skeleton.dim):
            key = (color, double)
            if key not in known:
                known[key] = len(materials)
                materials.append({"name": f"{color}{' double-sided' if double else ''}", "doubleSided": double,
                                  "pbrMetallicRoughness": {"baseColorFactor": linear_color(color),
                                                           "metallicFactor": 0.0, "roughnessFactor": 1.0}})  # fmt: skip
            attributes = {"POSITION": add(positions, "VEC3", True, VERTICES)}
            if normals is not None:
                attributes["NORMAL"] = add(normals, "VEC3", False, VERTICES)
            primitives.append({"attributes": attributes, "mode": mode, "material": known[key]})
        if primitives:
            doc["nodes"][i]["mesh"] = len(meshes)
            meshes.append({"name": joint.name, "primitives": primitives})
    if meshes:
        doc["meshes"] = meshes
        doc["materials"] = materials
    return len(meshes)
