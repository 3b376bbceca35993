"""BVH files as clips (issue 14, reading): forward kinematics equal to the numbers bvhio and
bvh-python publish for the corpus files; the variants of real files; located errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from corpus_readers import CORPUS

from animcli.errors import ClipError
from animcli.formats import load, read_clip_bytes

BVH = CORPUS / "bvh"


def _origins(clip, frames: np.ndarray, samples=None) -> dict[str, np.ndarray]:  # type: ignore[no-untyped-def]
    x = frames / clip.fps
    samples = samples if samples is not None else clip.sample(x)
    poses = clip.skeleton.poses(samples, len(x), np.pi / 180)
    return {j.name: p.origin() for j, p in zip(clip.skeleton.joints, poses, strict=True)}


def test_forward_kinematics_equals_bvhio() -> None:
    clip = load(BVH / "bvhio_example.bvh")
    expected = json.loads((BVH / "bvhio_example.expected.json").read_text())
    # the rest pose: every channel zero
    rest = {
        n: (np.zeros((1, 3)) if ch.kind == "vector" else np.array([[1.0, 0, 0, 0]])) for n, ch in clip.channels.items()
    }
    got = _origins(clip, np.zeros(1), rest)
    for row in expected["rest_pose_world_positions"]:
        np.testing.assert_allclose(got[row["joint"]][0], row["position"], atol=1e-5, err_msg=row["joint"])
    # frame 0 under RotY(180°) · Scale(0.0254), and frame 1 minus frame 0 under Scale(2.54), as bvhio's README
    got = _origins(clip, np.array([0.0, 1.0]))
    turn = np.diag([-1.0, 1.0, -1.0])
    for row in expected["frame0_world_positions_root_scale0.0254_rotY180"]:
        if row["joint"] != "Root":
            np.testing.assert_allclose(turn @ got[row["joint"]][0] * 0.0254, row["position"], atol=2e-5)
    for row in expected["delta_frame1_minus_frame0_root_scale2.54"]:
        if row["joint"] != "Root":
            delta = (got[row["joint"]][1] - got[row["joint"]][0]) * 2.54
            np.testing.assert_allclose(delta, row["position"], atol=2e-4, err_msg=row["joint"])


@pytest.mark.parametrize("name", ["bvhpython_test_freebvh.bvh", "bvhpython_test_mocapbank.bvh"])
def test_frames_offsets_and_channel_values_equal_bvh_python(name: str) -> None:
    facts = json.loads((BVH / "bvhpython.expected.json").read_text())["files"][name]
    clip = load(BVH / name)
    sanitize = lambda s: s.replace(":", "_")  # noqa: E731
    key_count = {len(ch.key_times) for ch in clip.channels.values()}
    assert key_count == {facts["nframes"]}
    assert abs(1 / clip.fps - facts["frame_time"]) < 1e-5 and clip.fps == 30
    joints = [j.name for j in clip.skeleton.joints]  # type: ignore[union-attr]
    assert len(joints) == facts["n_joints_incl_root"] and joints[0] == sanitize(facts["root"])
    for index, joint in facts.get("joint_order_spotchecks", {}).items():
        assert joints[int(index)] == sanitize(joint)
    for joint, offset in facts["joint_offsets"].items():
        j = clip.skeleton.joints[joints.index(sanitize(joint))]  # type: ignore[union-attr]
        if isinstance(j.translate, list):
            np.testing.assert_allclose(j.translate, offset)
    for row in facts["frame_channel_values"]:
        j, channel, frame = sanitize(row["joint"]), row["channel"], row["frame"]
        if channel.endswith("position"):
            value = clip.channels[f"{j}_translation"].curve.sample(np.array([frame / clip.fps]))[0][
                "XYZ".index(channel[0])
            ]
        else:
            curve = clip.channels[f"{j}_rotation"].curve
            value = np.rad2deg(curve.euler_keys[frame, curve.order.index(channel[0])])  # type: ignore[union-attr,index]
        assert value == pytest.approx(row["value"], abs=1e-9), row


def test_at_each_frame_the_file_values_come_back() -> None:
    clip = load(BVH / "bvhpython_test_mocapbank.bvh")
    text = (BVH / "bvhpython_test_mocapbank.bvh").read_text()
    frames = np.array([[float(v) for v in line.split()] for line in text.split("Frame Time:")[1].splitlines()[1:]
                       if line.strip()])  # fmt: skip
    hips = clip.channels["Hips_translation"].curve.sample(np.arange(len(frames)) / clip.fps)
    np.testing.assert_array_equal(hips, frames[:, :3])


VARIANTS = """HIERARCHY\r
ROOT  root joint\r
{\r
\tOFFSET 1 2 3\r
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r
\tJOINT 1st:arm\r
\t{\r
\t\tOFFSET 0 5 0\r
\t\tCHANNELS 4 Xrotation Yposition Zrotation Yrotation\r
\t\tJOINT hand\r
\t\t{\r
\t\t\tOFFSET 0 4 0\r
\t\t\tCHANNELS 0\r
\t\t\tEnd Site\r
\t\t\t{\r
\t\t\t\tOFFSET 0 1 0\r
\t\t\t}\r
\t\t}\r
\t}\r
}\r
ROOT other\r
{\r
\tOFFSET 10 0 0\r
\tCHANNELS 1 Yrotation\r
}\r
MOTION\r
Frames: 2\r
Frame Time: 0.0416667\r
0 0 0 0 0 0   30 1.5 0 0   45  \r
\r
1 1 1 90 0 0 0 0 0 10 90\t\r
"""


def _rot(axis: str, degrees: float) -> np.ndarray:
    c, s = np.cos(np.deg2rad(degrees)), np.sin(np.deg2rad(degrees))
    i, j = {"X": (1, 2), "Y": (2, 0), "Z": (0, 1)}[axis]
    m = np.eye(3)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def test_every_variant_of_real_files_is_read() -> None:
    clip = read_clip_bytes(VARIANTS.encode(), "<stdin>")  # told by its HIERARCHY line
    assert clip.fps == 24 and [j.name for j in clip.skeleton.joints] == ["root_joint", "_1st_arm", "hand", "other"]  # type: ignore[union-attr]
    got = _origins(clip, np.array([0.0, 1.0]))
    for f, (pos, zr, xr, yr, ax, ay, az_, ayy, other) in enumerate(
        [([0, 0, 0], 0, 0, 0, 30, 1.5, 0, 0, 45), ([1, 1, 1], 90, 0, 0, 0, 0, 0, 10, 90)]
    ):
        root_r = _rot("Z", zr) @ _rot("X", xr) @ _rot("Y", yr)
        root_t = np.array(pos, float)  # position channels replace the OFFSET
        arm_t = np.array([0.0, ay, 0.0])  # Yposition replaces y only; x and z keep the OFFSET's 0 and 0
        arm_r = _rot("X", ax) @ _rot("Z", az_) @ _rot("Y", ayy)
        arm = root_t + root_r @ arm_t
        hand = arm + root_r @ arm_r @ np.array([0.0, 4.0, 0.0])
        np.testing.assert_allclose(got["root_joint"][f], root_t, atol=1e-12)
        np.testing.assert_allclose(got["_1st_arm"][f], arm, atol=1e-12)
        np.testing.assert_allclose(got["hand"][f], hand, atol=1e-12)
        np.testing.assert_allclose(got["other"][f], [10, 0, 0], atol=1e-12)
        turn = clip.channels["other_rotation"].curve.sample(np.array([f / clip.fps]))[0]
        half = np.deg2rad(other) / 2  # a lone Yrotation turns about y only
        assert abs(abs(float(turn @ [np.cos(half), 0, np.sin(half), 0])) - 1) < 1e-12
    added = load_text_with(VARIANTS, bvh_offsets="add")
    np.testing.assert_allclose(added.channels["root_joint_translation"].curve.sample(np.array([0.0]))[0], [1, 2, 3])
    np.testing.assert_allclose(added.channels["_1st_arm_translation"].curve.sample(np.array([0.0]))[0], [0, 6.5, 0])


def load_text_with(text: str, **options: str):  # type: ignore[no-untyped-def]
    return read_clip_bytes(text.encode(), "take.bvh", **options)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda t: t.replace("0 0 0 0 0 0   30 1.5 0 0   45", "0 0 0 0 0 0   30 1.5 0 0"),
            "take.bvh:29:1: MOTION frame 0: expected 11 numbers, found 10",
        ),
        (  # one number moved from frame 0 to frame 1: the total is right, the frames are not
            lambda t: t.replace("0 0   45  ", "0 0  ").replace("10 90\t", "10 90 45\t"),
            "take.bvh:29:1: MOTION frame 0: expected 11 numbers, found 10",
        ),
        (
            lambda t: t.replace("CHANNELS 4 Xrotation", "CHANNELS 5 Xrotation"),
            "take.bvh:9:1: CHANNELS says 5 and lists 4",
        ),
        (lambda t: t.replace("Frames: 2", "Frames: -2"), "take.bvh:27: the frame count must be positive, found -2"),
        (lambda t: t.replace("\t}\r\n}\r\nROOT", "\t}\r\nROOT"), "ROOT inside a joint"),
        (lambda t: t.replace(" 45  ", " 4x5  "), "take.bvh:29:28: MOTION frame 0: '4x5' is not a finite number"),
        (
            lambda t: t.replace("Xrotation Yrotation\r", "Xrotation Wrotation\r"),
            "take.bvh:5: unknown channel 'Wrotation'",
        ),
    ],
)
def test_malformed_files_end_with_one_located_error(change, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ClipError) as info:
        load_text_with(change(VARIANTS))
    assert message in str(info.value)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("name", sorted(p.name for p in BVH.glob("*.bvh")))
def test_import_writes_a_clip_with_the_same_joint_positions(name: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from click.testing import CliRunner

    from animcli.cli.main import cli

    out = tmp_path / "take.yaml"
    result = CliRunner().invoke(cli, ["import", str(BVH / name), "-o", str(out)])
    assert result.exit_code == 0, result.output
    a, b = load(BVH / name), load(out)
    frames = np.linspace(0, len(next(iter(a.channels.values())).key_times) - 1, 37)
    got_a, got_b = _origins(a, frames), _origins(b, frames)
    size = max(float(np.max(np.abs(v))) for v in got_a.values())
    for joint in got_a:
        np.testing.assert_allclose(got_b[joint], got_a[joint], atol=1e-9 * size, rtol=0)


def _all_frames(clip) -> dict[str, np.ndarray]:  # type: ignore[no-untyped-def]
    x = next(iter(clip.channels.values())).key_times
    poses = clip.skeleton.poses(clip.sample(x), len(x), np.pi / 180)
    return {j.name: p.origin() for j, p in zip(clip.skeleton.joints, poses, strict=True)}


@pytest.mark.parametrize("name", sorted(p.name for p in BVH.glob("*.bvh")))
def test_world_positions_equal_pybvh_and_bvhio(name: str) -> None:
    """pybvh computes in float64: 1e-12 of the skeleton's size; bvhio in float32: 1e-6 of it."""
    pybvh = pytest.importorskip("pybvh")
    bvhio = pytest.importorskip("bvhio")
    clip = load(BVH / name)
    ours = _all_frames(clip)
    size = max(float(np.max(np.abs(v))) for v in ours.values())
    theirs = pybvh.read_bvh_file(str(BVH / name))
    stacked = np.stack([ours[n.replace(":", "_")] for n in theirs.joint_names], axis=1)
    assert np.max(np.abs(stacked - theirs.joint_positions())) <= 1e-12 * size
    root = bvhio.readAsHierarchy(str(BVH / name))
    frames = len(next(iter(clip.channels.values())).key_times)
    for f in sorted({0, frames // 2, frames - 1}):
        root.loadPose(f)
        for joint, _, _ in root.layout():
            np.testing.assert_allclose(np.array(joint.PositionWorld), ours[joint.Name.replace(":", "_")][f],
                                       atol=1e-6 * size, rtol=0)  # fmt: skip


def _export_bvh(source, out, *flags: str) -> None:  # type: ignore[no-untyped-def]
    from click.testing import CliRunner

    from animcli.cli.main import cli

    result = CliRunner().invoke(cli, ["export", str(source), "-o", str(out), *flags])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize("name", sorted(p.name for p in BVH.glob("*.bvh")))
@pytest.mark.parametrize("order", ["keep", "ZXY", "XYZ"])
def test_import_export_import_gives_the_same_positions(name: str, order: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "again.bvh"
    _export_bvh(BVH / name, out, "--order", order, "--precision", "exact")
    a, b = _all_frames(load(BVH / name)), _all_frames(load(out))
    size = max(float(np.max(np.abs(v))) for v in a.values())
    for joint in a:
        np.testing.assert_allclose(b[joint], a[joint], atol=1e-9 * size, rtol=0, err_msg=joint)
    _bvhio_agrees(out, a, size)  # independent readers read the written file to the same positions
    pybvh = pytest.importorskip("pybvh")
    theirs = pybvh.read_bvh_file(str(out))
    stacked = np.stack([a[n] for n in theirs.joint_names], axis=1)
    assert np.max(np.abs(stacked - theirs.joint_positions())) <= 1e-9 * size


@pytest.mark.parametrize("example", ["arm", "robot", "sway"])
def test_a_yaml_skeleton_exports_to_bvh_with_its_positions(example: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    src = CORPUS.parent.parent.parent / "examples" / f"{example}.yaml"
    out = tmp_path / f"{example}.bvh"
    _export_bvh(src, out, "--precision", "exact")
    clip, back = load(src), load(out)
    frames = np.arange(round((clip.end - clip.start) * clip.fps) + 1)
    x = clip.start + frames / clip.fps
    a, b = clip.joint_positions(x), back.joint_positions(frames / back.fps)
    size = max(float(np.max(np.abs(v))) for v in a.values()) + 1e-12
    # BVH is y up: a z-up 3D clip is turned -90 degrees about x at its roots (issue 26); a 2D one lies in XY
    turn = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]]) if clip.skeleton.dim == 3 else np.eye(3)  # type: ignore[union-attr]
    for joint, pos in a.items():
        padded = np.hstack((pos, np.zeros((len(pos), 3 - pos.shape[1]))))
        np.testing.assert_allclose(b[joint], padded @ turn.T, atol=1e-9 * size, rtol=0, err_msg=joint)


def test_a_joint_scale_other_than_one_is_refused(tmp_path) -> None:  # type: ignore[no-untyped-def]
    text = (
        "channels:\n  a: {keys: [[0, 0], [1, 90]]}\nskeleton:\n  arm: {rotate: a, scale: 2, draw: [[0, 0], [1, 0]]}\n"
    )
    src = tmp_path / "scaled.yaml"
    src.write_text(text + "\n")
    from click.testing import CliRunner

    from animcli.cli.main import cli

    result = CliRunner().invoke(cli, ["export", str(src), "-o", str(tmp_path / "x.bvh")])
    assert result.exit_code == 1 and "joint 'arm' has a scale other than 1" in result.output


def test_import_interp_euler_gives_back_the_files_own_angles(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from click.testing import CliRunner

    from animcli.cli.main import cli

    name = "bvhpython_test_mocapbank.bvh"
    out = tmp_path / "take.yaml"
    result = CliRunner().invoke(cli, ["import", str(BVH / name), "--interp", "euler", "-o", str(out)])
    assert result.exit_code == 0, result.output
    clip = load(out)
    text = (BVH / name).read_text()
    frames = np.array([[float(v) for v in line.split()] for line in text.split("Frame Time:")[1].splitlines()[1:]
                       if line.strip()])  # fmt: skip
    chest = clip.channels["Chest_rotation"]
    assert chest.modes[0] == "euler" and chest.curve.order == "ZXY"  # type: ignore[union-attr]
    got = np.rad2deg(chest.curve.euler_angles(np.arange(len(frames)) / clip.fps))  # type: ignore[union-attr]
    np.testing.assert_allclose(got, frames[:, 6:9], rtol=0, atol=1e-12)
    assert clip.channels["Hips_translation"].modes[0] == "linear"  # positions keep theirs: euler is no scalar mode


# mixed orders per joint, CRLF, tabs, a 0-channel joint (pybvh models none: MIXED3 gives it channels)
MIXED = "\r\n".join([
    "HIERARCHY", "ROOT hips", "{", "\tOFFSET 0 0 0",
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
    "\tJOINT spine", "\t{", "\t\tOFFSET 0 5 0", "\t\tCHANNELS 3 Xrotation Yrotation Zrotation",
    "\t\tJOINT neck", "\t\t{", "\t\t\tOFFSET 0 4 1", "\t\t\tCHANNELS 0",
    "\t\t\tJOINT head", "\t\t\t{", "\t\t\t\tOFFSET 0 2 0", "\t\t\t\tCHANNELS 3 Yrotation Zrotation Xrotation",
    "\t\t\t\tEnd Site", "\t\t\t\t{", "\t\t\t\t\tOFFSET 0 1 0", "\t\t\t\t}", "\t\t\t}", "\t\t}", "\t}",
    "\tJOINT leg", "\t{", "\t\tOFFSET 2 -1 0", "\t\tCHANNELS 3 Zrotation Yrotation Xrotation",
    "\t\tEnd Site", "\t\t{", "\t\t\tOFFSET 0 -6 0", "\t\t}", "\t}", "}",
    "MOTION", "Frames: 3", "Frame Time: 0.0333333",
    "1 2 3 10 20 30 40 -50 60 70 80 -90 15 25 35",
    "1.5 2 3.5 -10 25 31 44 -55 66 77 -88 99 16 26 36",
    "2 2.5 4 170 -80 5 -40 50 -160 0 89 1 -170 0 10", "",
])  # fmt: skip
MIXED3 = (MIXED.replace("\t\t\tCHANNELS 0\r\n", "\t\t\tCHANNELS 3 Xrotation Zrotation Yrotation\r\n")
          .replace("70 80 -90 15", "70 80 -90 1 2 3 15").replace("77 -88 99 16", "77 -88 99 4 5 6 16")
          .replace("0 89 1 -170", "0 89 1 7 8 9 -170"))  # fmt: skip


def _bvhio_agrees(path, ours, size) -> None:  # type: ignore[no-untyped-def]
    bvhio = pytest.importorskip("bvhio")
    root = bvhio.readAsHierarchy(str(path))
    frames = len(next(iter(ours.values())))
    for f in sorted({0, frames // 2, frames - 1}):
        root.loadPose(f)
        for joint, _, _ in root.layout():
            np.testing.assert_allclose(np.array(joint.PositionWorld), ours[joint.Name.replace(":", "_")][f],
                                       atol=1e-6 * size, rtol=0)  # fmt: skip


@pytest.mark.parametrize("text", [MIXED, MIXED3], ids=["zero-channel-joint", "three-channels"])
def test_generated_variants_agree_with_the_oracles_and_so_do_the_files_written(text: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "mixed.bvh"
    path.write_bytes(text.encode())
    ours = _all_frames(load(path))
    size = max(float(np.max(np.abs(v))) for v in ours.values())
    _bvhio_agrees(path, ours, size)
    written = tmp_path / "written.bvh"
    _export_bvh(path, written, "--order", "keep")
    _bvhio_agrees(written, ours, size)
    if text is MIXED3:
        pybvh = pytest.importorskip("pybvh")
        for source in (path, written):
            theirs = pybvh.read_bvh_file(str(source))
            stacked = np.stack([ours[n] for n in theirs.joint_names], axis=1)
            assert np.max(np.abs(stacked - theirs.joint_positions())) <= 1e-12 * size


def test_joint_positions_in_blocks_are_the_positions_at_once() -> None:
    """joint_positions runs FK a block of samples at a time (memory); more samples than a block,
    cut anywhere, give what the skeleton's own FK gives for all of them at once."""
    from animcli import clip as clip_module

    take = load(BVH / "bvhpython_test_mocapbank.bvh")
    keys = next(iter(take.channels.values())).key_times
    t = np.linspace(keys[0] - 0.1, keys[-1] + 0.1, 2 * clip_module.FK_BLOCK + 37)
    got = take.joint_positions(t)
    skeleton = take.skeleton
    assert skeleton is not None
    poses = skeleton.poses(take.sample(t, sorted(skeleton.channels_used())), len(t), take.angle_scale)
    for joint, pose in zip(skeleton.joints, poses, strict=True):
        np.testing.assert_array_equal(got[joint.name], pose.origin())


def test_a_one_frame_take_gives_one_sample_everywhere(tmp_path: Path) -> None:
    """A 1-frame BVH gave two rows (t = 0 and 1/30); it is one instant (issue 25, 16)."""
    from click.testing import CliRunner

    from animcli.cli.main import cli

    path = tmp_path / "one.bvh"
    path.write_text("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\nEnd Site\n{\n"
                    "OFFSET 0 1 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n1 2 3\n")  # fmt: skip
    runner = CliRunner()
    table = runner.invoke(cli, ["interpolate", str(path)])
    assert table.exit_code == 0 and table.output.splitlines() == ["t,a_translation.0,a_translation.1,a_translation.2",
                                                                  "0.0,1.0,2.0,3.0"]  # fmt: skip
    imported = runner.invoke(cli, ["import", str(path), "-o", str(tmp_path / "one.yaml")])
    assert imported.exit_code == 0, imported.output
    again = runner.invoke(cli, ["interpolate", str(tmp_path / "one.yaml")])
    assert again.exit_code == 0 and again.output.count("\n") == 2, again.output
    exported = runner.invoke(cli, ["export", str(path), "-o", str(tmp_path / "one.glb")])
    assert exported.exit_code == 0, exported.output
    assert runner.invoke(cli, ["interpolate", str(tmp_path / "one.glb")]).output.count("\n") == 2


def test_bvh_export_writes_six_decimals_by_default(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """19.999999999999996 is 20 (issue 26): at most 6 decimals, in their fewest digits; exact on request."""
    src = CORPUS.parent.parent.parent / "examples" / "robot.yaml"
    out = tmp_path / "robot.bvh"
    _export_bvh(src, out)
    numbers = [
        w
        for line in out.read_text().splitlines()[1:]
        if not line.startswith("Frame Time")
        for w in line.split()
        if w.lstrip("-")[:1].isdigit()
    ]  # fmt: skip  (the frame time stays exact: 1/30)
    assert numbers and all(len(w.split(".")[1]) <= 6 for w in numbers if "." in w and "e" not in w)
    assert "-0" not in numbers and not any(w.endswith(".0") for w in numbers)
    assert "20" in out.read_text().split("MOTION")[1].split()
    back, clip = load(out), load(src)
    x = np.linspace(0, clip.end, 31)
    size = max(float(np.max(np.abs(v))) for v in clip.joint_positions(x).values())
    turn = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])
    for name, p in clip.joint_positions(x).items():
        np.testing.assert_allclose(back.joint_positions(x)[name], p @ turn.T, atol=1e-5 * size)
