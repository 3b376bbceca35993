"""Reading YAML into located nodes, and typed accessors that report where a value was wrong.

The text is composed (not constructed) with PyYAML's safe loader, the C one when libyaml is
present, so every node keeps its start mark. Only the standard tags are accepted; alias
expansion and nesting depth are bounded so a hostile file fails fast with a clear error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import yaml

from ..errors import ClipError, suggestion

try:
    _Loader: type = yaml.CSafeLoader
except AttributeError:  # pragma: no cover - libyaml missing
    _Loader = yaml.SafeLoader

MAX_NODES = 2_000_000  # nodes visited after alias expansion
MAX_DEPTH = 64
STANDARD_TAGS = {
    "tag:yaml.org,2002:" + t for t in ("str", "int", "float", "bool", "null", "seq", "map", "timestamp", "binary")
}


@dataclass
class Ctx:
    """Where the document came from; makes errors that point."""

    file: str
    visited: int = 0

    def error(self, node: yaml.Node | None, where: str, message: str) -> ClipError:
        line = col = None
        if node is not None:
            line, col = node.start_mark.line + 1, node.start_mark.column + 1
        return ClipError(message, file=self.file, line=line, col=col, where=where)


def compose(text: str, ctx: Ctx) -> yaml.Node | None:
    """The document's root node (``None`` for an empty document)."""
    _check_depth(text, ctx)
    try:
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        line = mark.line + 1 if mark else None
        col = mark.column + 1 if mark else None
        raise ClipError(f"YAML syntax: {problem}", file=ctx.file, line=line, col=col) from None
    except yaml.YAMLError as exc:
        raise ClipError(f"YAML: {exc}", file=ctx.file) from None
    except RecursionError:
        raise ClipError(f"nesting deeper than {MAX_DEPTH} levels", file=ctx.file) from None
    if node is not None:
        _check_tree(node, ctx, "", 0)
    return node


def _check_depth(text: str, ctx: Ctx) -> None:
    """Refuse flow-style nesting deeper than ``MAX_DEPTH`` before the parser recurses into it."""
    depth = 0
    line = 1
    for ch in text:
        if ch in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                raise ClipError(f"nesting deeper than {MAX_DEPTH} levels", file=ctx.file, line=line)
        elif ch in "]}":
            depth = max(0, depth - 1)
        elif ch == "\n":
            line += 1


def _check_tree(node: yaml.Node, ctx: Ctx, where: str, depth: int) -> None:
    ctx.visited += 1
    if ctx.visited > MAX_NODES:
        raise ctx.error(node, where, f"document expands to more than {MAX_NODES:,} nodes (alias bomb?)")
    if depth > MAX_DEPTH:
        raise ctx.error(node, where, f"nesting deeper than {MAX_DEPTH} levels")
    if node.tag not in STANDARD_TAGS:
        raise ctx.error(node, where, f"tag {node.tag!r} is not allowed (plain YAML only)")
    if isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _check_tree(item, ctx, f"{where}[{i}]", depth + 1)
    elif isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            _check_tree(k, ctx, where, depth + 1)
            _check_tree(v, ctx, join(where, str(k.value) if isinstance(k, yaml.ScalarNode) else "?"), depth + 1)


def join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


# --- typed accessors -------------------------------------------------------------------------


def is_null(node: yaml.Node) -> bool:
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
            raise ctx.error(k, join(where, name), f"unknown key {name!r}{suggestion(name, allowed)}")
        out[name] = v
        keys[name] = k
    return out


def sequence(node: yaml.Node, ctx: Ctx, where: str) -> list[yaml.Node]:
    if not isinstance(node, yaml.SequenceNode):
        raise ctx.error(node, where, f"expected a list, found {describe(node)}")
    return list(node.value)


def number(node: yaml.Node, ctx: Ctx, where: str, finite: bool = True) -> float:
    """A real number. Plain scalars like ``1e-9`` count (YAML 1.1 would read them as text)."""
    if isinstance(node, yaml.ScalarNode) and not node.tag.endswith(":bool") and not node.tag.endswith(":null"):
        if node.style is None or node.tag.endswith((":int", ":float")):
            text = str(node.value).replace("_", "")
            value = _parse_number(text)
            if value is not None:
                if finite and not math.isfinite(value):
                    raise ctx.error(node, where, f"expected a finite number, found {node.value}")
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
    items = sequence(node, ctx, where)
    if length is not None and len(items) != length:
        raise ctx.error(node, where, f"expected {length} numbers, found {len(items)}")
    return [number(item, ctx, f"{where}[{i}]") for i, item in enumerate(items)]


def text(node: yaml.Node, ctx: Ctx, where: str) -> str:
    if isinstance(node, yaml.ScalarNode) and node.tag.endswith((":str", ":int", ":float")):
        return str(node.value)
    raise ctx.error(node, where, f"expected text, found {describe(node)}")


def choice(node: yaml.Node, ctx: Ctx, where: str, options: tuple[str, ...], what: str) -> str:
    value = text(node, ctx, where)
    if value not in options:
        raise ctx.error(node, where, f"unknown {what} {value!r}{suggestion(value, options)}")
    return value


def boolean(node: yaml.Node, ctx: Ctx, where: str) -> bool:
    if isinstance(node, yaml.ScalarNode) and node.tag.endswith(":bool"):
        return str(node.value).lower() in ("true", "yes", "on", "y")
    raise ctx.error(node, where, f"expected true or false, found {describe(node)}")


def describe(node: yaml.Node) -> str:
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
    return (
        isinstance(node, yaml.ScalarNode)
        and (node.style is None or node.tag.endswith((":int", ":float")))
        and not node.tag.endswith((":bool", ":null"))
        and _parse_number(str(node.value).replace("_", "")) is not None
    )
