"""Drawing ``PlotData`` with matplotlib (imported here only, on the Agg canvas).

``draw(data, path, size)`` writes a PNG, SVG or PDF atomically and returns what it drew: each
curve's arrays, colour and the pixel positions of its points in the saved image, so tests can
check the picture against the data.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..curves.rotation_modes import ROTATION_MODE_TABLE
from ..curves.scalar_modes import SCALAR_MODE_TABLE
from ..errors import ClipError, UsageError
from .atomic import atomic_file
from .plot_data import PlotData

FORMATS = ("png", "svg", "pdf")
DPI = 100
PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f7f"]
COMPONENT_STYLES = ["-", "--", ":", "-."]
MODE_MARKERS = {**{n: m.marker for n, m in SCALAR_MODE_TABLE.items()},
                **{n: m.marker for n, m in ROTATION_MODE_TABLE.items()}}  # fmt: skip


@dataclass
class Drawn:
    """One drawn curve: data, colour (hex) and pixel positions ``(M, 2)`` (x right, y down)."""

    t: NDArray[np.float64]
    y: NDArray[np.float64]
    color: str
    pixels: NDArray[np.float64]


@dataclass
class PlotResult:
    """What ``draw`` drew: the picture's size and each curve's arrays, colour and pixels."""

    size: tuple[int, int]
    curves: dict[str, Drawn] = field(default_factory=dict)
    lines: dict[str, object] = field(default_factory=dict, repr=False)  # the Line2D of each curve


def plot_format(path: str, given: str | None = None) -> str:
    """The output format: ``given`` (``--format``), else the extension; ``UsageError`` when neither
    tells (standard output, ``-``, needs ``--format``)."""
    if given is not None:
        return given
    if path == "-":
        raise UsageError("plotting to standard output (-o -) needs --format png, svg or pdf")
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if ext not in FORMATS:
        raise UsageError(f"cannot tell the plot format from {path!r}: use .png, .svg or .pdf")
    return ext


def default_size(data: PlotData) -> tuple[int, int]:
    """1000 pixels wide, 190 a panel (and 380 for sphere paths)."""
    rows = max(1, len(data.panels))
    height = 170 + 190 * rows + (380 if data.spheres or data.routes else 0)
    return 1000, min(height, 4000)


def draw(data: PlotData, path: str, size: tuple[int, int] | None = None, fmt: str | None = None) -> PlotResult:
    """Draw ``data`` with matplotlib into ``path`` (PNG, SVG or PDF, atomically; ``-``: standard
    output in ``fmt``) at ``size`` pixels."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fmt = plot_format(path, fmt)
    width, height = size or default_size(data)
    with plt.rc_context({"font.size": 10, "axes.titlesize": 11, "legend.fontsize": 8, "svg.fonttype": "none",
                         "axes.spines.top": False, "axes.spines.right": False}):  # fmt: skip
        fig = plt.figure(figsize=(width / DPI, height / DPI), dpi=DPI, layout="constrained")
        try:
            try:
                result = _draw(fig, data, width, height)
                fig.canvas.draw()
                _record_pixels(fig, result, height)
            except (ValueError, OverflowError) as exc:  # matplotlib on values near the float limits
                raise ClipError(f"cannot lay out axes for these values ({exc})", file=data.source) from None
            if path == "-":
                import io
                import sys

                buffer = io.BytesIO()  # whole, so a failure writes nothing to the pipe
                fig.savefig(buffer, format=fmt, dpi=DPI)
                sys.stdout.buffer.write(buffer.getvalue())
                sys.stdout.buffer.flush()
            else:
                with atomic_file(path, "wb") as fh:
                    fig.savefig(fh, format=fmt, dpi=DPI)
        finally:
            plt.close(fig)
    return result


def _draw(fig, data: PlotData, width: int, height: int) -> PlotResult:  # type: ignore[no-untyped-def]
    result = PlotResult((width, height))
    fig.suptitle(data.title or "animcli", fontsize=13)
    n_sphere = len(data.spheres) + len(data.routes)
    if n_sphere:
        top, bottom = fig.subfigures(2, 1, height_ratios=[max(1, len(data.panels)) * 190, 380])
    else:
        top, bottom = fig, None
    if data.panels:
        axes = top.subplots(len(data.panels), 1, sharex=True, squeeze=False)[:, 0]
        modes = _modes(data)
        for ax, panel in zip(axes, data.panels, strict=True):
            _draw_panel(ax, panel, modes, result)
        axes[-1].set_xlabel("time (s)")
    if bottom is not None:
        column = 0
        for name, paths in data.spheres.items():
            column += 1
            ax = bottom.add_subplot(1, n_sphere, column, projection="3d")
            _draw_sphere(ax, name, paths, _modes(data), result)
        for route in data.routes.values():
            column += 1
            ax = bottom.add_subplot(1, n_sphere, column, **({"projection": "3d"} if route.dim == 3 else {}))
            _draw_route(ax, route, result)
    return result


def _draw_route(ax, route, result: PlotResult) -> None:  # type: ignore[no-untyped-def]
    """A path's route: the curve, its points (squares) and the traveller at equal time steps (dots)."""
    c, p, k = route.curve, route.points, route.ticks
    labels = ("x", "y", "z (up)")
    if route.dim == 3 and route.up == "y":  # the clip's y drawn vertical, as render draws it: (x, -z, y)
        c, p, k = (np.stack((a[:, 0], -a[:, 2], a[:, 1]), axis=1) for a in (c, p, k))
        labels = ("x", "-z", "y (up)")
    if route.dim == 3:
        ax.plot(c[:, 0], c[:, 1], c[:, 2], color=PALETTE[0], lw=1.8, label=route.label)
        ax.scatter(p[:, 0], p[:, 1], p[:, 2], marker="s", color="black", s=18, depthshade=False, label="points")
        ax.scatter(k[:, 0], k[:, 1], k[:, 2], color=PALETTE[1], s=10, depthshade=False, label="equal time steps")
        ax.set_zlabel(labels[2])
        ax.set_box_aspect((1, 1, 1))
    else:
        ax.plot(c[:, 0], c[:, 1], color=PALETTE[0], lw=1.8, label=route.label)
        ax.plot(p[:, 0], p[:, 1], "s", color="black", ms=5, mfc="white", label="points")
        ax.plot(k[:, 0], k[:, 1], "o", color=PALETTE[1], ms=3.5, label="equal time steps")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.25)
    ax.set_title(f"{route.label}: route", fontsize=10)
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1] if route.dim == 3 else "y")
    ax.legend(loc="upper left", fontsize=7, frameon=False)
    result.curves[f"route {route.label}"] = Drawn(np.arange(len(c), dtype=float), c, PALETTE[0], np.empty((0, 2)))


def _modes(data: PlotData) -> list[str]:
    """The compared modes in the order given (their colours and legend order)."""
    found = {c.group for p in data.panels for c in p.curves if c.group}
    found |= {s.group for paths in data.spheres.values() for s in paths if s.group}
    return [m for m in data.compare if m in found] + sorted(found - set(data.compare))


def _draw_panel(ax, panel, modes: list[str], result: PlotResult) -> None:  # type: ignore[no-untyped-def]
    ax.set_title(panel.title, loc="left")
    ax.set_ylabel(panel.ylabel)
    ax.grid(True, alpha=0.25)
    for k, curve in enumerate(panel.curves):
        if curve.group:
            color = PALETTE[modes.index(curve.group) % len(PALETTE)]
            style = COMPONENT_STYLES[curve.component % len(COMPONENT_STYLES)]
        else:
            color = PALETTE[k % len(PALETTE)]
            style = "-"
        if curve.inside is not None and not np.all(curve.inside):
            # the extrapolated part, dashed, without a legend entry
            edge = np.convolve(curve.inside.astype(float), [1, 1, 1], mode="same") > 0
            outside = np.where(edge | ~curve.inside, curve.y, np.nan)
            ax.plot(curve.t, outside, "--", color=color, lw=1.2, alpha=0.8)
            y = np.where(curve.inside, curve.y, np.nan)
        else:
            y = curve.y
        (line,) = ax.plot(curve.t, y, style, color=color, lw=1.6, label=curve.label)
        line.set_gid("curve-" + re.sub(r"[^A-Za-z0-9_.-]+", "_", curve.label))  # a valid SVG id
        result.curves[curve.label] = Drawn(curve.t, curve.y, color, np.empty((0, 2)))
        result.lines[curve.label] = line
    compared = any(c.group for c in panel.curves)
    if panel.keys is not None:
        keys = panel.keys
        # one line of markers per mode and component, not one per key: a take keyed on every frame
        # has 30,000 keys, and an artist each cost minutes and a gigabyte. Under --compare several
        # modes are drawn through the same keys: the markers are plain keys, not the channel's own mode.
        kinds = np.array([""] * len(keys.modes)) if compared else np.asarray(keys.modes, dtype=object)
        for kind in dict.fromkeys(kinds.tolist()):
            at = kinds == kind
            for c in range(keys.y.shape[1]):
                label = ("keys" if compared else f"key ({kind})") if c == 0 else None
                ax.plot(keys.t[at], keys.y[at, c], MODE_MARKERS.get(kind, "o"), linestyle="none", color="black",
                        ms=5, mfc="white", mew=1.2, label=label, zorder=5)  # fmt: skip
    handles, labels = ax.get_legend_handles_labels()
    if any(c.group for c in panel.curves):
        handles, labels = _comparison_legend(ax, panel, modes, handles, labels)
    if len(handles) > 1:
        ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)


def _comparison_legend(ax, panel, modes, handles, labels):  # type: ignore[no-untyped-def]
    """One entry per mode (colour) and per component (line style), not one per curve."""
    from matplotlib.lines import Line2D

    out_h, out_l = [], []
    for mode in [m for m in modes if any(c.group == m for c in panel.curves)]:
        out_h.append(Line2D([], [], color=PALETTE[modes.index(mode) % len(PALETTE)], lw=2))
        out_l.append(mode)
    components = sorted({c.component for c in panel.curves})
    if len(components) > 1:
        for c in components:
            name = next(cv.label.split(" [")[0] for cv in panel.curves if cv.component == c)
            out_h.append(Line2D([], [], color="#555555", ls=COMPONENT_STYLES[c % len(COMPONENT_STYLES)]))
            out_l.append(name)
    keep = [(h, lab) for h, lab in zip(handles, labels, strict=True) if lab == "keys" or lab.startswith("key (")]
    return out_h + [h for h, _ in keep], out_l + [lab for _, lab in keep]


def _draw_sphere(ax, name: str, paths, modes: list[str], result: PlotResult) -> None:  # type: ignore[no-untyped-def]
    lo, hi = sphere_view(paths)
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 73), np.linspace(0, np.pi, 37))
    sx, sy, sz = np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)
    # only the part of the sphere inside the view (3D axes do not clip)
    out = (sx < lo[0]) | (sx > hi[0]) | (sy < lo[1]) | (sy > hi[1]) | (sz < lo[2]) | (sz > hi[2])
    sx, sy, sz = (np.where(out, np.nan, a) for a in (sx, sy, sz))
    ax.plot_wireframe(sx, sy, sz, color="#cccccc", lw=0.4, rstride=3, cstride=3)
    for k, path in enumerate(paths):
        color = PALETTE[(modes.index(path.group) if path.group else k) % len(PALETTE)]
        p = path.points
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color=color, lw=1.8, label=path.label)
        ax.scatter(path.keys[:, 0], path.keys[:, 1], path.keys[:, 2], color="black", s=14, depthshade=False)
        result.curves[f"sphere {path.label}"] = Drawn(np.arange(len(p), dtype=float), p, color, np.empty((0, 2)))
    ax.set_title(f"{name}: path of R·x̂", fontsize=10)
    ax.set_box_aspect((1, 1, 1))
    for setter, a, b in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), lo, hi, strict=True):
        setter(a, b)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    if len(paths) > 1:
        ax.legend(loc="upper left", fontsize=7, frameon=False)


def sphere_view(paths) -> tuple[NDArray[np.float64], NDArray[np.float64]]:  # type: ignore[no-untyped-def]
    """Equal-sided view bounds ``(lo, hi)`` (3,) around the drawn paths and keys, with a margin,
    never beyond the unit sphere's box."""
    pts = np.concatenate([np.concatenate((p.points, p.keys)) for p in paths])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if not len(pts):
        return -np.ones(3), np.ones(3)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    half = max(float(np.max(hi - lo)) / 2 * 1.15, 0.15)
    mid = np.clip(0.5 * (lo + hi), -1 + half, 1 - half) if half < 1 else np.zeros(3)
    half = min(half, 1.0)
    return mid - half, mid + half


def _record_pixels(fig, result: PlotResult, height: int) -> None:  # type: ignore[no-untyped-def]
    for label, line in result.lines.items():
        drawn = result.curves[label]
        xy = line.axes.transData.transform(np.column_stack((drawn.t, drawn.y)))  # type: ignore[attr-defined]
        drawn.pixels = np.column_stack((xy[:, 0], height - xy[:, 1]))
    result.lines.clear()
