"""Long runs of plain numbers in a clip's text, read as arrays before YAML sees them.

Large clips are mostly numbers: a columnar list ``t: [0, 0.033, ...]`` or ``euler: [[...], ...]``
(a *block*), or thousands of key lines of one shape such as ``- [0.5, 1.25]`` or
``- {t: 0.5, quat: [1, 0, 0, 0]}`` (a *run*). Building a YAML event and a node for every number
is what made such clips slow. :func:`substitute` finds them with byte-level scans, parses their
numbers in C (:func:`~animcli.number_parse.parse_numbers`), and puts a short placeholder scalar in their place, padded
so every line and column after it stays where it was. The composer then turns each placeholder
into a :class:`NumbersNode` (a block) or a :class:`RowsNode` (a run inside its block sequence).

Both stand in for the nodes YAML would have built: their ``value`` is built on first access,
with every number's own line and column, so any check that needs single nodes (and every error
message) sees exactly what YAML gives. Fast paths read ``array`` instead. A placeholder found
anywhere but where a flow sequence or a sequence entry stood (inside a quoted string, a comment,
a block scalar, as a mapping key) makes the composer read the original text instead.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import yaml

from ..number_parse import parse_numbers

TOKEN_PREFIX = "_animcli_numbers_"
MIN_BLOCK = 40  # characters: shorter lists are cheaper through YAML than through a placeholder
MIN_ROWS = 16  # key lines of one shape before they are read as one run
MAX_DEPTH = 3  # lists of numbers, of rows, of matrices


class _Lazy:
    """A regular expression compiled when first used (a small clip never needs these)."""

    def __init__(self, pattern: str) -> None:
        self.pattern = pattern
        self._compiled: re.Pattern[str] | None = None

    def __getattr__(self, name: str) -> Any:
        if self._compiled is None:
            self._compiled = re.compile(self.pattern)
        return getattr(self._compiled, name)


_NUMBER_CHARS = b"0123456789.+-eE"
_DIGITS = frozenset(b"0123456789")
_TO_NUMBERS = bytes(c if c in _NUMBER_CHARS else 32 for c in range(256))  # everything else a space
_TO_N = bytes(110 if c in _NUMBER_CHARS else c for c in range(256))  # every number character an ``n``
_SPACES = b" \t\r\n"
_LINE_END = re.compile(r"[ \t\r]*(?:\n|\Z)")  # nothing but spaces up to the end of the line
_BLOCK_START = _Lazy(r"\[[-+.0-9eE,\[\] \t\r\n]{" + str(MIN_BLOCK - 1) + ",}")
# after a newline (a literal, which the regex engine scans for fast); a clip's first line is never a key
_RUN = _Lazy(r"\n(( *)- [\[{][^\n]*\n(?:\2- [\[{][^\n]*\n){" + str(MIN_ROWS - 1) + ",})")
_NUMBER = _Lazy(r"(?<![\w.+-])[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?(?![\w.+-])")
_LIST_TOKEN = _Lazy(r"[\[\],]|[^\s\[\],]+")


def _numbers(data: bytes, expected: int) -> np.ndarray | None:
    """The ``expected`` numbers of ``data`` (separated by anything but number characters), parsed
    in C and correctly rounded as ``float`` would; ``None`` when one is no number or there are
    not ``expected``."""
    return parse_numbers(data.translate(_TO_NUMBERS), expected)


# --- blocks: one flow list of numbers ---------------------------------------------------------


@dataclass
class Block:
    """A flow list of numbers at ``text[start:end]``, read as ``array``."""

    text: str
    start: int
    end: int
    array: np.ndarray


def _groups(text: str, start: int, stop: int, raw: bytes | None = None) -> list[tuple[int, int]]:
    """The top-level bracketed groups ``(start, end)`` in ``text[start:stop]`` (whose characters
    are all list characters; ``raw``: those as bytes, when the caller has them), up to the first
    bracket that closes one opened before ``start``."""
    buf = np.frombuffer(text[start:stop].encode("ascii") if raw is None else raw, dtype=np.uint8)
    brackets = np.flatnonzero((buf == 91) | (buf == 93))
    depth = np.cumsum(np.where(buf[brackets] == 91, 1, -1))
    negative = np.flatnonzero(depth < 0)
    if len(negative):
        brackets, depth = brackets[: negative[0]], depth[: negative[0]]
    closes = np.flatnonzero(depth == 0)
    if not len(closes):
        return []
    opens = np.concatenate(([0], closes[:-1] + 1))
    return [(start + int(brackets[a]), start + int(brackets[b]) + 1) for a, b in zip(opens.tolist(), closes.tolist(),
                                                                                       strict=True)]  # fmt: skip


def _block_array(raw: bytes) -> np.ndarray | None:
    """The flow list ``raw`` as an array of depth 1 to 3 with equal-length rows, or ``None`` when
    it is not such a list (ragged, empty items, a malformed number, deeper nesting): its brackets
    and commas must be exactly those of that shape, every item one number."""
    brackets = raw.translate(None, _NUMBER_CHARS + _SPACES)
    shape = _shape(brackets)
    if shape is None:
        return None
    if _items(raw.translate(_TO_N, _SPACES)) != _skeleton(shape):
        return None  # an empty item, or a number glued to a bracket
    values = _numbers(raw, int(np.prod(shape)))
    if values is None:
        return None  # two numbers in one item, or one that is no number
    return values.reshape(shape)


def _items(marked: bytes) -> bytes:
    """The list with each run of ``n`` (a number's characters) cut to one ``n``."""
    chars = np.frombuffer(marked, dtype=np.uint8)
    number = chars == 110
    keep = ~number
    keep[0] |= number[0]
    keep[1:] |= number[1:] & ~number[:-1]
    return chars[keep].tobytes()


def _skeleton(shape: tuple[int, ...]) -> bytes:
    """The list of that shape with each number an ``n``: ``[[n,n],[n,n]]``."""
    inner = b"n"
    for n in reversed(shape):
        inner = _repeated(inner, n)
    return inner


def _shape(brackets: bytes) -> tuple[int, ...] | None:
    """The array shape whose flow list has these brackets and commas (numbers and spaces left
    out), or ``None`` when no shape of depth 1 to 3 has exactly them."""
    levels = len(brackets) - len(brackets.lstrip(b"["))
    if levels == 1:
        n = brackets.count(b",") + 1
        return (n,) if brackets == _repeated(b"", n) else None
    if levels == 2:
        row = brackets[1 : brackets.index(b"]") + 1]
        rows = brackets.count(b"[") - 1
        shape: tuple[int, ...] = (rows, row.count(b",") + 1)
        return shape if brackets == _repeated(row, rows) else None
    if levels == 3:
        matrix = brackets[1 : brackets.index(b"]]") + 2]
        row = matrix[1 : matrix.index(b"]") + 1]
        height = matrix.count(b"[") - 1
        count = (brackets.count(b"[") - 1) // (height + 1)
        shape = (count, height, row.count(b",") + 1)
        good = matrix == _repeated(row, height) and brackets == _repeated(matrix, count)
        return shape if good else None
    return None


@functools.lru_cache(maxsize=16)
def _repeated(item: bytes, n: int) -> bytes:
    """``[item,item,...]`` with ``n`` items (a long take's lists share a few of these)."""
    return b"[" + b",".join([item] * n) + b"]"


def json_blocks(text: str) -> tuple[str, dict[str, Block]]:
    """``text`` (JSON) with its long flow lists of finite numbers replaced by quoted placeholder
    strings, padded so every line and column after them stays put, and the lists read."""
    tokens: dict[str, Block | Run] = {}
    if TOKEN_PREFIX in text:
        return text, {}
    reduced = _blocks(text, tokens, quoted=True)
    return reduced, {k: v for k, v in tokens.items() if isinstance(v, Block)}


def _blocks(text: str, tokens: dict[str, Block | Run], quoted: bool = False) -> str:
    pieces: list[str] = []
    done = 0
    parsed: dict[bytes, np.ndarray | None] = {}  # the same list written again (every channel's times)
    missing = np.zeros(0)
    for m in _BLOCK_START.finditer(text):
        run = text[m.start() : m.end()].encode("ascii")  # list characters only: ASCII
        for start, end in _groups(text, m.start(), m.end(), run):
            if end - start < MIN_BLOCK:
                continue
            before = text[start - 1] if start else "\n"
            if before not in " \t\r\n[{,:" or text[end : end + 1] not in ("", " ", "\t", "\r", "\n", ",", "]", "}"):
                continue
            raw = run[start - m.start() : end - m.start()]
            array = parsed.get(raw, missing)
            if array is missing:
                array = parsed[raw] = _block_array(raw)
            if array is None or (quoted and not np.all(np.isfinite(array))):
                continue
            token = f"{TOKEN_PREFIX}{len(tokens)}"
            tokens[token] = Block(text, start, end, array)
            if quoted:
                token = f'"{token}"'
            lines = raw.count(b"\n") if b"\n" in raw else 0
            pad = len(raw) - len(token) if not lines else end - (text.rfind("\n", start, end) + 1)
            if _LINE_END.match(text, end):
                pad = 0  # nothing after it on its line: no column to keep
            pieces.append(text[done:start])
            pieces.append(token + "\n" * lines + " " * max(pad, 0))
            done = end
    if not pieces:
        return text
    pieces.append(text[done:])
    return "".join(pieces)


# --- runs: key lines of one shape ---------------------------------------------------------------


@dataclass
class Run:
    """``count`` key lines of one shape, the first at ``text[start:]``; ``array (count, m)`` holds
    their numbers in order, ``template`` is the first line's node (numbers in document order)."""

    text: str
    start: int
    line_starts: np.ndarray
    array: np.ndarray
    template: yaml.Node
    number_leaves: int


def _runs(text: str, tokens: dict[str, Block | Run], compose_line: Any) -> str:
    pieces: list[str] = []
    done = 0
    for m in _RUN.finditer(text):
        try:
            raw = m.group(1).encode("ascii")
        except UnicodeEncodeError:
            continue
        offsets = np.concatenate(([0], np.flatnonzero(np.frombuffer(raw, dtype=np.uint8) == 10) + 1))
        # each line's shape (the line without its number characters); lines of one shape in a row
        shapes = np.array(raw.translate(None, _NUMBER_CHARS).split(b"\n")[:-1])
        firsts = np.concatenate(([0], np.flatnonzero(shapes[1:] != shapes[:-1]) + 1))
        for row, count in zip(firsts.tolist(), np.diff(np.append(firsts, len(shapes))).tolist(), strict=True):
            if count >= MIN_ROWS:
                a, b = int(offsets[row]), int(offsets[row + count])
                run = _run(text, m.start(1) + a, raw[a:b], count, offsets[row : row + count] - a, compose_line)
                if run is not None:
                    indent = len(m.group(2))
                    token = f"{TOKEN_PREFIX}{len(tokens)}"
                    tokens[token] = run
                    pieces.append(text[done : m.start(1) + a])
                    pieces.append(" " * indent + "- " + token + "\n" * count)
                    done = m.start(1) + b
    if not pieces:
        return text
    pieces.append(text[done:])
    return "".join(pieces)


def _run(text: str, start: int, raw: bytes, count: int, line_starts: np.ndarray, compose_line: Any) -> Run | None:
    first_line = raw[: raw.index(b"\n")]
    first = first_line.translate(_TO_NUMBERS).split()
    per = len(first)
    template = compose_line(first_line.decode("ascii"))
    if template is None:
        return None
    leaves = [n.value for n in _scalars(template) if is_plain_number(n)]
    numeric = [i for i in range(per) if _DIGITS.intersection(first[i])]
    if [first[i].decode("ascii") for i in numeric] != leaves:
        return None
    if len(numeric) == per:  # every number-character run a number: the lines' numbers in one go
        values = _numbers(raw, count * per)
        if values is None:
            return None
        return Run(text, start, line_starts.astype(np.int64), values.reshape(count, per), template, per)
    tokens = raw.translate(_TO_NUMBERS).split()
    if len(tokens) != count * per:
        return None
    for i in range(per):  # the other number-character runs (``-``, letters of words) are the same on every line
        if i not in numeric and len(set(tokens[i::per])) != 1:
            return None
    array = np.empty((count, len(numeric)))
    for j, i in enumerate(numeric):
        column = _numbers(b" ".join(tokens[i::per]), count)
        if column is None:
            return None
        array[:, j] = column
    return Run(text, start, line_starts.astype(np.int64), array, template, len(numeric))


def _scalars(node: yaml.Node) -> list[yaml.ScalarNode]:
    if isinstance(node, yaml.ScalarNode):
        return [node]
    if isinstance(node, yaml.SequenceNode):
        return [s for item in node.value for s in _scalars(item)]
    return [s for k, v in node.value for s in (*_scalars(k), *_scalars(v))]


def is_plain_number(node: yaml.ScalarNode) -> bool:
    return not node.style and _NUMBER.fullmatch(str(node.value)) is not None


def substitute(text: str, compose_line: Any) -> tuple[str, dict[str, Block | Run]]:
    """``text`` with its long number lists and key runs replaced by placeholders, and what each
    placeholder stands for. ``compose_line(line)`` composes one key line (the sequence's item)."""
    tokens: dict[str, Block | Run] = {}
    if TOKEN_PREFIX in text:
        return text, tokens
    text = _runs(text, tokens, compose_line)
    text = _blocks(text, tokens)
    return text, tokens


# --- nodes that stand for what YAML would have built -----------------------------------------


class LazySequenceNode(yaml.SequenceNode):  # type: ignore[misc]
    """A flow sequence whose ``value`` (its item nodes, each with its location) is built by
    ``items()`` when first asked for; fast paths read what the subclass holds instead."""

    def __init__(self, start_mark: Any, end_mark: Any, items: Callable[[], list[yaml.Node]]) -> None:
        self._build = items
        self._items: list[yaml.Node] | None = None
        super().__init__("tag:yaml.org,2002:seq", [], start_mark, end_mark, flow_style=True)

    @property  # type: ignore[override]
    def value(self) -> list[yaml.Node]:
        if self._items is None:
            self._items = self._build()
        return self._items

    @value.setter
    def value(self, items: list[yaml.Node]) -> None:
        pass  # the items are built from the source


class NumbersNode(LazySequenceNode):
    """A list of numbers read as ``array``."""

    def __init__(self, array: np.ndarray, start_mark: Any, end_mark: Any, items: Callable[[], list[yaml.Node]]):
        self.array = array
        super().__init__(start_mark, end_mark, items)

    @classmethod
    def of_block(cls, block: Block, start_mark: Any, end_mark: Any) -> NumbersNode:
        """The node of a flow list found in the text (its ``[`` at ``start_mark``)."""
        return cls(block.array, start_mark, end_mark, lambda: _list_nodes(block.text, block.start, block.end,
                                                                          start_mark).value)  # fmt: skip


def _list_nodes(text: str, start: int, end: int, mark: yaml.Mark) -> yaml.SequenceNode:
    """The flow list ``text[start:end]`` (its ``[`` at ``mark``) as YAML's nodes, each with its
    line and column."""
    seg = text[start:end]
    stack: list[yaml.SequenceNode] = []
    root: yaml.SequenceNode | None = None
    line, last_newline, scanned = mark.line, -1 - mark.column, 0
    for m in _LIST_TOKEN.finditer(seg):
        pos = m.start()
        breaks = seg.count("\n", scanned, pos)
        if breaks:
            line += breaks
            last_newline = seg.rfind("\n", scanned, pos)
        scanned = pos
        here = yaml.Mark("<clip>", start + pos, line, pos - last_newline - 1, "", 0)
        tok = m.group(0)
        if tok == "[":
            node = yaml.SequenceNode("tag:yaml.org,2002:seq", [], here, here, flow_style=True)
            if stack:
                stack[-1].value.append(node)
            else:
                root = node
            stack.append(node)
        elif tok == "]":
            stack.pop().end_mark = here
        elif tok != ",":
            stack[-1].value.append(yaml.ScalarNode("tag:yaml.org,2002:str", tok, here, here, style=None))
    assert root is not None
    return root


class RowsNode(yaml.Node):  # type: ignore[misc]
    """A run of key lines of one shape inside a block sequence, read as ``array``."""

    def __init__(self, run: Run, start_mark: yaml.Mark) -> None:
        self.run = run
        self.array = run.array
        super().__init__("tag:yaml.org,2002:seq", [], start_mark, start_mark)

    def rows_cached(self) -> list[yaml.Node]:
        """:meth:`rows`, built once."""
        if "_rows" not in self.__dict__:
            self.__dict__["_rows"] = self.rows()
        return self.__dict__["_rows"]  # type: ignore[no-any-return]

    def rows(self) -> list[yaml.Node]:
        """The run's key nodes as YAML builds them, each number at its own line and column."""
        run = self.run
        first_line = self.start_mark.line
        out = []
        for r, offset in enumerate(run.line_starts.tolist()):
            line_text = run.text[run.start + offset : run.text.index("\n", run.start + offset)]
            numbers = iter(m for m in _NUMBER.finditer(line_text))
            out.append(_filled(run.template, numbers, first_line + r, [0]))
        return out


def _filled(node: yaml.Node, numbers: Any, line: int, shift: list[int]) -> yaml.Node:
    """A copy of a template node (composed from the run's first line, so its columns are that
    line's) on line ``line``, its number leaves from ``numbers`` (the number matches of that line).
    ``shift`` holds how far this line's text has moved from the first line's so far (its numbers
    may be written with more or fewer characters)."""
    mark = yaml.Mark("<clip>", 0, line, node.start_mark.column + shift[0], "", 0)
    if isinstance(node, yaml.ScalarNode):
        if is_plain_number(node):
            m = next(numbers)
            here = yaml.Mark("<clip>", 0, line, m.start(), "", 0)
            shift[0] += len(m.group(0)) - len(node.value)
            return yaml.ScalarNode(node.tag, m.group(0), here, here, style=None)
        return yaml.ScalarNode(node.tag, node.value, mark, mark, style=node.style)
    if isinstance(node, yaml.SequenceNode):
        items = [_filled(item, numbers, line, shift) for item in node.value]
        return yaml.SequenceNode(node.tag, items, mark, mark, flow_style=node.flow_style)
    pairs = []
    for k, v in node.value:
        key = _filled(k, numbers, line, shift)
        pairs.append((key, _filled(v, numbers, line, shift)))
    return yaml.MappingNode(node.tag, pairs, mark, mark, flow_style=getattr(node, "flow_style", None))


class SplicedSequenceNode(yaml.SequenceNode):  # type: ignore[misc]
    """A block sequence holding runs: ``parts`` as composed, ``value`` with every run's rows."""

    parts: list[yaml.Node]

    @property  # type: ignore[override]
    def value(self) -> list[yaml.Node]:
        items = self.__dict__.get("_items")
        if items is None:
            items = [n for p in self.parts for n in (p.rows_cached() if isinstance(p, RowsNode) else [p])]
            self.__dict__["_items"] = items
        return items  # type: ignore[no-any-return]

    @value.setter
    def value(self, items: list[yaml.Node]) -> None:
        self.__dict__["parts"] = items
        self.__dict__.pop("_items", None)


class RecordsNode(LazySequenceNode):
    """A list of keys that all have the same fields (JSON's ``[{"t": ..., "quat": [...]}, ...]``):
    ``numbers`` holds each numeric field as an array, ``words`` each text field that is the same
    on every key (its first node); ``value`` (the key nodes) is built when first asked for."""

    def __init__(self, numbers: dict[str, np.ndarray], words: dict[str, yaml.Node], start_mark: Any,
                 items: Callable[[], list[yaml.Node]]) -> None:  # fmt: skip
        self.numbers, self.words = numbers, words
        super().__init__(start_mark, None, items)


def splice(node: yaml.SequenceNode) -> None:
    """Make the composed block sequence ``node`` (runs among its items) a spliced one in place, so
    anchors and aliases that hold it see the rows."""
    parts = node.__dict__.pop("value")
    node.__class__ = SplicedSequenceNode
    node.__dict__["parts"] = parts
