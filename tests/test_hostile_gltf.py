"""glTF files written by an attacker (issue 25): a ``uri`` reads nothing outside the model's folder
and nothing but regular files, at most ``byteLength`` bytes; any field of the wrong type or range
gives one located :class:`ClipError`, never a traceback; loading is linear in the file."""

from __future__ import annotations

import base64
import copy
import json
import os
import random
import struct
import time
from pathlib import Path

import numpy as np
import pytest

from animcli.errors import ClipError
from animcli.formats import load, read_clip_bytes

CORPUS = Path(__file__).resolve().parent / "data" / "corpus" / "gltf"


def _model(folder: Path, uri: str, length: int = 36) -> Path:
    """A one-node model in ``folder`` whose buffer is read from ``uri``."""
    t = np.array([0, 1, 2], "<f4").tobytes()
    doc = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"name": "thing"}],
        "buffers": [{"byteLength": length, "uri": uri}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 12}, {"buffer": 0, "byteOffset": 12,
                                                                           "byteLength": 24}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "SCALAR"},
                      {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}],
        "animations": [{"samplers": [{"input": 0, "output": 1}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}],
    }  # fmt: skip
    doc["accessors"][0]["count"] = 2
    doc["bufferViews"][0]["byteLength"] = 8
    doc["bufferViews"][1]["byteOffset"] = 8
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "model.gltf"
    path.write_text(json.dumps(doc))
    (folder / "good.bin").write_bytes(t[:8] + np.arange(6, dtype="<f4").tobytes() + b"\0" * 4)
    return path


def _refused(path: Path, *words: str) -> str:
    with pytest.raises(ClipError) as info:
        load(path)
    text = str(info.value)
    assert "\n" not in text and text.startswith(str(path)) and "buffers[0].uri" in text, text
    for w in words:
        assert w in text, text
    return text


def test_a_buffer_beside_the_model_is_read(tmp_path: Path) -> None:
    clip = load(_model(tmp_path / "m", "good.bin"))
    assert np.allclose(clip.sample(np.array([1.0]))["thing_translation"], [[3, 4, 5]])
    sub = tmp_path / "m" / "data"
    sub.mkdir()
    (sub / "good bin.bin").write_bytes((tmp_path / "m" / "good.bin").read_bytes())
    assert load(_model(tmp_path / "m", "data/good%20bin.bin")).sample(np.array([0.0]))["thing_translation"].shape


ESCAPES = ["/etc/passwd", "/proc/self/environ", "../../../../etc/passwd", "..%2F..%2Fetc%2Fpasswd",
           "data/../../outside.bin", "%2Fetc%2Fpasswd"]  # fmt: skip


@pytest.mark.parametrize("uri", ESCAPES)
def test_absolute_paths_and_escapes_are_refused(uri: str, tmp_path: Path) -> None:
    (tmp_path / "outside.bin").write_bytes(b"\0" * 64)
    _refused(_model(tmp_path / "m", uri), "outside the model's folder")


def test_a_symlink_out_of_the_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "secret.bin").write_bytes(b"\0" * 64)
    path = _model(tmp_path / "m", "link.bin")
    os.symlink(tmp_path / "secret.bin", tmp_path / "m" / "link.bin")
    _refused(path, "outside the model's folder")


@pytest.mark.parametrize("uri", ["good.bin%00.png", "good.bin\u0000x"])
def test_nul_is_refused(uri: str, tmp_path: Path) -> None:
    _refused(_model(tmp_path / "m", uri), "NUL")


@pytest.mark.parametrize("uri", ["http://example.com/a.bin", "https://x/y.bin", "file:///etc/passwd", "ftp://x/y"])
def test_urls_are_not_fetched(uri: str, tmp_path: Path) -> None:
    _refused(_model(tmp_path / "m", uri), "URL", "fetches nothing")


def test_devices_and_fifos_are_not_opened_for_reading(tmp_path: Path) -> None:
    path = _model(tmp_path / "m", "zero.bin")
    os.symlink("/dev/zero", tmp_path / "m" / "zero.bin")
    _refused(path, "outside the model's folder")  # the symlink leaves the folder
    os.mkfifo(tmp_path / "m" / "fifo.bin")
    start = time.monotonic()
    _refused(_model(tmp_path / "m", "fifo.bin"), "not a regular file")
    assert time.monotonic() - start < 5  # a FIFO with no writer would hang a plain open()


def test_at_most_byte_length_bytes_are_read(tmp_path: Path) -> None:
    import tracemalloc

    path = _model(tmp_path / "m", "big.bin")
    with open(tmp_path / "m" / "big.bin", "wb") as fh:
        fh.write((tmp_path / "m" / "good.bin").read_bytes())
        fh.truncate(1 << 30)  # a sparse 1 GiB file: reading it whole would allocate 1 GiB
    tracemalloc.start()
    try:
        load(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 20 * 1024 * 1024


def test_a_uri_naming_a_file_too_short_for_its_byte_length_is_refused(tmp_path: Path) -> None:
    path = _model(tmp_path / "m", "good.bin", length=4096)
    with pytest.raises(ClipError, match=r"buffers\[0\].byteLength: byteLength 4096 but the buffer has 36 bytes"):
        load(path)


# -- every field of the wrong type or range: one located error ------------------------------------

BASE = json.loads((CORPUS / "BoxAnimated" / "BoxAnimated.gltf").read_text())
BIN = (CORPUS / "BoxAnimated" / "BoxAnimated0.bin").read_bytes()
BASE["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(BIN).decode()


def _edit(change) -> bytes:  # type: ignore[no-untyped-def]
    doc = copy.deepcopy(BASE)
    change(doc)
    return json.dumps(doc).encode()


def _one_line_error(data: bytes) -> str:
    try:
        read_clip_bytes(data, "model.gltf")
    except ClipError as exc:
        text = str(exc)
        assert "\n" not in text and text.startswith("model.gltf: "), text
        return text
    return ""


def _set(path: list, value: object):  # type: ignore[no-untyped-def]
    def change(doc: dict) -> None:
        at = doc
        for key in path[:-1]:
            at = at[key]
        at[path[-1]] = value

    return change


CASES = [
    (["animations"], [5], "animations[0]: expected an object"),
    (["animations", 0, "samplers"], {"a": 1}, "animations[0].samplers: expected an array"),
    (["animations", 0, "channels", 0, "sampler"], "0", "channels[0].sampler"),
    (["animations", 0, "channels", 0, "sampler"], True, "channels[0].sampler"),
    (["animations", 0, "channels", 0, "target"], 3, "channels[0].target: expected an object"),
    (["animations", 0, "channels", 0, "target", "node"], 99, "target.node: nodes index 99 out of range"),
    (["animations", 0, "channels", 0, "target", "node"], "0", "target.node: nodes index '0'"),
    (["animations", 0, "channels", 0, "target", "path"], 7, "target.path: expected a string"),
    (["animations", 0, "samplers", 0, "input"], 1.5, "samplers[0].input: accessors index 1.5"),
    (["nodes", 0, "children"], 1, "nodes[0].children: expected an array"),
    (["nodes", 0, "children"], ["1"], "nodes[0].children[0]: nodes index '1'"),
    (["nodes", 0, "matrix"], "abc", "nodes[0].matrix: expected an array"),
    (["nodes", 0, "matrix"], ["a"] * 16, "nodes[0].matrix[0]: expected a number, found a string 'a'"),
    (["nodes", 2, "translation"], ["a", 0, 0], "nodes[2].translation[0]: expected a number"),
    (["nodes", 2, "translation"], [float("nan"), 0, 0], "nodes[2].translation: holds a number that is not finite"),
    (["nodes", 2, "translation"], [1e400, 0, 0], "nodes[2].translation: holds a number that is not finite"),
    (["nodes", 2, "rotation"], [0, 0, 1], "nodes[2].rotation: expected 4 numbers, found 3"),
    (["nodes", 2, "scale"], None, "nodes[2].scale: expected an array, found null"),
    (["nodes", 1], "x", "nodes[1]: expected an object"),
    (["nodes", 0, "name"], 5, "nodes[0].name: expected a string"),
    (["nodes", 2, "mesh"], "m", "meshes index 'm'"),
    (["meshes", 0], 4, "meshes[0]: expected an object"),
    (["meshes", 0, "primitives"], 4, "primitives: expected an array"),
    (["scenes", 0], [], "scenes[0]: expected an object"),
    (["scenes", 0, "nodes"], [0, 0], "scenes[0].nodes[1]: node 0 is listed twice as a root"),
    (["scenes", 0, "nodes"], [0, 1], "scenes[0].nodes[1]: node 1 is a root here and a child of node"),
    (["scene"], 4, "scene: scenes index 4 out of range"),
    (["bufferViews", 2, "byteStride"], "x", "bufferViews[2].byteStride: expected an integer"),
    (["bufferViews", 2, "byteOffset"], -4, "bufferViews[2].byteOffset: -4 is out of range"),
    (["bufferViews", 2, "buffer"], None, "bufferViews[2].buffer: buffers index None"),
    (["accessors", 6, "count"], True, "count: expected an integer, found true"),
    (["accessors", 6, "byteOffset"], "x", "byteOffset: expected an integer"),
    (["accessors", 6, "normalized"], "yes", "normalized: expected true or false"),
    (["accessors", 6, "type"], ["SCALAR"], "type: an animation accessor is SCALAR or VECn, found an array"),
    (["buffers", 0, "uri"], "a\u0000b", "buffers[0].uri: holds a NUL character"),
    (["buffers", 0, "uri"], 12, "buffers[0].uri: expected a string"),
    (["buffers", 0, "byteLength"], "12", "buffers[0].byteLength: expected an integer"),
    (["animations", 0, "name"], ["walk"], "animations[0].name: expected a string"),
]


@pytest.mark.parametrize(("path", "value", "message"), CASES, ids=[c[2][:40] for c in CASES])
def test_a_field_of_the_wrong_type_or_range_is_one_located_error(path: list, value: object, message: str) -> None:
    text = _one_line_error(_edit(_set(path, value)))
    assert message in text, text


def test_sparse_fields_of_the_wrong_type_are_located() -> None:
    def sparse(indices: object, offset: object = 0):  # type: ignore[no-untyped-def]
        def change(doc: dict) -> None:
            values = {"bufferView": 3, "byteOffset": offset}
            doc["accessors"][7]["sparse"] = {"count": 1, "indices": indices, "values": values}

        return change

    assert "sparse.indices: expected an object" in _one_line_error(_edit(sparse([0, 1])))
    good = {"bufferView": 0, "componentType": 5123}
    assert "sparse.values.byteOffset: -4 is out of range" in _one_line_error(_edit(sparse(good, -4)))
    assert "sparse.values.byteOffset: expected an integer" in _one_line_error(_edit(sparse(good, "x")))


def test_a_huge_count_with_no_buffer_view_is_refused_before_allocating() -> None:
    def change(doc: dict) -> None:
        doc["accessors"][7].pop("bufferView")
        doc["accessors"][7]["count"] = 1_000_000_000

    text = _one_line_error(_edit(change))
    assert "1,000,000,000 elements with no bufferView" in text


def test_a_number_of_5000_digits_is_one_located_error() -> None:
    data = _edit(_set(["accessors", 6, "count"], 12345)).replace(b"12345", b"9" * 5000)
    assert "digits" in _one_line_error(data)


def _walk(value: object, path: list) -> list[list]:  # type: ignore[type-arg]
    out = [path]
    if isinstance(value, dict):
        for k, v in value.items():
            out += _walk(v, [*path, k])
    elif isinstance(value, list):
        for i, v in enumerate(value[:4]):
            out += _walk(v, [*path, i])
    return out


SWAPS = ["x", -4, -1, 0, 2**40, 1.5, True, None, [], {}, [5], {"a": 1}, float("nan"), 1e400, "\u0000", "../x"]


@pytest.mark.parametrize("model", ["BoxAnimated", "RiggedSimple", "SimpleMorph", "InterpolationTest"])
def test_fuzzing_fields_gives_only_located_errors(model: str) -> None:
    folder = CORPUS / model
    source = json.loads((folder / f"{model}.gltf").read_text())
    for buf in source["buffers"]:
        buf["uri"] = (
            "data:application/octet-stream;base64," + base64.b64encode((folder / buf["uri"]).read_bytes()).decode()
        )
    paths = [p for p in _walk(source, []) if p and p[-1] != "uri"]
    rng = random.Random(25)
    runs = int(os.environ.get("ANIMCLI_FUZZ_EXAMPLES", "150"))
    for _ in range(runs):
        doc = copy.deepcopy(source)
        path = rng.choice(paths)
        value = rng.choice(SWAPS)
        at = doc
        for key in path[:-1]:
            at = at[key]
        at[path[-1]] = value
        try:
            data = json.dumps(doc).encode()
        except ValueError:
            continue
        try:
            read_clip_bytes(data, "model.gltf")
        except ClipError as exc:
            assert "\n" not in str(exc) and str(exc).startswith("model.gltf: "), (path, value, str(exc))


# -- size: linear in the file, no read cap ---------------------------------------------------------


def _best_load_time(data: bytes, name: str) -> float:
    times = []
    for _ in range(2):
        start = time.perf_counter()
        read_clip_bytes(data, name)
        times.append(time.perf_counter() - start)
    return min(times)


def test_a_long_chain_of_nodes_loads_in_linear_time() -> None:
    """A chain of 10⁵ nodes took 201 s (membership tests in a list). Four times the nodes take
    about four times as long, not sixteen (benchmarks/hostile_checks.py times the 10⁵ nodes)."""
    from benchmarks.hostile_checks import gltf_chain

    small, big = (gltf_chain(n).encode() for n in (6_000, 24_000))
    ratio = _best_load_time(big, "big.gltf") / _best_load_time(small, "small.gltf")
    assert ratio < 8, ratio
    clip = read_clip_bytes(big, "big.gltf")
    assert clip.skeleton is not None and len(clip.skeleton.joints) == 24_000


def test_bvh_loaders_are_linear_in_the_joints() -> None:
    """20,000 sibling joints took 50 s (every joint scanned per joint); 10⁴ nested joints 73 s to check."""
    from animcli.checks import clip_warnings
    from benchmarks.hostile_checks import bvh_nested, bvh_siblings

    for make in (lambda n: bvh_siblings(n, channels=True), bvh_nested):
        small, big = (make(n).encode() for n in (1_000, 4_000))
        ratio = _best_load_time(big, "big.bvh") / _best_load_time(small, "small.bvh")
        assert ratio < 8, ratio
        clip = read_clip_bytes(big, "big.bvh")
        start = time.perf_counter()
        clip_warnings(clip)
        per_joint = (time.perf_counter() - start) / 4_000
        assert per_joint < 2e-3  # the warnings' prefilter is one pass over all joints (≈7 ms a channel before)


def test_a_glb_larger_than_64_mib_is_read_whole(tmp_path: Path) -> None:
    glb = (CORPUS / "BoxAnimated" / "BoxAnimated.glb").read_bytes()
    _, _, _ = struct.unpack_from("<4sII", glb, 0)
    json_len = struct.unpack_from("<I", glb, 12)[0]
    doc = json.loads(glb[20 : 20 + json_len])
    binary = glb[20 + json_len + 8 :]
    padded = binary + b"\0" * (70 * 1024 * 1024)
    doc["buffers"][0]["byteLength"] = len(padded)
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(padded), 0x004E4942) + padded
    path = tmp_path / "big.glb"
    path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
    small = load(CORPUS / "BoxAnimated" / "BoxAnimated.glb")
    big = load(path)
    t = np.linspace(0, small.end, 7)
    for name, values in small.sample(t).items():
        assert np.array_equal(values, big.sample(t)[name])
