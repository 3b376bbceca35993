"""A clip's skeleton written as BVH (``animcli export CLIP -o OUT.bvh``).

Each joint's static translate is its OFFSET; a joint whose translate is animated (and every root)
gets position channels, written as the full position (they replace the OFFSET when read, as
Blender and bvhio read them). Rotations are written as intrinsic Euler angles in ``order`` (``ZXY``
by default, the CMU convention; ``keep`` keeps a BVH joint's own order), kept continuous from frame
to frame. Frames are at the clip's fps (or ``fps``) from its start; every number is written in its
shortest round-trip text, so reading back gives the same pose. A 2D skeleton lies in the XY plane.
Joint scale that is not 1 has no BVH form and is refused, naming the joint.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .. import rotations as rot
from ..clip import Clip
from ..errors import ClipError
from ..output.angle_columns import continuous_triples
from ..skeleton import Joint, _entries, rotation_quats

Array = NDArray[np.float64]


def _order_of(clip: Clip, j: Joint, order: str) -> str:
    if order != "keep":
        return order
    if j.rotate.kind == "channel":
        curve = clip.channels[j.rotate.channel].curve
        own = getattr(curve, "order", "ZXY")
        if own.isupper() and len(set(own)) == 3:
            return str(own)
    return "ZXY"


def write(clip: Clip, order: str = "ZXY", fps: float | None = None, up: str = "y", precision: int | None = 6) -> str:
    """The BVH text of ``clip``'s skeleton, every number with at most ``precision`` decimals (the
    fewest that give the value rounded so: ``20``, not ``19.999999999999996``; ``None``: the
    shortest exact round trip). BVH is y up: a z-up 3D clip is turned -90° about x at its roots
    (their OFFSET, positions and rotations), unless ``up="keep"``; a y-up clip is untouched."""
    from ..clip import Z_UP_TO_Y_UP, Z_UP_TO_Y_UP_Q
    from .gltf_export import needs_y_up

    sk = clip.skeleton
    if sk is None:
        raise ClipError("export to BVH needs a skeleton, and this clip has none", file=clip.source)
    if order != "keep" and (len(order) != 3 or set(order) != set("XYZ")):
        raise ClipError(f"--order is three axes of XYZ in upper case (intrinsic) or 'keep', found {order!r}",
                        file=clip.source)  # fmt: skip
    turn = needs_y_up(clip, up)

    def text(values: Array) -> list[str]:
        return _texts(values[None, :], precision)[0]

    rate = fps or clip.fps
    count = int(np.floor((clip.end - clip.start) * rate + 1e-9)) + 1
    t = clip.start + np.arange(count) / rate
    samples = clip.sample(t, list(sk.channels_used()))
    scale = np.pi / 180 if clip.units == "degrees" else 1.0
    children: dict[int, list[int]] = {}
    for i, j in enumerate(sk.joints):
        children.setdefault(j.parent, []).append(i)
    columns: list[Array] = []
    lines = ["HIERARCHY"]

    def joint(i: int, depth: int) -> None:
        """Joint ``i``'s header lines and columns (its children follow, then its closing brace)."""
        j = sk.joints[i]
        pad = "\t" * depth
        s = _entries(j.scale, samples, 3, 1.0)
        if not isinstance(j.scale, str) and len(j.scale) == 1:
            s = [s[0]] * 3
        if any(np.any(np.asarray(v) != 1.0) for v in s):
            raise ClipError(f"joint {j.name!r} has a scale other than 1, which BVH cannot write", file=clip.source)
        translate = [np.broadcast_to(np.asarray(v, dtype=np.float64), (count,)) for v in _entries(j.translate,
                     samples, 3, 0.0)]  # fmt: skip
        position = np.stack(translate, axis=1)
        animated = j.parent < 0 or bool(np.any(position != position[:1]))
        axes = _order_of(clip, j, order)
        q = rotation_quats(j.rotate, samples, count, scale)
        if j.parent < 0 and turn:
            position = position @ Z_UP_TO_Y_UP.T
            q = rot.quat_multiply(Z_UP_TO_Y_UP_Q, q)
        angles = np.rad2deg(continuous_triples(rot.euler_from_quat(q, axes), False))
        lines.append(f"{pad}{'ROOT' if j.parent < 0 else 'JOINT'} {j.name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}\tOFFSET " + " ".join(text(position[0])))
        names = [f"{a}position" for a in "XYZ"] if animated else []
        names += [f"{a}rotation" for a in axes]
        lines.append(f"{pad}\tCHANNELS {len(names)} " + " ".join(names))
        if animated:
            columns.extend(position.T)
        columns.extend(angles.T)
        if not children.get(i):
            tip = next((s.points[-1] for s in j.shapes if s.kind == "polyline" and len(s.points)), np.zeros(3))
            end = " ".join(text(np.asarray(tip, dtype=np.float64)))
            lines.extend([f"{pad}\tEnd Site", f"{pad}\t{{", f"{pad}\t\tOFFSET {end}", f"{pad}\t}}"])

    # depth first, with a stack of its own (a chain of 10⁴ joints is deeper than Python's recursion)
    stack: list[tuple[int, int]] = [(root, 0) for root in reversed(children.get(-1, []))]
    while stack:
        i, depth = stack.pop()
        if i < 0:  # the closing brace of a joint whose children are written
            lines.append("\t" * depth + "}")
            continue
        joint(i, depth)
        stack.append((-1, depth))
        stack.extend((c, depth + 1) for c in reversed(children.get(i, [])))
    table = np.stack(columns, axis=1)
    if not np.all(np.isfinite(table)):
        frame, column = (int(v[0]) for v in np.nonzero(~np.isfinite(table)))
        raise ClipError(f"cannot export: frame {frame} holds a value that is not finite (column {column + 1}), "
                        "which BVH cannot hold", file=clip.source)  # fmt: skip
    lines += ["MOTION", f"Frames: {count}", f"Frame Time: {1.0 / rate!r}"]
    lines += [" ".join(row) for row in _texts(table, precision)]
    return "\n".join(lines) + "\n"


def _texts(values: Array, precision: int | None) -> list[list[str]]:
    """Rows of numbers as text: rounded to ``precision`` decimals, each written in the fewest
    digits that give that rounded value (``20`` for ``19.999999999999996``; no ``-0``). ``repr`` a
    number: measured on a 20,000 × 96 table, 1.33 s against 2.29 s for numpy's ``astype(str)``."""
    rounded = (values if precision is None else np.round(values, precision)) + 0.0  # no negative zero
    out = []
    for row in rounded.tolist():
        words = [repr(v) for v in row]
        out.append([w[:-2] if w.endswith(".0") else w for w in words])
    return out
