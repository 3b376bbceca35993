"""glTF 2.0 files (``.gltf`` with external or data-URI buffers, ``.glb``) read as clips.

One animation becomes the clip: each channel that targets a node's ``translation``, ``rotation``,
``scale`` or morph ``weights`` becomes a channel named ``<node>_<path>`` (see :func:`channel_names`),
with the sampler's interpolation: STEP → ``step``; LINEAR → ``linear`` (rotations: shortest-path
``slerp``); CUBICSPLINE → ``hermite`` with the file's in/out tangents (rotations: the ``hermite``
rotation mode). The scene's nodes become a 3D skeleton with their static TRS, bound to the
animated channels. Quaternions are x, y, z, w in the file and w, x, y, z in animcli.

Accessors are decoded as the specification says: float and normalised integer components,
byte offsets of accessor and view, byte strides, sparse substitution; every read is bounds-checked,
and a malformed file ends with one :class:`ClipError` naming where (``animations[0].samplers[1].output``).
"""

from __future__ import annotations

import base64
import json
import os
import struct
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..clip import channel_names as names_of
from ..errors import ClipError, ClipWarning

Array = NDArray[np.float64]
GLB_MAGIC = b"glTF"
UNIT_TOLERANCE = 5e-4  # |1 - |q||: keys within it are renormalised silently (glTF-Validator's threshold)
COMPONENTS = {5120: ("<i1", 1, 127.0), 5121: ("<u1", 1, 255.0), 5122: ("<i2", 2, 32767.0),
              5123: ("<u2", 2, 65535.0), 5125: ("<u4", 4, 0.0), 5126: ("<f4", 4, 0.0)}  # fmt: skip
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
PATHS = ("translation", "rotation", "scale", "weights")


def sniff(data: bytes) -> bool:
    """A GLB (its magic), or JSON text with a glTF ``asset`` object near its start."""
    if data[:4] == GLB_MAGIC:
        return True
    head = data[:4096].lstrip()
    return head[:1] == b"{" and b'"asset"' in head


class Document:
    """A parsed glTF file: its JSON and its buffers, with checked accessor reads."""

    def __init__(self, data: bytes, source: str) -> None:
        self.source = source
        self.bin: bytes | None = None
        text = data
        if data[:4] == GLB_MAGIC:
            text = self._glb(data)
        try:
            self.json = json.loads(text.decode("utf-8-sig"))
        except UnicodeDecodeError:
            raise ClipError("the glTF JSON is not UTF-8 text", file=source) from None
        except json.JSONDecodeError as exc:
            raise ClipError(f"not valid glTF JSON: {exc.msg}", file=source, line=exc.lineno, col=exc.colno) from None
        if not isinstance(self.json, dict) or not isinstance(self.json.get("asset"), dict):
            raise self.error("", "not a glTF file: no 'asset' object")
        version = str(self.json["asset"].get("version", ""))
        if not version.startswith("2."):
            raise self.error("asset.version", f"glTF {version or '(no version)'} is not supported (2.x is)")
        self._buffers: dict[int, bytes] = {}
        self._accessors: dict[int, Array] = {}

    def error(self, where: str, message: str) -> ClipError:
        """A :class:`ClipError` at ``where`` in the file."""
        return ClipError(message, file=self.source, where=where)

    def _glb(self, data: bytes) -> bytes:
        if len(data) < 20:
            raise ClipError("truncated GLB: shorter than its 12-byte header and first chunk header", file=self.source)
        _, version, length = struct.unpack_from("<4sII", data, 0)
        if version != 2:
            raise ClipError(f"GLB version {version} is not supported (2 is)", file=self.source)
        if length > len(data):
            raise ClipError(
                f"truncated GLB: its header says {length} bytes, the file has {len(data)}", file=self.source
            )
        pos, chunks = 12, list[tuple[int, bytes]]()
        while pos + 8 <= length:
            size, kind = struct.unpack_from("<II", data, pos)
            if pos + 8 + size > length:
                raise ClipError(f"truncated GLB: chunk {len(chunks)} runs past the end of the file", file=self.source)
            chunks.append((kind, data[pos + 8 : pos + 8 + size]))
            pos += 8 + ((size + 3) & ~3)
        if not chunks or chunks[0][0] != 0x4E4F534A:
            raise ClipError("GLB without a JSON chunk first", file=self.source)
        if len(chunks) > 1 and chunks[1][0] == 0x004E4942:
            self.bin = chunks[1][1]
        return chunks[0][1]

    def items(self, kind: str) -> list[Any]:
        """The top-level array ``kind`` (``[]`` when absent)."""
        value = self.json.get(kind, [])
        if not isinstance(value, list):
            raise self.error(kind, f"expected an array, found {type(value).__name__}")
        return value

    def item(self, kind: str, index: Any, where: str) -> dict[str, Any]:
        """``kind[index]``, checked."""
        items = self.items(kind)
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(items):
            raise self.error(where, f"{kind} index {index!r} out of range (the file has {len(items)})")
        entry = items[index]
        if not isinstance(entry, dict):
            raise self.error(f"{kind}[{index}]", "expected an object")
        return entry

    def buffer(self, index: int, where: str) -> bytes:
        """The bytes of ``buffers[index]``: the GLB's binary chunk, a data URI or a file beside the source."""
        if index in self._buffers:
            return self._buffers[index]
        buf = self.item("buffers", index, where)
        here = f"buffers[{index}]"
        uri = buf.get("uri")
        if uri is None:
            if index != 0 or self.bin is None:
                raise self.error(here, "a buffer without a uri is only allowed as buffer 0 of a GLB")
            data = self.bin
        elif not isinstance(uri, str):
            raise self.error(f"{here}.uri", "expected a string")
        elif uri.startswith("data:"):
            head, _, payload = uri.partition(",")
            if not head.endswith(";base64"):
                raise self.error(f"{here}.uri", "only base64 data URIs are supported")
            try:
                data = base64.b64decode(payload, validate=True)
            except ValueError:
                raise self.error(f"{here}.uri", "the data URI is not valid base64") from None
        else:
            from urllib.parse import unquote

            folder = os.path.dirname(self.source) if self.source not in ("-", "<stdin>") else "."
            path = os.path.join(folder, unquote(uri))
            try:
                with open(path, "rb") as fh:
                    data = fh.read()
            except OSError as exc:
                raise self.error(f"{here}.uri", f"cannot read the buffer file {uri!r}: {exc.strerror or exc}") from None
        length = buf.get("byteLength")
        if not isinstance(length, int) or length > len(data):
            raise self.error(f"{here}.byteLength", f"byteLength {length!r} but the buffer has {len(data)} bytes")
        self._buffers[index] = data
        return data

    def _view(self, index: Any, where: str) -> tuple[bytes, int, int, int | None]:
        """``(buffer bytes, start, length, stride)`` of a buffer view, bounds-checked."""
        view = self.item("bufferViews", index, where)
        here = f"bufferViews[{index}]"
        data = self.buffer(view.get("buffer", -1), f"{here}.buffer")
        start, length = view.get("byteOffset", 0), view.get("byteLength")
        if not isinstance(start, int) or not isinstance(length, int) or start < 0 or length < 0:
            raise self.error(here, "byteOffset and byteLength must be non-negative integers")
        if start + length > len(data):
            raise self.error(here, f"bytes {start} to {start + length} lie beyond its buffer ({len(data)} bytes)")
        stride = view.get("byteStride")
        return data, start, length, stride

    def accessor(self, index: Any, where: str) -> Array:
        """An accessor's elements as floats ``(count, components)`` (normalised integers mapped
        as the specification says, sparse values substituted)."""
        if isinstance(index, int) and index in self._accessors:
            return self._accessors[index]
        acc = self.item("accessors", index, where)
        here = f"accessors[{index}]"
        kind, ctype, count = acc.get("type"), acc.get("componentType"), acc.get("count")
        if kind not in WIDTHS:
            raise self.error(f"{here}.type", f"an animation accessor is SCALAR or VECn, found {kind!r}")
        if ctype not in COMPONENTS:
            raise self.error(f"{here}.componentType", f"unknown componentType {ctype!r}")
        if not isinstance(count, int) or count < 1:
            raise self.error(f"{here}.count", f"count must be a positive integer, found {count!r}")
        width = WIDTHS[kind]
        dtype, size, scale = COMPONENTS[ctype]
        normalized = bool(acc.get("normalized", False))
        if "bufferView" in acc:
            data, start, length, stride = self._view(acc["bufferView"], f"{here}.bufferView")
            offset = acc.get("byteOffset", 0)
            element = size * width
            step = stride or element
            if not isinstance(offset, int) or offset < 0 or step < element:
                raise self.error(here, "byteOffset must be non-negative and byteStride at least one element")
            need = offset + step * (count - 1) + element
            if need > length:
                raise self.error(here, f"{count} elements need {need} bytes of a {length}-byte buffer view")
            raw = np.ndarray((count, width), dtype=np.dtype(dtype), buffer=data, offset=start + offset,
                             strides=(step, size))  # fmt: skip
            values = raw.astype(np.float64)
        else:
            values = np.zeros((count, width))
        if "sparse" in acc:
            values = self._sparse(acc["sparse"], values, dtype, size, width, f"{here}.sparse")
        if normalized:
            if not scale:
                raise self.error(f"{here}.normalized", "only (u)byte and (u)short components can be normalized")
            values = np.maximum(values / scale, -1.0)
        if not np.all(np.isfinite(values)):
            raise self.error(here, "holds a non-finite number")
        if isinstance(index, int):
            self._accessors[index] = values
        return values

    def _sparse(self, sparse: Any, values: Array, dtype: str, size: int, width: int, here: str) -> Array:
        if not isinstance(sparse, dict) or not isinstance(sparse.get("count"), int) or sparse["count"] < 1:
            raise self.error(here, "a sparse accessor needs a positive count")
        n = sparse["count"]
        idx, vals = sparse.get("indices", {}), sparse.get("values", {})
        if idx.get("componentType") not in (5121, 5123, 5125):
            raise self.error(f"{here}.indices.componentType", "sparse indices are unsigned byte, short or int")
        idtype, isize, _ = COMPONENTS[idx["componentType"]]
        data, start, length, _ = self._view(idx.get("bufferView"), f"{here}.indices.bufferView")
        offset = idx.get("byteOffset", 0)
        if offset + isize * n > length:
            raise self.error(f"{here}.indices", f"{n} indices lie beyond their buffer view")
        indices = np.frombuffer(data, dtype=idtype, count=n, offset=start + offset).astype(np.int64)
        if np.any(indices >= len(values)) or np.any(np.diff(indices) <= 0):
            raise self.error(f"{here}.indices", "sparse indices must increase and lie within the accessor's count")
        data, start, length, _ = self._view(vals.get("bufferView"), f"{here}.values.bufferView")
        offset = vals.get("byteOffset", 0)
        if offset + size * width * n > length:
            raise self.error(f"{here}.values", f"{n} values lie beyond their buffer view")
        sub = np.frombuffer(data, dtype=dtype, count=n * width, offset=start + offset).reshape(n, width)
        out = values.copy()
        out[indices] = sub
        return out


def channel_names(doc: Document) -> list[str]:
    """Each node's name in channel names, by :func:`animcli.clip.channel_names` (an unnamed node
    is ``node<index>``)."""
    written = [n.get("name") if isinstance(n, dict) and isinstance(n.get("name"), str) else None
               for n in doc.items("nodes")]  # fmt: skip
    return names_of(written, "node")


def animation_list(doc: Document) -> list[tuple[str, int, float]]:
    """``(name, channels, duration)`` of every animation."""
    out = []
    for a, anim in enumerate(doc.items("animations")):
        duration = 0.0
        for s, sampler in enumerate(anim.get("samplers", [])):
            t = doc.accessor(sampler.get("input"), f"animations[{a}].samplers[{s}].input")
            duration = max(duration, float(t[-1, 0]))
        out.append((str(anim.get("name", "")), len(anim.get("channels", [])), duration))
    return out


def pick_animation(doc: Document, animation: str | int | None) -> int:
    """The index of the animation named or numbered ``animation`` (default 0)."""
    anims = doc.items("animations")
    if not anims:
        raise doc.error("animations", "the file has no animations")
    if animation is None:
        return 0
    if isinstance(animation, int) or str(animation).isdigit():
        index = int(animation)
        if not 0 <= index < len(anims):
            raise doc.error("animations", f"no animation {index}: the file has {len(anims)} (0 to {len(anims) - 1})")
        return index
    names = [str(a.get("name", "")) for a in anims]
    if animation not in names:
        from ..errors import suggestion

        raise doc.error("animations", f"no animation named {animation!r}{suggestion(str(animation), names)}")
    return names.index(str(animation))


def read(data: bytes, source: str, animation: str | int | None = None) -> Any:
    """The clip of one animation of a glTF file (``animation``: name or index, default 0)."""
    from .gltf_clip import clip_of

    doc = Document(data, source)
    return clip_of(doc, pick_animation(doc, animation))


Keys = tuple[str, str, Array, Array, Any]  # path, interpolation, times, values, tangents


def sampler_keys(doc: Document, a: int, c: int, channel: dict[str, Any], node_weights: int) -> Keys:
    """One channel's ``(path, interpolation, times (K,), values (K, D), tangents (in, out) or None)``,
    checked; rotations as w, x, y, z."""
    anim = doc.json["animations"][a]
    where = f"animations[{a}].channels[{c}]"
    samplers = anim.get("samplers", [])
    s = channel.get("sampler")
    if not isinstance(s, int) or not 0 <= s < len(samplers):
        raise doc.error(f"{where}.sampler", f"sampler {s!r} out of range (the animation has {len(samplers)})")
    sampler = samplers[s]
    here = f"animations[{a}].samplers[{s}]"
    interp = sampler.get("interpolation", "LINEAR")
    if interp not in ("STEP", "LINEAR", "CUBICSPLINE"):
        raise doc.error(f"{here}.interpolation", f"unknown interpolation {interp!r}")
    t = doc.accessor(sampler.get("input"), f"{here}.input")
    if t.shape[1] != 1:
        raise doc.error(f"{here}.input", "the input accessor must be SCALAR times")
    times = t[:, 0]
    if np.any(np.diff(times) <= 0):
        i = int(np.argmax(np.diff(times) <= 0)) + 1
        raise doc.error(f"{here}.input", f"times must increase: element {i} ({times[i]:g}) after {times[i - 1]:g}")
    out = doc.accessor(sampler.get("output"), f"{here}.output")
    path = channel["target"]["path"]
    per_key = 3 if interp == "CUBICSPLINE" else 1
    if path == "weights":
        width = node_weights or max(1, len(out) // (len(times) * per_key))
        out = out.reshape(-1, 1)
        if len(out) != len(times) * per_key * width:
            raise doc.error(f"{here}.output", f"{len(out)} values for {len(times)} keys of {width} morph weights"
                            + (" (with in and out tangents)" if per_key == 3 else ""))  # fmt: skip
        out = out.reshape(len(times) * per_key, width)
    else:
        expect = 4 if path == "rotation" else 3
        if out.shape[1] != expect:
            raise doc.error(f"{here}.output", f"a {path} output is VEC{expect}, found {out.shape[1]} components")
        if len(out) != len(times) * per_key:
            raise doc.error(f"{here}.output", f"{len(out)} outputs for {len(times)} input times"
                            + (" (CUBICSPLINE needs 3 per key: in-tangent, value, out-tangent)" if per_key == 3
                               else ""))  # fmt: skip
    tangents = None
    if per_key == 3:
        tangents = (out[0::3], out[2::3])
        out = out[1::3]
    if path == "rotation":
        out = out[:, [3, 0, 1, 2]]
        if tangents is not None:
            tangents = (tangents[0][:, [3, 0, 1, 2]], tangents[1][:, [3, 0, 1, 2]])
    return path, interp, times, out, tangents


def unit_keys(q: Array, name: str, source: str, where: str) -> tuple[Array, ClipWarning | None]:
    """Rotation keys made unit length; one warning when any is off by more than the tolerance."""
    length = np.linalg.norm(q, axis=1)
    if np.any(length == 0):
        raise ClipError(f"a zero quaternion key in {name}", file=source, where=where)
    worst = float(np.max(np.abs(length - 1)))
    note = None
    if worst > UNIT_TOLERANCE:
        note = ClipWarning(f"{name}: rotation keys up to {worst:.3g} from unit length, renormalised", source,
                           where=where, code="renormalised")  # fmt: skip
    return q / length[:, None], note
