"""Key reduction: dense motion as few editable keys within a bound (``animcli reduce``)."""

from .clip_reducer import INTERPS, ChannelReport, reduce_clip

__all__ = ["INTERPS", "ChannelReport", "reduce_clip"]
