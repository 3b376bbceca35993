"""The command group and its commands."""

from __future__ import annotations

import os
import sys

import click
import numpy as np

from .. import __version__
from ..errors import UsageError, suggestion
from .common import (
    Failure,
    check_output_target,
    handles_errors,
    max_option,
    parse_csv_floats,
    read_clip,
    text_output,
    time_range_options,
    warn,
)

MAX_GRID = 10_000_000


@click.group(context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="animcli")
def cli() -> None:
    """Keyframes in, motion out.

    \b
    A clip is a YAML file of channels keyed over time (numbers, vectors, orientations).
    animcli interpolates them and writes samples, plots or animations:

    \b
      animcli interpolate arm.yaml -o arm.csv        # samples at the clip's fps
      animcli interpolate arm.yaml --samples 5       # five rows to the terminal
      animcli check arm.yaml                         # validate, warn about surprises
      animcli convert euler:ZYX quat 90 0 0          # one orientation, another form

    Run 'animcli COMMAND --help' for each command's options and examples.
    """


def _channel_list(clip_channels: list[str], text: str | None) -> list[str]:
    if not text:
        return clip_channels
    wanted = [c.strip() for c in text.split(",") if c.strip()]
    for c in wanted:
        if c not in clip_channels:
            raise click.BadParameter(f"no channel {c!r}{suggestion(c, clip_channels)}; the clip has "
                                     f"{', '.join(clip_channels)}", param_hint="--channels")  # fmt: skip
    return [c for c in clip_channels if c in wanted]


@cli.command()
@click.argument("clip", metavar="CLIP")
@click.option("-o", "--output", metavar="OUT", help="Write here (atomically) instead of standard output.")
@click.option("--fps", type=float, help="Samples per second (default: the clip's fps).")
@click.option("--step", type=float, metavar="DT", help="Seconds between samples.")
@click.option("--samples", type=int, metavar="N", help="N evenly spaced samples, both ends included.")
@click.option("--times", metavar="T1,T2,...", help="Exactly these sample times.")
@time_range_options("sample")
@click.option("--channels", metavar="A,B", help="Only these channels (columns stay in file order).")
@click.option(
    "--rotations",
    "rep",
    default="quat",
    metavar="REP",
    show_default=True,
    help="quat, matrix, rotvec, axis-angle, euler:ORDER or rpy (angles in the clip's units).",
)
@click.option("--joints", is_flag=True, help="Append each skeleton joint's world origin (JOINT.px, .py, .pz).")
@click.option("--derivative", is_flag=True, help="Append time derivatives (angular velocity for rotations).")
@click.option("--format", "fmt", type=click.Choice(["csv", "tsv", "json"]), default="csv", show_default=True)
@click.option(
    "--precision",
    type=click.IntRange(1, 17),
    metavar="DIGITS",
    help="Significant digits (default: shortest exact round trip).",
)
@max_option("--max-samples", MAX_GRID, "Refuse --fps/--step grids longer than this (explicit --samples are trusted).")
@handles_errors
def interpolate(clip: str, output: str | None, fps: float | None, step: float | None, samples: int | None,
                times: str | None, start: float | None, end: float | None, channels: str | None, rep: str,
                joints: bool, derivative: bool, fmt: str, precision: int | None, max_samples: int) -> None:  # fmt: skip
    """Sample a clip's channels to CSV, TSV or JSON.

    \b
    Examples:
      animcli interpolate arm.yaml                       # CSV on stdout at the clip's fps
      animcli interpolate arm.yaml -o arm.csv --fps 60
      animcli interpolate arm.yaml --times 0,0.5,1 --channels theta1,head
      animcli interpolate arm.yaml --rotations euler:ZYX --derivative --format json
      cat arm.yaml | animcli interpolate - | python -c "import pandas, sys; print(pandas.read_csv(sys.stdin))"

    Columns: t, then per channel in file order: NAME (scalar), NAME.0 NAME.1 ... (vector),
    NAME.w NAME.x NAME.y NAME.z (rotation as quat; see --rotations for the others).
    """
    from ..output.table import Representation, TableSpec, write_delimited, write_json
    from ..timegrid import TimeGrid

    try:
        representation = Representation.parse(rep)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--rotations") from None
    explicit = parse_csv_floats(times, "--times") if times is not None else None
    TimeGrid.check_flags(fps=fps, step=step, samples=samples, times=explicit, start=start, end=end)
    check_output_target(output, [clip])
    loaded = read_clip(clip)
    names = _channel_list(list(loaded.channels), channels)
    grid = TimeGrid.for_clip(loaded.start, loaded.end, loaded.fps, fps=fps, step=step, samples=samples,
                             times=explicit, start=start, end=end, max_samples=max_samples)  # fmt: skip
    extra = None
    if joints:
        if loaded.skeleton is None:
            raise Failure(f"{loaded.source}: --joints needs a skeleton, and this clip has none")
        from functools import partial

        from ..skeleton import joint_columns

        extra = partial(joint_columns, loaded, loaded.skeleton)

    spec = TableSpec(loaded, names, representation, derivative, extra)
    header = spec.header()
    chunk = 8192
    blocks = spec.chunks(grid.chunk(a, min(a + chunk, len(grid))) for a in range(0, len(grid), chunk))
    with text_output(output) as fh:
        if fmt == "json":
            write_json(fh, header, blocks, precision)
        else:
            write_delimited(fh, header, blocks, "," if fmt == "csv" else "\t", precision, len(grid))


@cli.command()
@click.argument("clip", metavar="CLIP")
@handles_errors
def check(clip: str) -> None:
    """Validate a clip; print a summary and warnings. Exit 0 if it is usable, 1 if not.

    \b
    Examples:
      animcli check arm.yaml
      cat arm.yaml | animcli check -

    Warnings: cubic channels that overshoot their keys (pchip does not), keys that were
    renormalised or projected, Euler-keyed orientations passing through gimbal lock, keys
    more than 180 degrees apart with 'shortest: false', sign flips between quaternion keys.
    """
    from ..checks import clip_warnings, summary

    loaded = read_clip(clip)
    for line in summary(loaded):
        click.echo(line)
    for w in clip_warnings(loaded):
        warn(w)


@cli.command(context_settings={"ignore_unknown_options": True})
@click.argument("source", metavar="FROM")
@click.argument("target", metavar="TO")
@click.argument("values", nargs=-1, type=float)
@click.option("--radians", is_flag=True, help="Angles in radians (default degrees).")
@click.option("--precision", type=click.IntRange(1, 17), metavar="DIGITS", help="Significant digits.")
@handles_errors
def convert(source: str, target: str, values: tuple[float, ...], radians: bool, precision: int | None) -> None:
    """Convert orientations between representations.

    FROM and TO are quat (w x y z), matrix (9 numbers, row-major), rotvec, axis-angle
    (ax ay az angle), euler:ORDER (any of the 24 orders, e.g. euler:ZYX or euler:xyz) or rpy
    (roll pitch yaw). Angles are degrees unless --radians. With no VALUES, each line of
    standard input is one orientation (numbers separated by spaces or commas).

    \b
    Examples:
      animcli convert euler:ZYX quat 90 0 0
      animcli convert matrix rotvec 1 0 0 0 0 -1 0 1 0
      printf '0 0 90\\n0 90 0\\n' | animcli convert rpy axis-angle
    """
    from ..convert import convert_rows, parse_form
    from ..output.formatting import number_formatter

    try:
        src, dst = parse_form(source), parse_form(target)
    except ValueError as exc:
        raise click.UsageError(str(exc)) from None
    rows: list[list[float]]
    if values:
        rows = [list(values)]
    else:
        rows = []
        for n, line in enumerate(sys.stdin, 1):
            line = line.replace(",", " ").strip()
            if not line or line.startswith("#"):
                continue
            try:
                rows.append([float(x) for x in line.split()])
            except ValueError:
                raise Failure(f"<stdin>:{n}: expected numbers, found {line!r}") from None
    out, notes = convert_rows(src, dst, rows, degrees=not radians)
    for note in notes:
        warn(note)
    fmt = number_formatter(precision)
    stdout = sys.stdout
    for row in out:
        stdout.write(" ".join(fmt(float(x) + 0.0) for x in row) + "\n")


def main(argv: list[str] | None = None) -> None:
    """Entry point: usage errors become one line on stderr with exit status 2."""
    args = sys.argv[1:] if argv is None else argv
    if "--debug" not in args:
        # stderr carries our messages only: overflow in a user's numbers shows as inf/nan in
        # the output, not as a numpy warning; library warnings (matplotlib's) stay quiet too
        import warnings

        warnings.simplefilter("ignore")
        np.seterr(all="ignore")
    try:
        cli.main(args=args, prog_name="animcli", standalone_mode=False)
    except click.exceptions.UsageError as exc:
        hint = f" (see 'animcli {exc.ctx.info_name} --help')" if exc.ctx is not None and exc.ctx.parent else ""
        if exc.ctx is not None and exc.ctx.parent is None:
            hint = " (see 'animcli --help')"
        click.echo(f"animcli: error: {exc.format_message()}{hint}", err=True)
        sys.exit(2)
    except click.exceptions.Abort:
        click.echo("animcli: error: interrupted; nothing was written", err=True)
        sys.exit(1)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.ClickException as exc:
        click.echo(f"animcli: error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code)


def _parse_size(text: str | None, option: str = "--size") -> tuple[int, int] | None:
    if text is None:
        return None
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise click.BadParameter(f"expected WIDTHxHEIGHT in pixels, like 800x600, found {text!r}",
                                 param_hint=option) from None  # fmt: skip
    if not (16 <= w <= 8000 and 16 <= h <= 8000):
        raise click.BadParameter("each side must be 16 to 8000 pixels", param_hint=option)
    return w, h


@cli.command()
@click.argument("source", metavar="CLIP|SAMPLES.csv|-")
@click.option(
    "-o", "--output", required=True, metavar="OUT.{png,svg,pdf}", help="The picture (format from the extension)."
)
@click.option("--channels", metavar="A,B", help="Only these channels.")
@click.option(
    "--rotations",
    "rep",
    default="quat",
    show_default=True,
    metavar="REP",
    help="How rotation channels are shown: quat, matrix, rotvec, axis-angle, euler:ORDER, rpy.",
)
@click.option("--compare", metavar="MODE,MODE,...", help="Overlay the same keys interpolated by several modes.")
@click.option("--velocity", is_flag=True, help="Add speed panels (|angular velocity| for rotations).")
@click.option("--sphere", is_flag=True, help="Draw each rotation's path of R·x on the unit sphere.")
@click.option("--size", metavar="WxH", help="Picture size in pixels (default 1000 wide, 190 per panel).")
@handles_errors
def plot(source: str, output: str, channels: str | None, rep: str, compare: str | None, velocity: bool,
         sphere: bool, size: str | None) -> None:  # fmt: skip
    """Plot channels over time, with the keys marked, from a clip or a sample table.

    \b
    Examples:
      animcli plot arm.yaml -o arm.png
      animcli plot arm.yaml -o head.svg --channels head --rotations euler:ZYX --velocity
      animcli plot tumble.yaml -o modes.png --compare slerp,nlerp,squad,spline --velocity --sphere
      animcli interpolate arm.yaml | animcli plot - -o curves.pdf

    Each channel gets a panel; key markers show the mode of the segment leaving each key and
    the extrapolated part of a curve is dashed. --compare shows why slerp beats lerp (constant
    speed) and why squad and spline beat slerp (no jumps in angular velocity at the keys).
    """
    from ..output.plot import draw, plot_format
    from ..output.plot_data import check_compare_modes, from_clip, from_table, table_channels
    from ..output.samples_table import looks_like_table, parse_table
    from ..output.table import Representation

    try:
        plot_format(output)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="-o") from None
    pixels = _parse_size(size)
    try:
        representation = Representation.parse(rep)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--rotations") from None
    modes = [m.strip() for m in compare.split(",") if m.strip()] if compare else None
    if modes:
        try:
            check_compare_modes(modes)
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--compare") from None
    check_output_target(output, [source])
    raw, name = _read_source(source)
    text = raw.decode("utf-8-sig", errors="replace")
    if name.lower().endswith((".csv", ".tsv")) or looks_like_table(text):
        if velocity or sphere or modes:
            raise click.UsageError("--velocity, --sphere and --compare need a clip, not a sample table")
        header, table = parse_table(text, name)
        names = _channel_list(table_channels(header), channels) if channels else None
        data = from_table(os.path.splitext(os.path.basename(name))[0], header, table, names, source=name)
    else:
        from .. import loader

        clip = loader.loads(raw, source=name)
        names = _channel_list(list(clip.channels), channels)
        data = from_clip(clip, names, representation, velocity, sphere, modes)
        for w in data.warnings:
            warn(w)
    draw(data, output, pixels)
    click.echo(f"animcli: wrote {output}", err=True)


def _read_source(path: str) -> tuple[bytes, str]:
    if path == "-":
        return sys.stdin.buffer.read(), "<stdin>"
    try:
        with open(path, "rb") as fh:
            return fh.read(), path
    except FileNotFoundError:
        raise Failure(f"{path}: no such file") from None
    except OSError as exc:
        raise Failure(f"{path}: cannot read: {exc.strerror or exc}") from None


MAX_FRAMES = 20_000


@cli.command()
@click.argument("clip", metavar="CLIP")
@click.option("-o", "--output", required=True, metavar="OUT.gif|DIR/", help="A GIF, or a folder of PNG frames.")
@click.option("--fps", type=float, help="Frames per second (default: render.fps, else the clip's fps).")
@click.option("--size", metavar="WxH", help="Frame size in pixels (default 480x480 or render.size).")
@time_range_options("frame")
@click.option("--camera", metavar="AZ,EL", help="3D camera azimuth and elevation in degrees (default -60,30).")
@max_option("--max-frames", MAX_FRAMES, "Refuse animations longer than this.")
@handles_errors
def render(clip: str, output: str, fps: float | None, size: str | None, start: float | None, end: float | None,
           camera: str | None, max_frames: int) -> None:  # fmt: skip
    """Animate the clip's skeleton (or its rotation channels as boxes) to a GIF or PNG frames.

    \b
    Examples:
      animcli render arm.yaml -o arm.gif
      animcli render arm.yaml -o frames/ --fps 24 --size 640x480
      animcli render robot.yaml -o robot.gif --camera 30,20
      animcli render tumble.yaml -o tumble.gif --start 0 --end 2

    The view is fitted once to the whole motion, so the figure never leaves the frame. 3D
    skeletons use an orthographic camera (render.projection: perspective for perspective) with
    z up; a clip with rotation channels and no skeleton shows one box per channel.
    """
    from ..output.render import write_gif, write_png_folder
    from ..output.scene import Settings, build_scene
    from ..timegrid import TimeGrid

    is_gif = output.lower().endswith(".gif")
    is_dir = output.endswith(("/", os.sep)) or os.path.isdir(output)
    if not (is_gif or is_dir):
        raise click.BadParameter("name a .gif file or a folder ending in /", param_hint="-o")
    TimeGrid.check_flags(fps=fps, start=start, end=end)  # the same checks as interpolate's, before any work
    pixels = _parse_size(size)
    cam = None
    if camera is not None:
        cam_values = parse_csv_floats(camera, "--camera")
        if len(cam_values) != 2:
            raise click.BadParameter("expected AZ,EL in degrees", param_hint="--camera")
        cam = (cam_values[0], cam_values[1])
    check_output_target(output, [clip])
    if is_dir:
        from ..output.frames_folder import check_frames_folder

        check_frames_folder(output, [clip])  # before any work: never a folder of the user's files
    loaded = read_clip(clip)
    if loaded.skeleton is None and not any(c.kind == "rotation" for c in loaded.channels.values()):
        raise Failure(f"{loaded.source}: nothing to render: the clip has no skeleton and no rotation channels")
    rate = fps or loaded.render.get("fps") or loaded.fps
    if is_gif:
        rate = _gif_rate(rate, fps is not None)
    grid = TimeGrid.for_clip(loaded.start, loaded.end, rate, start=start, end=end, max_samples=max_frames,
                             noun="frames")  # fmt: skip
    settings = Settings.from_clip(loaded, size=pixels, camera=cam)
    scene = build_scene(loaded, grid.all(), settings)
    progress = _progress_bar() if sys.stderr.isatty() else None
    if is_gif:
        write_gif(scene, output, rate, progress)
    else:
        write_png_folder(scene, output, progress)
    if progress:
        sys.stderr.write("\n")
    click.echo(f"animcli: wrote {output} ({len(grid)} frames, {settings.size[0]}x{settings.size[1]})", err=True)


def _gif_rate(rate: float, from_flag: bool) -> float:
    """The frame rate a GIF can play: at most 50 fps (with a warning), at least one frame per 655.35 s."""
    from ..output.render import GIF_MAX_DELAY_CS, GIF_MAX_FPS

    if rate > GIF_MAX_FPS:
        warn(f"a GIF plays at most {GIF_MAX_FPS:g} fps (browsers slow shorter delays to 100 ms); "
             f"frames at {rate:g} fps dropped to {GIF_MAX_FPS:g} fps (PNG frames keep every one)")  # fmt: skip
        return GIF_MAX_FPS
    if 100.0 / rate > GIF_MAX_DELAY_CS:
        message = (f"a GIF frame lasts at most {GIF_MAX_DELAY_CS / 100:g} s, and {rate:g} fps asks "
                   f"{1 / rate:g} s per frame; give a higher --fps or write PNG frames")  # fmt: skip
        raise UsageError(message) if from_flag else Failure(message)
    return rate


def _progress_bar():  # type: ignore[no-untyped-def]
    def show(done: int, total: int) -> None:
        width = 30
        filled = width * done // total
        sys.stderr.write(f"\ranimcli: rendering [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
        sys.stderr.flush()

    return show
