"""Files that appear whole or not at all, and output targets that are not plain files.

Every output path goes through :func:`output_target` first, which tells what is there:

- nothing, or a regular file: the output is written to a temporary file beside it (in the
  folder of the file a symlink points to, so the link stays a link) and renamed over it only
  when everything succeeded and is on disk (``fsync``); a replaced file keeps its permission
  bits; a read-only file is refused unless replacing read-only files is allowed
  (:data:`REPLACE_READ_ONLY`, the command line's ``--force``);
- a FIFO, a character device (``/dev/null``, a terminal) or an existing path under ``/dev`` or
  ``/proc`` (``/dev/stdout``, ``/proc/self/fd/1``, even when it is a file the shell opened, perhaps
  to append): written into directly, never renamed over;
- a folder, a socket or a block device: refused.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import shutil
import stat
from collections.abc import Iterator
from typing import IO, NamedTuple

from ..errors import OutputError

__all__ = ["REPLACE_READ_ONLY", "OutputError", "Target", "atomic_file", "atomic_path", "output_target", "same_file"]

REPLACE_READ_ONLY: contextvars.ContextVar[bool] = contextvars.ContextVar("animcli_replace_read_only", default=False)
TEMP_PREFIX = ".animcli-"
DESCRIPTOR_FOLDERS = ("/dev/", "/proc/")  # paths that name an open descriptor (/dev/stdout, /proc/self/fd/1)


class Target(NamedTuple):
    """Where an output goes: ``path`` to write (a symlink's target for a file), ``direct`` when it
    is written into as it is (a FIFO or a device), ``mode`` the permission bits to keep (``None``
    for a new file)."""

    path: str
    direct: bool
    mode: int | None


def output_target(path: str) -> Target:
    """What writing ``path`` means (see the module's docstring); :class:`OutputError` for a
    target that cannot be written."""
    try:
        st: os.stat_result | None = os.stat(path)  # follows symlinks
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    real = os.path.realpath(path)
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise OutputError(f"{path}: is a folder")
    if st is not None and (stat.S_ISFIFO(st.st_mode) or stat.S_ISCHR(st.st_mode)):
        return Target(path, True, None)
    if st is not None and not stat.S_ISREG(st.st_mode):
        kind = "a socket" if stat.S_ISSOCK(st.st_mode) else "a block device" if stat.S_ISBLK(st.st_mode) else "special"
        raise OutputError(f"{path}: is {kind}; animcli writes regular files, FIFOs and character devices")
    if st is not None and (os.path.abspath(path).startswith(DESCRIPTOR_FOLDERS) or real.startswith(DESCRIPTOR_FOLDERS)):
        return Target(path, True, None)  # /dev/stdout redirected to a file (>> log): the shell's file, written into
    folder = os.path.dirname(real)
    if not os.path.isdir(folder):
        raise OutputError(f"{path}: folder {os.path.dirname(os.path.abspath(path))} does not exist")
    if st is not None:
        read_only = not (st.st_mode & 0o222) or not os.access(real, os.W_OK)
        if read_only and not REPLACE_READ_ONLY.get():
            raise OutputError(f"{path}: is read-only; --force replaces it")
        return Target(real, False, stat.S_IMODE(st.st_mode))
    return Target(real, False, None)


@contextlib.contextmanager
def atomic_file(path: str, mode: str = "w") -> Iterator[IO]:
    """A stream for ``path``: a temporary file beside it, renamed over ``path`` only on success
    (on any failure, Ctrl-C or a signal, removed, and an existing ``path`` left untouched); a
    FIFO or device is written into directly."""
    target = output_target(path)
    if target.direct:  # appending: a file behind /dev/stdout keeps what the shell's >> kept (w truncated it)
        with _wrapped(path), _open(target.path, mode.replace("w", "a")) as fh:
            yield fh
        return
    with _replacing(path, target, ".tmp") as tmp:
        with _wrapped(path), _open(tmp, mode) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())


@contextlib.contextmanager
def atomic_path(path: str, suffix: str = ".tmp") -> Iterator[str]:
    """A temporary file's path beside ``path`` (ending in ``suffix``, for tools that tell a format
    by it), renamed over ``path`` only when the block succeeds; removed on any failure. A FIFO or
    device target receives the finished file's bytes instead."""
    target = output_target(path)
    if not target.direct:
        with _replacing(path, target, suffix) as tmp, _wrapped(path):
            yield tmp
            _fsync(tmp)
        return
    import tempfile

    with tempfile.TemporaryDirectory(prefix="animcli-") as folder:
        tmp = os.path.join(folder, "out" + suffix)
        with _wrapped(path):
            yield tmp
        with _wrapped(path), open(tmp, "rb") as src, open(target.path, "ab") as dst:
            shutil.copyfileobj(src, dst, 1 << 20)


@contextlib.contextmanager
def _replacing(path: str, target: Target, suffix: str) -> Iterator[str]:
    """A new temporary file beside ``target.path``, given the target's mode and renamed over it
    when the block ends without an error; removed otherwise."""
    import tempfile  # only commands that write files pay for it

    try:
        fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=suffix, dir=os.path.dirname(target.path))
        os.close(fd)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    try:
        yield tmp
        with _wrapped(path):
            os.chmod(tmp, target.mode if target.mode is not None else 0o666 & ~_umask())
            os.replace(tmp, target.path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def _wrapped(path: str) -> Iterator[None]:
    """``OSError`` as one :class:`OutputError` line naming ``path``."""
    try:
        yield
    except (OutputError, BrokenPipeError):  # a closed pipe ends quietly, as on standard output
        raise
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None


def _open(path: str, mode: str) -> IO:
    return open(path, mode) if "b" in mode else open(path, mode, newline="", encoding="utf-8")


def _fsync(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def same_file(a: str, b: str) -> bool:
    """Whether two paths name the same existing file."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False
