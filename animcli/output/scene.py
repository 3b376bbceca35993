"""Render stage 2: camera, view fitting and depth order, giving every primitive's pixels.

The posed figure of stage 1 (``posed.py``) is projected by a camera (orthographic or perspective
at azimuth/elevation, z up; 2D figures are drawn flat), the view is fitted once to the whole
motion, back faces are hidden and 3D primitives ordered far to near, all as array expressions
over all frames. What remains per frame is stage 3, rasterising (``render.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..clip import Clip
from .posed import PosedFigure, WorldItem, hex_rgb, pose_figure, renderable

Array = NDArray[np.float64]

TRAIL_COLOR = "#f0a030"
MARGIN = 0.08


@dataclass
class Settings:
    """How a render looks: size (pixels), background, camera (azimuth, elevation, degrees),
    projection, line width (pixels), trail joint, view bounds (world units)."""

    size: tuple[int, int] = (480, 480)
    background: str = "#ffffff"
    camera: tuple[float, float] = (-60.0, 30.0)
    projection: str = "orthographic"
    line_width: float = 3.0
    trail: str | None = None
    view: list[float] | None = None
    show_time: bool = False  # --time: the current time over every frame
    joints: bool = True  # --no-joints hides the joint dots
    up: str | None = None  # --up: the world axis drawn up (default the clip's: z, or y for glTF and BVH)
    axes: bool | None = None  # --axes / --no-axes: joints' x/y/z triads (default: where a turn is unseen)

    @classmethod
    def from_clip(cls, clip: Clip, **overrides: Any) -> Settings:
        """The defaults, then the clip's ``render:`` section, then ``overrides`` that are not ``None``."""
        s = cls()
        for k, v in {**clip.render, **{k: v for k, v in overrides.items() if v is not None}}.items():
            if hasattr(s, k):
                setattr(s, k, v)
        return s


@dataclass
class Item:
    """One primitive on screen: ``kind`` is line, polygon, circle, dot or text; ``points (F, P, 2)``
    pixels (for circles and dots the centre, ``radius (F,)`` pixels); ``depth (F,)`` for 3D
    ordering; ``visible (F,)`` (back faces are hidden)."""

    kind: str
    points: Array
    color: str
    depth: Array
    radius: Array | None = None
    outline: str | None = None
    visible: NDArray[np.bool_] | None = None
    text: str = ""
    fill: str | None = None


@dataclass
class Scene:
    """Stage 2's result: every screen item's pixels for every frame, the drawing order in 3D and the trail."""

    size: tuple[int, int]
    frames: int
    background: str
    line_width: float
    dim: int
    items: list[Item] = field(default_factory=list)
    order: NDArray[np.intp] | None = None  # (F, N) drawing order in 3D
    trail: Array | None = None  # (F, 2) pixel path of the trail joint
    project: Any = None  # world points (..., 3) -> pixels (..., 2)
    times: Array | None = None  # (F,) the frames' times
    show_time: bool = False
    world: PosedFigure | None = None  # stage 1's figure, for writers that project it themselves (HTML)
    view: dict[str, Any] = field(default_factory=dict)  # how stage 2 projected and fitted it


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
    """Stages 1 and 2: the clip's figure posed at ``times`` and laid out in pixels."""
    return layout(pose_figure(renderable(clip), times, settings.up, settings.axes), settings)


def layout(figure: PosedFigure, settings: Settings) -> Scene:
    """Stage 2: project the posed figure, fit the view over all frames, order by depth."""
    frames = figure.frames
    if figure.dim == 2:
        project: Any = _flat
    else:
        pts = np.concatenate([it.points.reshape(-1, 3) for it in figure.items if it.role == "figure"]
                             + [figure.origins.reshape(-1, 3)])  # fmt: skip
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        radius = float(np.linalg.norm(hi - lo)) / 2 + 1e-9
        project = Camera(*settings.camera, settings.projection, 0.5 * (lo + hi), radius)
    screen = [_on_screen(it, project, frames, settings) for it in figure.items]
    label_drop: dict[int, float] = {}  # figure item index -> screen units below the joint's origin
    for i, (it, world) in enumerate(zip(screen, figure.items, strict=True)):
        if world.role == "label":
            # below everything the joint draws over the whole motion, so the shape never covers it;
            # drawn last (infinite depth) in a colour that stands out from the background
            own = [s.points for s, w in zip(screen, figure.items, strict=True)
                   if w.joint == world.joint and w.role == "figure" and w.kind != "dot"]  # fmt: skip
            it.points = it.points.copy()
            label_drop[i] = _extent_below(it.points, own)
            it.points[..., 1] -= label_drop[i]
    lo, hi = _extent(screen, settings, project, figure.dim)
    width, height = settings.size
    span = np.maximum(hi - lo, 1e-9)
    scale = (1 - 2 * MARGIN) * min(width / span[0], height / span[1])
    mid = 0.5 * (lo + hi)

    def to_pixels(s: Array) -> Array:
        out = np.empty_like(s)
        out[..., 0] = width / 2 + (s[..., 0] - mid[0]) * scale
        out[..., 1] = height / 2 - (s[..., 1] - mid[1]) * scale
        return out

    scene = Scene(settings.size, frames, settings.background, settings.line_width, figure.dim,
                  times=figure.times, show_time=settings.show_time, world=figure)  # fmt: skip
    camera = None
    if isinstance(project, Camera):
        camera = {"az": settings.camera[0], "el": settings.camera[1], "perspective": project.perspective,
                  "centre": project.centre.tolist(), "distance": project.distance}  # fmt: skip
    scene.view = {"mid": mid.tolist(), "scale": float(scale), "camera": camera, "joints": settings.joints,
                  "trail": figure.joint_names.index(settings.trail) if settings.trail else -1,
                  "label_drop": label_drop}  # fmt: skip
    if not settings.joints:
        screen = [it for it in screen if it.kind != "dot"]
    for it in screen:
        it.points = to_pixels(it.points)
        if it.radius is not None:
            it.radius = it.radius * scale if it.kind == "circle" else it.radius * settings.line_width * 1.3
        scene.items.append(it)
    if figure.dim == 3:
        depths = np.stack([it.depth for it in scene.items], axis=1)
        scene.order = np.argsort(depths, axis=1, kind="stable")
    if settings.trail:
        k = figure.joint_names.index(settings.trail)
        s, _ = project(figure.origins[k][:, None, :])
        scene.trail = to_pixels(s[:, 0])

    def project_world(points: Array) -> Array:
        s, _ = project(np.asarray(points, dtype=np.float64))
        return to_pixels(s)

    scene.project = project_world
    return scene


def _on_screen(it: WorldItem, project: Any, frames: int, settings: Settings) -> Item:
    """A world item in screen units (before fitting), with its depth and visibility."""
    s, d = project(it.points)
    if it.role == "grid":
        depth = np.full(frames, -np.inf)
    elif it.role == "label":
        depth = np.full(frames, np.inf)
    elif it.kind == "dot":
        depth = d[:, 0] + 1e-6
    elif it.kind == "circle":
        depth = d[:, 0]
    elif it.kind == "line" and project is _flat:
        depth = np.zeros(frames)
    else:
        depth = d.mean(axis=1)
    visible = None
    if it.normal is not None:
        centre = it.points.mean(axis=1)
        # back faces are hidden; a flat box's faces are seen from both sides
        visible = project.facing(it.normal, centre) | (np.linalg.norm(it.normal, axis=-1) < 1e-12)
    radius = it.radius if it.kind == "circle" else np.full(frames, 1.0) if it.kind == "dot" else None
    color = label_color(settings.background) if it.role == "label" else it.color
    return Item(it.kind, s, color, depth, radius, it.outline, visible, it.text, it.fill)


def _extent(items: list[Item], settings: Settings, project: Any, dim: int) -> tuple[Array, Array]:
    """The screen-space bounds the view fits: every primitive but text over all frames (circles
    by their radius), or the clip's ``render.view``."""
    extent = np.concatenate([it.points.reshape(-1, 2) for it in items if it.kind != "text"])
    lo, hi = extent.min(axis=0), extent.max(axis=0)
    for it in items:
        if it.kind == "circle":
            assert it.radius is not None
            r = float(np.max(it.radius))
            centres = it.points.reshape(-1, 2)
            lo, hi = np.minimum(lo, centres.min(0) - r), np.maximum(hi, centres.max(0) + r)
    view = settings.view
    if view is not None and len(view) >= 4:
        if dim == 2:
            lo, hi = np.array(view[0:4:2]), np.array(view[1:4:2])
        elif len(view) == 6:
            corners = np.array([[x, y, z] for x in view[0:2] for y in view[2:4] for z in view[4:6]])
            s, _ = project(corners)
            lo, hi = s.min(axis=0), s.max(axis=0)
    return lo, hi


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
