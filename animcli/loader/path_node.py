"""Reading a ``type: path`` channel: points, the curve through them, its timing and its frame."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import yaml

from ..clip import Channel
from ..curves.path import AXES, PATH_INTERPS, PATH_ORIENTS, PathChannel
from ..curves.scalar import ScalarChannel
from ..errors import ClipWarning
from . import nodes as N

if TYPE_CHECKING:
    from .channels import ParsedChannel

PATH_FIELDS = ("type", "points", "interp", "alpha", "closed", "timing", "orient", "forward", "up")
POINT_FIELDS = ("at", "in", "out")
NEAR_UP = 1.0  # degrees: a tangent this close to up is warned about


def parse_path(name: str, node: yaml.Node, ctx: N.Ctx, angle_scale: float,
               warnings: list[ClipWarning]) -> ParsedChannel:  # fmt: skip
    """The path channel ``name`` from its mapping node, checked with locations."""
    from .channels import ParsedChannel, parse_channel

    where = f"channels.{name}"
    m = N.mapping(node, ctx, where, PATH_FIELDS)
    if "points" not in m:
        raise ctx.error(node, where, "a path needs 'points'")
    if "timing" not in m:
        raise ctx.error(node, where, "a path needs 'timing' (a scalar channel: [t, u] keys, u the fraction of the "
                        "length travelled)")  # fmt: skip
    interp = N.choice(m["interp"], ctx, f"{where}.interp", PATH_INTERPS, "path interpolation") \
        if "interp" in m else "catmull-rom"  # fmt: skip
    points, ins, outs = _points(m["points"], ctx, f"{where}.points", interp)
    alpha = 0.5
    if "alpha" in m:
        alpha = N.number(m["alpha"], ctx, f"{where}.alpha")
        if not 0 <= alpha <= 1:
            raise ctx.error(m["alpha"], f"{where}.alpha", "alpha is 0 (uniform), 0.5 (centripetal) or 1 (chordal), "
                            "or between")  # fmt: skip
        if interp != "catmull-rom":
            raise ctx.error(m["alpha"], f"{where}.alpha", "'alpha' applies to catmull-rom paths only")
    closed = N.boolean(m["closed"], ctx, f"{where}.closed") if "closed" in m else False
    orient = N.choice(m["orient"], ctx, f"{where}.orient", PATH_ORIENTS, "orient") if "orient" in m else "none"
    forward = N.choice(m["forward"], ctx, f"{where}.forward", tuple(AXES), "axis") if "forward" in m else "x"
    up = N.numbers(m["up"], ctx, f"{where}.up", 3) if "up" in m else [0.0, 0.0, 1.0]
    if points.shape[1] == 2 and forward in ("z", "-z"):
        raise ctx.error(m["forward"], f"{where}.forward", "a 2D path turns about z: forward is x, y, -x or -y")
    timing, units = _timing(name, m["timing"], ctx, f"{where}.timing", angle_scale, warnings, parse_channel)
    try:
        path = PathChannel(points, timing, interp, closed, alpha, (ins, outs) if interp == "bezier" else None,
                           units, orient, forward, up)  # fmt: skip
    except ValueError as exc:
        at = m["up"] if "up" in str(exc) and "up" in m else m["points"]
        raise ctx.error(at, f"{where}.up" if at is m.get("up") else f"{where}.points", str(exc)) from None
    _warn(path, m, ctx, where, warnings)
    return ParsedChannel(Channel(name, "path", path, path.dim, timing.times, list(timing.modes)))  # type: ignore[arg-type]


def _points(node: yaml.Node, ctx: N.Ctx, where: str, interp: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points ``(K, D)`` and, for bezier, their ``in``/``out`` handle offsets (default: smooth)."""
    items = N.sequence(node, ctx, where)
    if len(items) < 2:
        raise ctx.error(node, where, "a path needs at least 2 points")
    pts: list[list[float]] = []
    handles: list[dict[str, list[float]]] = []
    for i, item in enumerate(items):
        w = f"{where}[{i}]"
        if isinstance(item, yaml.MappingNode):
            pm = N.mapping(item, ctx, w, POINT_FIELDS)
            if "at" not in pm:
                raise ctx.error(item, w, "a point written as a mapping needs 'at: [x, y(, z)]'")
            if interp != "bezier" and ("in" in pm or "out" in pm):
                side = "in" if "in" in pm else "out"
                raise ctx.error(pm[side], f"{w}.{side}", f"'{side}' handles belong to bezier paths (interp: bezier)")
            p = N.numbers(pm["at"], ctx, f"{w}.at")
            h = {}
            for side in ("in", "out"):
                if side in pm:
                    h[side] = N.numbers(pm[side], ctx, f"{w}.{side}", len(p))
            handles.append(h)
        else:
            p = N.numbers(item, ctx, w)
            handles.append({})
        if len(p) not in (2, 3):
            raise ctx.error(item, w, f"a point has 2 or 3 coordinates, found {len(p)}")
        if pts and len(p) != len(pts[0]):
            raise ctx.error(item, w, f"every point of a path has the same number of coordinates ({len(pts[0])})")
        pts.append(p)
    points = np.array(pts, dtype=np.float64)
    from ..curves.path import default_handles

    with np.errstate(all="ignore"):  # overflowing points are refused by the path itself
        ins, outs = default_handles(points, False)
    for i, h in enumerate(handles):
        if "in" in h:
            ins[i] = h["in"]
        if "out" in h:
            outs[i] = h["out"]
    return points, ins, outs


def _timing(name: str, node: yaml.Node, ctx: N.Ctx, where: str, angle_scale: float, warnings: list[ClipWarning],
            parse_channel) -> tuple[ScalarChannel, str]:  # type: ignore[no-untyped-def]  # fmt: skip
    """The timing channel (any scalar channel definition) and its units (fraction or length)."""
    m = N.mapping(node, ctx, where)
    units = N.choice(m["units"], ctx, f"{where}.units", ("fraction", "length"), "timing units") \
        if "units" in m else "fraction"  # fmt: skip
    inner = yaml.MappingNode(node.tag, [(k, v) for k, v in node.value if not (isinstance(k, yaml.ScalarNode)
                             and k.value == "units")], node.start_mark, node.end_mark)  # type: ignore[attr-defined]  # fmt: skip
    if "type" in m and N.text(m["type"], ctx, f"{where}.type") != "scalar":
        raise ctx.error(m["type"], f"{where}.type", "a path's timing is a scalar channel")
    parsed = parse_channel(f"{name}.timing", inner, ctx, angle_scale, warnings)
    ch = parsed.channel
    if ch.kind != "scalar":
        raise ctx.error(node, where, f"a path's timing is a scalar channel (one number per key), not a {ch.kind} one")
    return ch.curve, units


def _warn(path: PathChannel, m: dict[str, yaml.Node], ctx: N.Ctx, where: str, warnings: list[ClipWarning]) -> None:
    node = m.get("orient", m["points"])
    mark = (node.start_mark.line + 1, node.start_mark.column + 1)
    if path.dim == 3 and path.orient == "tangent":
        closest, at = closest_to_up(path)
        if closest < NEAR_UP:
            warnings.append(ClipWarning(f"the tangent passes within {closest:.3g} degrees of up at s={at:.6g} "
                                        "(distance along the path): the frame spins fast about it there; "
                                        "orient: rmf does not", ctx.file, *mark, f"{where}.orient",
                                        "tangent-near-up"))  # fmt: skip
    if path.dim == 3 and path.orient == "frenet":
        straight = path.straight_fraction()
        if straight > 0:
            warnings.append(ClipWarning(f"the path is straight over {100 * straight:.3g}% of its length, where a "
                                        "Frenet frame is undefined: it is carried over from the last defined one",
                                        ctx.file, *mark, f"{where}.orient", "frenet-undefined"))  # fmt: skip


def closest_to_up(path: PathChannel, count: int = 4001) -> tuple[float, float]:
    """The smallest angle (degrees) between the tangent and the ``up`` line, and its distance along the path."""
    s = np.linspace(0, path.length, count)
    d = path.at_distance(s, 1)
    tan = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-300)
    angle = np.degrees(np.arccos(np.clip(np.abs(tan @ path.up), 0.0, 1.0)))
    i = int(np.argmin(angle))
    return float(angle[i]), float(s[i])
