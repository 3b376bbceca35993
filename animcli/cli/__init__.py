"""The ``animcli`` command line: parse options, call the library, write, map errors to exits."""

from __future__ import annotations

from .main import main

__all__ = ["main"]
