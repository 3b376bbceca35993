"""Transformation hierarchies (forward kinematics) and `animcli render`."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

import animcli
from animcli.output.scene import Settings, build_scene
from animcli.output.table import joint_columns

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def animcli_process(*args):
    cmd = [sys.executable, "-c", "from animcli.cli import main; main()", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def tr(x, y, z=0.0):
    m = np.eye(4)
    m[:3, 3] = x, y, z
    return m


def test_2d_arm_fk_against_hand_composed_transforms(rng):
    clip = animcli.load(EXAMPLES / "arm.yaml")
    sk = clip.skeleton
    assert sk.dim == 2 and [j.name for j in sk.joints] == ["body", "head", "uarm", "larm"]
    n = 50
    samples = {k: rng.uniform(-100, 100, n) for k in ("x", "y", "theta1", "theta2", "theta3")}
    world = sk.world(samples, n, clip.angle_scale)
    d = np.deg2rad
    for f in range(n):
        s = {k: v[f] for k, v in samples.items()}
        body = tr(s["x"], s["y"]) @ rz(d(s["theta1"]))  # glTranslate(x, y); glRotate(theta1)
        head = body @ tr(0, 7)  # glPushMatrix(); glTranslate(0, 7); ... glPopMatrix()
        uarm = body @ tr(2.5, 5.5) @ rz(d(s["theta2"]))
        larm = uarm @ tr(0, -3.5) @ rz(d(s["theta3"]))
        for k, m in enumerate((body, head, uarm, larm)):
            np.testing.assert_allclose(world[k, f], m, atol=1e-12)


def test_3d_chain_against_scipy(rng):
    clip = animcli.load(EXAMPLES / "robot.yaml")
    sk = clip.skeleton
    assert sk.dim == 3
    t = rng.uniform(0, 6, 40)
    samples = clip.sample(t)
    world = sk.world(samples, len(t), clip.angle_scale)
    r_base = Rotation.from_quat(np.roll(samples["base"], -1, axis=1))
    r_upper = Rotation.from_rotvec(np.outer(np.deg2rad(samples["shoulder"]), [0, 1, 0]))
    r_fore = Rotation.from_euler("XYZ", np.stack([0 * t, samples["elbow"], 0 * t], axis=1), degrees=True)
    r_hand = Rotation.from_quat(np.roll(samples["wrist"], -1, axis=1))
    rot_world = r_base * r_upper * r_fore * r_hand
    upper_origin = r_base.apply([0, 0, 0.5])
    fore_origin = upper_origin + (r_base * r_upper).apply([0, 0, 3])
    hand = fore_origin + (r_base * r_upper * r_fore).apply([0, 0, 2.5])
    np.testing.assert_allclose(world[1, :, :3, 3], upper_origin, atol=1e-12)
    np.testing.assert_allclose(world[2, :, :3, 3], fore_origin, atol=1e-12)
    np.testing.assert_allclose(world[3, :, :3, 3], hand, atol=1e-12)
    np.testing.assert_allclose(world[3, :, :3, :3], rot_world.as_matrix(), atol=1e-12)


def test_scale_and_vector_translate():
    clip = animcli.loads(
        "channels:\n  p: {keys: [[0, [1, 2]], [1, [3, 4]]]}\n  s: {keys: [[0, 1], [1, 3]]}\n"
        "skeleton:\n  a: {translate: p, scale: [s, 2], children: {b: {translate: [1, 1]}}}\n"
    )
    cols = dict(joint_columns(clip, clip.skeleton, np.array([0.0, 1.0])))
    np.testing.assert_allclose(cols["b.px"], [1 + 1, 3 + 3])
    np.testing.assert_allclose(cols["b.py"], [2 + 2, 4 + 2])


def test_interpolate_joints_columns():
    r = animcli_process("interpolate", str(EXAMPLES / "arm.yaml"), "--joints", "--times", "0", "--channels", "x")
    header, row = r.stdout.splitlines()
    assert header == "t,x,body.px,body.py,head.px,head.py,uarm.px,uarm.py,larm.px,larm.py"
    values = [float(v) for v in row.split(",")]
    assert values[4:6] == [0.0, 7.0]
    r = animcli_process("interpolate", str(EXAMPLES / "robot.yaml"), "--joints", "--times", "0")
    assert r.stdout.splitlines()[0].endswith("hand.px,hand.py,hand.pz")
    r = animcli_process("interpolate", str(EXAMPLES / "tumble.yaml"), "--joints")
    assert r.returncode == 1 and "needs a skeleton" in r.stderr


@pytest.mark.parametrize(
    "skeleton, words",
    [
        ("{a: {rotate: nope}}", "no channel 'nope'"),
        ("{a: {translate: [x, 1, 2, 3]}}", "expected 2 or 3 values"),
        ("{a: {translate: [1, 2, 3], rotate: x}}", "this skeleton is 3D"),
        ("{a: {rotate: r, translate: [1, 2]}}", "translate needs 3 components"),
        ("{a: {translate: r}}", "is a rotation channel"),
        ("{a: {draw: {circle: -1}}}", "radius must be positive"),
        ("{a: {draw: {square: 1}}}", "unknown key 'square'"),
        ("{a: {color: 'octarine'}}", "expected a colour"),
        ("{a: {rotate: {axis: [0, 0, 1]}}}", "needs an 'angle'"),
    ],
)
def test_skeleton_errors(skeleton, words):
    text = ("channels:\n  x: {keys: [[0, 0], [1, 1]]}\n  r: {keys: [{t: 0, quat: [1, 0, 0, 0]}]}\n"
            f"skeleton: {skeleton}\n")  # fmt: skip
    with pytest.raises(animcli.ClipError) as info:
        animcli.loads(text, source="s.yaml")
    assert words in info.value.message
    assert info.value.line == 4 and info.value.where.startswith("skeleton")


def test_render_gif(tmp_path):
    out = tmp_path / "arm.gif"
    r = animcli_process("render", str(EXAMPLES / "arm.yaml"), "-o", str(out), "--fps", "10", "--size", "200x160")
    assert r.returncode == 0, r.stderr
    assert r.stdout == ""
    with Image.open(out) as im:
        assert im.n_frames == 101 and im.size == (200, 160)
        assert im.info["loop"] == 0
        durations = []
        for k in range(im.n_frames):
            im.seek(k)
            durations.append(im.info["duration"])
        assert set(durations) == {100}


def test_render_pixels_lie_where_fk_puts_the_joints(tmp_path):
    clip = animcli.load(EXAMPLES / "arm.yaml")
    times = np.linspace(clip.start, clip.end, 21)
    scene = build_scene(clip, times, Settings.from_clip(clip, size=(240, 240)))
    from animcli.formats.gif import write as write_gif

    out = tmp_path / "a.gif"
    write_gif(scene, str(out), 2.0)
    world = clip.skeleton.world(clip.sample(times), len(times), clip.angle_scale)
    pixels = scene.project(world[:, :, :3, 3])  # (J, F, 2)
    background = np.array([255, 255, 255])
    with Image.open(out) as im:
        for f in (0, 7, 13, 20):
            im.seek(f)
            frame = np.asarray(im.convert("RGB")).astype(int)
            for x, y in pixels[:, f]:
                xi, yi = round(x), round(y)
                assert 0 <= xi < 240 and 0 <= yi < 240, "the figure stays in the frame"
                assert np.abs(frame[yi, xi] - background).sum() > 150, "a joint dot is drawn there"
            # and a point well away from the figure is background
            far = np.array([[2, 2], [237, 2], [2, 237], [237, 237]])
            assert all(np.abs(frame[y, x] - background).sum() < 30 for x, y in far)


def test_render_png_folder(tmp_path):
    out = tmp_path / "frames"
    r = animcli_process("render", str(EXAMPLES / "robot.yaml"), "-o", f"{out}/", "--fps", "5", "--end", "1",
                        "--size", "120x100", "--camera", "10,40")  # fmt: skip
    assert r.returncode == 0, r.stderr
    names = sorted(os.listdir(out))
    assert names == [f"frame_{k:05d}.png" for k in range(6)]
    with Image.open(out / names[0]) as im:
        assert im.size == (120, 100)
    assert not [n for n in os.listdir(tmp_path) if n.startswith(".animcli")]
    # rendering again replaces the folder whole
    r = animcli_process("render", str(EXAMPLES / "robot.yaml"), "-o", f"{out}/", "--fps", "2", "--end", "1")
    assert r.returncode == 0 and len(os.listdir(out)) == 3


def test_orientation_only_clip_renders_boxes(tmp_path):
    out = tmp_path / "t.gif"
    r = animcli_process("render", str(EXAMPLES / "tumble.yaml"), "-o", str(out), "--end", "0.5")
    assert r.returncode == 0, r.stderr
    with Image.open(out) as im:
        im.seek(0)
        colors = {tuple(c) for c in np.asarray(im.convert("RGB")).reshape(-1, 3)[::7]}
    # distinct face colours are present: +x red and +z blue face the default camera
    assert any(c[0] > 150 and c[1] < 80 for c in colors) and any(c[2] > 150 and c[0] < 80 for c in colors)


def test_render_errors(tmp_path):
    r = animcli_process("render", str(EXAMPLES / "arm.yaml"), "-o", str(tmp_path / "a.avi"))
    assert r.returncode == 2 and ".gif" in r.stderr
    p = tmp_path / "flat.yaml"
    p.write_text("channels: {x: {keys: [[0, 0], [1, 1]]}}")
    r = animcli_process("render", str(p), "-o", str(tmp_path / "a.gif"))
    assert r.returncode == 1 and "nothing to render" in r.stderr
    assert not (tmp_path / "a.gif").exists()
    r = animcli_process("render", str(EXAMPLES / "arm.yaml"), "-o", str(tmp_path / "no" / "a.gif"))
    assert r.returncode == 1 and "does not exist" in r.stderr


def test_perspective_camera_and_view_bounds(tmp_path):
    text = (
        (EXAMPLES / "robot.yaml")
        .read_text()
        .replace(
            "render: {camera: [30, 20], trail: hand, size: [480, 480]}",
            "render: {camera: [30, 20], projection: perspective, size: [160, 160], background: '#fff8e0'}",
        )
    )
    clip = animcli.loads(text)
    times = np.linspace(0, 6, 7)
    scene = build_scene(clip, times, Settings.from_clip(clip))
    from animcli.formats.gif import write as write_gif

    write_gif(scene, str(tmp_path / "p.gif"), 1.0)
    poses = clip.skeleton.poses(clip.sample(times), len(times), clip.angle_scale)
    pixels = scene.project(np.stack([p.origin() for p in poses]))
    with Image.open(tmp_path / "p.gif") as im:
        assert im.size == (160, 160)
        for f in range(len(times)):
            im.seek(f)
            frame = np.asarray(im.convert("RGB")).astype(int)
            assert np.abs(frame[2, 2] - [0xFF, 0xF8, 0xE0]).sum() < 12  # the background colour
            for x, y in pixels[:, f]:
                assert 0 <= x < 160 and 0 <= y < 160
                assert np.abs(frame[round(y), round(x)] - [0xFF, 0xF8, 0xE0]).sum() > 60
    # perspective: nearer things are larger, so the projection differs from orthographic
    ortho = build_scene(animcli.loads(text.replace("perspective", "orthographic")), times, Settings())
    assert not np.allclose(ortho.project(np.stack([p.origin() for p in poses])), pixels)


def test_view_bounds_from_render_section():
    clip = animcli.loads((EXAMPLES / "arm.yaml").read_text().replace("render: {size: [480, 480], trail: larm}",
                                                                     "render: {view: [-20, 20, -20, 20]}"))  # fmt: skip
    scene = build_scene(clip, np.array([0.0]), Settings.from_clip(clip, size=(200, 200)))
    np.testing.assert_allclose(scene.project(np.array([[0.0, 0.0, 0.0]])), [[100, 100]])
    # the view spans 40 units over 84% of the frame
    np.testing.assert_allclose(scene.project(np.array([[20.0, 0.0, 0.0]]))[0, 0], 100 + 0.84 * 100, atol=1e-9)


def test_progress_bar_only_on_a_terminal(tmp_path):
    import pty

    master, slave = pty.openpty()
    cmd = [sys.executable, "-c", "from animcli.cli import main; main()", "render", str(EXAMPLES / "arm.yaml"),
           "-o", str(tmp_path / "a.gif"), "--fps", "5", "--size", "64x64"]  # fmt: skip
    p = subprocess.run(cmd, stderr=slave, stdout=subprocess.PIPE, timeout=120)
    os.close(slave)
    seen = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:
            break
        if not chunk:
            break
        seen += chunk
    os.close(master)
    assert p.returncode == 0 and p.stdout == b""
    assert b"rendering [" in seen and b"51/51" in seen
    piped = animcli_process("render", str(EXAMPLES / "arm.yaml"), "-o", str(tmp_path / "b.gif"), "--fps", "5")
    assert "rendering [" not in piped.stderr


@pytest.mark.parametrize("background", ["#ffffff", "#101020"])
def test_box_labels_show_in_every_frame_on_any_background(background):
    from animcli.output.render import frames
    from animcli.output.scene import label_color

    clip = animcli.load(EXAMPLES / "tumble.yaml")
    clip.render["background"] = background
    t = np.linspace(clip.start, clip.end, 40)
    scene = build_scene(clip, t, Settings.from_clip(clip, size=(300, 200)))
    labels = [it for it in scene.items if it.kind == "text"]
    assert [it.text for it in labels] == ["slerp", "squad"]
    ink = np.array([int(label_color(background)[i : i + 2], 16) for i in (1, 3, 5)])
    bg = np.array([int(background[i : i + 2], 16) for i in (1, 3, 5)])
    assert np.abs(ink - bg).sum() > 400  # the label contrasts with the background
    for f, image in enumerate(frames(scene)):
        rgb = np.asarray(image).astype(int)
        for it in labels:
            x, y = np.round(it.points[f, 0]).astype(int)
            patch = rgb[y + 8 : y + 22, x - 15 : x + 15].reshape(-1, 3)
            # the label's own ink is there, not covered by a box
            assert (np.abs(patch - ink).sum(axis=1) < 60).sum() >= 10, (f, it.text)
