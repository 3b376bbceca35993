"""The clip file (YAML format 1, or the same clip as JSON): the only module that knows the format.

``loads(text)`` returns a :class:`animcli.clip.Clip` or raises :class:`animcli.ClipError` —
nothing else, whatever the input. It is the ``yaml`` reader of ``animcli.formats``, where
``animcli.load(path)`` picks a reader for any file.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from typing import Any

import yaml

from ..clip import UP_AXES, Clip
from ..errors import ClipError, ClipWarning
from . import nodes as N
from .channels import ParsedChannel, RotationInfo, parse_channel

CHANNEL_LEVEL_FIELDS = ("interp", "keys", "extrapolate", "type", "order", "shortest", "ease", "points", "timing")
MAX_BYTES = 64 * 1024 * 1024  # a YAML or JSON clip's text (BVH and glTF files are read whole, however large)
TOP_FIELDS = ("animcli", "name", "fps", "units", "up", "start", "end", "channels", "skeleton", "render")


def loads(text: str | bytes, source: str = "<clip>") -> Clip:
    """Parse clip text (``str`` or UTF-8 ``bytes``)."""
    try:
        with N.collector_paused():
            return _loads(text, source)
    except ClipError:
        raise
    except (RecursionError, MemoryError):
        raise ClipError("document too deeply nested or too large", file=source) from None
    except Exception as exc:  # a bug, but the contract is ClipError only
        raise ClipError(f"could not read the clip ({type(exc).__name__}: {exc})", file=source) from None


def _looks_like_json(text: str) -> bool:
    """Whether ``text`` opens as a JSON object does (then the JSON parser reads it first)."""
    return text.lstrip(" \t\r\n\ufeff")[:1] == "{"


def _decode(text: str | bytes, source: str) -> str:
    if isinstance(text, str):
        return text
    if len(text) > MAX_BYTES:
        size = f"{len(text) / (1024 * 1024):.1f} MiB"
        raise ClipError(f"a YAML or JSON clip is at most {MAX_BYTES // (1024 * 1024)} MiB, and this one has "
                        f"{size} (BVH and glTF files of any size are read)", file=source)  # fmt: skip
    try:
        return text.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = text[: exc.start].count(b"\n") + 1
        col = exc.start - (text.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ClipError("not UTF-8 text", file=source, line=line, col=col) from None


HEADER = "# written by animcli from "
CAME_FROM = ", which came from "


def written_from(text: str) -> list[str]:
    """The sources a clip's first line says it was written from (``# written by animcli from A,
    which came from B``), or ``[]``."""
    if not text.startswith(HEADER):
        return []
    line = text[len(HEADER) :].split("\n", 1)[0].rstrip("\r")
    return [part for part in line.split(CAME_FROM) if part]


def _verbatim(text: str, root: yaml.Node, top: Mapping[str, yaml.Node], joints: list[str],
              render: Mapping[str, Any]) -> dict[str, str]:  # fmt: skip
    """The ``skeleton:`` and ``render:`` sections' own text, where it reads back to what was loaded
    (the same joints in order, the same render keys; a YAML clip's sections, not JSON's), so
    ``reduce`` and ``import`` write them as they were given."""
    out: dict[str, str] = {}
    if _looks_like_json(text) or not isinstance(root, yaml.MappingNode):
        return out
    for section in ("skeleton", "render"):
        if section not in top:
            continue
        key = N.key_node(root, section)
        start, end = key.start_mark.index, top[section].end_mark.index
        chunk = text[start:end].rstrip()
        if key.start_mark.column != 0 or not chunk.startswith(f"{section}:"):
            continue
        try:
            parsed = yaml.safe_load(chunk)
        except yaml.YAMLError:
            continue
        if not isinstance(parsed, dict) or list(parsed) != [section] or not isinstance(parsed[section], dict):
            continue
        if (section == "skeleton" and _joint_names(parsed[section]) == joints) or \
                (section == "render" and sorted(parsed[section]) == sorted(render)):  # fmt: skip
            out[section] = chunk  # the clip keeps it with a fingerprint of what it describes (Clip.verbatim)
    return out


def _joint_names(joints: Mapping[str, Any]) -> list[str]:
    """The joint names of a parsed ``skeleton:`` mapping, parents before children (as the loader orders them)."""
    out: list[str] = []
    stack = list(reversed(list(joints.items())))
    while stack:
        name, body = stack.pop()
        out.append(str(name))
        children = body.get("children") if isinstance(body, dict) else None
        if isinstance(children, dict):
            stack.extend(reversed(list(children.items())))
    return out


def _loads(raw: str | bytes, source: str) -> Clip:
    text = _decode(raw, source)
    if "\x00" in text:
        raise ClipError("not a text file (contains NUL bytes)", file=source)
    ctx = N.Ctx(source)
    root = None
    if _looks_like_json(text):
        from . import json_nodes  # only JSON clips pay for the json module

        root = json_nodes.compose(text)
    if root is None:
        root = N.compose(text, ctx)
    if root is None:
        raise ClipError("empty clip: expected a mapping with 'channels'", file=source, line=1, col=1)
    top = N.mapping(root, ctx, "", TOP_FIELDS)
    if "animcli" in top:
        version = N.number(top["animcli"], ctx, "animcli")
        if version != 1:
            raise ctx.error(top["animcli"], "animcli", f"format version {version:g} is not supported (this is 1)")
    name = N.text(top["name"], ctx, "name") if "name" in top else os.path.splitext(os.path.basename(source))[0]
    fps = 30.0
    if "fps" in top:
        fps = N.number(top["fps"], ctx, "fps")
        if fps <= 0:
            raise ctx.error(top["fps"], "fps", f"fps must be positive, found {fps:g}")
    units = N.choice(top["units"], ctx, "units", ("degrees", "radians"), "units") if "units" in top else "degrees"
    up = N.choice(top["up"], ctx, "up", UP_AXES, "up axis") if "up" in top else "z"
    scale = 3.141592653589793 / 180.0 if units == "degrees" else 1.0
    if "channels" not in top:
        raise ctx.error(root, "", "missing 'channels'")
    chan_nodes = N.mapping(top["channels"], ctx, "channels")
    if not chan_nodes:
        raise ctx.error(top["channels"], "channels", "no channels")
    warnings: list[ClipWarning] = []
    parsed: dict[str, ParsedChannel] = {}
    marks = ChannelMarks()
    for cname, cnode in chan_nodes.items():
        N.check_name(top["channels"], cname, ctx, f"channels.{cname}", "channel")
        if cname == "t":
            raise ctx.error(N.key_node(top["channels"], cname), "channels.t", "'t' is the name of the time column "
                            "in every table; give the channel another name")  # fmt: skip
        if cname in CHANNEL_LEVEL_FIELDS and not isinstance(cnode, yaml.MappingNode):
            raise ctx.error(cnode, f"channels.{cname}", f"{cname!r} is a channel's field, not a channel: indent it "
                            "under the channel's name (channels: {name: {" + cname + ": ...}})")  # fmt: skip
        parsed[cname] = parse_channel(cname, cnode, ctx, scale, warnings)
        marks.nodes[cname] = cnode
    first = min(float(p.channel.key_times[0]) for p in parsed.values())
    last = max(float(p.channel.key_times[-1]) for p in parsed.values())
    start = N.number(top["start"], ctx, "start") if "start" in top else first
    end = N.number(top["end"], ctx, "end") if "end" in top else last
    if ("start" in top or "end" in top) and not start <= end:  # start == end: one instant (a 1-frame take)
        node = top.get("end", top.get("start"))
        raise ctx.error(node, "end" if "end" in top else "start", f"start ({start:g}) must not be after end ({end:g})")
    if start > end:
        end = start
    channels = {k: p.channel for k, p in parsed.items()}
    skeleton = None
    render: dict[str, Any] = {}
    if "skeleton" in top or "render" in top:
        from .skeleton_node import parse_render, parse_skeleton

        if "skeleton" in top:
            skeleton = parse_skeleton(top["skeleton"], ctx, channels)
        if "render" in top:
            render = parse_render(top["render"], ctx, [j.name for j in skeleton.joints] if skeleton else None)
    clip = Clip(
        channels=channels,
        name=name,
        fps=fps,
        units=units,
        start=start,
        end=end,
        source=source,
        warnings=warnings,
        skeleton=skeleton,
        render=render,
        rotation_info={k: p.rotation for k, p in parsed.items() if p.rotation is not None},
        marks=marks,
        up=up,
        origins=written_from(text),
        verbatim=_verbatim(text, root, top, [j.name for j in skeleton.joints] if skeleton else [], render),
    )
    return clip


__all__ = ["RotationInfo", "loads"]


class ChannelMarks(Mapping[str, tuple[int, int]]):
    """Each channel's 1-based line and column in its file, read from its node only when asked
    (a JSON clip finds a node's position by walking the text, too slow to do for every channel
    on every load)."""

    def __init__(self) -> None:
        self.nodes: dict[str, yaml.Node] = {}

    def __getitem__(self, name: str) -> tuple[int, int]:
        mark = self.nodes[name].start_mark
        return mark.line + 1, mark.column + 1

    def __iter__(self) -> Iterator[str]:
        return iter(self.nodes)

    def __len__(self) -> int:
        return len(self.nodes)
