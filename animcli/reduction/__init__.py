"""Key reduction: dense motion as few editable keys within a bound (``animcli reduce``).

``INTERPS`` is here so the command line can offer the choices without importing the reducer
(and its helper processes) at start-up; the reducer loads when first used."""

from __future__ import annotations

from typing import Any

INTERPS = ("auto", "linear", "hermite")  # what `reduce --interp` offers

__all__ = ["INTERPS", "ChannelReport", "reduce_clip"]


def __getattr__(name: str) -> Any:
    if name in ("ChannelReport", "reduce_clip"):
        from . import clip_reducer

        return getattr(clip_reducer, name)
    raise AttributeError(name)
