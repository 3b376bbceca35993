"""Which way is up (issue 26, item 1): glTF and BVH are y up, animcli's own clips z up; a clip says
``up: y`` or ``up: z``, the readers set it, ``import`` writes it, and every render stands the figure on
the grid with its up drawn up (``render --up`` overrides)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from animcli import load, loads
from animcli.cli.main import cli
from animcli.formats.yaml_clip import dump
from animcli.output.scene import Settings, build_scene

CORPUS = Path(__file__).resolve().parent / "data" / "corpus"
FIGURES = {  # file: (the head joint, the feet)
    "bvh/bvhio_example.bvh": ("Head", ("LeftFoot", "RightFoot")),
    "bvh/bvhpython_test_freebvh.bvh": ("mixamorig_Head", ("mixamorig_LeftFoot", "mixamorig_RightFoot")),
    "bvh/bvhpython_test_mocapbank.bvh": ("Head", ("LeftAnkle", "RightAnkle")),
    "gltf/RiggedFigure/RiggedFigure.gltf": ("neck_joint_2", ("leg_joint_L_5", "leg_joint_R_5")),
    "gltf/RiggedSimple/RiggedSimple.gltf": ("Bone_001", ("Bone",)),
    "gltf/SimpleSkin/SimpleSkin.gltf": ("node2", ("node1",)),
}


def _drawn(clip, up: str | None = None) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:  # type: ignore[no-untyped-def]
    """Each joint's dot in a render: its pixel row in every frame (rows grow downwards), and its
    place in the renderer's world (z up)."""
    times = np.linspace(clip.start, clip.end, 7)
    scene = build_scene(clip, times, Settings.from_clip(clip, up=up))
    assert scene.world is not None
    names = scene.world.joint_names
    rows = {names[w.joint]: scene.items[i].points[:, 0, 1] for i, w in enumerate(scene.world.items)
            if w.kind == "dot"}  # fmt: skip
    return rows, dict(zip(names, scene.world.origins, strict=True))


@pytest.mark.parametrize("path", list(FIGURES))
def test_every_corpus_figure_stands_with_its_head_above_its_feet(path: str) -> None:
    clip = load(CORPUS / path)
    assert clip.up == "y"
    head, feet = FIGURES[path]
    rows, world = _drawn(clip)
    every = np.stack(list(rows.values()))
    height = every.max(axis=0) - every.min(axis=0)  # the figure's height on screen, per frame
    for foot in feet:
        # standing: the feet are well below the head (lying in the floor, seen from 30 degrees up,
        # the head-to-feet line is foreshortened to a small part of the figure's height, or reversed)
        # (the first frame: every take starts standing; mocapbank's performer crouches later)
        assert rows[foot][0] - rows[head][0] > 0.5 * height[0], (path, rows[head], rows[foot], height)
        # and in the renderer's world the body stands along its up (z): lying, the line is level
        line = world[head][0] - world[foot][0]
        assert line[2] > 0.8 * np.linalg.norm(line), (path, line)


def test_a_clip_says_its_up_and_import_writes_it(tmp_path: Path) -> None:
    take = load(CORPUS / "bvh" / "bvhpython_test_mocapbank.bvh")
    text = dump(take)
    assert "\nup: y\n" in text
    assert loads(text).up == "y"
    plain = loads("animcli: 1\nchannels:\n  x: {keys: [[0, 0], [1, 1]]}\n")
    assert plain.up == "z" and "up:" not in dump(plain)
    with pytest.raises(Exception, match="unknown up axis 'x'"):
        loads("animcli: 1\nup: x\nchannels:\n  x: {keys: [[0, 0], [1, 1]]}\n")


def test_render_up_overrides_the_clip(tmp_path: Path) -> None:
    path = CORPUS / "bvh" / "bvhio_example.bvh"
    for up in ("y", "z"):
        result = CliRunner().invoke(cli, ["render", str(path), "-o", str(tmp_path / f"{up}.gif"), "--up", up,
                                          "--end", "0.2"])  # fmt: skip
        assert result.exit_code == 0, result.output
    assert (tmp_path / "y.gif").read_bytes() != (tmp_path / "z.gif").read_bytes()


def test_the_readme_picture_of_a_take_standing_is_what_render_draws(tmp_path: Path) -> None:
    """docs/images/take-upright.png is render's first frame of the mocapbank take (ANIMCLI_DOC_IMAGES=1
    rewrites it); its figure's pixels lie above the grid's."""
    import os

    import imageio.v3 as iio

    picture = Path(__file__).resolve().parent.parent / "docs" / "images" / "take-upright.png"
    result = CliRunner().invoke(cli, ["render", str(CORPUS / "bvh" / "bvhpython_test_mocapbank.bvh"), "-o", "-",
                                      "--format", "png", "--size", "360x360"])  # fmt: skip
    assert result.exit_code == 0
    if os.environ.get("ANIMCLI_DOC_IMAGES"):
        picture.write_bytes(result.stdout_bytes)
    shown, drawn = iio.imread(picture), iio.imread(result.stdout_bytes)
    assert shown.shape == drawn.shape and np.mean(np.any(shown != drawn, axis=-1)) < 0.02
    blue = (drawn[..., 2] > 150) & (drawn[..., 0] < 120)  # the figure (#3366cc); the grid is grey
    grey = (np.abs(drawn[..., 0].astype(int) - drawn[..., 2]) < 10) & (drawn[..., 0] < 230) & (drawn[..., 0] > 150)
    assert np.median(np.nonzero(blue)[0]) < np.median(np.nonzero(grey)[0])  # the figure above its floor


def _triads(clip, axes: bool | None = None):  # type: ignore[no-untyped-def]
    times = np.linspace(clip.start, clip.end, 9)
    scene = build_scene(clip, times, Settings.from_clip(clip, axes=axes))
    assert scene.world is not None
    colors = ("#d62728", "#2ca02c", "#1f77b4")
    return [(w, scene.items[i]) for i, w in enumerate(scene.world.items) if w.kind == "line" and w.color in colors]


def test_a_turn_with_nothing_drawn_shows_as_axes(tmp_path: Path) -> None:
    """AnimatedCube's node turns and draws only a dot: render drew one still ring (issue 26, 2).
    Its x/y/z axes are drawn by default, red, green and blue, and they turn."""
    cube = load(CORPUS / "gltf" / "AnimatedCube" / "AnimatedCube.gltf")
    triads = _triads(cube)
    assert [w.color for w, _ in triads] == ["#d62728", "#2ca02c", "#1f77b4"]
    tips = np.stack([item.points[:, 1] for _, item in triads])  # (3 axes, F frames, 2 pixels)
    assert np.ptp(tips, axis=1).max() > 20  # the tips move on screen as the node turns
    assert _triads(cube, axes=False) == []
    figure = load(CORPUS / "gltf" / "RiggedFigure" / "RiggedFigure.gltf")
    joints = figure.skeleton.joints  # type: ignore[union-attr]
    parents = {j.parent for j in joints}
    shown = {w.joint for w, _ in _triads(figure)}
    assert shown and all(k not in parents for k in shown)  # bones show the others' turns: axes only on leaves
    assert len(_triads(figure, axes=True)) == 3 * len(figure.skeleton.joints)  # type: ignore[union-attr]
    result = CliRunner().invoke(cli, ["render", str(CORPUS / "gltf" / "AnimatedCube" / "AnimatedCube.gltf"), "-o",
                                      str(tmp_path / "c.gif"), "--no-axes", "--end", "0.1"])  # fmt: skip
    assert result.exit_code == 0, result.output


def test_check_says_when_a_render_shows_no_motion() -> None:
    from animcli.checks import clip_warnings

    morph = clip_warnings(load(CORPUS / "gltf" / "SimpleMorph" / "SimpleMorph.gltf"))
    assert [w.code for w in morph if w.code == "nothing-shown"] == ["nothing-shown"]
    for moving in ("AnimatedCube/AnimatedCube.gltf", "BoxAnimated/BoxAnimated.gltf", "RiggedFigure/RiggedFigure.gltf"):
        assert not [w for w in clip_warnings(load(CORPUS / "gltf" / moving)) if w.code == "nothing-shown"], moving
