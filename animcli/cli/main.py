"""The command group and its commands: each parses its options, calls the library, writes."""

from __future__ import annotations

import sys
from typing import Any

import click
import numpy as np

from .. import __version__
from ..clip import Clip
from ..curves.rotation_modes import ROTATION_MODE_TABLE
from ..curves.scalar_modes import SCALAR_MODE_TABLE
from ..errors import counted
from ..formats import READERS, writers
from ..reduction import INTERPS
from ..rotation_forms import FORM_NAMES, ROTATION_FORM_TABLE, Representation
from .common import (
    _quiet_stdout,
    animation_option,
    check_output_target,
    error_line,
    force_option,
    guard_standard_streams,
    handles_errors,
    info,
    os_error_line,
    pick_channels,
    progress_bar,
    quiet_option,
    read_clip,
    text_output,
    warn,
    warn_all,
)
from .options import (
    Decimals,
    NumberList,
    channels_option,
    max_option,
    rotations_option,
    size_option,
    time_range_options,
)

SHORT_HELP = (  # each command's line in animcli --help, whole (click cuts longer ones with ...)
    "Sample channels to CSV, TSV or JSON tables.",
    "Validate clips; print a summary and warnings.",
    "Write a clip as glTF 2.0 (.gltf, .glb) or BVH.",
    "Write a glTF, BVH or clip file as an editable YAML clip.",
    "Turn dense motion (mocap, bakes) into few keys within a bound.",
    "Convert orientations between forms.",
    "Plot channels over time, keys marked (PNG, SVG, PDF).",
    "Animate the figure: GIF, MP4, WebM, HTML player, PNG frames.",
    "Show the help of animcli, or of one command.",
    "List modes, easings, orders, forms, shapes and formats.",
)
MAX_GRID = 10_000_000
MAX_FRAMES = 20_000
READABLE = ", ".join(f"{r.name} ({', '.join(r.suffixes)}: {r.help})" for r in READERS.values())
TABLES = [w.name for w in writers("table")]
TABLE_HELP = "; ".join(f"{w.name}: {w.help}" for w in writers("table"))
ANIMATIONS = "; ".join(f"{w.name} ({'DIR/' if w.folder else w.suffixes[0]}): {w.help}" for w in writers("animation"))
FORMS = "\n".join(f"  {n}: {f.help}" for n, f in zip(FORM_NAMES, ROTATION_FORM_TABLE.values(), strict=True))


def _listing(text: str) -> str:
    """A help paragraph that click prints as it is (no re-wrapping), wrapped at word boundaries
    only, so no name is broken at its hyphen."""
    import textwrap

    return "\b\n" + "\n".join(textwrap.wrap(text, 92, break_on_hyphens=False))


MODES = (_listing(f"Scalar modes: {', '.join(SCALAR_MODE_TABLE)}.") + "\n\n"
         + _listing(f"Rotation modes: {', '.join(ROTATION_MODE_TABLE)}."))  # fmt: skip


@click.group(context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
             epilog=f"CLIP is any readable source: {READABLE}; '-' reads standard input.",
             invoke_without_command=True)  # fmt: skip
@click.version_option(__version__, "--version", "-V", prog_name="animcli")
@click.pass_context
def cli(ctx: click.Context) -> None:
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
    if ctx.invoked_subcommand is None:  # bare `animcli`: a short usage, not the whole help
        assert isinstance(ctx.command, click.Group)
        lines = ["Usage: animcli COMMAND [ARGS]...   (animcli --help, animcli COMMAND --help)", "", "Commands:"]
        for name in ctx.command.list_commands(ctx):
            cmd = ctx.command.get_command(ctx, name)
            lines.append(f"  {name:<12} {cmd.get_short_help_str(70) if cmd else ''}")
        click.echo("\n".join(lines), err=True)
        ctx.exit(2)


@cli.command(short_help=SHORT_HELP[0],
             epilog=f"Table formats (from --format, else the -o suffix, else csv): {TABLE_HELP}.\n\n"
             f"\b\nRotation forms (REP):\n{FORMS}")  # fmt: skip
@click.argument("clips", nargs=-1, required=True, metavar="CLIP...")
@click.option("-o", "--output", metavar="OUT",
              help="Write here (atomically) instead of standard output; with several clips, a folder.")  # fmt: skip
@click.option("--fps", type=float, metavar="FPS", help="Samples per second (default: the clip's fps).")
@click.option("--step", type=float, metavar="DT", help="Seconds between samples.")
@click.option("--samples", type=int, metavar="N", help="N evenly spaced samples, both ends included.")
@click.option("--times", type=NumberList(), metavar="T1,T2,...", help="Exactly these sample times.")
@time_range_options("sample")
@channels_option
@rotations_option("Rotation columns (angles in the clip's units)")
@click.option("--joints", is_flag=True, help="Append each skeleton joint's world origin (JOINT.px, .py, .pz).")
@click.option("--no-channels", is_flag=True, help="With --joints: only the time and the joint columns.")
@click.option("--derivative", type=click.IntRange(1, 2), is_flag=False, flag_value=1, default=None, metavar="[2]",
              help="Append time derivatives (angular velocity for rotations); 2: second ones too.")  # fmt: skip
@click.option("--angular", type=click.Choice(["world", "body"]), default="world", show_default=True,
              help="The frame of rotations' angular velocity (and acceleration) under --derivative.")  # fmt: skip
@click.option("--format", "fmt", type=click.Choice(TABLES), help="Table format (default: from -o, else csv).")
@click.option("--precision", type=click.IntRange(1, 17), metavar="DIGITS",
              help="Significant digits (default: shortest exact round trip).")  # fmt: skip
@max_option("--max-samples", MAX_GRID, "Refuse --fps/--step grids longer than this (explicit --samples are trusted).")
@force_option
@quiet_option
@animation_option
@handles_errors
def interpolate(clips: tuple[str, ...], output: str | None, fps: float | None, step: float | None,
                samples: int | None, times: list[float] | None, start: float | None, end: float | None,
                channels: str | None, rep: Representation, joints: bool, no_channels: bool, derivative: int | None,
                angular: str, fmt: str | None, precision: int | None, max_samples: int,
                animation: str | None) -> None:  # fmt: skip
    """Sample a clip's channels to CSV, TSV or JSON.

    \b
    Examples:
      animcli interpolate arm.yaml                       # CSV on stdout at the clip's fps
      animcli interpolate arm.yaml -o arm.csv --fps 60
      animcli interpolate arm.yaml --times 0,0.5,1 --channels theta1,head
      animcli interpolate arm.yaml --rotations euler:ZYX --derivative --format json
      animcli interpolate take.bvh --joints --no-channels -o positions.csv
      cat arm.yaml | animcli interpolate - | python -c "import pandas, sys; print(pandas.read_csv(sys.stdin))"
      animcli interpolate clips/*.yaml -o out/            # out/a.csv, out/b.csv, ...; past a bad file

    Columns: t, then per channel in file order: NAME (scalar), NAME.0 NAME.1 ... (vector),
    NAME.w NAME.x NAME.y NAME.z (rotation as quat; see --rotations for the others).
    """
    import os

    from ..errors import AnimcliError, OutputError
    from ..formats import writer_for
    from ..timegrid import TimeGrid

    TimeGrid.check_flags(fps=fps, step=step, samples=samples, times=times, start=start, end=end)
    if no_channels and not joints:
        raise click.UsageError("--no-channels goes with --joints (there would be no columns)")
    sampling = {"fps": fps, "step": step, "samples": samples, "times": times, "start": start, "end": end,
                "max_samples": max_samples}  # fmt: skip
    table = (channels, rep, joints, no_channels, derivative or 0, angular, precision, animation)
    if len(clips) == 1 and not (output and output.endswith(("/", os.sep))):
        check_output_target(output, list(clips))
        _interpolate_one(clips[0], output, writer_for(output, "table", fmt), sampling, *table)
        if output not in (None, "-"):
            info(f"wrote {output}")
        return
    if output in (None, "-"):
        raise click.UsageError("several clips need -o FOLDER/ (one table each, named after the clip)")
    assert output is not None
    if os.path.exists(output) and not os.path.isdir(output):
        raise click.UsageError(f"several clips need -o FOLDER/, and {output} is a file")
    writer = writer_for(None, "table", fmt)
    targets: dict[str, str] = {}
    for clip in clips:
        stem = "stdin" if clip == "-" else os.path.splitext(os.path.basename(clip))[0]
        target = os.path.join(output, stem + writer.suffixes[0])
        if target in targets:
            raise click.UsageError(f"{targets[target]} and {clip} would both be written to {target}; "
                                   "give clips of different names, or one at a time")  # fmt: skip
        targets[target] = clip
    try:
        os.makedirs(output, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{output}: cannot make the folder: {exc.strerror or exc}") from None
    failed = False
    for target, clip in targets.items():
        try:
            check_output_target(target, [clip])
            _interpolate_one(clip, target, writer, sampling, *table)
        except AnimcliError as exc:
            failed = True
            error_line(str(exc))
            continue
        info(f"wrote {target}")
    if failed:
        sys.exit(1)


def _interpolate_one(clip: str, output: str | None, writer: Any, sampling: dict[str, Any], channels: str | None,
                     rep: Representation, joints: bool, no_channels: bool, derivative: int, angular: str,
                     precision: int | None, animation: str | None) -> None:  # fmt: skip
    """One clip's table into ``output`` (standard output for ``None``)."""
    from ..output.table import TableSpec
    from ..timegrid import TimeGrid

    loaded = read_clip(clip, animation)
    names = [] if no_channels else pick_channels(list(loaded.channels), channels)
    grid = TimeGrid.for_clip(loaded.start, loaded.end, loaded.fps, **sampling)
    spec = TableSpec(loaded, names, rep, derivative, joints, angular)
    header = spec.header()
    rows = min(8192, max(256, 262_144 // len(header)))  # blocks of about the same size, however wide the table
    with text_output(output) as fh:
        writer.write(fh, header, spec.chunks(grid.blocks(rows)), precision, len(grid))


@cli.command(short_help=SHORT_HELP[1])
@click.argument("clips", nargs=-1, required=True, metavar="CLIP...")
@click.option("--strict", is_flag=True, help="Warnings fail too (exit 1), as errors do.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True,
              help="json: a line per diagnostic (file, line, col, where, level, code, message).")  # fmt: skip
@quiet_option
@animation_option
@handles_errors
def check(clips: tuple[str, ...], strict: bool, fmt: str, animation: str | None) -> None:
    """Validate clips; print a summary and warnings. Exit 0 if all are usable, 1 if any is not.

    \b
    Examples:
      animcli check arm.yaml
      cat arm.yaml | animcli check -
      animcli check clips/*.yaml --strict                  # CI: warnings fail too
      animcli check clips/*.yaml --format json > diagnostics.jsonl
      animcli check character.glb --animation Walk    # lists every animation of a glTF file

    Every file is checked, past a bad one. Warnings: cubic channels that overshoot their keys
    (pchip does not), keys that were renormalised or projected, Euler-keyed orientations passing
    through gimbal lock, keys more than 180 degrees apart with 'shortest: false', sign flips
    between quaternion keys, hermite keys without slopes, paths whose frame is undefined.
    """
    import json

    from ..checks import clip_warnings, summary
    from ..errors import AnimcliError

    failed = False
    for path in clips:
        try:
            loaded = read_clip(path, animation)
        except AnimcliError as exc:
            failed = True
            if fmt == "json":
                click.echo(json.dumps(_diagnostic(exc, "error", "error")))
            else:
                error_line(str(exc))
            continue
        if fmt == "text" and not click.get_current_context().meta.get("animcli.quiet"):  # -q: no summary
            for line in summary(loaded):
                click.echo(line)
        found = clip_warnings(loaded)
        failed |= strict and any(w.level == "warning" for w in found)  # infos never fail
        if fmt == "json":
            click.echo("".join(json.dumps(_diagnostic(w, w.level, w.code)) + "\n" for w in found), nl=False)
        else:
            warn_all(found)
    if failed:
        sys.exit(1)


def _diagnostic(item: object, level: str, code: str) -> dict[str, object]:
    """One line of ``check --format json``."""
    return {"file": getattr(item, "file", None), "line": getattr(item, "line", None), "col": getattr(item, "col", None),
            "where": getattr(item, "where", "") or "", "level": level, "code": code,
            "message": getattr(item, "message", str(item))}  # fmt: skip


@cli.command(short_help=SHORT_HELP[2])
@click.argument("clip", metavar="CLIP")
@click.option("-o", "--output", required=True, metavar="OUT.{gltf,glb,bvh}",
              help="The file: .glb binary glTF, .gltf with the buffer embedded, or .bvh.")  # fmt: skip
@click.option("--max-error", type=click.FloatRange(min=0, min_open=True), default=1e-4, show_default=True,
              metavar="E", help="Baked channels stay this close to the clip (its value units).")  # fmt: skip
@click.option("--max-angle", type=click.FloatRange(min=0, min_open=True), default=0.01, show_default=True,
              metavar="DEG", help="Baked rotations stay this close to the clip (degrees).")  # fmt: skip
@click.option("--order", default="ZXY", show_default=True, metavar="ORDER|keep",
              help="BVH: the rotation channels' order (intrinsic), or keep each BVH joint's own.")  # fmt: skip
@click.option("--fps", type=click.FloatRange(min=0, min_open=True), metavar="FPS",
              help="BVH: frames per second (default: the clip's).")  # fmt: skip
@click.option("--up", "up", type=click.Choice(["y", "keep"]), default="y", show_default=True,
              help="y: glTF's and BVH's (a z-up clip is turned at its roots); keep: the clip's axes.")  # fmt: skip
@click.option("--precision", type=Decimals(), default="6", show_default=True, metavar="DECIMALS|exact",
              help="BVH: at most this many decimals a number, or exact (glTF stores binary floats).")  # fmt: skip
@click.option("--no-meshes", is_flag=True, help="glTF: bare nodes, without the draw shapes as meshes.")
@animation_option
@force_option
@quiet_option
@handles_errors
def export(clip: str, output: str, max_error: float, max_angle: float, order: str, fps: float | None, up: str,
           precision: int | None, no_meshes: bool, animation: str | None) -> None:  # fmt: skip
    """Write a clip as a glTF 2.0 animation (skeleton as nodes) for Blender, three.js, Godot, ..., or as BVH.

    \b
    Examples:
      animcli export arm.yaml -o arm.glb
      animcli export robot.yaml -o robot.gltf --max-angle 0.1
      animcli export take.bvh -o again.bvh --order keep      # BVH: frames at the clip's fps

    Exact where glTF allows (step, linear, slerp, the cubic modes with their slopes, rotation
    hermite); everything else is baked to LINEAR keys within --max-error / --max-angle. One
    line per channel on standard error says which, with the keys and the error.
    """
    from ..formats.gltf_export import write
    from ..output.atomic import atomic_file

    if not output.lower().endswith((".gltf", ".glb", ".bvh")):
        raise click.BadParameter("name a .gltf, .glb or .bvh file", param_hint="-o")
    check_output_target(output, [clip])
    loaded = read_clip(clip, animation)
    if output.lower().endswith(".bvh"):
        from ..formats.bvh_export import write as write_bvh

        data, report = write_bvh(loaded, order, fps, up, precision).encode(), list[str]()
    else:
        data, report = write(loaded, output, max_error, max_angle, up, not no_meshes)
    with atomic_file(output, "wb") as fh:
        fh.write(data)
    for line in report:
        info(line)
    info(f"wrote {output} ({len(data):,} bytes)")


def _reinterpolate(clip: Clip, mode: str) -> None:
    """Every channel whose kind has ``mode`` interpolated by it (``--interp`` of import)."""
    from ..errors import UsageError, unknown

    both = [*SCALAR_MODE_TABLE, *ROTATION_MODE_TABLE]
    if mode not in both:
        raise UsageError(f"unknown mode {mode!r}{unknown(mode, both, 'modes')}")
    for ch in clip.channels.values():
        table = ROTATION_MODE_TABLE if ch.kind == "rotation" else SCALAR_MODE_TABLE
        if mode in table and ch.kind != "path":
            ch.curve = ch.curve.with_mode(mode)  # type: ignore[assignment, union-attr]
            ch.modes = tuple(ch.curve.modes)


@cli.command("import", short_help=SHORT_HELP[3])
@click.argument("source", metavar="FILE")
@click.option("-o", "--output", metavar="OUT.yaml", help="Write the clip here (atomically) instead of standard output.")
@animation_option
@click.option("--bvh-offsets", type=click.Choice(["replace", "add"]), default=None,
              help="BVH position channels replace a joint's OFFSET (default) or add to it.")  # fmt: skip
@click.option(
    "--interp",
    metavar="MODE",
    default=None,
    help="Interpolate the imported keys by MODE instead (each channel kind that has it; e.g. euler).",
)
@force_option
@quiet_option
@handles_errors
def import_(source: str, output: str | None, animation: str | None, bvh_offsets: str | None,
            interp: str | None) -> None:  # fmt: skip
    """Write any readable file (a glTF animation, a BVH take, a clip) as an editable YAML clip.

    \b
    Examples:
      animcli import character.glb -o character.yaml
      animcli import InterpolationTest.gltf --animation "CubicSpline Rotation" -o cubic.yaml
      animcli import walk.gltf | animcli check -
      animcli import take.bvh -o take.yaml
      animcli import take.bvh --interp euler -o take.yaml   # the file's own angles at every frame

    Keys go in the columnar form (one list per field), every number in its shortest text
    (a glTF file's float32 numbers as float32 text), so the clip loads back to the file's
    numbers; the file's node hierarchy becomes the skeleton.
    """
    from ..formats import read_clip as read_any
    from ..formats.yaml_clip import dump

    check_output_target(output, [source])
    loaded = read_any(source, animation=animation, bvh_offsets=bvh_offsets)
    if interp is not None:
        _reinterpolate(loaded, interp)
    warn_all(loaded.warnings, "animcli check --format json CLIP lists them all")
    with text_output(output) as fh:
        fh.write(dump(loaded))
    if output not in (None, "-"):
        info(f"wrote {output} ({counted(len(loaded.channels), 'channel')})")


@cli.command(short_help=SHORT_HELP[4])
@click.argument("clip", metavar="CLIP")
@click.option("-o", "--output", metavar="OUT.yaml", help="Write the clip here (atomically) instead of standard output.")
@click.option("--max-error", type=click.FloatRange(min=0, min_open=True), default=None, metavar="E",
              help="Scalars and vectors stay this close to the source (value units, per component; default "
                   "1e-4 of the clip's size: its rest skeleton's extent, else the channel's range).")  # fmt: skip
@click.option("--max-angle", type=click.FloatRange(min=0, min_open=True), default=0.1, show_default=True, metavar="DEG",
              help="Rotation channels stay this close to the source (degrees, geodesic angle).")  # fmt: skip
@click.option("--interp", type=click.Choice(INTERPS), default="auto", show_default=True,
              help="linear/slerp keys, cubic hermite keys, or per channel whichever needs fewer.")  # fmt: skip
@click.option("--channels", metavar="A,B,...", help="Reduce only these channels (the rest are kept as they are).")
@click.option("--fps", type=click.FloatRange(min=0, min_open=True), metavar="FPS",
              help="The reference frame rate (default: the clip's fps).")  # fmt: skip
@animation_option
@force_option
@quiet_option
@handles_errors
def reduce(clip: str, output: str | None, max_error: float | None, max_angle: float, interp: str, channels: str | None,
           fps: float | None, animation: str | None) -> None:  # fmt: skip
    """Turn dense motion (mocap, baked animation) into few editable keys, within a bound that holds.

    \b
    Examples:
      animcli reduce take.bvh -o take.yaml
      animcli import take.bvh | animcli reduce - -o take.yaml
      animcli reduce walk.glb -o walk.yaml --max-angle 0.5 --interp hermite
      animcli reduce arm.yaml --channels elbow,wrist --max-error 0.01 -o arm-keys.yaml

    The source is sampled on its frame grid (its fps, or --fps) plus every key time; at
    those times, and at 3 points between each pair, every reduced channel is within
    --max-error (rotations: --max-angle) of it. One line per channel on standard error
    says keys before -> after, the largest error reached with its time, and the bound. The
    defaults (1e-4 of the clip's size, 0.1 degrees) are for editing; export bakes
    near-losslessly (1e-4, 0.01). auto keeps whichever writes fewer numbers: an Euler-keyed
    take reduces to slerp keys written as Euler angles.
    linear picks the fewest keys on the frames (dynamic programming, not a greedy split);
    hermite fits cubic keys with in/out slopes (glTF CUBICSPLINE exports them exactly).
    """
    from ..formats import read_clip as read_any
    from ..formats.yaml_clip import dump
    from ..reduction import reduce_clip

    check_output_target(output, [clip])
    loaded = read_any(clip, animation=animation)
    names = pick_channels(list(loaded.channels), channels)
    reduced, reports = reduce_clip(loaded, max_error, max_angle, interp, names, fps)
    text = dump(reduced)
    with text_output(output) as fh:
        fh.write(text)
    for r in reports:
        info(r.line())
    if output not in (None, "-"):
        info(f"wrote {output} ({counted(len(reports), 'channel')} reduced)")


@cli.command(short_help=SHORT_HELP[5], context_settings={"ignore_unknown_options": True}, epilog=f"\b\nForms:\n{FORMS}")
@click.argument("source", metavar="FROM", type=click.UNPROCESSED)
@click.argument("target", metavar="TO", type=click.UNPROCESSED)
@click.argument("values", nargs=-1, type=float)
@click.option("--radians", is_flag=True, help="Angles in radians (default degrees).")
@click.option("--precision", type=click.IntRange(1, 17), metavar="DIGITS", help="Significant digits.")
@quiet_option
@handles_errors
def convert(source: str, target: str, values: tuple[float, ...], radians: bool, precision: int | None) -> None:
    """Convert orientations between forms.

    FROM and TO are quat (w x y z), xyzw (x y z w, as glTF, ROS and SciPy), matrix (9 numbers,
    row-major), rotvec, axis-angle (ax ay az angle), euler:ORDER (any of the 24 orders, e.g.
    euler:ZYX or euler:xyz) or rpy (roll pitch yaw). Angles are degrees unless --radians. With
    no VALUES, each line of standard input is one orientation (numbers separated by spaces or
    commas).

    \b
    Examples:
      animcli convert euler:ZYX quat 90 0 0
      animcli convert matrix rotvec 1 0 0 0 0 -1 0 1 0
      printf '0 0 90\\n0 90 0\\n' | animcli convert rpy axis-angle
    """
    from ..convert import convert_rows, format_rows, read_rows
    from ..errors import UsageError

    try:
        src, dst = Representation.parse(source), Representation.parse(target)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    rows = [list(values)] if values else read_rows(sys.stdin)
    out, notes = convert_rows(src, dst, rows, degrees=not radians)
    for note in notes:
        warn(note)
    sys.stdout.writelines(format_rows(out, precision))


@cli.command(short_help=SHORT_HELP[6], epilog=MODES)
@click.argument("source", metavar="CLIP|SAMPLES.csv|-")
@click.option("-o", "--output", required=True, metavar="OUT.{png,svg,pdf}|-",
              help="The picture (format from the extension); - for standard output, with --format.")  # fmt: skip
@click.option("--format", "fmt", type=click.Choice(["png", "svg", "pdf"]), help="Picture format (default: from -o).")
@channels_option
@rotations_option("How rotation channels are shown")
@click.option("--compare", metavar="MODE,MODE,...", help="Overlay the same keys interpolated by several modes.")
@click.option("--velocity", is_flag=True, help="Add speed panels (|angular velocity| for rotations).")
@click.option("--sphere", is_flag=True, help="Draw each rotation's path of R·x on the unit sphere.")
@size_option("Picture size in pixels (default 1000 wide, 190 per panel).")
@animation_option
@force_option
@quiet_option
@handles_errors
def plot(source: str, output: str, fmt: str | None, channels: str | None, rep: Representation, compare: str | None,
         velocity: bool, sphere: bool, size: tuple[int, int] | None, animation: str | None) -> None:  # fmt: skip
    """Plot channels over time, with the keys marked, from a clip or a sample table.

    \b
    Examples:
      animcli plot arm.yaml -o arm.png
      animcli plot arm.yaml -o - --format svg > arm.svg
      animcli plot arm.yaml -o head.svg --channels head --rotations euler:ZYX --velocity
      animcli plot tumble.yaml -o modes.png --compare slerp,nlerp,squad,spline --velocity --sphere
      animcli interpolate arm.yaml | animcli plot - -o curves.pdf

    Each channel gets a panel; key markers show the mode of the segment leaving each key and
    the extrapolated part of a curve is dashed. --compare shows why slerp beats lerp (constant
    speed) and why squad and spline beat slerp (no jumps in angular velocity at the keys).
    MODE is any scalar or rotation mode (listed below; see docs/format.md).
    """
    from ..output.plot import draw, plot_format
    from ..output.plot_data import plot_source

    plot_format(output, fmt)
    modes = [m.strip() for m in compare.split(",") if m.strip()] if compare else None
    check_output_target(output, [source])
    data = plot_source(source, lambda names: pick_channels(names, channels), rep, velocity, sphere, modes, animation)
    for w in data.warnings:
        warn(w)
    draw(data, output, size, fmt)
    if output != "-":
        info(f"wrote {output}")


@cli.command(short_help=SHORT_HELP[7], epilog=f"Animation formats: {ANIMATIONS}.")
@click.argument("clip", metavar="CLIP")
@click.option("-o", "--output", required=True, metavar="OUT.{gif,mp4,webm,html}|DIR/|-",
              help="A GIF, a video, an HTML player or a folder of PNG frames, by the suffix.")  # fmt: skip
@click.option("--fps", type=float, metavar="FPS", help="Frames per second (default: render.fps, else the clip's fps).")
@size_option("Frame size in pixels (default 480x480 or render.size).")
@time_range_options("frame")
@click.option("--camera", type=NumberList(2, "AZ,EL in degrees"), metavar="AZ,EL",
              help="3D camera azimuth and elevation in degrees (default -60,30).")  # fmt: skip
@max_option("--max-frames", MAX_FRAMES, "Refuse animations longer than this.")
@click.option("--quality", type=click.IntRange(0, 63), metavar="CRF",
              help="Video quality as a CRF, lower is better (default 20 for .mp4, 32 for .webm).")  # fmt: skip
@click.option("--format", "fmt", type=click.Choice(["gif", "png"]),
              help="With -o -: a GIF, or a PNG of the first frame, on standard output.")  # fmt: skip
@click.option("--time", "show_time", is_flag=True, help="Show the current time on every frame.")
@click.option("--no-joints", is_flag=True, help="Hide the joint dots.")
@click.option("--up", type=click.Choice(["z", "y"]), default=None,
              help="The world axis drawn up (default: the clip's up: z, or y for glTF and BVH).")  # fmt: skip
@click.option("--axes/--no-axes", default=None,
              help="Draw each joint's x/y/z axes (red, green, blue); default: where a turn is unseen.")  # fmt: skip
@animation_option
@force_option
@quiet_option
@handles_errors
def render(clip: str, output: str, fps: float | None, size: tuple[int, int] | None, start: float | None,
           end: float | None, camera: list[float] | None, max_frames: int, quality: int | None, fmt: str | None,
           show_time: bool, no_joints: bool, up: str | None, axes: bool | None,
           animation: str | None) -> None:  # fmt: skip
    """Animate the clip's skeleton (or its rotation channels as boxes): a GIF, an MP4 or WebM video,
    an HTML player, a folder of PNG frames, or (-o -) a GIF or first-frame PNG on standard output.

    \b
    Examples:
      animcli render arm.yaml -o arm.gif
      animcli render arm.yaml -o frames/ --fps 24 --size 640x480
      animcli render robot.yaml -o robot.gif --camera 30,20
      animcli render tumble.yaml -o tumble.gif --start 0 --end 2
      animcli render arm.yaml -o arm.mp4 --quality 18     # needs: pip install 'animcli[video]'
      animcli render arm.yaml -o arm.webm --time
      animcli render robot.yaml -o robot.html             # a player: scrub, step, orbit in 3D
      animcli render arm.yaml -o - --format png > first-frame.png

    The view is fitted once to the whole motion, so the figure never leaves the frame. 3D
    skeletons use an orthographic camera (render.projection: perspective for perspective) with
    the clip's up axis up (z, or y for glTF and BVH files; --up overrides), so a take stands on
    the grid; a clip with rotation channels and no skeleton shows one box per channel.
    """
    from ..formats import writer_for
    from ..output.scene import build_scene
    from ..timegrid import TimeGrid

    if output == "-":
        if fmt is None:
            raise click.UsageError("rendering to standard output (-o -) needs --format gif or png (the first frame)")
        if quality is not None:
            raise click.BadParameter("applies to video files", param_hint="--quality")
        _render_to_stdout(clip, fmt, fps, size, start, end, camera, max_frames, show_time, no_joints, animation, up,
                          axes)  # fmt: skip
        return
    if fmt is not None:
        raise click.BadParameter("goes with -o - (a file's format follows its suffix)", param_hint="--format")
    writer = writer_for(output, "animation")
    if quality is not None and "quality" not in writer.options:
        videos = ", ".join(w.suffixes[0] for w in writers("animation") if "quality" in w.options)
        raise click.BadParameter(f"applies to {videos} output, not {writer.name}", param_hint="--quality")
    if writer.name in ("mp4", "webm"):
        from ..formats.video import require

        require()  # the extra, named, before any work
    TimeGrid.check_flags(fps=fps, start=start, end=end)  # the same checks as interpolate's, before any work
    check_output_target(output, [clip])
    if writer.folder:
        from ..formats.png_frames import check_frames_folder

        check_frames_folder(output, [clip])  # before any work: never a folder of the user's files
    loaded, grid, rate, settings = _render_setup(clip, writer, fps, size, start, end, camera, max_frames, show_time,
                                                 no_joints, animation, up=up, axes=axes)  # fmt: skip
    extra: dict[str, object] = {"quality": quality} if quality is not None else {}
    if "keys" in writer.options:
        times = np.unique(np.concatenate([c.key_times for c in loaded.channels.values()]))
        extra |= {"keys": times[(times >= grid.all()[0]) & (times <= grid.all()[-1])].tolist(), "title": loaded.name}
    writer.write(build_scene(loaded, grid.all(), settings), output, rate, progress_bar(), **extra)
    info(f"wrote {output} ({counted(len(grid), 'frame')}, {settings.size[0]}x{settings.size[1]})")


def _render_setup(clip: str, writer: Any, fps: float | None, size: tuple[int, int] | None, start: float | None,
                  end: float | None, camera: list[float] | None, max_frames: int, show_time: bool, no_joints: bool,
                  animation: str | None, rate_note: bool = True, up: str | None = None,
                  axes: bool | None = None) -> tuple[Clip, Any, float, Any]:  # fmt: skip
    """What every render needs: the clip, its frame grid, the rate ``writer`` plays (said once
    when it differs from the one asked, with ``rate_note``) and the look."""
    from ..output.posed import renderable
    from ..output.scene import Settings
    from ..timegrid import TimeGrid

    loaded = renderable(read_clip(clip, animation))
    rate, note = writer.playable_rate(fps or loaded.render.get("fps") or loaded.fps, fps is not None)
    if note and rate_note:
        warn(note)
    grid = TimeGrid.for_clip(loaded.start, loaded.end, rate, start=start, end=end, max_samples=max_frames,
                             noun="frames")  # fmt: skip
    settings = Settings.from_clip(loaded, size=size, camera=tuple(camera) if camera else None,
                                  show_time=show_time or None, joints=False if no_joints else None, up=up,
                                  axes=axes)  # fmt: skip
    return loaded, grid, rate, settings


def _render_to_stdout(clip: str, fmt: str, fps: float | None, size: tuple[int, int] | None, start: float | None,
                      end: float | None, camera: list[float] | None, max_frames: int, show_time: bool,
                      no_joints: bool, animation: str | None, up: str | None = None,
                      axes: bool | None = None) -> None:  # fmt: skip
    """``render -o -``: a GIF, or a PNG of the first frame, written whole to standard output."""
    import io
    import os
    import tempfile

    from ..formats import WRITERS
    from ..output.render import frames
    from ..output.scene import build_scene
    from ..timegrid import TimeGrid

    TimeGrid.check_flags(fps=fps, start=start, end=end)
    loaded, grid, rate, settings = _render_setup(clip, WRITERS["gif"], fps, size, start, end, camera, max_frames,
                                                 show_time, no_joints, animation, rate_note=fmt == "gif",
                                                 up=up, axes=axes)  # fmt: skip
    if fmt == "png":
        scene = build_scene(loaded, grid.all(), settings)  # the view fitted to the whole motion, as for files
        buffer = io.BytesIO()
        next(iter(frames(scene))).save(buffer, format="PNG")  # type: ignore[attr-defined]
        data = buffer.getvalue()
    else:
        with tempfile.TemporaryDirectory(prefix="animcli-") as folder:
            target = os.path.join(folder, "out.gif")
            WRITERS["gif"].write(build_scene(loaded, grid.all(), settings), target, rate, None)
            with open(target, "rb") as fh:
                data = fh.read()
    sys.stdout.buffer.write(data)
    sys.stdout.buffer.flush()


LISTS = ("modes", "easings", "extrapolations", "orders", "forms", "shapes", "formats")
EXTRAPOLATIONS = {  # name: (kinds it applies to, what it does)
    "constant": ("scalar, rotation", "hold the first and last values (the default)"),
    "linear": ("scalar", "continue along the end slopes"),
    "cycle": ("scalar, rotation", "repeat the keyed span"),
    "cycle-offset": ("scalar, rotation", "repeat it, each repetition starting where the last one ended"),
    "pingpong": ("scalar, rotation", "play it forth, then back, and again"),
}
SHAPES = {  # draw: entries of a skeleton joint, in the joint's frame
    "polyline": "[[x, y], ...] or {polyline: [...]}: a line through the points (closed when it ends where it "
    "starts; fill: colours it)",
    "line": "{line: [[x, y], [x, y]]}: one segment",
    "box": "{box: [w, h]} or [w, h, d], centred at at: (faces: shaded or distinct)",
    "circle": "{circle: r}: a disc in 2D, a ring facing the camera in 3D, centred at at:",
}
OUTPUTS = [  # what the other commands write, by suffix (the table and animation writers are in formats)
    ("png", ".png", "plot", "a PNG picture (plot -o OUT.png)"),
    ("svg", ".svg", "plot", "an SVG picture"),
    ("pdf", ".pdf", "plot", "a PDF picture"),
    ("gltf", ".gltf", "export", "glTF 2.0 JSON with its buffer embedded"),
    ("glb", ".glb", "export", "binary glTF 2.0"),
    ("bvh", ".bvh", "export", "BVH motion capture"),
    ("yaml", ".yaml", "import, reduce", "an animcli clip (YAML format 1)"),
]


def list_entries(what: str) -> list[dict[str, str]]:
    """The names (with a one-line description) that ``animcli list WHAT`` prints, read from the
    mode, form and format tables."""
    from .. import rotations as rot
    from ..curves.scalar_modes import EASES

    if what == "modes":
        scalar = [{"name": n, "kind": "scalar", "help": m.help} for n, m in SCALAR_MODE_TABLE.items()
                  if n not in EASES or n == "cubic-bezier"]  # fmt: skip
        return scalar + [{"name": n, "kind": "rotation", "help": m.help} for n, m in ROTATION_MODE_TABLE.items()]
    if what == "easings":
        return [{"name": n, "kind": "easing", "help": SCALAR_MODE_TABLE[n].help} for n in EASES]
    if what == "orders":
        return [{"name": o, "kind": "intrinsic" if o.isupper() else "extrinsic",
                 "help": ("rotating axes" if o.isupper() else "fixed axes") + f", {o[0]} then {o[1]} then {o[2]}"}
                for o in rot.EULER_ORDERS]  # fmt: skip
    if what == "forms":
        return [{"name": n, "kind": "rotation form", "help": f.help} for n, f in ROTATION_FORM_TABLE.items()]
    if what == "extrapolations":
        return [{"name": n, "kind": kinds, "help": text} for n, (kinds, text) in EXTRAPOLATIONS.items()]
    if what == "shapes":
        return [{"name": n, "kind": "shape", "help": text} for n, text in SHAPES.items()]
    return ([{"name": r.name, "kind": "reader", "help": f"{', '.join(r.suffixes)}: {r.help}"} for r in READERS.values()]
            + [{"name": w.name, "kind": f"{w.kind} writer", "help": f"{'DIR/' if w.folder else ', '.join(w.suffixes)}: "
                f"{w.help}"} for w in writers("table") + writers("animation")]
            + [{"name": n, "kind": f"{k} writer", "help": f"{suffix}: {text}"}
               for n, suffix, k, text in OUTPUTS])  # fmt: skip


@cli.command("help", short_help=SHORT_HELP[8])
@click.argument("command", required=False, metavar="[COMMAND]")
@click.pass_context
def help_(ctx: click.Context, command: str | None) -> None:
    """Show the help of animcli, or of one command (the same as COMMAND --help).

    \b
    Examples:
      animcli help
      animcli help render
    """
    from ..errors import unknown

    group = ctx.parent.command if ctx.parent is not None else cli
    assert isinstance(group, click.Group)
    if command is None:
        assert ctx.parent is not None
        click.echo(group.get_help(ctx.parent))
        return
    found = group.get_command(ctx, command)
    if found is None:
        raise click.UsageError(f"no command {command!r}{unknown(command, group.list_commands(ctx))}")
    with click.Context(found, info_name=command, parent=ctx.parent) as sub:
        click.echo(found.get_help(sub))


@cli.command("list", short_help=SHORT_HELP[9])
@click.argument("what", type=click.Choice(LISTS))
@click.option("--json", "as_json", is_flag=True, help="One JSON array of {name, kind, help}.")
@quiet_option
@handles_errors
def list_(what: str, as_json: bool) -> None:
    """List the names animcli knows, each with one line about it.

    \b
    Examples:
      animcli list modes
      animcli list easings
      animcli list orders --json
      animcli list forms
      animcli list formats
    """
    entries = list_entries(what)
    if as_json:
        import json

        click.echo(json.dumps(entries, indent=1))
        return
    width = max(len(e["name"]) for e in entries)
    for e in entries:
        kind = f"[{e['kind']}] " if what in ("modes", "formats", "extrapolations") else ""
        click.echo(f"{e['name']:<{width}}  {kind}{e['help']}")


def _stop_on_signals() -> None:
    """SIGTERM and SIGHUP end a command as Ctrl-C does: every temporary file is removed, an
    existing output stays, one line says so (exit 1)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return

    def stop(signum: int, _frame: object) -> None:
        raise KeyboardInterrupt(signal.Signals(signum).name)

    for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if sig is not None:
            signal.signal(sig, stop)


def main(argv: list[str] | None = None) -> None:
    """Entry point: errors become one line on stderr; exit 0, 1 (bad input, failed work) or 2 (usage)."""
    args = sys.argv[1:] if argv is None else argv
    if "--debug" not in args:
        # stderr carries our messages only: overflow in a user's numbers shows as inf/nan in
        # the output, not as a numpy warning; library warnings (matplotlib's) stay quiet too
        import warnings

        warnings.simplefilter("ignore")
        np.seterr(all="ignore")
    _stop_on_signals()
    guard_standard_streams()
    try:
        code = cli.main(args=args, prog_name="animcli", standalone_mode=False)
        sys.stdout.flush()  # list, --help, --version: a full or closed output fails here, not at exit
        if isinstance(code, int) and code:  # ctx.exit(code) returns here without standalone mode
            sys.exit(code)
    except BrokenPipeError:  # a reader that stopped early (animcli list modes | head -1): done
        _quiet_stdout()
        sys.exit(0)
    except SystemExit as exc:
        # click ends a closed pipe under --help or --version itself, with exit 1, having wrapped stdout
        if exc.code == 1 and type(sys.stdout).__name__.endswith("PacifyFlushWrapper"):
            _quiet_stdout()
            sys.exit(0)
        raise
    except OSError as exc:
        error_line(os_error_line(exc))
        sys.exit(1)
    except click.exceptions.UsageError as exc:
        hint = f" (see 'animcli {exc.ctx.info_name} --help')" if exc.ctx is not None and exc.ctx.parent else ""
        if exc.ctx is not None and exc.ctx.parent is None:
            hint = " (see 'animcli --help')"
        click.echo(f"animcli: error: {exc.format_message()}{hint}", err=True)
        sys.exit(2)
    except click.exceptions.Abort:
        click.echo("animcli: error: interrupted; nothing was written", err=True)
        sys.exit(1)
    except KeyboardInterrupt as exc:  # a signal outside a command (while click parses)
        cause = f" by {exc.args[0]}" if exc.args else ""
        click.echo(f"animcli: error: interrupted{cause}; nothing was written", err=True)
        sys.exit(1)
    except click.exceptions.Exit as exc:
        try:
            sys.stdout.flush()
        except BrokenPipeError:
            _quiet_stdout()
        except OSError as err:
            error_line(os_error_line(err))
            sys.exit(1)
        sys.exit(exc.exit_code)
    except click.ClickException as exc:
        click.echo(f"animcli: error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code)
