"""Reading YAML into located nodes, and typed accessors that report where a value was wrong.

The text is composed (not constructed) with PyYAML's safe loader, the C one when libyaml is
present, so every node keeps its start mark. Only the standard tags are accepted; alias
expansion and nesting depth are bounded so a hostile file fails fast with a clear error.
"""

from __future__ import annotations

import contextlib
import gc
import math
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import yaml

from ..clip import NAME_RE
from ..errors import ClipError, unknown

if TYPE_CHECKING:
    from . import numeric_runs as R

_Base: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
MIN_TEXT = 4096  # characters: a shorter clip is read node by node (fast anyway), and never imports .numeric_runs

MAX_NODES = 2_000_000  # nodes after alias expansion
MAX_DEPTH = 64
TAG = "tag:yaml.org,2002:"
STANDARD_TAGS = {TAG + t for t in ("str", "int", "float", "bool", "null", "seq", "map", "timestamp", "binary")}
_NULLS = {"", "~", "null", "Null", "NULL"}
_NUMBER_TAGS = {TAG + "int", TAG + "float"}
_STR_TAG = TAG + "str"
_BOOLS = {v for w in ("yes", "no", "true", "false", "on", "off") for v in (w, w.capitalize(), w.upper())}


class _Loader(_Base):  # type: ignore[misc, valid-type]
    """The safe loader with a lean resolver: plain scalars are null, bool or text; numbers are
    read by ``number`` (PyYAML's regular-expression resolver dominated load time)."""

    def resolve(self, kind, value, implicit):  # type: ignore[no-untyped-def]
        if kind is yaml.ScalarNode:
            if implicit[0]:
                if value in _NULLS:
                    return TAG + "null"
                if value in _BOOLS:
                    return TAG + "bool"
            return TAG + "str"
        return TAG + ("seq" if kind is yaml.SequenceNode else "map")


class Ctx:
    """Where the document came from; makes errors that point."""

    __slots__ = ("file",)

    def __init__(self, file: str) -> None:
        self.file = file

    def error(self, node: yaml.Node | None, where: str, message: str) -> ClipError:
        """A :class:`ClipError` at ``node``'s line and column."""
        line = col = None
        if node is not None:
            line, col = node.start_mark.line + 1, node.start_mark.column + 1
        return ClipError(message, file=self.file, line=line, col=col, where=where)


@contextlib.contextmanager
def collector_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector: building many small objects (nodes, keys) triggers it
    over and over, which made large clips load several times slower; they hold no cycles."""
    was_on = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_on:
            gc.enable()


def compose(text: str, ctx: Ctx) -> yaml.Node | None:
    """The document's root node (``None`` for an empty document).

    Nodes are built here from libyaml's event stream rather than by PyYAML's composer: that
    is several times faster for large clips, and it checks tags and nesting depth as it goes.
    Long lists of numbers and long runs of key lines of one shape are read as arrays first
    (:mod:`.numeric_runs`); when their placeholders do not all land where the lists stood, the
    original text is composed instead, so the result is always what YAML reads.
    """
    tokens = None
    if len(text) >= MIN_TEXT:
        from . import numeric_runs

        fast, tokens = numeric_runs.substitute(text, _compose_line)
    if tokens:
        try:
            placed = _compose_text(fast, ctx, tokens)
        except ClipError:
            placed = None
        if placed is not None:
            return placed
    return _compose_text(text, ctx, None)


def _compose_line(line: str) -> yaml.Node | None:
    """The one item of a block sequence written on one line (``None`` when it is not one)."""
    try:
        root = _compose_text(line, Ctx("<line>"), None)
    except ClipError:
        return None
    if isinstance(root, yaml.SequenceNode) and not root.flow_style and len(root.value) == 1:
        return root.value[0]  # type: ignore[no-any-return]
    return None


def _syntax_hint(problem: str, text: str, line: int | None) -> str:
    """A hint for YAML's messages that usually mean a tab or a slip in indentation."""
    row = text.splitlines()[line - 1] if line and line <= len(text.splitlines()) else ""
    if "\t" in row[: len(row) - len(row.lstrip())] or ("cannot start any token" in problem and "\t" in row):
        return " (a tab: YAML indents with spaces only)"
    if (
        "mapping values are not allowed" in problem
        or "did not find expected key" in problem
        or "expected <block end>" in problem
    ):
        return " (check the indentation of this line against the one above)"
    return ""


def _compose_text(text: str, ctx: Ctx, tokens: dict[str, R.Block | R.Run] | None) -> yaml.Node | None:
    """The root node of ``text``; with ``tokens``, ``None`` when a placeholder is out of place."""
    try:
        root, aliased, placed = _compose_events(_Loader(text), ctx, tokens)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        if "nesting depth" in problem:  # libyaml's limit on nested lists and mappings
            problem = f"nested too deep (a clip nests lists and mappings at most {MAX_DEPTH} levels)"
        line = mark.line + 1 if mark else None
        col = mark.column + 1 if mark else None
        raise ClipError(f"YAML syntax: {problem}{_syntax_hint(problem, text, line)}", file=ctx.file, line=line,
                        col=col) from None  # fmt: skip
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        col = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        raise ClipError(f"character {exc.character!r} is not allowed in YAML", file=ctx.file, line=line,
                        col=col) from None  # fmt: skip
    except yaml.YAMLError as exc:
        raise ClipError("YAML: " + " ".join(str(exc).split()), file=ctx.file) from None
    if not placed:
        return None
    if root is not None and aliased:
        _check_size(root, ctx)
    return root


def _compose_events(
    loader: Any, ctx: Ctx, tokens: dict[str, R.Block | R.Run] | None
) -> tuple[yaml.Node | None, bool, bool]:
    events = yaml.events
    scalar, alias = events.ScalarEvent, events.AliasEvent
    seq_start, map_start = events.SequenceStartEvent, events.MappingStartEvent
    seq_end, map_end = events.SequenceEndEvent, events.MappingEndEvent
    scalar_node, seq_node, map_node = yaml.ScalarNode, yaml.SequenceNode, yaml.MappingNode
    check_event, get_event, resolve = loader.check_event, loader.get_event, loader.resolve
    str_tag, seq_tag, map_tag = TAG + "str", TAG + "seq", TAG + "map"
    anchors: dict[str, yaml.Node] = {}
    # the collections being built: [node, is a sequence, pending mapping key]
    stack: list[list[Any]] = []
    root: yaml.Node | None = None
    documents = 0
    aliased = False
    seen: set[str] = set()
    misplaced = False
    spliced: set[int] = set()
    if tokens:
        from . import numeric_runs as R
    try:
        while check_event():
            ev = get_event()
            kind = type(ev)
            if kind is scalar:
                tag = ev.tag
                if tag is None or tag == "!":
                    tag = resolve(scalar_node, ev.value, ev.implicit)
                if tokens and not ev.style and ev.value in tokens and tag == str_tag:
                    node, misplaced = _placeholder(ev, tokens, seen, stack, misplaced)
                    if type(node) is R.RowsNode:
                        spliced.add(id(stack[-1][0]))
                else:
                    node = scalar_node(tag, ev.value, ev.start_mark, ev.end_mark, style=ev.style)
                if tag is not str_tag and tag not in STANDARD_TAGS:
                    raise ctx.error(node, "", f"tag {tag!r} is not allowed (plain YAML only)")
            elif kind is seq_end or kind is map_end:
                done = stack.pop()[0]
                done.end_mark = ev.end_mark
                if spliced and id(done) in spliced:
                    R.splice(done)
                if not stack:
                    root = done
                continue
            elif kind is seq_start or kind is map_start:
                tag = ev.tag
                if tag is None or tag == "!":
                    tag = seq_tag if kind is seq_start else map_tag
                cls = seq_node if kind is seq_start else map_node
                node = cls(tag, [], ev.start_mark, None, flow_style=ev.flow_style)
                if tag not in STANDARD_TAGS:
                    raise ctx.error(node, "", f"tag {tag!r} is not allowed (plain YAML only)")
            elif kind is alias:
                if ev.anchor not in anchors:
                    raise ClipError(f"alias *{ev.anchor} names no anchor", file=ctx.file,
                                    line=ev.start_mark.line + 1, col=ev.start_mark.column + 1)  # fmt: skip
                aliased = True
                node = anchors[ev.anchor]
            else:
                if kind is events.DocumentStartEvent:
                    documents += 1
                    if documents > 1:
                        raise ClipError("expected one YAML document, found more", file=ctx.file,
                                        line=ev.start_mark.line + 1, col=ev.start_mark.column + 1)  # fmt: skip
                continue
            if kind is not alias and ev.anchor is not None:
                anchors[ev.anchor] = node
            # place the node: a sequence item, a mapping key, or the value of the pending key
            if stack:
                frame = stack[-1]
                if frame[1]:
                    frame[0].value.append(node)
                elif frame[2] is None:
                    frame[2] = node
                else:
                    frame[0].value.append((frame[2], node))
                    frame[2] = None
            else:
                root = node
            if kind is seq_start or kind is map_start:
                if len(stack) >= MAX_DEPTH:
                    raise ctx.error(node, "", f"nesting deeper than {MAX_DEPTH} levels")
                stack.append([node, kind is seq_start, None])
    finally:
        loader.dispose()
    placed = not tokens or (not misplaced and len(seen) == len(tokens))
    return root, aliased, placed


def _placeholder(ev: Any, tokens: dict[str, R.Block | R.Run], seen: set[str], stack: list[list[Any]],
                 misplaced: bool) -> tuple[yaml.Node, bool]:  # fmt: skip
    """The node a placeholder scalar stands for, and whether any placeholder so far is out of
    place: a block anywhere a value goes (not a mapping key), a run only as a block sequence's
    entry, each exactly once."""
    from . import numeric_runs as R

    value = ev.value
    misplaced = misplaced or value in seen
    seen.add(value)
    stands_for = tokens[value]
    frame = stack[-1] if stack else None
    if isinstance(stands_for, R.Block):
        if frame is not None and not frame[1] and frame[2] is None:
            misplaced = True  # a mapping key
        return R.NumbersNode.of_block(stands_for, ev.start_mark, ev.end_mark), misplaced
    if frame is None or not frame[1] or frame[0].flow_style:
        misplaced = True
    return R.RowsNode(stands_for, ev.start_mark), misplaced


def _check_size(root: yaml.Node, ctx: Ctx) -> None:
    """Refuse documents whose aliases expand to more than ``MAX_NODES`` nodes ("billion laughs"),
    counted without expanding: each distinct node's expanded size is computed once."""
    size: dict[int, int] = {}
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if key in size:
            continue
        children = _children(node)
        if done or not children:
            total = 1 + sum(size.get(id(c), 1) for c in children)
            size[key] = total
            if total > MAX_NODES:
                raise ctx.error(node, "", f"document expands to more than {MAX_NODES:,} nodes (an alias bomb?)")
            continue
        stack.append((node, True))
        stack.extend((c, False) for c in children if id(c) not in size)


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def join(where: str, key: str) -> str:
    """``where.name``: a place inside the document."""
    return f"{where}.{key}" if where else key


# --- typed accessors -------------------------------------------------------------------------


def is_null(node: yaml.Node) -> bool:
    """Whether the node is YAML's null."""
    return isinstance(node, yaml.ScalarNode) and node.tag.endswith(":null")


def mapping(node: yaml.Node, ctx: Ctx, where: str, allowed: tuple[str, ...] | None = None) -> dict[str, yaml.Node]:
    """A mapping with string keys; unknown keys refused with a suggestion."""
    if not isinstance(node, yaml.MappingNode):
        raise ctx.error(node, where, f"expected a mapping, found {describe(node)}")
    out: dict[str, yaml.Node] = {}
    keys: dict[str, yaml.Node] = {}
    for k, v in node.value:
        if not isinstance(k, yaml.ScalarNode):
            raise ctx.error(k, where, "mapping keys must be plain names")
        name = str(k.value)
        if name in out:
            raise ctx.error(k, join(where, name), f"duplicate key {name!r}")
        if allowed is not None and name not in allowed:
            raise ctx.error(
                k, join(where, name), f"unknown key {name!r}{unknown(name, allowed)}{_indent_hint(name, where)}"
            )
        out[name] = v
        keys[name] = k
    return out


def _indent_hint(name: str, where: str) -> str:
    """A hint when an unknown key is probably an indentation slip: a channel or joint field at the
    level above (``x:`` at the top, ``interp`` directly under ``channels``)."""
    channel_fields = ("interp", "keys", "extrapolate", "type", "order", "shortest", "ease", "points", "timing")
    if where == "" and name not in ("channels", "skeleton", "render"):
        return f" (is {name!r} a channel? channels go indented under 'channels:'; check the indentation)"
    if where in ("channels", "skeleton") and name in (*channel_fields, "translate", "rotate", "draw", "children"):
        return (
            f" ({name!r} belongs inside one {where[:-1] if where == 'channels' else 'joint'}: indent it under its name)"
        )
    return ""


def key_node(node: yaml.Node, name: str) -> yaml.Node:
    """The key node of ``name`` in a mapping node (for its location)."""
    return next(k for k, _ in node.value if k.value == name)


def check_name(node: yaml.Node, name: str, ctx: Ctx, where: str, what: str) -> None:
    """Channel and joint names are column names: letters, digits, ``_`` and ``-``, starting with a
    letter or ``_``, so no name can break a CSV header or shift its columns."""
    if not NAME_RE.match(name):
        raise ctx.error(key_node(node, name), where, f"{what} names are letters, digits, _ and -, starting with "
                                                     f"a letter or _ (found {name!r})")  # fmt: skip


def sequence(node: yaml.Node, ctx: Ctx, where: str) -> list[yaml.Node]:
    """A list node's items (``ClipError`` for anything else)."""
    if not isinstance(node, yaml.SequenceNode):
        raise ctx.error(node, where, f"expected a list, found {describe(node)}")
    return list(node.value)


def number(node: yaml.Node, ctx: Ctx, where: str, finite: bool = True) -> float:
    """A real number. Plain scalars like ``1e-9`` count (YAML 1.1 would read them as text)."""
    if (
        type(node) is yaml.ScalarNode
        and (not node.style or node.tag in _NUMBER_TAGS)
        and (node.tag == TAG + "str" or node.tag in _NUMBER_TAGS)
    ):
        try:
            value = float(node.value)  # the common case, fast
        except ValueError:
            parsed = _parse_number(str(node.value).replace("_", ""))
            if parsed is None:
                raise ctx.error(node, where, f"expected a number, found {describe(node)}") from None
            value = parsed
        if finite and not math.isfinite(value):
            text = str(node.value)
            shown = text if len(text) <= 40 else f"{text[:12]}... ({len(text):,} characters)"
            raise ctx.error(node, where, f"expected a finite number, found {shown}")
        return value
    raise ctx.error(node, where, f"expected a number, found {describe(node)}")


def _parse_number(text: str) -> float | None:
    low = text.strip().lower()
    specials = {".inf": math.inf, "+.inf": math.inf, "-.inf": -math.inf, ".nan": math.nan}
    if low in specials:
        return specials[low]
    try:
        if low.startswith(("0x", "-0x", "+0x")):
            return float(int(low, 16))
        if low.startswith(("0o", "-0o", "+0o")):
            return float(int(low, 8))
        return float(low)
    except (ValueError, OverflowError):
        return None


def numbers(node: yaml.Node, ctx: Ctx, where: str, length: int | None = None) -> list[float]:
    """Finite numbers of a flat list node (``length`` of them when given)."""
    items = sequence(node, ctx, where)
    if length is not None and len(items) != length:
        raise ctx.error(node, where, f"expected {length} numbers, found {len(items)}")
    try:  # the common case, plain finite numbers, without building locations
        values = [float(item.value) for item in items if type(item) is yaml.ScalarNode and not item.style
                  and item.tag == _STR_TAG]  # fmt: skip
        if len(values) == len(items) and all(map(math.isfinite, values)):
            return values
    except ValueError:
        pass
    return [number(item, ctx, f"{where}[{i}]") for i, item in enumerate(items)]


def text(node: yaml.Node, ctx: Ctx, where: str) -> str:
    """A plain scalar as text (``ClipError`` for a list or mapping)."""
    if isinstance(node, yaml.ScalarNode) and node.tag.endswith((":str", ":int", ":float")):
        return str(node.value)
    raise ctx.error(node, where, f"expected text, found {describe(node)}")


def cross_kind(value: str, options: tuple[str, ...]) -> str:
    """A hint when a mode of the other channel kind is used (``slerp`` on a scalar channel)."""
    from ..curves.rotation_modes import ROTATION_MODES
    from ..curves.scalar_modes import SCALAR_MODES

    if value in ROTATION_MODES and value not in options and "linear" in options:
        return (f": {value!r} is a rotation mode: key orientations ({{t: 0, quat: [w, x, y, z]}}, euler, rotvec, "
                "...) or set type: rotation")  # fmt: skip
    if value in SCALAR_MODES and value not in options and "slerp" in options:
        return (f": {value!r} is a scalar mode (for numbers); rotation modes are {', '.join(options)}, and a "
                "rotation channel's ease: takes the easings")  # fmt: skip
    return ""


LISTINGS = {
    "interpolation mode": "modes",
    "rotation interpolation mode": "modes",
    "easing": "easings",
    "Euler order": "orders",
    "extrapolation": "extrapolations",
}  # what `animcli list` shows them


def choice(node: yaml.Node, ctx: Ctx, where: str, options: tuple[str, ...], what: str) -> str:
    """One of ``choices`` (``ClipError`` naming the nearest when not)."""
    value = text(node, ctx, where)
    if value not in options:
        other = cross_kind(value, options)
        listing = LISTINGS.get(what, "")
        raise ctx.error(node, where, f"unknown {what} {value!r}{other or unknown(value, options, listing)}")
    return value


def boolean(node: yaml.Node, ctx: Ctx, where: str) -> bool:
    """``true`` or ``false``."""
    if isinstance(node, yaml.ScalarNode) and node.tag.endswith(":bool"):
        return str(node.value).lower() in ("true", "yes", "on", "y")
    raise ctx.error(node, where, f"expected true or false, found {describe(node)}")


def describe(node: yaml.Node) -> str:
    """A few words for what a node is, for messages."""
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return f"a list of {len(node.value)}"
    if is_null(node):
        return "nothing"
    value = str(node.value)
    if len(value) > 40:
        value = value[:37] + "..."
    return repr(value)


def is_number(node: yaml.Node) -> bool:
    """Whether a node is a plain number."""
    return (
        isinstance(node, yaml.ScalarNode)
        and (not node.style or node.tag in _NUMBER_TAGS)
        and (node.tag == TAG + "str" or node.tag in _NUMBER_TAGS)
        and _parse_number(str(node.value).replace("_", "")) is not None
    )
