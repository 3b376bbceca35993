"""Files in and out: readers and writers in two registries, keyed by name and file suffix.

A **reader** turns the bytes of a file (or standard input, recognised by its content) into a
:class:`~animcli.clip.Clip`; every command takes any readable source as ``CLIP``. A **writer**
puts out a sample table (``kind="table"``: csv, tsv, json) or an animation (``kind="animation"``:
gif, png frames). Implementations live in their own modules and are imported only when used, so
a command pays for no format it does not touch. A new format is one module plus one entry here.
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NamedTuple

from ..errors import ClipError, UsageError

if TYPE_CHECKING:
    from ..clip import Clip


def _load(target: str) -> Callable[..., Any]:
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)  # type: ignore[no-any-return]


class Reader(NamedTuple):
    """``read(data: bytes, source: str) -> Clip`` at ``target`` ("module:function"); ``sniff(data)``
    tells it by content (for ``-`` and unknown suffixes)."""

    name: str
    suffixes: tuple[str, ...]
    help: str
    target: str
    sniff: Callable[[bytes], bool]
    options: tuple[str, ...] = ()  # the reading options it takes (``animation``)

    def read(self, data: bytes, source: str, **options: Any) -> Clip:
        """The clip in ``data`` (the bytes of the file called ``source``); ``options`` that are
        ``None`` are left out, any other this reader does not take is a usage error."""
        given = {k: v for k, v in options.items() if v is not None}
        for key in given:
            if key not in self.options:
                raise UsageError(f"--{key} applies to {', '.join(r.name for r in READERS.values() if key in r.options)}"
                                 f" files, and {source} is read as {self.name}")  # fmt: skip
        return _load(self.target)(data, source, **given)  # type: ignore[no-any-return]


class Writer(NamedTuple):
    """``kind`` is ``table`` (``write(fh, header, blocks, precision, rows)`` into a text stream) or
    ``animation`` (``write(scene, path, fps, progress)``); ``folder`` writers take a folder path."""

    name: str
    suffixes: tuple[str, ...]
    kind: str
    help: str
    target: str
    folder: bool = False
    rate_rule: str = ""  # "module:function" (rate, from_flag) -> (playable rate, warning or None)
    options: tuple[str, ...] = ()  # the writing options it takes (``quality``)

    def write(self, *args: Any, **kwargs: Any) -> Any:
        """Call the writer's function (imported on first use) with these arguments."""
        return _load(self.target)(*args, **kwargs)

    def playable_rate(self, rate: float, from_flag: bool) -> tuple[float, str | None]:
        """The frame rate this format can play (animation writers), and a warning if it differs."""
        return _load(self.rate_rule)(rate, from_flag) if self.rate_rule else (rate, None)  # type: ignore[no-any-return]


def _sniff_gltf(data: bytes) -> bool:
    from .gltf import sniff

    return sniff(data)


def _sniff_bvh(data: bytes) -> bool:
    from .bvh import sniff

    return sniff(data)


def _is_text(data: bytes) -> bool:
    return b"\x00" not in data[:4096]


READERS: dict[str, Reader] = {
    r.name: r
    for r in (
        Reader("gltf", (".gltf", ".glb"), "glTF 2.0 (one animation: --animation NAME|INDEX, default 0)",
               "animcli.formats.gltf:read", _sniff_gltf, ("animation",)),
        Reader("bvh", (".bvh",), "BVH motion capture (position channels replace OFFSETs; --bvh-offsets add)",
               "animcli.formats.bvh:read", _sniff_bvh, ("bvh_offsets",)),
        Reader("yaml", (".yaml", ".yml", ".json"), "animcli clip, YAML format 1, or the same clip as JSON",
               "animcli.loader:loads", _is_text),
    )
}  # fmt: skip

WRITERS: dict[str, Writer] = {
    w.name: w
    for w in (
        Writer("csv", (".csv",), "table", "comma-separated samples, a header row first",
               "animcli.formats.delimited:write_csv"),
        Writer("tsv", (".tsv", ".tab"), "table", "tab-separated samples (gnuplot, spreadsheets)",
               "animcli.formats.delimited:write_tsv"),
        Writer("json", (".json",), "table", "one object with an array per column", "animcli.formats.json_table:write"),
        Writer("gif", (".gif",), "animation", "animated GIF, looping", "animcli.formats.gif:write",
               rate_rule="animcli.formats.gif:playable_rate"),
        Writer("png", ("/",), "animation", "a folder of frame_00000.png, ...", "animcli.formats.png_frames:write",
               folder=True),
        Writer("mp4", (".mp4",), "animation", "H.264 video (needs animcli[video])", "animcli.formats.video:write",
               options=("quality",)),
        Writer("webm", (".webm",), "animation", "VP9 video (needs animcli[video])", "animcli.formats.video:write",
               options=("quality",)),
        Writer("html", (".html", ".htm"), "animation", "a self-contained player page: play, scrub, step, orbit",
               "animcli.formats.html_player:write", options=("keys", "title")),
    )
}  # fmt: skip


def writers(kind: str) -> list[Writer]:
    """The writers of ``kind`` (``table`` or ``animation``), in registry order."""
    return [w for w in WRITERS.values() if w.kind == kind]


def writer_for(path: str | None, kind: str, name: str | None = None) -> Writer:
    """The writer named ``name``, else the one whose suffix ``path`` has (a folder for a path
    ending in ``/`` or naming an existing folder), else for a table without a suffix the first (CSV);
    ``UsageError`` when nothing fits (an unknown suffix: ``out.xlsx``)."""
    choices = writers(kind)
    if name is not None:
        for w in choices:
            if w.name == name:
                return w
        raise UsageError(f"unknown format {name!r}; expected one of {', '.join(w.name for w in choices)}")
    if path in (None, "-"):
        return choices[0]
    assert path is not None
    if path.endswith(("/", os.sep)) or os.path.isdir(path):
        for w in choices:
            if w.folder:
                return w
    low = path.lower()
    for w in choices:
        if not w.folder and low.endswith(w.suffixes):
            return w
    if kind == "table" and not os.path.splitext(os.path.basename(path))[1]:
        return choices[0]  # no suffix (/dev/stdout, a FIFO): CSV
    if kind == "table":
        names = ", ".join(f"{' or '.join(w.suffixes)} ({w.name})" for w in choices)
        raise UsageError(f"cannot tell the table format of {path!r}; name {names}, or give --format")
    names = ", ".join(f"{w.suffixes[0]} ({w.name})" if not w.folder else "a folder ending in / (png frames)"
                      for w in choices)  # fmt: skip
    raise UsageError(f"cannot tell the output format of {path!r}; name {names}")


def reader_for(name: str, data: bytes) -> Reader:
    """The reader for a file ``name`` by its suffix, else by its content."""
    low = name.lower()
    for r in READERS.values():
        if low.endswith(r.suffixes):
            return r
    for r in READERS.values():
        if r.sniff(data):
            return r
    raise ClipError(f"not a file animcli can read (expected {', '.join(READERS)})", file=name)


MAX_STREAM_BYTES = 1024**3  # a pipe or device (standard input, /dev/zero) is read up to this; files whole


def read_bytes(path: str) -> tuple[bytes, str]:
    """The bytes of ``path`` (``-``: standard input) and the name to report it by."""
    if path == "-":
        if sys.stdin is None:
            raise ClipError("standard input is closed", file="<stdin>")
        try:
            return _read_stream(sys.stdin.buffer, "<stdin>"), "<stdin>"
        except (OSError, ValueError) as exc:
            raise ClipError(f"cannot read: {getattr(exc, 'strerror', None) or exc}", file="<stdin>") from None
    return read_file_bytes(path), path


def read_file_bytes(path: str) -> bytes:
    """The bytes of the file ``path``, all of them (``ClipError`` when it cannot be read). A pipe
    or device is read up to :data:`MAX_STREAM_BYTES`, and a longer one refused with that figure."""
    import stat

    try:
        with open(path, "rb") as fh:
            if stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                return fh.read()
            return _read_stream(fh, path)
    except FileNotFoundError:
        raise ClipError("no such file", file=path) from None
    except IsADirectoryError:
        raise ClipError("is a folder, not a clip file", file=path) from None
    except OSError as exc:
        raise ClipError(f"cannot read: {exc.strerror or exc}", file=path) from None


def _read_stream(fh: Any, name: str) -> bytes:
    data = fh.read(MAX_STREAM_BYTES + 1)
    if len(data) > MAX_STREAM_BYTES:
        raise ClipError(f"holds more than {MAX_STREAM_BYTES / 1024**3:g} GiB, the most animcli reads from a pipe "
                        "or device (a file is read whole)", file=name)  # fmt: skip
    return data


def read_clip(path: str, **options: Any) -> Clip:
    """Any readable source (a path, or ``-`` for standard input) as a clip (``options``: see
    :meth:`Reader.read`)."""
    data, name = read_bytes(path)
    return read_clip_bytes(data, name, **options)


def read_clip_bytes(data: bytes, name: str, **options: Any) -> Clip:
    """A clip from the bytes of a file called ``name``, by the reader its suffix or content picks."""
    return reader_for(name, data).read(data, name, **options)


def load(path: str | os.PathLike[str], **options: Any) -> Clip:
    """A clip from the file at ``path``, in any readable format (``-`` is a file name here).
    ``options``: ``animation=`` (glTF: a name or index), ``bvh_offsets="add"`` (BVH)."""
    name = os.fspath(path)
    return read_clip_bytes(read_file_bytes(name), name, **options)
