"""`animcli plot`: files of the right size and format, and pictures that show the data."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

import animcli
from animcli.output.plot import draw
from animcli.output.plot_data import from_clip, from_table
from animcli.output.samples_table import parse_table
from animcli.output.table import Representation

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "arm.yaml"


def animcli_process(*args, input=None):
    cmd = [sys.executable, "-c", "from animcli.cli import main; main()", *args]
    return subprocess.run(cmd, input=input, capture_output=True, timeout=120)


@pytest.fixture(scope="module")
def clip():
    return animcli.load(EXAMPLE)


@pytest.mark.parametrize(
    "args",
    [
        [],
        ["--channels", "head", "--rotations", "euler:ZYX"],
        ["--channels", "head", "--rotations", "rotvec", "--velocity"],
        ["--channels", "head,x", "--compare", "slerp,nlerp,squad,spline,euler,pchip", "--velocity", "--sphere"],
        ["--channels", "theta1", "--sphere"],
    ],
)
def test_every_option_writes_a_png_of_the_right_size(tmp_path, args):
    out = tmp_path / "p.png"
    r = animcli_process("plot", str(EXAMPLE), "-o", str(out), "--size", "640x480", *args)
    assert r.returncode == 0, r.stderr
    assert r.stdout == b""
    image = iio.imread(out)
    assert image.shape[:2] == (480, 640)


def test_svg_and_pdf(tmp_path):
    svg = tmp_path / "p.svg"
    assert animcli_process("plot", str(EXAMPLE), "-o", str(svg), "--size", "800x600").returncode == 0
    text = svg.read_text()
    assert re.search(r'width="576pt" height="432pt"', text)  # 800x600 px at 100 dpi
    # one curve per plotted component: 5 scalars + 4 quaternion components
    assert len(re.findall(r'id="curve-', text)) == 9
    pdf = tmp_path / "p.pdf"
    assert animcli_process("plot", str(EXAMPLE), "-o", str(pdf), "--size", "800x600").returncode == 0
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF") and b"/MediaBox [ 0 0 576 432 ]" in data


def test_plotted_arrays_equal_the_samples(clip, tmp_path):
    data = from_clip(clip, list(clip.channels), Representation("quat"), velocity=True)
    result = draw(data, str(tmp_path / "p.png"), (800, 1600))
    t = result.curves["x"].t
    table = clip.sample(t)
    np.testing.assert_array_equal(result.curves["x"].y, table["x"])
    q = animcli.rotations.quat_sign_continuous(table["head"])
    for i, c in enumerate("wxyz"):
        np.testing.assert_array_equal(result.curves[f"head.{c}"].y, q[:, i])
    w = np.linalg.norm(clip.channels["head"].curve.angular_velocity(t), axis=1) / clip.angle_scale
    np.testing.assert_allclose(result.curves["|ω| head"].y, w)


def test_csv_path_plots_the_table(tmp_path):
    csv = tmp_path / "s.csv"
    r = animcli_process("interpolate", str(EXAMPLE), "-o", str(csv))
    assert r.returncode == 0
    header, table = parse_table(csv.read_text(), "s.csv")
    result = draw(from_table("s", header, table, None), str(tmp_path / "p.svg"), (800, 1200))
    for j, name in enumerate(header[1:], 1):
        np.testing.assert_array_equal(result.curves[name].y, table[:, j])
    # and through a pipe
    out = tmp_path / "piped.png"
    p = subprocess.run(
        f"{sys.executable} -c 'from animcli.cli import main; main()' interpolate {EXAMPLE} | "
        f"{sys.executable} -c 'from animcli.cli import main; main()' plot - -o {out}",
        shell=True, capture_output=True, timeout=120,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert iio.imread(out).ndim == 3


def test_png_shows_the_curve_where_the_data_says(tmp_path):
    clip = animcli.loads("name: wave\nchannels:\n  y: {interp: sine-in-out, keys: [[0, 0], [1, 5], [2, -3]]}")
    out = tmp_path / "p.png"
    result = draw(from_clip(clip, ["y"], Representation("quat")), str(out), (600, 400))
    image = iio.imread(out)[:, :, :3].astype(int)
    drawn = result.curves["y"]
    color = np.array([int(drawn.color[i : i + 2], 16) for i in (1, 3, 5)])
    hits = 0
    away_from_keys = np.min(np.abs(drawn.t[:, None] - np.array([0.0, 1.0, 2.0])), axis=1) > 0.05
    checked = drawn.pixels[away_from_keys][::20]
    for x, y in checked:
        xi, yi = round(x), round(y)
        patch = image[max(0, yi - 2) : yi + 3, max(0, xi - 2) : xi + 3]
        if np.min(np.abs(patch - color).sum(axis=-1)) < 60:
            hits += 1
    assert hits >= 0.9 * len(checked)
    # and not where it isn't: the top-left corner is background
    assert np.abs(image[5, 5] - 255).sum() < 10


@pytest.mark.parametrize(
    "setup, args, code, words",
    [
        ("clip", ["-o", "{tmp}/p.jpg"], 2, "format"),
        ("clip", ["-o", "{tmp}/p.png", "--channels", "nope"], 2, "no channel"),
        ("clip", ["-o", "{tmp}/p.png", "--compare", "slurp"], 2, "unknown mode"),
        ("clip", ["-o", "{tmp}/p.png", "--size", "big"], 2, "WIDTHxHEIGHT"),
        ("notime", ["-o", "{tmp}/p.png"], 1, "no 't' column"),
        ("text", ["-o", "{tmp}/p.png"], 1, "expected a number"),
        ("text", ["-o", "{tmp}/p.png", "--velocity"], 2, "need a clip"),
    ],
)
def test_plot_errors(tmp_path, setup, args, code, words):
    sources = {
        "clip": EXAMPLE,
        "notime": tmp_path / "a.csv",
        "text": tmp_path / "b.csv",
    }
    (tmp_path / "a.csv").write_text("time,x\n0,1\n1,2\n")
    (tmp_path / "b.csv").write_text("t,x\n0,1\n1,two\n")
    existing = tmp_path / "p.png"
    existing.write_bytes(b"precious")
    r = animcli_process("plot", str(sources[setup]), *[a.format(tmp=tmp_path) for a in args])
    assert r.returncode == code
    err = r.stderr.decode().strip().splitlines()
    assert len(err) == 1 and words in err[0] and err[0].startswith("animcli: error:")
    assert existing.read_bytes() == b"precious"
    if setup == "text":
        assert ":3:" in err[0] or "--velocity" in args


def svg_texts(path):
    import xml.etree.ElementTree as ET

    return [el.text.strip() for el in ET.parse(path).iter() if el.tag.endswith("text") and el.text and el.text.strip()]


def test_compare_follows_the_given_order_and_names_no_single_mode_for_the_keys(clip, tmp_path):
    from animcli.output.plot import PALETTE

    order = ["squad", "slerp", "nlerp"]
    data = from_clip(clip, ["head"], Representation("quat"), compare=order)
    result = draw(data, str(tmp_path / "p.svg"), (800, 600))
    for k, mode in enumerate(order):
        assert result.curves[f"head.w [{mode}]"].color == PALETTE[k]
    texts = svg_texts(tmp_path / "p.svg")
    legend = [t for t in texts if t in order]
    assert legend == order
    assert "keys" in texts and not any(t.startswith("key (") for t in texts)


def test_compare_skips_modes_of_the_other_kind_with_one_warning(clip, tmp_path):
    data = from_clip(clip, ["x", "head"], Representation("quat"), compare=["slerp", "pchip"])
    assert len(data.warnings) == 1 and "pchip" in data.warnings[0] and "slerp" in data.warnings[0]
    x_panel, head_panel = data.panels
    assert [c.label for c in x_panel.curves] == ["x [pchip]"]
    assert {c.label.split(" ")[1] for c in head_panel.curves} == {"[slerp]"}
    # a channel none of the modes applies to shows its own curve
    data = from_clip(clip, ["x"], Representation("quat"), compare=["slerp"])
    assert [c.label for c in data.panels[0].curves] == ["x"] and len(data.warnings) == 1
    out = str(tmp_path / "x.png")
    r = animcli_process("plot", str(EXAMPLE), "-o", out, "--channels", "x", "--compare", "slerp")
    assert r.stderr.count(b"warning") == 1


def test_sphere_view_fits_the_path_and_labels_its_axes(clip, tmp_path):
    from animcli.output.plot import sphere_view

    data = from_clip(clip, ["head"], Representation("quat"), sphere=True)
    paths = data.spheres["head"]
    lo, hi = sphere_view(paths)
    pts = np.concatenate([p.points for p in paths])
    assert np.all(pts >= lo) and np.all(pts <= hi)
    assert np.max(hi - lo) < 0.8 * np.ptp(pts, axis=0).max() + 0.5  # a fit, not the whole sphere (2 wide)
    draw(data, str(tmp_path / "s.svg"), (800, 900))
    texts = svg_texts(tmp_path / "s.svg")
    assert {"x", "y", "z"} <= set(texts)


def test_a_take_keyed_on_every_frame_plots_in_seconds_with_its_keys_drawn(tmp_path, monkeypatch):
    """A key marker was one matplotlib artist per key and component: a 30,000-frame one-joint take
    took 128-212 s and 1.2-1.6 GB to plot (issue 25, 16). The markers of one mode are one artist."""
    from matplotlib.axes import Axes

    frames = 30_000
    angles = np.cumsum(np.random.default_rng(25).normal(size=(frames, 3)), axis=0)
    text = ["HIERARCHY", "ROOT a", "{", "OFFSET 0 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation", "End Site", "{",
            "OFFSET 0 1 0", "}", "}", "MOTION", f"Frames: {frames}", "Frame Time: 0.0333333"]  # fmt: skip
    path = tmp_path / "long.bvh"
    path.write_text("\n".join(text + [" ".join(f"{v:.4f}" for v in row) for row in angles]) + "\n")
    clip = animcli.load(path)
    data = from_clip(clip, list(clip.channels), Representation("quat"))
    points: list[int] = []
    real = Axes.plot

    def counted(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        lines = real(self, *args, **kwargs)
        points.extend(len(line.get_xdata()) for line in lines if line.get_marker() not in (None, "None", ""))
        return lines

    monkeypatch.setattr(Axes, "plot", counted)
    draw(data, str(tmp_path / "long.png"), (1000, 400))  # benchmarks/hostile_checks.py times it
    assert 1 <= len(points) <= 8  # a line of markers per mode and component
    assert sum(points) == 4 * frames  # every key drawn


def test_a_y_up_route_is_drawn_with_its_y_vertical():
    """plot's route panel measures from the clip's up, as render does (issue 26)."""
    from animcli.output.plot import PlotResult, _draw_route
    from animcli.output.plot_data import Route

    class Recorder:
        def __init__(self):  # type: ignore[no-untyped-def]
            self.lines, self.labels = [], {}

        def plot(self, *args, **kwargs):  # type: ignore[no-untyped-def]
            self.lines.append(args[:3])

        def __getattr__(self, name):  # type: ignore[no-untyped-def]
            return lambda *a, **k: self.labels.__setitem__(name, a[0] if a else None)

    rising = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.5], [2.0, 4.0, 1.0]])
    for up, vertical, label in (("y", rising[:, 1], "y (up)"), ("z", rising[:, 2], "z (up)")):
        ax = Recorder()
        _draw_route(ax, Route("cam", rising, rising, rising, 3, up), PlotResult((10, 10)))
        np.testing.assert_array_equal(ax.lines[0][2], vertical)
        assert ax.labels["set_zlabel"] == label
