"""What a newcomer, a batch user and CI meet (issue 18): discoverable names, errors that say what
is valid and hint at slips, located warnings, several clips at once, strict and JSON checks,
``--quiet`` everywhere."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from animcli.cli.main import LISTS, cli, list_entries
from animcli.curves.rotation_modes import ROTATION_MODE_TABLE
from animcli.curves.scalar_modes import SCALAR_MODE_TABLE
from animcli.curves.timeline import ROTATION_EXTRAPOLATION, SCALAR_EXTRAPOLATION
from animcli.formats import READERS, WRITERS
from animcli.rotation_forms import ROTATION_FORM_TABLE

ROOT = Path(__file__).resolve().parent.parent
ARM = ROOT / "examples" / "arm.yaml"


def run(*args: str, input: str | None = None):  # type: ignore[no-untyped-def]
    return CliRunner().invoke(cli, list(args), input=input)


def error_of(text: str, tmp_path: Path) -> str:
    f = tmp_path / "e.yaml"
    f.write_text(text)
    result = run("check", str(f))
    assert result.exit_code == 1, result.output
    return result.stderr


# -- discoverability -------------------------------------------------------------------------


@pytest.mark.parametrize("what", LISTS)
def test_list_prints_every_name_from_the_tables(what: str) -> None:
    result = run("list", what)
    assert result.exit_code == 0
    expected = {
        "modes": [*[n for n in SCALAR_MODE_TABLE if "-in" not in n and "-out" not in n], *ROTATION_MODE_TABLE],
        "easings": [n for n in SCALAR_MODE_TABLE if n.endswith(("-in", "-out", "-in-out"))],
        "orders": ["XYZ", "zyx", "ZXZ"],
        "forms": list(ROTATION_FORM_TABLE),
        "formats": [*READERS, *WRITERS, "svg", "pdf", "glb", "gltf", "bvh", "yaml"],
        "extrapolations": sorted({*SCALAR_EXTRAPOLATION, *ROTATION_EXTRAPOLATION}),
        "shapes": ["polyline", "line", "box", "circle"],
    }[what]
    names = [line.split()[0] for line in result.stdout.splitlines()]
    for name in expected:
        assert name in names, (what, name)
    data = json.loads(run("list", what, "--json").stdout)
    assert [d["name"] for d in data] == [e["name"] for e in list_entries(what)] and all(d["help"] for d in data)


def test_bare_animcli_prints_a_short_usage_and_exits_2() -> None:
    done = subprocess.run(
        [sys.executable, "-c", "from animcli.cli import main; main()"], capture_output=True, text=True
    )
    assert done.returncode == 2 and done.stdout == ""
    assert "Usage: animcli COMMAND" in done.stderr and "interpolate" in done.stderr and len(done.stderr) < 2000


@pytest.mark.parametrize("clip, text", [
    ("channels: {x: {keys: [[0, 0], [1, 1]], extrapolate: loop}}", "did you mean 'cycle'"),
    ("channels: {x: {keys: [[0, 0], [1, 1]], extrapolate: sideways}}", "expected one of constant, linear, cycle"),
    ("channels: {x: {type: rot, keys: [[0, 0], [1, 1]]}}", "did you mean 'rotation'"),
    ("channels: {x: {type: rotor, keys: [[0, 0], [1, 1]]}}", "expected one of scalar, vector, rotation, path"),
    ("channels: {x: {interp: slerp, keys: [[0, 0], [1, 1]]}}", "'slerp' is a rotation mode: key orientations"),
    ("channels: {x: {interp: sine-inn, keys: [[0, 0], [1, 1]]}}", "the nearest are sine-in"),
    ("channels: {r: {type: rotation, interp: pchip, keys: [{t: 0, quat: [1, 0, 0, 0]}]}}", "'pchip' is a scalar mode"),
    ("channels: {r: {keys: [{t: 0, quaternion: [1, 0, 0, 0]}]}}", "did you mean 'quat'"),
    ("x: 1\nchannels: {a: {keys: [[0, 0]]}}", "is 'x' a channel? channels go indented under 'channels:'"),
    ("channels:\n  interp: linear\n  a: {keys: [[0, 0]]}", "'interp' is a channel's field, not a channel: indent it"),
    ("channels:\ninterp: linear\n  a: {keys: [[0, 0]]}", "check the indentation"),
    ("channels:\n\ta: {keys: [[0, 0]]}", "a tab: YAML indents with spaces only"),
])  # fmt: skip
def test_errors_say_what_is_valid_and_hint_at_slips(clip: str, text: str, tmp_path: Path) -> None:
    message = error_of(clip, tmp_path)
    assert text in message, message
    assert message.count("\n") == 1 and "e.yaml:" in message  # one line, located


# -- warnings: located, with codes, and the silent surprises -----------------------------------


def test_every_warning_of_check_has_a_location(tmp_path: Path) -> None:
    f = tmp_path / "w.yaml"
    f.write_text("""units: radians
channels:
  over: {interp: catmull-rom, keys: [[0, 0], [1, 10], [2, 10], [3, 0]]}
  r: {type: rotation, keys: [{t: 0, euler: [0, 0, 90]}, {t: 1, euler: [0, 0, 0]}]}
  h: {interp: hermite, keys: [[0, 0], [1, 1], [2, 0]]}
  q: {type: rotation, keys: [{t: 0, quat: [2, 0, 0, 0]}, {t: 1, quat: [0.7071, 0, 0, 0.7071]}]}
""")
    result = run("check", str(f), "--format", "json")
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    codes = {r["code"] for r in rows}
    assert {"overshoot", "radians-above-turn", "hermite-no-slopes", "renormalised"} <= codes
    assert all(r["line"] and r["col"] and r["file"] == str(f) and r["level"] == "warning" for r in rows)
    renormalised = [r for r in rows if r["code"] == "renormalised"]
    assert len(renormalised) == 1 and "keys[0]" in renormalised[0]["where"]  # 0.7071 0 0 0.7071 is silent


# -- batch and CI ------------------------------------------------------------------------------


def test_check_takes_several_clips_past_a_bad_one_and_strict_fails_on_warnings(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("channels: {x: {keys: []}}")
    result = run("check", str(ARM), str(bad), str(ROOT / "examples" / "robot.yaml"))
    assert result.exit_code == 1
    assert "clip 'arm'" in result.stdout and "clip 'robot'" in result.stdout and "bad.yaml" in result.stderr
    assert run("check", str(ROOT / "examples" / "robot.yaml")).exit_code == 0
    assert run("check", str(ARM)).exit_code == 0 and run("check", str(ARM), "--strict").exit_code == 1
    rows = [json.loads(line) for line in run("check", str(ARM), str(bad), "--format", "json").stdout.splitlines()]
    assert {r["level"] for r in rows} == {"warning", "error"}
    assert set(rows[0]) == {"file", "line", "col", "where", "level", "code", "message"}


def test_interpolate_writes_one_table_per_clip_into_a_folder(tmp_path: Path) -> None:
    out = tmp_path / "out" / "deeper"
    bad = tmp_path / "bad.yaml"
    bad.write_text("not a clip")
    result = run("interpolate", str(ARM), str(bad), str(ROOT / "examples" / "robot.yaml"), "-o", f"{out}/",
                 "--samples", "3")  # fmt: skip
    assert result.exit_code == 1
    assert sorted(p.name for p in out.iterdir()) == ["arm.csv", "robot.csv"]
    assert (out / "arm.csv").read_text().startswith("t,x,y")
    assert f"wrote {out / 'arm.csv'}" in result.stderr and "bad.yaml" in result.stderr
    assert run("interpolate", str(ARM), str(ARM)).exit_code == 2  # several clips need a folder


@pytest.mark.parametrize("args", [
    ["interpolate", str(ARM), "--samples", "2", "-o", "{tmp}/a.csv"],
    ["plot", str(ARM), "-o", "{tmp}/a.png"],
    ["render", str(ARM), "-o", "{tmp}/a.gif", "--end", "0.2"],
    ["export", str(ARM), "-o", "{tmp}/a.glb"],
    ["import", str(ARM), "-o", "{tmp}/a.yaml"],
    ["reduce", str(ARM), "-o", "{tmp}/r.yaml"],
])  # fmt: skip
def test_every_command_says_what_it_wrote_unless_quiet(args: list[str], tmp_path: Path) -> None:
    filled = [a.replace("{tmp}", str(tmp_path)) for a in args]
    loud, quiet = run(*filled), run(*filled, "--quiet")
    assert loud.exit_code == 0 and quiet.exit_code == 0, loud.output
    assert "wrote" in loud.stderr
    assert "wrote" not in quiet.stderr and "animcli: " not in quiet.stderr.replace("animcli: warning", "")
    for command in ("check", "convert", "list", "interpolate", "plot", "render", "export", "import", "reduce"):
        assert "--quiet" in run(command, "--help").stdout


def test_quat_xyzw_names_the_xyzw_columns() -> None:
    result = run("interpolate", str(ARM), "--samples", "2", "--channels", "head", "--rotations", "quat-xyzw")
    assert result.stdout.splitlines()[0] == "t,head.x,head.y,head.z,head.w"


# -- pictures to standard output ---------------------------------------------------------------


def test_plot_and_render_write_to_standard_output_with_a_format() -> None:
    base = [sys.executable, "-c", "from animcli.cli import main; main()"]
    svg = subprocess.run([*base, "plot", str(ARM), "-o", "-", "--format", "svg"], capture_output=True)
    assert svg.returncode == 0 and svg.stdout.startswith(b"<?xml") and b"<svg" in svg.stdout and svg.stderr == b""
    png = subprocess.run([*base, "render", str(ARM), "-o", "-", "--format", "png"], capture_output=True)
    assert png.returncode == 0 and png.stdout.startswith(b"\x89PNG")
    gif = subprocess.run([*base, "render", str(ARM), "-o", "-", "--format", "gif", "--end", "0.5"], capture_output=True)
    assert gif.returncode == 0 and gif.stdout.startswith(b"GIF89a")
    for cmd in (["plot", str(ARM), "-o", "-"], ["render", str(ARM), "-o", "-"]):
        done = subprocess.run([*base, *cmd], capture_output=True, text=True)
        assert done.returncode == 2 and "--format" in done.stderr and done.stdout == ""


# -- for robotics and graphics users -----------------------------------------------------------


def _table(*args: str) -> tuple[list[str], np.ndarray]:
    out = run("interpolate", *args).stdout.splitlines()
    return out[0].split(","), np.array([[float(x) for x in line.split(",")] for line in out[1:]])


def test_body_angular_velocity_is_the_world_one_seen_from_the_body() -> None:
    from scipy.spatial.transform import Rotation

    common = [str(ARM), "--samples", "41", "--channels", "head", "--derivative"]
    header, world = _table(*common)
    _, body = _table(*common, "--angular", "body")
    q = world[:, [header.index(f"head.{c}") for c in "xyzw"]]
    w = world[:, [header.index(f"head.w{c}") for c in "xyz"]]
    wb = body[:, [header.index(f"head.w{c}") for c in "xyz"]]
    assert np.allclose(Rotation.from_quat(q).inv().apply(w), wb, atol=1e-9)


def test_second_derivatives_match_the_spline_and_the_rate_of_angular_velocity(tmp_path: Path) -> None:
    from scipy.interpolate import CubicSpline

    f = tmp_path / "d.yaml"
    f.write_text("""channels:
  x: {interp: natural, keys: [[0, 0], [1, 3], [2, -1], [4, 2]]}
  r: {type: rotation, interp: spline, keys: [{t: 0, rotvec: [0, 0, 0]}, {t: 1, rotvec: [40, 0, 10]},
                                           {t: 2, rotvec: [0, 60, 0]}, {t: 4, rotvec: [20, 0, 90]}]}
""")
    header, table = _table(str(f), "--samples", "57", "--derivative", "2")
    t = table[:, 0]
    spline = CubicSpline([0, 1, 2, 4], [0, 3, -1, 2], bc_type="natural")
    inner = (t > 0.01) & (t < 3.99)
    assert np.allclose(table[inner, header.index("x.dd")], spline(t[inner], 2), atol=1e-4)
    from animcli import load

    clip = load(str(f))
    dw = table[:, [header.index(f"r.dw{c}") for c in "xyz"]]
    h = 1e-4  # a central difference of the angular velocity, a step a hundred times coarser
    rate = (clip.derivative(t[inner] + h, ["r"])["r"] - clip.derivative(t[inner] - h, ["r"])["r"]) / (2 * h)
    assert np.allclose(dw[inner], rate, atol=1e-3 * np.abs(dw).max())


def test_help_and_version_answer_as_people_type_them() -> None:
    top = run("help")
    assert top.exit_code == 0 and "Commands:" in top.output
    render = run("help", "render")
    assert render.exit_code == 0 and render.output.startswith("Usage: ") and " render [OPTIONS] CLIP" in render.output
    assert run("help", "nope").exit_code == 2
    assert run("-V").output == run("--version").output != ""


def test_the_command_list_is_whole_and_render_help_names_every_output() -> None:
    listing = run("--help").output.split("Commands:", 1)[1].split("\n\n", 1)[0]
    assert "..." not in listing and "…" not in listing
    assert len([ln for ln in listing.splitlines() if ln.strip()]) == len(cli.commands)  # one line each
    text = " ".join(run("render", "--help").output.split())
    for output in ("GIF", "MP4", "WebM", "HTML player", "PNG frames", "standard output"):
        assert output in text, output


def test_an_unknown_table_suffix_is_refused_with_the_formats(tmp_path: Path) -> None:
    result = run("interpolate", str(ROOT / "examples" / "arm.yaml"), "-o", str(tmp_path / "x.xlsx"))
    assert result.exit_code == 2 and not (tmp_path / "x.xlsx").exists()
    assert ".csv (csv)" in result.stderr and ".json (json)" in result.stderr and "--format" in result.stderr
    forced = run("interpolate", str(ROOT / "examples" / "arm.yaml"), "-o", str(tmp_path / "x.xlsx"), "--format", "tsv")
    assert forced.exit_code == 0 and "\t" in (tmp_path / "x.xlsx").read_text()


def test_one_of_a_thing_is_said_in_the_singular(tmp_path: Path) -> None:
    clip = tmp_path / "one.yaml"
    clip.write_text("animcli: 1\nchannels:\n  x: {keys: [[0, 1]]}\n")
    text = run("check", str(clip)).output
    assert "1 channel," in text and "1 key from" in text, text
