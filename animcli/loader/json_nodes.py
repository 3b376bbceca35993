"""A clip written as JSON, read by the ``json`` module's C parser.

JSON is YAML's subset, so a JSON clip means what it would mean as YAML; this reads it far
faster. The parsed values become the same nodes the YAML composer builds (lists of numbers as
:class:`~.numeric_runs.NumbersNode` arrays), so every check is the YAML clip's. JSON's parser
keeps no positions: each node's line and column are found when an error asks for them, by
walking the text to the node's path (:class:`JsonMark`). Text the JSON parser refuses is read as
YAML, which reports the problem with its own location (or accepts it, being YAML).

Long lists of numbers are read first, by the array reader YAML clips use, and stand in the text
as quoted placeholders (padded, so lines and columns stay put); the json module then parses a
small text. A list may hold numbers JSON refuses but YAML reads (``+1``, ``.5``): the clip is
then read as YAML would read it, positions still found in the text with placeholders.
"""

from __future__ import annotations

import itertools
import json
import math
import re
from json.decoder import JSONDecoder, scanstring  # type: ignore[attr-defined]
from typing import Any

import numpy as np
import yaml

from .numeric_runs import MIN_ROWS, TOKEN_PREFIX, Block, NumbersNode, RecordsNode, json_blocks

TAG = "tag:yaml.org,2002:"
MIN_ARRAY = 16  # numbers in a list before it is kept as an array
_SPACE = re.compile(r"[ \t\n\r]*")
_NUMBER_TEXT = re.compile(r"-?[0-9.eE+]+|-?Infinity|NaN")
_DECODER = JSONDecoder()


def _int(text: str) -> int | float:
    """A JSON integer; ``-0`` stays negative zero, as YAML reads it; one of more digits than
    Python converts to an integer (4,300) is read as the float it is (infinite, then refused
    where it stands)."""
    if len(text) > 4000:
        return float(text)
    return -0.0 if text == "-0" else int(text)


class _Pairs(list):  # type: ignore[type-arg]
    """A JSON object as its (key, value) pairs in order, duplicates kept (YAML refuses them)."""


def compose(text: str) -> yaml.Node | None:
    """The clip's root node when ``text`` is JSON, else ``None`` (read it as YAML)."""
    reduced, blocks = json_blocks(text)  # long lists of numbers parsed in C, not as Python floats
    if blocks:
        try:
            value = json.loads(reduced, object_pairs_hook=_Pairs, parse_int=_int)
        except (json.JSONDecodeError, RecursionError):
            value = None
        if isinstance(value, _Pairs):
            # positions are found in the reduced text: JSON throughout (a list may hold numbers
            # JSON refuses but YAML reads, such as +1), and every line and column where it was
            locator = Locator(reduced)
            locator.blocks = blocks
            root = _node(value, locator, ())
            if not locator.blocks:  # every placeholder stood where its list did
                return root
    try:
        value = json.loads(text, object_pairs_hook=_Pairs, parse_int=_int)
    except (json.JSONDecodeError, RecursionError):
        return None
    if not isinstance(value, _Pairs):
        return None
    return _node(value, Locator(text), ())


class Locator:
    """Finds where a value's path (pair or item indices; a last ``-1`` after a pair index asks for
    that pair's key) starts in the JSON text; each path is walked once."""

    def __init__(self, text: str) -> None:
        self.text = text
        self._found: dict[tuple[int, ...], tuple[int, int]] = {}
        self.blocks: dict[str, Block] = {}  # placeholders not yet met, and the lists they stand for

    def line_column(self, path: tuple[int, ...]) -> tuple[int, int]:
        """0-based line and column of the value (or key) at ``path``."""
        if path not in self._found:
            offset = self._offset(path)
            line = self.text.count("\n", 0, offset)
            self._found[path] = (line, offset - (self.text.rfind("\n", 0, offset) + 1))
        return self._found[path]

    def number_text(self, path: tuple[int, ...]) -> str:
        """The number at ``path`` as written."""
        start = self._offset(path)
        return _NUMBER_TEXT.match(self.text, start).group(0)  # type: ignore[union-attr]

    def _offset(self, path: tuple[int, ...]) -> int:
        text = self.text
        pos = _SPACE.match(text, 0).end()  # type: ignore[union-attr]
        for depth, step in enumerate(path):
            if step < 0:
                break
            key_wanted = depth + 1 < len(path) and path[depth + 1] < 0
            opening = text[pos]
            pos = _SPACE.match(text, pos + 1).end()  # type: ignore[union-attr]
            for i in range(step + 1):
                if opening == "{":
                    key_at = pos
                    _, pos = scanstring(text, pos + 1)
                    pos = _SPACE.match(text, pos).end() + 1  # type: ignore[union-attr]
                    pos = _SPACE.match(text, pos).end()  # type: ignore[union-attr]
                    if i == step and key_wanted:
                        return key_at
                if i == step:
                    break
                _, pos = _DECODER.raw_decode(text, pos)
                pos = _SPACE.match(text, pos).end() + 1  # type: ignore[union-attr]  # the comma
                pos = _SPACE.match(text, pos).end()  # type: ignore[union-attr]
        return pos


class JsonMark:
    """A node's start, found in the text only when read (``line`` and ``column``, 0-based)."""

    __slots__ = ("_locator", "_path")

    def __init__(self, locator: Locator, path: tuple[int, ...]) -> None:
        self._locator = locator
        self._path = path

    @property
    def line(self) -> int:
        """0-based line."""
        return self._locator.line_column(self._path)[0]

    @property
    def column(self) -> int:
        """0-based column."""
        return self._locator.line_column(self._path)[1]


def _node(value: Any, locator: Locator, path: tuple[int, ...]) -> yaml.Node:
    mark: Any = JsonMark(locator, path)  # read as a yaml.Mark: only line and column are used
    if isinstance(value, _Pairs):
        key_marks: list[Any] = [JsonMark(locator, (*path, i, -1)) for i in range(len(value))]
        pairs = [(yaml.ScalarNode(TAG + "str", k, key_marks[i], None, style='"'),
                  _node(v, locator, (*path, i))) for i, (k, v) in enumerate(value)]  # fmt: skip
        return yaml.MappingNode(TAG + "map", pairs, mark, None, flow_style=True)
    if isinstance(value, list):
        array = _array(value)
        if array is not None:
            return NumbersNode(array, mark, None, lambda: _items(value, locator, path))
        records = _records(value, locator, path)
        if records is not None:
            return RecordsNode(*records, mark, lambda: _items(value, locator, path))
        return yaml.SequenceNode(TAG + "seq", _items(value, locator, path), mark, None, flow_style=True)
    if isinstance(value, str):
        block = locator.blocks.pop(value, None) if value.startswith(TOKEN_PREFIX) else None
        if block is not None:  # its items, when an error needs them, located in the original text
            return NumbersNode.of_block(block, mark, None)
        return yaml.ScalarNode(TAG + "str", value, mark, None, style='"')
    if value is None:
        return yaml.ScalarNode(TAG + "null", "null", mark, None, style="")
    if isinstance(value, bool):
        return yaml.ScalarNode(TAG + "bool", "true" if value else "false", mark, None, style="")
    text = repr(value) if math.isfinite(value) else locator.number_text(path)  # 1e999 is reported as written
    return yaml.ScalarNode(TAG + "str", text, mark, None, style="")  # a number, as its shortest text


def _items(values: list[Any], locator: Locator, path: tuple[int, ...]) -> list[yaml.Node]:
    return [_node(v, locator, (*path, i)) for i, v in enumerate(values)]


_NUMBER_TYPES = {int, float}


Records = tuple[dict[str, np.ndarray], dict[str, yaml.Node]]


def _records(values: list[Any], locator: Locator, path: tuple[int, ...]) -> Records | None:
    """A list of objects with the same fields in the same order, each field numbers of one shape
    (or one text on every object), as arrays; ``None`` otherwise."""
    if len(values) < MIN_ROWS or set(map(type, values)) != {_Pairs}:
        return None
    names = [k for k, _ in values[0]]
    if len(set(names)) != len(names) or any([k for k, _ in v] != names for v in values):
        return None
    numbers: dict[str, np.ndarray] = {}
    words: dict[str, yaml.Node] = {}
    for j, name in enumerate(names):
        column = [v[j][1] for v in values]
        if set(map(type, column)) == {str} and len(set(column)) == 1:
            words[name] = _node(column[0], locator, (*path, 0, j))
            continue
        array = _array(column, minimum=1)
        if array is None:
            return None
        numbers[name] = array
    return numbers, words


def _array(values: list[Any], minimum: int = MIN_ARRAY) -> np.ndarray | None:
    """A list of numbers, of equal-length lists of them, or of such lists of lists, as an array
    (``None`` for anything else, or fewer than ``MIN_ARRAY`` numbers)."""
    leaves: Any = values
    for _ in range(3):
        kinds = set(map(type, leaves))
        if kinds <= _NUMBER_TYPES and kinds:
            break
        if kinds != {list} or len(set(map(len, leaves))) != 1:
            return None
        leaves = list(itertools.chain.from_iterable(leaves))
    else:
        return None
    if len(leaves) < minimum:
        return None
    try:
        array = np.array(values, dtype=np.float64)
    except (OverflowError, ValueError):
        return None
    return array if np.all(np.isfinite(array)) else None
