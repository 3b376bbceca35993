"""A channel's keys as arrays, when they were read as arrays (:mod:`.numeric_runs`).

Two layouts qualify: the columnar form, whose columns are long number lists
(``keys: {t: [...], v: [...]}``, ``keys: {t: [...], euler: [[...], ...], order: ZXY}``), and a
block sequence that is one run of key lines of one shape (``- [t, v]``, ``- {t: ..., quat: [...]}``).
:func:`key_arrays` gives their times and fields as arrays, or ``None`` for anything else (option
columns, mixed shapes, short lists), which the per-key reader handles. Nothing here checks
values; the channel readers do, and fall back to the per-key reader for the exact message.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import yaml

from . import numeric_runs as R


@dataclass
class KeyArrays:
    """``times (K,)``; ``numbers[name]``: a field's numbers, ``(K,)``, ``(K, D)`` or ``(K, 3, 3)``;
    ``words[name]``: a field every key has with the same text (``order: ZXY``) and its node."""

    times: np.ndarray
    numbers: dict[str, np.ndarray]
    words: dict[str, yaml.Node] = field(default_factory=dict)
    columns: dict[str, yaml.Node] = field(default_factory=dict)  # the columnar form's lists
    keys: yaml.SequenceNode | None = None  # or the list of keys (a run of key lines, JSON records or pairs)

    def field_node(self, name: str, i: int) -> yaml.Node:
        """Key ``i``'s node of field ``name`` (built on demand, for a message's location)."""
        if self.keys is not None:
            key = self.keys.value[i]
            if isinstance(key, yaml.SequenceNode):
                return key.value[0 if name == "t" else 1]  # type: ignore[no-any-return]
            return next(v for k, v in key.value if k.value == name)  # type: ignore[no-any-return]
        return self.columns[name].value[i]  # type: ignore[no-any-return]

    def key_node(self, i: int) -> yaml.Node:
        """Key ``i``'s node (its time's node in the columnar form)."""
        return self.keys.value[i] if self.keys is not None else self.field_node("t", i)  # type: ignore[no-any-return]


def key_arrays(node: yaml.Node, fields: tuple[str, ...]) -> KeyArrays | None:
    """The keys under ``node`` as arrays, when every field is one of ``fields`` and was read as an
    array (or is one word for every key); ``None`` otherwise."""
    if isinstance(node, yaml.MappingNode):
        return _columns(node, fields)
    if type(node) is R.SplicedSequenceNode and len(node.parts) == 1 and type(node.parts[0]) is R.RowsNode:
        return _rows(node, node.parts[0], fields)
    if type(node) is R.NumbersNode and node.array.ndim == 2 and node.array.shape[1] == 2:  # [[t, v], ...]
        return KeyArrays(np.ascontiguousarray(node.array[:, 0]), {"v": np.ascontiguousarray(node.array[:, 1])},
                         keys=node)  # fmt: skip
    if type(node) is R.RecordsNode:
        numbers = dict(node.numbers)
        times = numbers.pop("t", None)
        if times is None or times.ndim != 1 or set(numbers) - set(fields) or set(node.words) - {"order"}:
            return None
        return KeyArrays(times, numbers, dict(node.words), keys=node)
    return None


def _columns(node: yaml.MappingNode, fields: tuple[str, ...]) -> KeyArrays | None:
    numbers: dict[str, np.ndarray] = {}
    words: dict[str, yaml.Node] = {}
    columns: dict[str, yaml.Node] = {}
    for k, v in node.value:
        if type(k) is not yaml.ScalarNode or k.value not in fields or k.value in numbers or k.value in words:
            return None
        if type(v) is R.NumbersNode:
            numbers[k.value] = v.array
            columns[k.value] = v
        elif k.value == "order" and type(v) is yaml.ScalarNode:
            words[k.value] = v
        else:
            return None
    times = numbers.pop("t", None)
    if times is None or times.ndim != 1 or any(len(a) != len(times) for a in numbers.values()):
        return None
    return KeyArrays(times, numbers, words, columns)


def _rows(node: yaml.SequenceNode, rows: R.RowsNode, fields: tuple[str, ...]) -> KeyArrays | None:
    """A run's template gives each field's columns: ``[t, v]`` or a mapping of fields."""
    template = rows.run.template
    columns = iter(range(rows.run.number_leaves))
    layout: dict[str, tuple[tuple[int, ...], list[int]]] = {}
    if isinstance(template, yaml.SequenceNode) and len(template.value) == 2:
        items = zip(("t", "v"), template.value, strict=True)
    elif isinstance(template, yaml.MappingNode):
        items = ((k.value if type(k) is yaml.ScalarNode else None, v) for k, v in template.value)
    else:
        return None
    words: dict[str, yaml.Node] = {}
    for name, value in items:
        if name not in fields or name in layout or name in words:
            return None
        shape = _leaf_shape(value)
        if shape is None:
            if name != "order" or type(value) is not yaml.ScalarNode or value.style:
                return None
            words[name] = value
            continue
        count = int(np.prod(shape)) if shape else 1
        layout[name] = (shape, [next(columns) for _ in range(count)])
    array = rows.array
    numbers = {name: array[:, cols].reshape((len(array), *shape)) for name, (shape, cols) in layout.items()}
    times = numbers.pop("t", None)
    if times is None or times.ndim != 1:
        return None
    contiguous = {k: np.ascontiguousarray(v) for k, v in numbers.items()}
    return KeyArrays(np.ascontiguousarray(times), contiguous, words, keys=node)


def _leaf_shape(node: yaml.Node) -> tuple[int, ...] | None:
    """``()`` for a number leaf, ``(D,)`` for a list of them, ``(R, C)`` for a list of such lists;
    ``None`` for anything else."""
    if isinstance(node, yaml.ScalarNode):
        return () if R.is_plain_number(node) else None
    if not isinstance(node, yaml.SequenceNode) or not node.value:
        return None
    inner = [_leaf_shape(item) for item in node.value]
    if any(s is None for s in inner) or len(set(inner)) != 1 or len(inner[0] or ()) > 1:  # type: ignore[arg-type]
        return None
    return (len(inner), *inner[0])  # type: ignore[misc]
