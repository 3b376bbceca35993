"""What the commands share: reading the clip, one-line errors and exit codes, output targets."""

from __future__ import annotations

import contextlib
import functools
import os
import sys
from collections.abc import Callable, Iterable, Iterator
from typing import IO, Any, TypeVar

import click

from ..clip import Clip
from ..errors import AnimcliError, ClipWarning, UsageError, suggestion
from ..output.atomic import atomic_file, same_file

F = TypeVar("F", bound=Callable[..., Any])
PROG = "animcli"


def error_line(message: str) -> None:
    """One ``animcli: error: ...`` line on standard error."""
    click.echo(f"{PROG}: error: {message}", err=True)


def warn(message: str | ClipWarning) -> None:
    """One ``animcli: warning: ...`` line on standard error."""
    click.echo(f"{PROG}: warning: {message}", err=True)


SAME_WARNINGS = 10  # warnings of one kind about one channel shown before the rest are counted


def warn_all(warnings: Iterable[ClipWarning], more: str = "animcli check --format json lists them all") -> None:
    """Warnings on standard error, written at once: of each kind (``code``) about one channel the
    first ``SAME_WARNINGS``, then one line counting the rest (a take of noisy keys can have a
    warning for every key: 100,000 lines help nobody, and cost seconds to print)."""
    lines: list[str] = []
    seen: dict[tuple[str, str], int] = {}
    counted: dict[tuple[str, str], tuple[int, ClipWarning]] = {}  # the line that counts the rest
    ctx = click.get_current_context(silent=True)
    quiet = ctx is not None and ctx.meta.get("animcli.quiet")
    for w in warnings:
        if w.level == "info":  # worth knowing, never a problem: an informational line (-q drops it)
            if not quiet:
                lines.append(f"{PROG}: info: {w}\n")
            continue
        key = (w.where.split(".keys[", 1)[0], w.code)
        seen[key] = seen.get(key, 0) + 1
        if seen[key] <= SAME_WARNINGS:
            lines.append(f"{PROG}: warning: {w}\n")
        elif key not in counted:
            counted[key] = (len(lines), w)
            lines.append("")
    for key, (at, w) in counted.items():
        rest = seen[key] - SAME_WARNINGS
        note = ClipWarning(f"{rest:,} more {w.code} warnings like these ({more})", w.file, where=key[0])
        lines[at] = f"{PROG}: warning: {note}\n"
    if lines:
        click.echo("".join(lines), err=True, nl=False)


def info(message: str) -> None:
    """An ``animcli: ...`` line on standard error (what was written, per-channel reports),
    unless the command was given ``--quiet``."""
    ctx = click.get_current_context(silent=True)
    if ctx is None or not ctx.meta.get("animcli.quiet"):
        click.echo(f"{PROG}: {message}", err=True)


def quiet_option(fn: F) -> F:
    """``-q/--quiet``: no informational lines on standard error (warnings and errors stay)."""

    def remember(ctx: click.Context, _param: click.Parameter, value: bool) -> bool:
        ctx.meta["animcli.quiet"] = value
        return value

    return click.option("-q", "--quiet", is_flag=True, callback=remember, expose_value=False, is_eager=True,
                        help="No informational lines on standard error (warnings and errors stay).")(fn)  # fmt: skip


def force_option(fn: F) -> F:
    """``--force``: an output file that is read-only is replaced too (its mode is kept)."""

    def remember(_ctx: click.Context, _param: click.Parameter, value: bool) -> bool:
        from ..output.atomic import REPLACE_READ_ONLY

        REPLACE_READ_ONLY.set(value)
        return value

    return click.option("--force", is_flag=True, callback=remember, expose_value=False,
                        help="Replace the output file even when it is read-only.")(fn)  # fmt: skip


def debug_option(fn: F) -> F:
    """``--debug``: show the full traceback on errors (the one debug path, added by ``handles_errors``)."""
    return click.option("--debug", is_flag=True, help="Show the full traceback on errors.")(fn)


def handles_errors(fn: F) -> F:
    """Turn library errors into one line on stderr and exit 1; a closed pipe ends quietly."""

    @functools.wraps(fn)
    def wrapper(*args: Any, debug: bool = False, **kwargs: Any) -> Any:
        try:
            result = fn(*args, **kwargs)
            sys.stdout.flush()  # a full or closed standard output fails here, as an error, not at exit
            return result
        except UsageError as exc:  # the same line and exit 2 as click's own usage errors
            if debug:
                _print_exc()
            raise click.UsageError(str(exc), ctx=click.get_current_context(silent=True)) from None
        except AnimcliError as exc:
            if debug:
                _print_exc()
            error_line(str(exc))
            sys.exit(exc.exit_code)
        except BrokenPipeError:
            _quiet_stdout()
            sys.exit(0)
        except OSError as exc:  # standard output closed, full (>/dev/full) or failing
            if debug:
                _print_exc()
            error_line(os_error_line(exc))
            sys.exit(1)
        except KeyboardInterrupt as exc:
            cause = f" by {exc.args[0]}" if exc.args and str(exc.args[0]).startswith("SIG") else ""
            error_line(f"interrupted{cause}; nothing was written")
            sys.exit(1)
        except click.exceptions.Exit:
            raise
        except click.ClickException:
            raise
        except MemoryError:
            error_line("out of memory (try fewer samples)")
            sys.exit(1)
        except Exception as exc:
            if debug:
                _print_exc()
            error_line(f"internal error: {type(exc).__name__}: {exc} (run with --debug and report it)")
            sys.exit(1)

    return debug_option(wrapper)  # type: ignore[return-value]


def os_error_line(exc: OSError) -> str:
    """The one line for an ``OSError`` that reached the command line: a file's with its name,
    else one of writing standard output (the only stream written without a name)."""
    if exc.filename:
        return f"{exc.filename}: {exc.strerror or exc}"
    return f"cannot write to standard output: {exc.strerror or exc}"


class ClosedStream:
    """Standard output when the process was started with it closed (``>&-``): every write fails
    with one ``OSError`` ("standard output is closed"), so a command's data is never silently
    lost; its descriptor is held by ``/dev/null`` so no file opened later takes it."""

    def __init__(self, name: str) -> None:
        self.name = name

    def _closed(self, *_args: Any, **_kwargs: Any) -> Any:
        import errno

        raise OSError(errno.EBADF, f"{self.name} is closed")

    write = writelines = _closed

    @property
    def buffer(self) -> Any:
        return self

    def flush(self) -> None:
        """Nothing to flush."""

    def isatty(self) -> bool:
        """Never a terminal."""
        return False


def guard_standard_streams() -> None:
    """Give every closed standard descriptor (0, 1, 2) ``/dev/null``, so that no file animcli opens
    becomes one of them (a closed fd 1 made the first output file standard output); a closed
    standard output becomes a :class:`ClosedStream` (writing fails), a closed standard input
    stays ``None`` (reading ``-`` says it is closed)."""
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            null = os.open(os.devnull, os.O_RDWR)
            if null != fd:
                os.dup2(null, fd)
                os.close(null)
            if fd == 1:
                sys.stdout = ClosedStream("standard output")  # type: ignore[assignment]


def _quiet_stdout() -> None:
    # Python flushes stdout at exit; point it at /dev/null so that flush cannot fail again
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())


def read_clip(path: str, animation: str | None = None) -> Clip:
    """Any readable source (a path, or ``-`` for standard input, told by its content) as a clip;
    ``animation`` picks one of a glTF file's animations."""
    from ..formats import read_clip as read

    return read(path, animation=animation)


def animation_option(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``--animation NAME|INDEX``: which animation of a glTF file (default: the first)."""
    return click.option("--animation", metavar="NAME|INDEX", default=None,
                        help="Which animation of a glTF file to read (its name or index; default 0).")(fn)  # fmt: skip


def pick_channels(available: list[str], text: str | None) -> list[str]:
    """The channels ``--channels A,B`` names, in the clip's order (all when ``text`` is empty)."""
    if not text:
        return available
    wanted = [c.strip() for c in text.split(",") if c.strip()]
    for c in wanted:
        if c not in available:
            raise click.BadParameter(f"no channel {c!r}{suggestion(c, available)}; the clip has "
                                     f"{', '.join(available)}", param_hint="--channels")  # fmt: skip
    return [c for c in available if c in wanted]


def check_output_target(output: str | None, inputs: list[str]) -> None:
    """Refuse ``-o`` onto an input file (usage error, exit 2)."""
    if output in (None, "-"):
        return
    assert output is not None
    for path in inputs:
        if path != "-" and (same_file(output, path) or os.path.abspath(output) == os.path.abspath(path)):
            raise click.UsageError(f"-o {output} would overwrite the input; choose another file")


@contextlib.contextmanager
def text_output(output: str | None) -> Iterator[IO[str]]:
    """Standard output, or an atomically written file."""
    if output in (None, "-"):
        yield sys.stdout
        return
    assert output is not None
    with atomic_file(output, "w") as fh:
        yield fh


def progress_bar() -> Callable[[int, int], None] | None:
    """A progress bar on standard error for people (a terminal), none for pipelines."""
    if not sys.stderr.isatty():
        return None

    def show(done: int, total: int) -> None:
        width = 30
        filled = width * done // total
        end = "\n" if done == total else ""
        sys.stderr.write(f"\ranimcli: rendering [{'#' * filled}{'.' * (width - filled)}] {done}/{total}{end}")
        sys.stderr.flush()

    return show


def _print_exc() -> None:
    import traceback  # only for --debug

    traceback.print_exc()
