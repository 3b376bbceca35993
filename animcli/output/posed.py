"""Render stage 1: the posed figure, in world space, for every frame at once.

Forward kinematics of the skeleton (or one oriented box per rotation channel when the clip has
no skeleton) turns each joint's shapes into world-space primitives over all frames: polylines,
circles, box faces (with their outward normals, for hiding back faces), joint origins and
labels, and a ground grid under a 3D figure. Nothing here knows the camera or pixels; stage 2
(``scene.py``) projects and fits, stage 3 (``render.py``) rasterises. Later writers that need
world-space motion (an HTML player, glTF) read this stage.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..clip import Y_UP_TO_Z_UP, Clip
from ..errors import ClipError
from ..skeleton import Joint, Pose, Rotate, Shape, Skeleton, shows_its_turn, turns

Array = NDArray[np.float64]

FACE_COLORS = ["#d62728", "#7f1d1d", "#2ca02c", "#14532d", "#1f77b4", "#1e3a8a"]  # +x -x +y -y +z -z
# box corners are numbered x·4 + y·2 + z (0 for the low side, 1 for the high side of each axis)
BOX_FACES = [(4, 5, 7, 6), (0, 1, 3, 2), (2, 3, 7, 6), (0, 1, 5, 4), (1, 3, 7, 5), (0, 2, 6, 4)]
GRID_COLOR = "#d0d0d0"


@dataclass
class WorldItem:
    """One primitive over all ``F`` frames, in world coordinates.

    ``kind`` is ``line`` (a polyline, ``points (F, P, 3)``), ``polygon`` (a box face, ``points
    (F, 4, 3)`` with its outward ``normal (F, 3)``), ``circle`` (centre ``points (F, 1, 3)``,
    ``radius (F,)`` world units), ``dot`` (a joint origin) or ``text`` (a label at ``points``).
    ``role`` tells figure from ``grid`` (drawn under everything) and ``label`` (over it).
    """

    kind: str
    points: Array
    color: str
    joint: int = -1
    radius: Array | None = None
    outline: str | None = None
    normal: Array | None = None
    text: str = ""
    role: str = "figure"
    fill: str | None = None  # a circle's inside


@dataclass
class PosedFigure:
    """The posed figure: ``items`` in drawing order before depth sorting, each joint's world
    ``origins (J, F, 3)``, the joints' names and the figure's dimension (2 or 3)."""

    times: Array
    dim: int
    items: list[WorldItem] = field(default_factory=list)
    origins: Array = field(default_factory=lambda: np.zeros((0, 0, 3)))
    joint_names: list[str] = field(default_factory=list)

    @property
    def frames(self) -> int:
        """The number of frames ``F``."""
        return len(self.times)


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


AXIS_COLORS = ("#d62728", "#2ca02c", "#1f77b4")  # a joint's x, y, z axes: red, green, blue
AXIS_LENGTH = 0.12  # of the figure's extent


def pose_figure(clip: Clip, times: Array, up: str | None = None, axes: bool | None = None) -> PosedFigure:
    """Stage 1: the clip's figure posed at ``times (F,)`` in world space, in the renderer's frame
    (z up): a figure whose ``up`` (default the clip's) is y is turned +90° about x, as Blender
    imports a glTF, so it stands on the ground grid. ``axes`` draws each joint's frame as a small
    x/y/z triad (red, green, blue); by default (``None``) only for a joint whose rotation is
    animated and that draws nothing that would show it (a glTF node that holds a mesh)."""
    skeleton = clip.skeleton or orientation_skeleton(clip)
    frames = len(times)
    samples = clip.sample(times, sorted(skeleton.channels_used()))
    poses = skeleton.poses(samples, frames, clip.angle_scale)
    origins = np.stack([p.origin() for p in poses])  # (J, F, 3)
    shapes: list[WorldItem] = []
    for k, joint in enumerate(skeleton.joints):
        for shape in joint.shapes:
            shapes += _shape_items(k, joint, shape, poses[k], skeleton.dim)
    if skeleton.dim == 3 and axes is not False:
        shapes += _axis_items(skeleton, poses, origins, shapes, every=bool(axes))
    paths = _path_items(clip, skeleton, poses, frames) if clip.render.get("paths", True) else []
    if (up or clip.up) == "y" and skeleton.dim == 3:
        origins = origins @ Y_UP_TO_Z_UP.T
        for it in (*shapes, *paths):
            it.points = it.points @ Y_UP_TO_Z_UP.T
            if it.normal is not None:
                it.normal = it.normal @ Y_UP_TO_Z_UP.T
    figure = PosedFigure(times, skeleton.dim, origins=origins, joint_names=[j.name for j in skeleton.joints])
    all_points = np.concatenate([it.points.reshape(-1, 3) for it in shapes] + [origins.reshape(-1, 3)])
    if not np.all(np.isfinite(all_points)):
        bad = next(f for f in range(frames) if not np.all(np.isfinite(origins[:, f])) or
                   not all(np.all(np.isfinite(it.points[f])) for it in shapes))  # fmt: skip
        raise ClipError(f"the figure's positions are not finite at t={times[bad]:g} (values overflow); "
                        "nothing to draw there", file=clip.source)  # fmt: skip
    if skeleton.dim == 3:
        for seg in _ground_grid(all_points):
            figure.items.append(WorldItem("line", np.broadcast_to(seg, (frames, 2, 3)), GRID_COLOR, role="grid"))
    figure.items += paths
    figure.items += shapes
    for k, joint in enumerate(skeleton.joints):
        figure.items.append(WorldItem("dot", origins[k][:, None, :], darker(joint.color), joint=k))
        if joint.label:
            figure.items.append(WorldItem("text", origins[k][:, None, :], "", joint=k, text=joint.label, role="label"))
    return figure


def _axis_items(skeleton: Skeleton, poses: list[Pose], origins: Array, shapes: list[WorldItem],
                every: bool) -> list[WorldItem]:  # fmt: skip
    """Each joint's x, y and z axes as three short lines (of every joint, or of those whose turn
    would not be seen otherwise), ``AXIS_LENGTH`` of the figure's extent long."""
    points = np.concatenate([it.points.reshape(-1, 3) for it in shapes] + [origins.reshape(-1, 3)])
    extent = float(np.max(points.max(axis=0) - points.min(axis=0)))
    discs = max((float(np.max(it.radius)) for it in shapes if it.radius is not None), default=0.0)
    # a figure that is one node (a glTF mesh's) has no extent: its triad is sized by its disc
    length = max(AXIS_LENGTH * extent, 5.0 * discs) or 1.0
    items = []
    for k, joint in enumerate(skeleton.joints):
        if not every and (shows_its_turn(joint) or not turns(joint)):
            continue
        ends = poses[k].apply(np.vstack((np.zeros(3), np.eye(3) * length)))  # (F, 4, 3)
        for a, color in enumerate(AXIS_COLORS):
            items.append(WorldItem("line", ends[:, [0, a + 1]], color, k))
    return items


def _path_items(clip: Clip, skeleton: Skeleton, poses: list[Pose], frames: int) -> list[WorldItem]:
    """Each path a joint travels (its ``translate``), drawn faintly in the joint's parent frame."""
    items = []
    for k, joint in enumerate(skeleton.joints):
        name = joint.translate
        if not isinstance(name, str) or clip.channels[name].kind != "path":
            continue
        path = clip.channels[name].curve
        count = 241 if frames <= 2000 else 61
        pts = path.at_distance(np.linspace(0.0, path.length, count))  # type: ignore[union-attr]
        world = np.broadcast_to(pts, (frames, count, 3)) if joint.parent < 0 else poses[joint.parent].apply(pts)
        items.append(WorldItem("line", world, _mix(joint.color, (255, 255, 255), 0.6), k, role="grid"))
    return items


def _shape_items(k: int, joint: Joint, shape: Shape, pose: Pose, dim: int) -> list[WorldItem]:
    if shape.kind == "polyline" and shape.fill is not None:  # a closed outline, filled
        pts = pose.apply(shape.points[:-1])
        return [WorldItem("polygon", pts, shape.fill, k, outline=joint.color)]
    if shape.kind == "polyline":
        pts = pose.apply(shape.points)
        if dim == 2:
            return [WorldItem("line", pts, joint.color, k)]
        # segments are depth-sorted on their own
        return [WorldItem("line", pts[:, i : i + 2], joint.color, k) for i in range(pts.shape[1] - 1)]
    if shape.kind == "circle":
        pts = pose.apply(shape.at[None, :])
        # a circle's radius scales with the transform's mean linear scale
        n = 3 if dim == 3 else 2
        linear = np.abs(np.linalg.det(pose.matrices()[:, :n, :n])) ** (1 / n)
        return [WorldItem("circle", pts, joint.color, k, radius=shape.radius * linear, fill=shape.fill)]
    w, h, d = shape.size / 2
    corners = pose.apply(shape.at + np.array([[x, y, z] for x in (-w, w) for y in (-h, h) for z in (-d, d)]))
    if dim == 2 and shape.fill is not None:  # the z = -d/2 face, filled
        return [WorldItem("polygon", corners[:, [0, 2, 6, 4]], shape.fill, k, outline=joint.color)]
    if dim == 2:  # the z = -d/2 face, as a closed outline
        return [WorldItem("line", corners[:, [0, 2, 6, 4, 0]], joint.color, k)]
    centre = corners.mean(axis=1)
    items = []
    for f, face in enumerate(BOX_FACES):
        poly = corners[:, list(face)]
        color = FACE_COLORS[f] if shape.faces == "distinct" else _shade(shape.fill or joint.color, f)
        items.append(WorldItem("polygon", poly, color, k, outline=darker(color), normal=poly.mean(axis=1) - centre))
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
    """``#rrggbb`` as three 0-255 integers."""
    return int(color[1:3], 16), int(color[3:5], 16), int(color[5:7], 16)


def _mix(color: str, other: tuple[int, int, int], amount: float) -> str:
    r, g, b = hex_rgb(color)
    m = [round(c + (o - c) * amount) for c, o in zip((r, g, b), other, strict=True)]
    return "#{:02x}{:02x}{:02x}".format(*m)


def darker(color: str) -> str:
    """The colour mixed 45% towards black (joint dots, face outlines)."""
    return _mix(color, (0, 0, 0), 0.45)


def _shade(color: str, face: int) -> str:
    # a fixed light from above-front: top faces light, sides mid, bottom dark
    amount = [0.15, 0.35, 0.25, 0.45, 0.0, 0.55][face]
    return _mix(color, (0, 0, 0), amount)
