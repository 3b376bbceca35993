"""Click parameter types and the option groups several commands share."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar

import click

from ..rotation_forms import FORM_NAMES, Representation

F = TypeVar("F", bound=Callable[..., Any])


class PixelSize(click.ParamType):
    """``WIDTHxHEIGHT`` in pixels, each side 16 to 8000."""

    name = "WxH"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> tuple[int, int]:
        """``(width, height)`` in pixels, or a usage error."""
        if isinstance(value, tuple):
            return value
        try:
            w, h = (int(v) for v in str(value).lower().split("x"))
        except ValueError:
            self.fail(f"expected WIDTHxHEIGHT in pixels, like 800x600, found {value!r}", param, ctx)
        if not (16 <= w <= 8000 and 16 <= h <= 8000):
            self.fail("each side must be 16 to 8000 pixels", param, ctx)
        return w, h


class Decimals(click.ParamType):
    """A count of decimals (0 to 17), or ``exact`` for the shortest text that reads back exactly."""

    name = "DECIMALS|exact"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> int | None:
        """The count, ``None`` for ``exact``, or a usage error."""
        if value is None or isinstance(value, int):
            return value
        if str(value).lower() == "exact":
            return None
        try:
            count = int(value)
        except ValueError:
            self.fail(f"expected a count of decimals (0 to 17) or 'exact', found {value!r}", param, ctx)
        if not 0 <= count <= 17:
            self.fail(f"expected 0 to 17 decimals, found {count}", param, ctx)
        return count


class RotationRepresentation(click.ParamType):
    """A rotation form as ``--rotations`` and ``convert`` name it (``euler:ZXY``, ``quat``, ...)."""

    name = "REP"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Representation:
        """The :class:`Representation` named, or a usage error listing the forms."""
        if isinstance(value, Representation):
            return value
        try:
            return Representation.parse(str(value))
        except ValueError as exc:
            self.fail(str(exc), param, ctx)


class NumberList(click.ParamType):
    """Numbers separated by commas (``0,0.5,1``); ``count`` fixes how many."""

    name = "LIST"

    def __init__(self, count: int | None = None, what: str = "numbers separated by commas") -> None:
        self.count, self.what = count, what

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> list[float]:
        """The numbers as floats, or a usage error."""
        if isinstance(value, list):
            return value
        try:
            values = [float(x) for x in str(value).split(",") if x.strip()]
        except ValueError:
            self.fail(f"expected {self.what}, found {value!r}", param, ctx)
        if not values or (self.count is not None and len(values) != self.count):
            self.fail(f"expected {self.what}", param, ctx)
        if not all(math.isfinite(v) for v in values):
            self.fail(f"expected finite numbers, found {value!r}", param, ctx)
        return values


def rotations_option(help_text: str) -> Callable[[F], F]:
    """``--rotations REP`` (default ``quat``), one of the form table's names."""
    return click.option("--rotations", "rep", type=RotationRepresentation(), default="quat", show_default=True,
                        metavar="REP", help=f"{help_text}: {', '.join(FORM_NAMES)}.")  # fmt: skip


def channels_option(fn: F) -> F:
    """``--channels A,B``: the channels to show, in the clip's order."""
    return click.option("--channels", metavar="A,B,...", help="Only these channels (columns stay in file order).")(fn)


def time_range_options(noun: str) -> Callable[[F], F]:
    """``--start`` and ``--end``, shared by the commands that sample time."""

    def decorate(fn: F) -> F:
        fn = click.option("--end", type=float, metavar="T", help=f"Last {noun} time (default: the clip's end).")(fn)
        return click.option("--start", type=float, metavar="T", help=f"First {noun} time (default: the clip's start).")(
            fn
        )

    return decorate


def max_option(name: str, default: int, help_text: str) -> Callable[[F], F]:
    """A ``--max-...`` limit on how much output a command may produce."""
    return click.option(name, type=click.IntRange(1), default=default, show_default=True, metavar="N", help=help_text)


def size_option(help_text: str) -> Callable[[F], F]:
    """``--size WxH`` in pixels (16 to 8000 a side)."""
    return click.option("--size", type=PixelSize(), metavar="WxH", help=help_text)
