"""A render scene: every drawn primitive's pixel coordinates for every frame, computed at once.

Forward kinematics, projection (orthographic or perspective camera at azimuth/elevation, z up),
view fitting and depth ordering are array expressions over all frames; what remains per frame is
handing the precomputed coordinates to the rasteriser (``render.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..clip import Clip
from ..errors import ClipError
from ..skeleton import Joint, Pose, Rotate, Shape, Skeleton

Array = NDArray[np.float64]

FACE_COLORS = ["#d62728", "#7f1d1d", "#2ca02c", "#14532d", "#1f77b4", "#1e3a8a"]  # +x -x +y -y +z -z
# box corners are numbered x·4 + y·2 + z (0 for the low side, 1 for the high side of each axis)
BOX_FACES = [(4, 5, 7, 6), (0, 1, 3, 2), (2, 3, 7, 6), (0, 1, 5, 4), (1, 3, 7, 5), (0, 2, 6, 4)]
GRID_COLOR = "#d0d0d0"
TRAIL_COLOR = "#f0a030"
MARGIN = 0.08


@dataclass
class Settings:
    size: tuple[int, int] = (480, 480)
    background: str = "#ffffff"
    camera: tuple[float, float] = (-60.0, 30.0)
    projection: str = "orthographic"
    line_width: float = 3.0
    trail: str | None = None
    view: list[float] | None = None

    @classmethod
    def from_clip(cls, clip: Clip, **overrides: Any) -> Settings:
        s = cls()
        for k, v in {**clip.render, **{k: v for k, v in overrides.items() if v is not None}}.items():
            if hasattr(s, k):
                setattr(s, k, v)
        return s


@dataclass
class Item:
    """One primitive: ``kind`` is line, polygon, circle, dot or text; ``points (F, P, 2)`` pixels
    (for circles and dots the centre, ``radius (F,)`` pixels); ``depth (F,)`` for 3D ordering;
    ``visible (F,)`` (back faces are hidden)."""

    kind: str
    points: Array
    color: str
    depth: Array
    radius: Array | None = None
    outline: str | None = None
    visible: NDArray[np.bool_] | None = None
    text: str = ""


@dataclass
class Scene:
    size: tuple[int, int]
    frames: int
    background: str
    line_width: float
    dim: int
    items: list[Item] = field(default_factory=list)
    order: NDArray[np.intp] | None = None  # (F, N) drawing order in 3D
    trail: Array | None = None  # (F, 2) pixel path of the trail joint
    project: Any = None  # world points (..., 3) -> pixels (..., 2)


def renderable(clip: Clip) -> Clip:
    """``clip`` if it has something to draw (a skeleton or rotation channels); ``ClipError`` else."""
    if clip.skeleton is None and not any(c.kind == "rotation" for c in clip.channels.values()):
        raise ClipError("nothing to render: the clip has no skeleton and no rotation channels", file=clip.source)
    return clip


def orientation_skeleton(clip: Clip) -> Skeleton:
    """One box with distinctly coloured faces per rotation channel, side by side and labelled."""
    joints = []
    names = [n for n, c in clip.channels.items() if c.kind == "rotation"]
    for k, name in enumerate(names):
        box = Shape("box", size=np.array([1.6, 1.0, 0.6]), faces="distinct")
        joints.append(Joint(name, -1, translate=[2.6 * k, 0.0, 0.0], rotate=Rotate("channel", channel=name),
                            shapes=[box], color="#555555", label=name))  # fmt: skip
    return Skeleton(joints, 3)


class Camera:
    """World to screen (world units) and depth; z is up. Perspective divides by distance."""

    def __init__(self, azimuth: float, elevation: float, projection: str, centre: Array, radius: float) -> None:
        az, el = np.deg2rad(azimuth), np.deg2rad(elevation)
        self.dir = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        self.right = np.array([-np.sin(az), np.cos(az), 0.0])
        self.up = np.cross(self.dir, self.right)
        self.centre = centre
        self.distance = 3.0 * max(radius, 1e-9)
        self.perspective = projection == "perspective"

    def facing(self, normal: Array, point: Array) -> NDArray[np.bool_]:
        """Whether surfaces with outward ``normal`` at ``point`` (``(..., 3)``) face the camera."""
        towards = self.dir if not self.perspective else self.centre + self.distance * self.dir - point
        return np.sum(normal * towards, axis=-1) > 0

    def __call__(self, p: Array) -> tuple[Array, Array]:
        q = p - self.centre
        x, y, depth = q @ self.right, q @ self.up, q @ self.dir
        if self.perspective:
            f = self.distance / np.maximum(self.distance - depth, 1e-6 * self.distance)
            x, y = x * f, y * f
        return np.stack((x, y), axis=-1), depth


def build_scene(clip: Clip, times: Array, settings: Settings) -> Scene:
    skeleton = clip.skeleton or orientation_skeleton(clip)
    frames = len(times)
    samples = clip.sample(times, sorted(skeleton.channels_used()))
    poses = skeleton.poses(samples, frames, clip.angle_scale)
    origins = np.stack([p.origin() for p in poses])  # (J, F, 3)
    geometry = _world_geometry(skeleton, poses)
    all_points = np.concatenate([g[1].reshape(-1, 3) for g in geometry] + [origins.reshape(-1, 3)])
    if skeleton.dim == 2:
        project = _flat
    else:
        lo, hi = all_points.min(axis=0), all_points.max(axis=0)
        centre = 0.5 * (lo + hi)
        project = Camera(*settings.camera, settings.projection, centre, float(np.linalg.norm(hi - lo)) / 2 + 1e-9)
    scene = Scene(settings.size, frames, settings.background, settings.line_width, skeleton.dim)
    screen_items: list[tuple[Any, ...]] = []
    grid = _ground_grid(all_points) if skeleton.dim == 3 else []
    for seg in grid:
        s, d = project(np.broadcast_to(seg, (frames, 2, 3)))
        screen_items.append(("line", s, GRID_COLOR, np.full(frames, -np.inf), None, None, None, ""))
    for joint_index, pts, shape in geometry:
        joint = skeleton.joints[joint_index]
        screen_items += _shape_items(joint, shape, pts, poses[joint_index].matrices(), project, skeleton.dim)
    for k, joint in enumerate(skeleton.joints):
        s, d = project(origins[k][:, None, :])
        screen_items.append(("dot", s, _darker(joint.color), d[:, 0] + 1e-6, np.full(frames, 1.0), None, None, ""))
        if joint.label:
            # below everything the joint draws over the whole motion, so the shape never covers it;
            # drawn last (infinite depth) in a colour that stands out from the background
            below = _extent_below(s, [project(g[1])[0] for g in geometry if g[0] == k])
            anchor = s.copy()
            anchor[..., 1] -= below
            screen_items.append(("text", anchor, label_color(settings.background), np.full(frames, np.inf), None,
                                 None, None, joint.label))  # fmt: skip
    # fit the view once over all frames: equal aspect, a margin, never moving
    pix = [it[1] for it in screen_items if it[0] != "text"]
    extent = np.concatenate([p.reshape(-1, 2) for p in pix])
    if not np.all(np.isfinite(extent)):
        bad = next(f for f in range(frames) if not all(np.all(np.isfinite(p[f])) for p in pix))
        raise ClipError(f"the figure's positions are not finite at t={times[bad]:g} (values overflow); "
                        "nothing to draw there", file=clip.source)  # fmt: skip
    radius_extent = [it for it in screen_items if it[0] == "circle"]
    lo, hi = extent.min(axis=0), extent.max(axis=0)
    for it in radius_extent:
        r = float(np.max(it[4]))
        lo, hi = np.minimum(lo, it[1].reshape(-1, 2).min(0) - r), np.maximum(hi, it[1].reshape(-1, 2).max(0) + r)
    if settings.view is not None and len(settings.view) >= 4:
        if skeleton.dim == 2:
            lo, hi = np.array(settings.view[0:4:2]), np.array(settings.view[1:4:2])
        elif len(settings.view) == 6:
            v = settings.view
            corners = np.array([[x, y, z] for x in v[0:2] for y in v[2:4] for z in v[4:6]])
            s, _ = project(corners)
            lo, hi = s.min(axis=0), s.max(axis=0)
    width, height = settings.size
    span = np.maximum(hi - lo, 1e-9)
    scale = (1 - 2 * MARGIN) * min(width / span[0], height / span[1])
    mid = 0.5 * (lo + hi)

    def to_pixels(s: Array) -> Array:
        out = np.empty_like(s)
        out[..., 0] = width / 2 + (s[..., 0] - mid[0]) * scale
        out[..., 1] = height / 2 - (s[..., 1] - mid[1]) * scale
        return out

    for kind, s, color, depth, radius, outline, visible, text in screen_items:
        r = None if radius is None else (radius * scale if kind == "circle" else radius * settings.line_width * 1.3)
        scene.items.append(Item(kind, to_pixels(s), color, depth, r, outline, visible, text))
    if skeleton.dim == 3:
        depths = np.stack([it.depth for it in scene.items], axis=1)
        scene.order = np.argsort(depths, axis=1, kind="stable")
    if settings.trail:
        k = [j.name for j in skeleton.joints].index(settings.trail)
        s, _ = project(origins[k][:, None, :])
        scene.trail = to_pixels(s[:, 0])

    def project_world(points: Array) -> Array:
        s, _ = project(np.asarray(points, dtype=np.float64))
        return to_pixels(s)

    scene.project = project_world
    return scene


def _extent_below(origin: Array, shapes: list[Array]) -> float:
    """How far (screen units) a joint's shapes ``(F, P, 2)`` reach below its origin ``(F, 1, 2)``
    over all frames."""
    reach = [float(np.max(origin[:, :, 1] - pts[..., 1])) for pts in shapes if pts.size]
    return max([0.0, *reach])


def label_color(background: str) -> str:
    """Near-black on a light background, near-white on a dark one."""
    r, g, b = hex_rgb(background)
    return "#222222" if 0.2126 * r + 0.7152 * g + 0.0722 * b > 128 else "#f2f2f2"


def _flat(p: Array) -> tuple[Array, Array]:
    return p[..., :2].copy(), np.zeros(p.shape[:-1])


def _world_geometry(skeleton: Skeleton, poses: list[Pose]) -> list[tuple[int, Array, Shape]]:
    """Each shape's defining points in world coordinates ``(F, P, 3)``."""
    out = []
    for k, joint in enumerate(skeleton.joints):
        for shape in joint.shapes:
            if shape.kind == "polyline":
                local = shape.points
            elif shape.kind == "box":
                w, h, d = shape.size / 2
                local = shape.at + np.array([[x, y, z] for x in (-w, w) for y in (-h, h) for z in (-d, d)])
            else:
                local = shape.at[None, :]
            out.append((k, poses[k].apply(local), shape))
    return out


def _shape_items(joint: Joint, shape: Shape, pts: Array, world: Array, project: Any, dim: int) -> list[tuple]:
    frames = pts.shape[0]
    items: list[tuple] = []
    if shape.kind == "polyline":
        s, d = project(pts)
        if dim == 2:
            items.append(("line", s, joint.color, np.zeros(frames), None, None, None, ""))
        else:  # segments depth-sorted on their own
            for i in range(pts.shape[1] - 1):
                items.append(("line", s[:, i : i + 2], joint.color, d[:, i : i + 2].mean(axis=1), None, None, None,
                              ""))  # fmt: skip
    elif shape.kind == "circle":
        s, d = project(pts)
        # a circle's radius scales with the transform's mean linear scale
        n = 3 if dim == 3 else 2
        linear = np.abs(np.linalg.det(world[:, :n, :n])) ** (1 / n)
        items.append(("circle", s, joint.color, d[:, 0], shape.radius * linear, None, None, ""))
    elif dim == 2:
        corners = pts[:, [0, 2, 6, 4, 0]]  # z = -d/2 face, as a closed outline
        s, _ = project(corners)
        items.append(("line", s, joint.color, np.zeros(frames), None, None, None, ""))
    else:
        s, d = project(pts)
        centre = pts.mean(axis=1)
        for f, face in enumerate(BOX_FACES):
            poly = s[:, list(face)]
            face_centre = pts[:, list(face)].mean(axis=1)
            normal = face_centre - centre
            # back faces are hidden; a flat box's faces are seen from both sides
            visible = project.facing(normal, face_centre) | (np.linalg.norm(normal, axis=-1) < 1e-12)
            color = FACE_COLORS[f] if shape.faces == "distinct" else _shade(joint.color, f)
            items.append(("polygon", poly, color, d[:, list(face)].mean(axis=1), None, _darker(color), visible, ""))
    return items


def _ground_grid(points: Array) -> list[Array]:
    lo, hi = points.min(axis=0), points.max(axis=0)
    span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-6))
    step = 10 ** np.floor(np.log10(span / 2))
    x0, x1 = np.floor(lo[0] / step) * step - step, np.ceil(hi[0] / step) * step + step
    y0, y1 = np.floor(lo[1] / step) * step - step, np.ceil(hi[1] / step) * step + step
    z = lo[2]
    lines = [np.array([[x, y0, z], [x, y1, z]]) for x in np.arange(x0, x1 + step / 2, step)]
    lines += [np.array([[x0, y, z], [x1, y, z]]) for y in np.arange(y0, y1 + step / 2, step)]
    return lines[:80]


def hex_rgb(color: str) -> tuple[int, int, int]:
    return int(color[1:3], 16), int(color[3:5], 16), int(color[5:7], 16)


def _mix(color: str, other: tuple[int, int, int], amount: float) -> str:
    r, g, b = hex_rgb(color)
    m = [round(c + (o - c) * amount) for c, o in zip((r, g, b), other, strict=True)]
    return "#{:02x}{:02x}{:02x}".format(*m)


def _darker(color: str) -> str:
    return _mix(color, (0, 0, 0), 0.45)


def _shade(color: str, face: int) -> str:
    # a fixed light from above-front: top faces light, sides mid, bottom dark
    amount = [0.15, 0.35, 0.25, 0.45, 0.0, 0.55][face]
    return _mix(color, (0, 0, 0), amount)
