"""Reading ``skeleton:`` and ``render:`` (SPEC §3) into checked objects, with locations."""

from __future__ import annotations

from typing import Any

import numpy as np
import yaml

from .. import rotations as rot
from ..clip import Channel
from ..rotation_input import axis_angle_input, quat_input
from ..skeleton import Joint, Rotate, Shape, Skeleton, Value
from . import nodes as N

JOINT_FIELDS = ("translate", "rotate", "scale", "draw", "color", "children", "label")
RENDER_FIELDS = ("size", "background", "view", "camera", "projection", "line_width", "trail", "fps", "paths")
NAMED_COLORS = {
    "black": "#000000", "white": "#ffffff", "red": "#d62728", "green": "#2ca02c", "blue": "#1f77b4",
    "orange": "#ff7f0e", "purple": "#9467bd", "brown": "#8c564b", "pink": "#e377c2", "gray": "#7f7f7f",
    "grey": "#7f7f7f", "olive": "#bcbd22", "cyan": "#17becf", "yellow": "#ffd700", "navy": "#1f3b73",
    "teal": "#008080",
}  # fmt: skip


def color(node: yaml.Node, ctx: N.Ctx, where: str) -> str:
    """``#rgb``, ``#rrggbb`` or a basic colour name, as ``#rrggbb``."""
    text = N.text(node, ctx, where).strip().lower()
    if text in NAMED_COLORS:
        return NAMED_COLORS[text]
    digits = text[1:]
    if text.startswith("#") and len(digits) in (3, 6) and all(c in "0123456789abcdef" for c in digits):
        return "#" + ("".join(c * 2 for c in digits) if len(digits) == 3 else digits)
    raise ctx.error(node, where, f"expected a colour like '#3366cc' or one of {', '.join(sorted(NAMED_COLORS))}")


class _Reader:
    def __init__(self, ctx: N.Ctx, channels: dict[str, Channel]) -> None:
        self.ctx = ctx
        self.channels = channels
        self.joints: list[Joint] = []
        self.nodes: list[dict[str, yaml.Node]] = []
        self.wheres: list[str] = []
        self.marks: list[yaml.Node] = []  # each joint's node, where its errors point

    def channel(self, node: yaml.Node, where: str, kinds: tuple[str, ...], what: str) -> Channel:
        name = N.text(node, self.ctx, where)
        if name not in self.channels:
            from ..errors import suggestion

            raise self.ctx.error(node, where, f"no channel {name!r}{suggestion(name, list(self.channels))}")
        ch = self.channels[name]
        if ch.kind not in kinds:
            raise self.ctx.error(node, where, f"{name!r} is a {ch.kind} channel; {what}")
        return ch

    def value(self, node: yaml.Node, where: str) -> Value:
        if N.is_number(node):
            return N.number(node, self.ctx, where)
        return self.channel(node, where, ("scalar",), "expected a number or a scalar channel").name

    def values(self, node: yaml.Node, where: str, sizes: tuple[int, ...]) -> list[Value] | str:
        if isinstance(node, yaml.ScalarNode) and not N.is_number(node):
            ch = self.channel(node, where, ("vector", "path"), "expected a vector or path channel, or a list")
            if ch.dim not in sizes:
                raise self.ctx.error(node, where, f"vector channel {ch.name!r} has {ch.dim} components; "
                                     f"expected {' or '.join(map(str, sizes))}")  # fmt: skip
            return ch.name
        if N.is_number(node) and 1 in sizes:
            return [N.number(node, self.ctx, where)]
        items = N.sequence(node, self.ctx, where)
        if len(items) not in sizes:
            raise self.ctx.error(node, where, f"expected {' or '.join(map(str, sizes))} values, found {len(items)}")
        return [self.value(item, f"{where}[{i}]") for i, item in enumerate(items)]

    def read(self, node: yaml.Node, where: str, name: str, parent: int) -> None:
        m = N.mapping(node, self.ctx, where, JOINT_FIELDS)
        joint = Joint(name, parent)
        if "translate" in m:
            joint.translate = self.values(m["translate"], f"{where}.translate", (2, 3))
        if "scale" in m:
            joint.scale = self.values(m["scale"], f"{where}.scale", (1, 2, 3))
        if "rotate" in m:
            joint.rotate = self.rotate(m["rotate"], f"{where}.rotate")
        if "draw" in m:
            joint.shapes = self.shapes(m["draw"], f"{where}.draw")
        if "color" in m:
            joint.color = color(m["color"], self.ctx, f"{where}.color")
        elif parent >= 0:
            joint.color = self.joints[parent].color
        if "label" in m:
            joint.label = N.text(m["label"], self.ctx, f"{where}.label")
        self.joints.append(joint)
        self.nodes.append(m)
        self.wheres.append(where)
        self.marks.append(node)
        index = len(self.joints) - 1
        if "children" in m:
            for child, cnode in N.mapping(m["children"], self.ctx, f"{where}.children").items():
                N.check_name(m["children"], child, self.ctx, f"{where}.children.{child}", "joint")
                self.read(cnode, f"{where}.children.{child}", child, index)

    def rotate(self, node: yaml.Node, where: str) -> Rotate:
        if isinstance(node, yaml.MappingNode):
            m = N.mapping(node, self.ctx, where, ("euler", "order", "axis", "angle", "quat"))
            if "quat" in m:  # a constant orientation, as imported files give it
                try:
                    q, _ = quat_input(N.numbers(m["quat"], self.ctx, f"{where}.quat", 4))
                except ValueError as exc:
                    raise self.ctx.error(m["quat"], f"{where}.quat", str(exc)) from None
                return Rotate("quat", values=list(q))
            if "euler" in m:
                order = (
                    N.choice(m["order"], self.ctx, f"{where}.order", rot.EULER_ORDERS, "Euler order")
                    if "order" in m
                    else "ZYX"
                )
                vals = self.values(m["euler"], f"{where}.euler", (3,))
                assert isinstance(vals, list)
                return Rotate("euler", values=vals, order=order)
            if "axis" in m:
                if "angle" not in m:
                    raise self.ctx.error(node, where, "'axis' needs an 'angle'")
                vals = self.values(m["axis"], f"{where}.axis", (3,))
                assert isinstance(vals, list)
                angle = self.value(m["angle"], f"{where}.angle")
                if all(not isinstance(v, str) for v in [*vals, angle]):
                    try:  # the rule of axis-angle keys
                        axis_angle_input([float(v) for v in vals], float(angle))
                    except ValueError as exc:
                        raise self.ctx.error(m["axis"], f"{where}.axis", str(exc)) from None
                return Rotate("axis", values=vals, angle=angle)
            raise self.ctx.error(node, where, "a rotate mapping has 'euler' (and 'order'), 'axis' and 'angle', or "
                                 "'quat'")  # fmt: skip
        if N.is_number(node):
            return Rotate("angle", angle=N.number(node, self.ctx, where))
        ch = self.channel(node, where, ("scalar", "rotation", "path"), "expected an angle, a rotation channel or "
                          "a path")  # fmt: skip
        if ch.kind == "rotation":
            return Rotate("channel", channel=ch.name)
        if ch.kind == "path":
            if getattr(ch.curve, "orient", "none") == "none":
                raise self.ctx.error(node, where, f"path {ch.name!r} has no frame to turn a joint by: give it "
                                     "orient: tangent (or frenet, rmf)")  # fmt: skip
            if ch.dim == 2:
                return Rotate("angle", angle=f"{ch.name}.heading")
            return Rotate("channel", channel=f"{ch.name}.orientation")
        return Rotate("angle", angle=ch.name)

    def point(self, node: yaml.Node, where: str) -> np.ndarray:
        p = N.numbers(node, self.ctx, where)
        if len(p) not in (2, 3):
            raise self.ctx.error(node, where, f"a point has 2 or 3 coordinates, found {len(p)}")
        return np.array(p + [0.0] * (3 - len(p)))

    def polyline(self, node: yaml.Node, where: str) -> Shape:
        items = N.sequence(node, self.ctx, where)
        if len(items) < 2:
            raise self.ctx.error(node, where, "a polyline needs at least 2 points")
        return Shape("polyline", points=np.array([self.point(p, f"{where}[{i}]") for i, p in enumerate(items)]))

    def shapes(self, node: yaml.Node, where: str) -> list[Shape]:
        if isinstance(node, yaml.SequenceNode):
            first = node.value[0] if node.value else None
            if isinstance(first, yaml.SequenceNode) and first.value and N.is_number(first.value[0]):
                return [self.polyline(node, where)]
            return [s for i, item in enumerate(node.value) for s in self.shapes(item, f"{where}[{i}]")]
        m = N.mapping(node, self.ctx, where, ("line", "polyline", "box", "circle", "at", "faces", "fill"))
        at = self.point(m["at"], f"{where}.at") if "at" in m else np.zeros(3)
        kinds = [k for k in ("line", "polyline", "box", "circle") if k in m]
        if len(kinds) != 1:
            raise self.ctx.error(node, where, "a shape is a polyline, {line: [[x, y], [x, y]]}, {polyline: [...]}, "
                                 "{box: [w, h]} or {circle: r}")  # fmt: skip
        kind = kinds[0]
        fill = color(m["fill"], self.ctx, f"{where}.fill") if "fill" in m else None
        if kind == "polyline":
            shape = self.polyline(m["polyline"], f"{where}.polyline")
            if fill is not None and not np.array_equal(shape.points[0], shape.points[-1]):
                raise self.ctx.error(m["fill"], f"{where}.fill", "only a closed polyline is filled: end it on its "
                                     "first point")  # fmt: skip
            shape.fill = fill
            return [shape]
        if kind == "line" and fill is not None:
            raise self.ctx.error(m["fill"], f"{where}.fill", "a line is not filled; fill a box, a circle or a closed "
                                 "polyline")  # fmt: skip
        if kind == "line":
            shape = self.polyline(m["line"], f"{where}.line")
            if len(shape.points) != 2:
                raise self.ctx.error(m["line"], f"{where}.line", "a line has exactly 2 points")
            return [shape]
        if kind == "box":
            size = N.numbers(m["box"], self.ctx, f"{where}.box")
            if len(size) not in (2, 3) or min(size) < 0:
                raise self.ctx.error(m["box"], f"{where}.box", "a box is [w, h] or [w, h, d], none negative")
            faces = (
                N.choice(m["faces"], self.ctx, f"{where}.faces", ("shaded", "distinct"), "faces")
                if "faces" in m
                else "shaded"
            )
            return [Shape("box", size=np.array(size + [0.0] * (3 - len(size))), at=at, faces=faces, fill=fill)]
        r = N.number(m["circle"], self.ctx, f"{where}.circle")
        if r <= 0:
            raise self.ctx.error(m["circle"], f"{where}.circle", "a circle's radius must be positive")
        return [Shape("circle", radius=r, at=at, fill=fill)]


def parse_skeleton(node: yaml.Node, ctx: N.Ctx, channels: dict[str, Channel]) -> Skeleton:
    """The ``skeleton:`` section as a :class:`Skeleton` (2D unless something written makes it 3D)."""
    roots = N.mapping(node, ctx, "skeleton")
    if not roots:
        raise ctx.error(node, "skeleton", "a skeleton needs at least one joint")
    reader = _Reader(ctx, channels)
    for name, jnode in roots.items():
        N.check_name(node, name, ctx, f"skeleton.{name}", "joint")
        reader.read(jnode, f"skeleton.{name}", name, -1)
    first: dict[str, int] = {}
    for i, joint in enumerate(reader.joints):
        k = first.setdefault(joint.name, i)
        if k != i:
            mark = reader.marks[k].start_mark
            raise ctx.error(reader.marks[i], reader.wheres[i], f"two joints are called {joint.name!r}, this one and "
                            f"{reader.wheres[k]} at line {mark.line + 1}:{mark.column + 1}; joint names must be "
                            "unique")  # fmt: skip
    reasons = [r for j, m in zip(reader.joints, reader.nodes, strict=True) if (r := _why_3d(j, m, channels))]
    if reasons:
        _check_3d(reader, ctx, channels, reasons[0])
    return Skeleton(reader.joints, 3 if reasons else 2)


def _why_3d(j: Joint, m: dict[str, yaml.Node], channels: dict[str, Channel]) -> str:
    """Why joint ``j`` makes its skeleton 3D, from what is written (``""`` if it does not): a joint
    without ``translate`` or ``rotate`` says nothing about the dimension."""
    t = j.translate
    if "translate" in m and ((isinstance(t, str) and channels[t].dim == 3) or (not isinstance(t, str) and len(t) == 3)):
        return f"joint {j.name!r} has a 3-component translate"
    if j.rotate.kind == "channel":
        return f"joint {j.name!r} turns by the rotation channel {j.rotate.channel!r}"
    if j.rotate.kind in ("euler", "axis"):
        return f"joint {j.name!r} turns by {j.rotate.kind} angles"
    if j.rotate.kind == "quat":
        return f"joint {j.name!r} turns by a quaternion"
    if any(np.any(s.points[:, 2] != 0) or s.size[2] != 0 or s.at[2] != 0 for s in j.shapes):
        return f"joint {j.name!r} draws a shape with a z coordinate"
    return ""


def _check_3d(reader: _Reader, ctx: N.Ctx, channels: dict[str, Channel], reason: str) -> None:
    for joint, m, where in zip(reader.joints, reader.nodes, reader.wheres, strict=True):
        if joint.rotate.kind == "angle" and "rotate" in m:
            raise ctx.error(
                m["rotate"],
                f"{where}.rotate",
                f"a scalar angle rotates joints of a 2D skeleton; this skeleton is 3D ({reason}): use a rotation "
                "channel, {euler: [a, b, c]} or {axis: [x, y, z], angle: a}",
            )
        t = joint.translate
        if "translate" in m and (
            (isinstance(t, str) and channels[t].dim != 3) or (not isinstance(t, str) and len(t) != 3)
        ):
            raise ctx.error(m["translate"], f"{where}.translate",
                            f"this skeleton is 3D ({reason}): translate needs 3 components")  # fmt: skip


def parse_render(node: yaml.Node, ctx: N.Ctx, joints: list[str] | None) -> dict[str, Any]:
    """The ``render:`` section's defaults (size, background, view, camera, projection, ...)."""
    m = N.mapping(node, ctx, "render", RENDER_FIELDS)
    out: dict[str, Any] = {}
    if "size" in m:
        w, h = N.numbers(m["size"], ctx, "render.size", 2)
        if not (16 <= w <= 8000 and 16 <= h <= 8000) or w != int(w) or h != int(h):
            raise ctx.error(m["size"], "render.size", "size is [width, height], whole pixels from 16 to 8000")
        out["size"] = (int(w), int(h))
    if "background" in m:
        out["background"] = color(m["background"], ctx, "render.background")
    if "view" in m:
        v = N.numbers(m["view"], ctx, "render.view")
        if len(v) not in (4, 6) or any(v[i] >= v[i + 1] for i in range(0, len(v), 2)):
            raise ctx.error(m["view"], "render.view", "view is [xmin, xmax, ymin, ymax] (3D: and zmin, zmax)")
        out["view"] = v
    if "camera" in m:
        out["camera"] = tuple(N.numbers(m["camera"], ctx, "render.camera", 2))
    if "projection" in m:
        out["projection"] = N.choice(m["projection"], ctx, "render.projection", ("orthographic", "perspective"),
                                     "projection")  # fmt: skip
    if "line_width" in m:
        lw = N.number(m["line_width"], ctx, "render.line_width")
        if not 0 < lw <= 50:
            raise ctx.error(m["line_width"], "render.line_width", "line_width is in pixels, 0 to 50")
        out["line_width"] = lw
    if "trail" in m:
        out["trail"] = N.text(m["trail"], ctx, "render.trail")
        if joints is not None and out["trail"] not in joints:
            from ..errors import suggestion

            raise ctx.error(m["trail"], "render.trail", f"no joint {out['trail']!r}{suggestion(out['trail'], joints)}")
    if "paths" in m:
        out["paths"] = N.boolean(m["paths"], ctx, "render.paths")
    if "fps" in m:
        fps = N.number(m["fps"], ctx, "render.fps")
        if fps <= 0:
            raise ctx.error(m["fps"], "render.fps", "fps must be positive")
        out["fps"] = fps
    return out
