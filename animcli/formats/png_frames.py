"""The folder of PNG frames that ``render -o DIR/`` writes into, and the rules that keep it safe.

A folder is used only when it does not exist yet, is empty, or holds nothing but
``frame_*.png`` files (left by an earlier render; those are replaced). Anything else in it,
and the input's own folder, is refused before any work, so a render never deletes a user's
files. A hidden ``.animcli-*`` folder of frames (what a killed render leaves) is not counted and
is cleared by the next render. New frames are written into a hidden temporary folder first and moved into place only
when every frame is done; an existing folder keeps its mode.
"""

from __future__ import annotations

import fnmatch
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable

from ..errors import OutputError
from ..output.atomic import TEMP_PREFIX

FRAME_PATTERN = "frame_*.png"


def frame_name(k: int) -> str:
    """``frame_00000.png`` for frame ``k`` (counted from 0)."""
    return f"frame_{k:05d}.png"


def check_frames_folder(folder: str, inputs: Iterable[str] = ()) -> str:
    """The absolute path of ``folder`` when it may receive frames; :class:`OutputError` otherwise.

    ``inputs`` are the command's input paths (``-`` for standard input is ignored): their own
    folders are refused, whatever they hold.
    """
    target = os.path.abspath(folder)
    parent = os.path.dirname(target)
    if not os.path.isdir(parent):
        raise OutputError(f"{folder}: folder {parent} does not exist")
    if os.path.exists(target) and not os.path.isdir(target):
        raise OutputError(f"{folder}: exists and is not a folder")
    for path in inputs:
        if path != "-" and os.path.exists(path) and _same_folder(os.path.dirname(os.path.abspath(path)), target):
            raise OutputError(f"{folder}: is the folder of the input {path}; frames go into a folder of their own")
    if os.path.isdir(target):
        try:
            entries = sorted(os.listdir(target))
        except OSError as exc:
            raise OutputError(f"{folder}: cannot read: {exc.strerror or exc}") from None
        for name in entries:
            if _own_temporary(os.path.join(target, name)):
                continue  # left by a render that was killed: cleared when frames are written
            if not (fnmatch.fnmatchcase(name, FRAME_PATTERN) and os.path.isfile(os.path.join(target, name))):
                raise OutputError(f"{folder}: holds {name!r}, which is not a frame_*.png file; frames are only "
                                  "written into an empty folder or one of earlier frames")  # fmt: skip
    return target


def _own_temporary(path: str) -> bool:
    """A hidden ``.animcli-*`` folder holding only ``frame_*.png`` files: a killed render's."""
    name = os.path.basename(path)
    if not name.startswith(TEMP_PREFIX) or os.path.islink(path) or not os.path.isdir(path):
        return False
    try:
        return all(fnmatch.fnmatchcase(n, FRAME_PATTERN) for n in os.listdir(path))
    except OSError:
        return False


def _same_folder(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.normcase(a) == os.path.normcase(b)


def write_frames_folder(folder: str, frames: Iterable[object], count: int,
                        progress: Callable[[int, int], None] | None = None) -> None:  # fmt: skip
    """Save ``frames`` (``PIL.Image``) as ``frame_00000.png``, ... in ``folder``.

    Frames are written into a hidden temporary folder (inside ``folder`` when it exists, beside
    it otherwise) and moved into place only when all are done; earlier ``frame_*.png`` files
    beyond the new count are removed then. On failure nothing in ``folder`` has changed.
    """
    target = check_frames_folder(folder)
    exists = os.path.isdir(target)
    if exists:
        for name in os.listdir(target):
            if _own_temporary(os.path.join(target, name)):
                shutil.rmtree(os.path.join(target, name), ignore_errors=True)
    home = target if exists else os.path.dirname(target)
    try:
        tmp = tempfile.mkdtemp(prefix=TEMP_PREFIX, dir=home)
    except OSError as exc:
        raise OutputError(f"{folder}: cannot write: {exc.strerror or exc}") from None
    try:
        written = []
        for k, frame in enumerate(frames):
            name = frame_name(k)
            frame.save(os.path.join(tmp, name), format="PNG")  # type: ignore[attr-defined]
            written.append(name)
            if progress:
                progress(k + 1, count)
        if not exists:
            os.mkdir(target)  # the usual mode for a new folder (umask applies)
        keep = set(written)
        for name in written:
            os.replace(os.path.join(tmp, name), os.path.join(target, name))
        for name in os.listdir(target):
            if fnmatch.fnmatchcase(name, FRAME_PATTERN) and name not in keep:
                os.unlink(os.path.join(target, name))
    except OSError as exc:
        raise OutputError(f"{folder}: cannot write: {exc.strerror or exc}") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def write(scene: object, folder: str, fps: float, progress: Callable[[int, int], None] | None = None) -> None:
    """The animation writer: ``frame_00000.png``, ... of ``scene`` in ``folder`` (``fps`` is not
    stored in PNG files)."""
    from ..output.render import frames

    write_frames_folder(folder, frames(scene), scene.frames, progress)  # type: ignore[arg-type, attr-defined]
