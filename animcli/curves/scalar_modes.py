"""The table of scalar (and vector) interpolation modes: the one place their names are listed.

Each entry says how the mode is evaluated (its ``family``), which per-key options it reads and
of what kind, whether it can overshoot its keys, its plot marker and its one-line help. The
loader, ``check``, ``plot`` and the help read this table; a new mode is one entry here plus, for
a new family, its segment math in ``scalar.py``.

Families: ``step`` and ``linear``; ``cubic`` (a piecewise cubic Hermite curve whose slopes the
entry's ``slopes`` function gives); ``bezier`` (time handles, solved for x(s) = t); ``ease``
(Penner's easing between the keys) and ``css`` (CSS cubic-bezier timing between the keys).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from . import slopes as rules
from .easing import EASING_NAMES

Array = NDArray[np.float64]
# (times (K,), values (K, D), per-key options, per-segment modes) -> (incoming, outgoing) slopes (K, D)
SlopeRule = Callable[[Array, Array, Sequence[Mapping[str, Any]], Sequence[str]], tuple[Array, Array]]


class ScalarMode(NamedTuple):
    """One scalar mode. ``options`` maps each per-key option it reads to its kind: ``slope``
    (value units per second), ``handle`` (``[dt, dv]``), ``number`` or ``css``
    (``[x1, y1, x2, y2]``). ``sides`` says which segment an option on a key belongs to:
    ``out`` and ``bezier`` the one leaving it, ``in`` the one arriving, others either."""

    name: str
    family: str
    help: str
    options: Mapping[str, str] = MappingProxyType({})
    overshoots: bool = False
    marker: str = "o"
    slopes: SlopeRule | None = None
    required: tuple[str, ...] = ()  # options a key of this mode (or its channel) must give


def _same(rule: Callable[[Array, Array], Array]) -> SlopeRule:
    def slopes(t: Array, p: Array, options: Sequence[Mapping[str, Any]], seg_modes: Sequence[str]):  # type: ignore[no-untyped-def]
        m = rule(t, p)
        return m, m

    return slopes


def _tcb(t: Array, p: Array, options: Sequence[Mapping[str, Any]], seg_modes: Sequence[str]) -> tuple[Array, Array]:
    tcb = [np.array([float(o.get(f, 0.0)) for o in options]) for f in ("tension", "continuity", "bias")]
    return rules.tcb(t, p, *tcb)


def _hermite(t: Array, p: Array, options: Sequence[Mapping[str, Any]], seg_modes: Sequence[str]) -> tuple[Array, Array]:
    # a key's 'out' belongs to the segment leaving it, its 'in' to the one arriving, so only the
    # sides that are hermite segments read them (a bezier neighbour's handles are [dt, dv] pairs)
    cr = rules.catmull_rom(t, p)
    mi, mo = cr.copy(), cr.copy()
    for j, o in enumerate(options):
        if j > 0 and seg_modes[j - 1] == "hermite":
            mi[j] = o.get("in", o.get("slope", mi[j]))
        if j < len(seg_modes) and seg_modes[j] == "hermite":
            mo[j] = o.get("out", o.get("slope", mo[j]))
    return mi, mo


def _easing_entry(name: str) -> ScalarMode:
    family = name.split("-")[0]
    return ScalarMode(name, "ease", f"Penner's {name} easing from one key to the next (easings.net)",
                      overshoots=family in ("back", "elastic"))  # fmt: skip


def _table(*entries: ScalarMode) -> dict[str, ScalarMode]:
    return {e.name: e for e in entries}


SCALAR_MODE_TABLE: dict[str, ScalarMode] = _table(
    ScalarMode("step", "step", "hold each key's value until the next key", marker="s"),
    ScalarMode("linear", "linear", "straight lines between keys (the default)", marker="o"),
    ScalarMode("catmull-rom", "cubic", "cubic through the keys, slopes from the neighbours", overshoots=True,
               marker="D", slopes=_same(rules.catmull_rom)),
    ScalarMode("natural", "cubic", "C2 natural cubic spline through all keys", overshoots=True, marker="^",
               slopes=_same(rules.natural)),
    ScalarMode("pchip", "cubic", "monotone cubic: never overshoots its keys", marker="P", slopes=_same(rules.pchip)),
    ScalarMode("akima", "cubic", "Akima spline: calm near outliers", overshoots=True, marker="X",
               slopes=_same(rules.akima)),
    ScalarMode("hermite", "cubic", "cubic with explicit slopes per key (in, out or slope)",
               {"in": "slope", "out": "slope", "slope": "slope"}, overshoots=True, marker="h", slopes=_hermite),
    ScalarMode("tcb", "cubic", "Kochanek-Bartels: per-key tension, continuity, bias",
               {"tension": "number", "continuity": "number", "bias": "number"}, overshoots=True, marker="p",
               slopes=_tcb),
    ScalarMode("bezier", "bezier", "Bezier with time handles per key (in, out as [dt, dv]), as Blender",
               {"in": "handle", "out": "handle"}, overshoots=True, marker="*"),
    *(_easing_entry(n) for n in EASING_NAMES),
    ScalarMode("cubic-bezier", "css", "CSS cubic-bezier timing between keys (bezier: [x1, y1, x2, y2])",
               {"bezier": "css"}, required=("bezier",)),
)  # fmt: skip
SCALAR_MODES = tuple(SCALAR_MODE_TABLE)
DEFAULT_SCALAR_MODE = "linear"
CUBIC_MODES = tuple(n for n, m in SCALAR_MODE_TABLE.items() if m.family == "cubic")
OPTION_SIDES = {"out": "leaving", "bezier": "leaving", "in": "arriving"}  # others: either side
KEY_OPTIONS = tuple(dict.fromkeys(o for m in SCALAR_MODE_TABLE.values() for o in m.options))
EASES = tuple(n for n, m in SCALAR_MODE_TABLE.items() if m.family in ("ease", "css"))  # `ease:` on rotations
