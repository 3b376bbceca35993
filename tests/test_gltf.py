"""glTF files as clips (issue 13, reading): the samples equal the specification's formulas,
evaluated here independently on the corpus files; accessors decoded by every rule; malformed
files end with one located error."""

from __future__ import annotations

import base64
import copy
import json
import struct
from pathlib import Path

import numpy as np
import pytest
from corpus_readers import CORPUS, gltf_accessor, read_gltf
from scipy.spatial.transform import Rotation, Slerp

from animcli.errors import ClipError, UsageError
from animcli.formats import read_clip, read_clip_bytes

MODELS = ["AnimatedCube", "AnimatedTriangle", "BoxAnimated", "InterpolationTest", "RiggedFigure", "RiggedSimple",
          "SimpleMorph", "SimpleSkin"]  # fmt: skip


def _segment(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Clamped times and each one's segment index and fraction, as the specification has them."""
    tc = np.clip(x, t[0], t[-1])
    k = np.clip(np.searchsorted(t, tc, side="right") - 1, 0, max(len(t) - 2, 0))
    u = (tc - t[k]) / (t[k + 1] - t[k]) if len(t) > 1 else np.zeros_like(tc)
    return k, u


def reference(interp: str, path: str, t: np.ndarray, out: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The glTF 2.0 rules: outside the keys clamp; STEP holds (a key's own time gives that key);
    LINEAR lerps (rotations: shortest-path slerp); CUBICSPLINE is a Hermite of in-tangent, value,
    out-tangent triplets whose tangents are scaled by the key interval (rotations normalised)."""
    if interp == "CUBICSPLINE":
        a, v, b = out[0::3], out[1::3], out[2::3]
    else:
        v = out
    if len(t) == 1:
        res = np.repeat(v[:1], len(x), axis=0)
    elif interp == "STEP":
        res = v[np.clip(np.searchsorted(t, np.clip(x, t[0], t[-1]), side="right") - 1, 0, len(t) - 1)]
    elif interp == "LINEAR" and path == "rotation":
        rots = Slerp(t, Rotation.from_quat(v / np.linalg.norm(v, axis=1, keepdims=True)))(np.clip(x, t[0], t[-1]))
        res = rots.as_quat()
    elif interp == "LINEAR":
        k, u = _segment(t, x)
        res = v[k] * (1 - u)[:, None] + v[k + 1] * u[:, None]
    else:
        k, u = _segment(t, x)
        h = (t[k + 1] - t[k])[:, None]
        u = u[:, None]
        res = ((2 * u**3 - 3 * u**2 + 1) * v[k] + (u**3 - 2 * u**2 + u) * h * b[k] + (-2 * u**3 + 3 * u**2) * v[k + 1]
               + (u**3 - u**2) * h * a[k + 1])  # fmt: skip
        if path == "rotation":
            res = res / np.linalg.norm(res, axis=1, keepdims=True)
    return res


def _node_names(gltf: dict) -> list[str]:
    import re

    names, taken = [], set()
    for i, node in enumerate(gltf.get("nodes", [])):
        name = re.sub(r"[^A-Za-z0-9_-]", "_", node["name"]) if node.get("name") else f"node{i}"
        name = name if re.match(r"[A-Za-z_]", name) else "_" + name
        base, n = name, 1
        while name in taken:
            n += 1
            name = f"{base}_{n}"
        taken.add(name)
        names.append(name)
    return names


def _main_file(model: str) -> Path:
    return CORPUS / "gltf" / model / f"{model}.gltf"


@pytest.mark.parametrize("model", MODELS)
def test_every_animation_samples_as_the_specification_says(model: str) -> None:
    path = _main_file(model)
    gltf = read_gltf(path)
    names = _node_names(gltf)
    for a, anim in enumerate(gltf["animations"]):
        clip = read_clip(str(path), animation=str(a))
        assert clip.start == 0.0
        for ch in anim["channels"]:
            s = anim["samplers"][ch["sampler"]]
            interp = s.get("interpolation", "LINEAR")
            t = gltf_accessor(gltf, s["input"], path.parent)[:, 0]
            out = gltf_accessor(gltf, s["output"], path.parent)
            target = ch["target"]["path"]
            if target == "weights":
                out = out.reshape(-1, len(out) // (len(t) * (3 if interp == "CUBICSPLINE" else 1)))
            name = f"{names[ch['target']['node']]}_{target}"
            mid = (t[:-1] + t[1:]) / 2 if len(t) > 1 else t
            x = np.concatenate((t, mid, t[:-1] + np.diff(t) / 7 if len(t) > 1 else t, [t[0] - 0.4, t[-1] + 0.4]))
            ours = clip.channels[name].curve.sample(x)
            ref = reference(interp, target, t, out, x)
            if target == "rotation":  # the orientations: keys as unit quaternions
                ref = ref[:, [3, 0, 1, 2]] / np.linalg.norm(ref, axis=1, keepdims=True)
                assert np.max(np.abs(np.abs(np.einsum("ij,ij->i", ours, ref)) - 1)) < 1e-12, (model, a, name)
            else:
                np.testing.assert_allclose(ours, ref.reshape(ours.shape), rtol=0, atol=1e-12, err_msg=f"{model} {name}")
        assert clip.end == pytest.approx(max(float(gltf_accessor(gltf, s["input"], path.parent)[-1, 0])
                                             for s in anim["samplers"]))  # fmt: skip


@pytest.mark.parametrize(("model", "variant"), [("BoxAnimated", "BoxAnimated.glb"),
                                                ("InterpolationTest", "InterpolationTest.glb"),
                                                ("AnimatedTriangle", "AnimatedTriangle.embedded.gltf")])  # fmt: skip
def test_glb_and_data_uri_files_give_the_same_clip(model: str, variant: str) -> None:
    a = read_clip(str(_main_file(model)))
    b = read_clip(str(CORPUS / "gltf" / model / variant))
    assert list(a.channels) == list(b.channels)
    x = np.linspace(-0.5, a.end + 0.5, 301)
    for name in a.channels:
        assert np.array_equal(a.channels[name].curve.sample(x), b.channels[name].curve.sample(x)), name
    data = (CORPUS / "gltf" / model / variant).read_bytes()
    if variant.endswith(".glb") or "embedded" in variant:  # standard input, told by its content
        c = read_clip_bytes(data, "<stdin>")
        assert list(c.channels) == list(a.channels)


def _trs_matrix(t: np.ndarray, q_xyzw: np.ndarray, s: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = Rotation.from_quat(q_xyzw).as_matrix() * s
    m[:3, 3] = t
    return m


@pytest.mark.parametrize("model", ["RiggedFigure", "RiggedSimple", "BoxAnimated"])
def test_joint_origins_are_the_node_transforms_composed(model: str) -> None:
    """World origins from animcli's skeleton equal 4×4 products of each node's T·R·S (animated
    values where a channel drives them, the node's own otherwise; a matrix node as given)."""
    path = _main_file(model)
    gltf = read_gltf(path)
    clip = read_clip(str(path))
    x = np.array([0.0, clip.end / 3, clip.end * 0.77])
    samples = {n: ch.curve.sample(x) for n, ch in clip.channels.items()}
    poses = clip.skeleton.poses(samples, len(x), np.pi / 180)  # type: ignore[union-attr]
    names = _node_names(gltf)
    nodes = gltf["nodes"]
    parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}

    def local(i: int, f: int) -> np.ndarray:
        node = nodes[i]
        if "matrix" in node:
            return np.array(node["matrix"], dtype=float).reshape(4, 4).T
        tr = samples.get(f"{names[i]}_translation", np.array([node.get("translation", [0, 0, 0])] * len(x)))[f]
        r = samples.get(f"{names[i]}_rotation")
        q = r[f][[1, 2, 3, 0]] if r is not None else np.array(node.get("rotation", [0, 0, 0, 1]), dtype=float)
        sc = samples.get(f"{names[i]}_scale", np.array([node.get("scale", [1, 1, 1])] * len(x)))[f]
        return _trs_matrix(np.asarray(tr, float), q, np.asarray(sc, float))

    def world(i: int, f: int) -> np.ndarray:
        return (world(parent[i], f) if i in parent else np.eye(4)) @ local(i, f)

    joint_names = [j.name for j in clip.skeleton.joints]  # type: ignore[union-attr]
    for i in range(len(nodes)):
        pose = poses[joint_names.index(names[i])]
        for f in range(len(x)):
            np.testing.assert_allclose(pose.origin()[f], world(i, f)[:3, 3], atol=1e-9, err_msg=f"{model} {names[i]}")


# --- files built here: every accessor rule, names, and malformed files -------------------------


def _file(
    times: list[float],
    out_bytes: bytes,
    accessor: dict,
    interp: str = "LINEAR",
    path: str = "translation",
    nodes: list[dict] | None = None,
    extra_bytes: bytes = b"",
    sparse_views: list[dict] | None = None,
) -> dict:
    t = np.asarray(times, dtype="<f4").tobytes()
    data = t + out_bytes + extra_bytes
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": len(t)},
             {"buffer": 0, "byteOffset": len(t), "byteLength": len(out_bytes), **accessor.pop("view", {})}]  # fmt: skip
    views += sparse_views or []
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes or [{"name": "thing"}],
        "buffers": [
            {"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}
        ],
        "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(times), "type": "SCALAR"},
            {"bufferView": 1, **accessor},
        ],
        "animations": [
            {
                "name": "go",
                "samplers": [{"input": 0, "output": 1, "interpolation": interp}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": path}}],
            }
        ],
    }


def _load(doc: dict, name: str = "built.gltf"):  # type: ignore[no-untyped-def]
    return read_clip_bytes(json.dumps(doc).encode(), name)


def test_normalised_integers_strides_and_sparse_values_decode_by_the_spec() -> None:
    raw = np.array([[-32768, 0, 32767], [16384, -16384, 100], [1, 2, 3]], dtype="<i2")
    padded = b"".join(row.tobytes() + b"\xff\xff" for row in raw)  # byteStride 8: 2 bytes of padding
    sparse_index = np.array([2], dtype="<u1").tobytes() + b"\x00\x00\x00"
    sparse_value = np.array([[32767, 32767, -32767]], dtype="<i2").tobytes() + b"\x00\x00"
    accessor = {"componentType": 5122, "normalized": True, "count": 3, "type": "VEC3", "view": {"byteStride": 8},
                "sparse": {"count": 1, "indices": {"bufferView": 2, "componentType": 5121},
                           "values": {"bufferView": 3}}}  # fmt: skip
    base = 12 + len(padded)
    views = [{"buffer": 0, "byteOffset": base, "byteLength": 1}, {"buffer": 0, "byteOffset": base + 4, "byteLength": 6}]
    doc = _file([0, 1, 2], padded, accessor, extra_bytes=sparse_index + sparse_value, sparse_views=views)
    clip = _load(doc)
    expected = np.maximum(raw / 32767.0, -1.0)
    expected[2] = np.array([32767, 32767, -32767]) / 32767.0
    np.testing.assert_array_equal(clip.channels["thing_translation"].curve.sample(np.array([0.0, 1.0, 2.0])), expected)
    for ctype, dtype, scale in ((5120, "<i1", 127.0), (5121, "<u1", 255.0), (5123, "<u2", 65535.0)):
        values = np.array([[0, 1, 2, 3], [4, 5, 6, 7]], dtype=dtype)
        values[0, 0] = np.iinfo(dtype).min
        acc = {"componentType": ctype, "normalized": True, "count": 2, "type": "VEC4"}
        doc = _file([0, 1], values.tobytes(), acc, path="rotation")
        q = _load(doc).channels["thing_rotation"].curve.sample(np.array([0.0]))[0]
        ref = np.maximum(values[0].astype(float) / scale, -1.0)
        ref = ref[[3, 0, 1, 2]] / np.linalg.norm(ref)
        assert abs(abs(float(q @ ref)) - 1) < 1e-12, dtype


def test_node_names_follow_the_rule() -> None:
    nodes = [{"name": "left arm", "children": [1, 2, 3, 4]}, {"name": "2nd"}, {}, {"name": "left arm"},
             {"name": "left_arm"}]  # fmt: skip
    doc = _file([0, 1], np.zeros((2, 3), "<f4").tobytes(), {"componentType": 5126, "count": 2, "type": "VEC3"},
                nodes=nodes)  # fmt: skip
    for k, expected in enumerate(["left_arm", "_2nd", "node2", "left_arm_2", "left_arm_3"]):
        doc["animations"][0]["channels"][0]["target"]["node"] = k
        assert list(_load(doc).channels) == [f"{expected}_translation"]


def test_the_animation_is_picked_by_name_or_index_and_yaml_refuses_the_flag() -> None:
    path = str(_main_file("InterpolationTest"))
    assert read_clip(path, animation="Linear Rotation").name == "Linear Rotation"
    assert read_clip(path, animation="4").name == "CubicSpline Rotation"
    with pytest.raises(ClipError, match=r"no animation named 'Linear rotation'.*did you mean 'Linear Rotation'"):
        read_clip(path, animation="Linear rotation")
    with pytest.raises(ClipError, match=r"no animation 9; the file has 0: .Step Scale., 1: .*8: .Linear Translation."):
        read_clip(path, animation="9")
    with pytest.raises(UsageError, match="--animation applies to gltf files"):
        read_clip(str(Path(__file__).parent.parent / "examples" / "arm.yaml"), animation="0")


GOOD = _file([0, 1, 2], np.arange(9, dtype="<f4").tobytes(), {"componentType": 5126, "count": 3, "type": "VEC3"})


def _broken(change) -> dict:  # type: ignore[no-untyped-def]
    doc = copy.deepcopy(GOOD)
    change(doc)
    return doc


@pytest.mark.parametrize(
    ("doc", "message"),
    [
        (_broken(lambda d: d["accessors"][1].update(count=5)), "accessors[1]: 5 elements need 60 bytes of a 36-byte"),
        (_broken(lambda d: d["bufferViews"][1].update(byteLength=400)), "bufferViews[1]: bytes 12 to 412 lie beyond"),
        (
            _broken(lambda d: d["animations"][0]["samplers"][0].update(interpolation="CUBICSPLINE")),
            "animations[0].samplers[0].output: 3 outputs for 3 input times (CUBICSPLINE needs 3 per key",
        ),
        (_broken(lambda d: d["buffers"][0].update(uri="missing.bin")), "buffers[0].uri: cannot read the buffer file"),
        (
            _broken(lambda d: d["animations"][0]["channels"][0].update(sampler=3)),
            "animations[0].channels[0].sampler: sampler 3 out of range",
        ),
        (_broken(lambda d: d["accessors"][1].update(type="MAT4")), "accessors[1].type: an animation accessor is"),
        (_broken(lambda d: d.update(asset={"version": "1.0"})), "asset.version: glTF 1.0 is not supported"),
    ],
)
def test_malformed_files_end_with_one_located_error(doc: dict, message: str) -> None:
    with pytest.raises(ClipError) as info:
        _load(doc)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_times_that_do_not_increase_and_bad_glb_are_refused() -> None:
    doc = _file([0, 2, 1], np.zeros((3, 3), "<f4").tobytes(), {"componentType": 5126, "count": 3, "type": "VEC3"})
    with pytest.raises(ClipError, match=r"samplers\[0\].input: times must increase: element 2 \(1\) after 2"):
        _load(doc)
    glb = (CORPUS / "gltf" / "BoxAnimated" / "BoxAnimated.glb").read_bytes()
    with pytest.raises(ClipError, match="truncated GLB"):
        read_clip_bytes(glb[: len(glb) // 2], "cut.glb")
    with pytest.raises(ClipError, match="truncated GLB"):
        read_clip_bytes(glb[:30] + struct.pack("<I", 10**6) + glb[34:100], "bad.glb")
    with pytest.raises(ClipError, match="not valid glTF JSON"):
        read_clip_bytes(b'{"asset": {"version": "2.0"}, ', "bad.gltf")


@pytest.mark.parametrize("model", MODELS)
def test_import_writes_a_clip_that_loads_back_to_the_same_samples(model: str, tmp_path: Path) -> None:
    from click.testing import CliRunner

    from animcli.cli.main import cli

    path = _main_file(model)
    for a in range(len(read_gltf(path)["animations"])):
        out = tmp_path / f"{model}{a}.yaml"
        result = CliRunner().invoke(cli, ["import", str(path), "--animation", str(a), "-o", str(out)])
        assert result.exit_code == 0, result.output
        original, back = read_clip(str(path), animation=str(a)), read_clip(str(out))
        assert list(back.channels) == list(original.channels)
        # the file's float32 numbers are written as their float32 text (issue 26): read back as
        # float32 they are the file's own; as doubles within a float32 step
        f32 = np.float32
        assert (f32(back.start), f32(back.end), back.fps) == (f32(original.start), f32(original.end), original.fps)
        for name, ch in original.channels.items():
            got = back.channels[name]
            assert got.modes == ch.modes
            assert np.array_equal(got.key_times.astype(f32), ch.key_times.astype(f32)), name
            keys = ch.curve.written if ch.kind == "rotation" else ch.curve.values  # type: ignore[union-attr]
            again = got.curve.written if ch.kind == "rotation" else got.curve.values  # type: ignore[union-attr]
            assert np.array_equal(again.astype(f32), keys.astype(f32)), name
        x = np.linspace(-0.3, original.end + 0.3, 257)
        keyed = np.concatenate([c.key_times for c in original.channels.values()])
        x = x[np.min(np.abs(x[:, None] - keyed[None]), axis=1) > 1e-4]  # not where a step jumps
        for name, ch in original.channels.items():
            ours, theirs = ch.curve.sample(x), back.channels[name].curve.sample(x)
            scale = max(float(np.max(np.abs(ours))), 1.0)
            np.testing.assert_allclose(theirs, ours, rtol=0, atol=1e-5 * scale, err_msg=f"{model} {a} {name}")


def test_channels_that_target_no_node_are_skipped_with_one_warning() -> None:
    doc = copy.deepcopy(GOOD)
    anim = doc["animations"][0]
    pointer = {"KHR_animation_pointer": {"pointer": "/materials/0/pbrMetallicRoughness/baseColorFactor"}}
    anim["channels"].append({"sampler": 0, "target": {"path": "pointer", "extensions": pointer}})
    clip = _load(doc)
    assert list(clip.channels) == ["thing_translation"]
    notes = [str(w) for w in clip.warnings]
    assert len(notes) == 1 and "skipped channels that target no node transform: animations[0].channels[1]" in notes[0]


def test_rotation_keys_off_unit_length_are_renormalised_with_one_warning() -> None:
    for scale, warned in ((1.0003, False), (0.9, True)):
        keys = np.array([[0, 0, 0, 1], [0, 0.6, 0, 0.8], [0.6, 0, 0, 0.8]], dtype="<f4") * scale
        doc = _file([0, 1, 2], keys.tobytes(), {"componentType": 5126, "count": 3, "type": "VEC4"}, path="rotation")
        clip = _load(doc)
        notes = [str(w) for w in clip.warnings]
        assert len(notes) == warned, notes
        q = clip.channels["thing_rotation"].curve.sample(np.array([1.0]))[0]
        np.testing.assert_allclose(q, [0.8, 0, 0.6, 0], atol=1e-7)


def test_a_matrix_node_is_decomposed_and_a_sheared_one_refused() -> None:
    turn = Rotation.from_euler("z", 30, degrees=True).as_matrix() * [2.0, 1.0, 1.0]
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = turn, [1, 2, 3]
    nodes = [{"name": "thing", "children": [1]}, {"name": "child", "matrix": m.T.reshape(-1).tolist()}]
    doc = _file([0, 1], np.zeros((2, 3), "<f4").tobytes(), {"componentType": 5126, "count": 2, "type": "VEC3"},
                nodes=nodes)  # fmt: skip
    clip = _load(doc)
    origin = clip.joint_positions([0.0])["child"][0]
    np.testing.assert_allclose(origin, [1, 2, 3], atol=1e-12)
    sheared = m.copy()
    sheared[0, 1] += 0.3
    nodes[1]["matrix"] = sheared.T.reshape(-1).tolist()
    with pytest.raises(ClipError, match=r"nodes\[1\].matrix: node 'child' has a matrix with shear"):
        _load(doc)


def test_import_then_export_keeps_the_file_s_numbers(tmp_path: Path) -> None:
    """A y-up glTF imported and exported again holds its own float32 keys (issue 26): the import
    writes them as their float32 text and the export neither widens nor turns them."""
    from click.testing import CliRunner

    from animcli.cli.main import cli

    path = _main_file("BoxAnimated")
    runner = CliRunner()
    assert runner.invoke(cli, ["import", str(path), "-o", str(tmp_path / "box.yaml")]).exit_code == 0
    assert "1.0000001192092896" not in (tmp_path / "box.yaml").read_text()
    result = runner.invoke(cli, ["export", str(tmp_path / "box.yaml"), "-o", str(tmp_path / "box.glb")])
    assert result.exit_code == 0, result.output
    original, again = read_clip(str(path)), read_clip(str(tmp_path / "box.glb"))
    for name, ch in original.channels.items():
        got = again.channels[name]
        assert np.array_equal(got.key_times, ch.key_times), name  # float32 in, float32 out: bit for bit
        keys = ch.curve.written if ch.kind == "rotation" else ch.curve.values  # type: ignore[union-attr]
        back = got.curve.written if ch.kind == "rotation" else got.curve.values  # type: ignore[union-attr]
        if ch.kind == "rotation":  # the same quaternions, or their negatives (export writes the short way)
            assert all(np.array_equal(b, k) or np.array_equal(b, -k) for b, k in zip(back, keys, strict=True)), name
        else:
            assert np.array_equal(back, keys), name
