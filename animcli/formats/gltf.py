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
import re
import stat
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
MAX_ZERO_ELEMENTS = 1 << 24  # elements of an accessor with no bufferView: all zeros, but memory all the same
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
PATHS = ("translation", "rotation", "scale", "weights")
URL_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")
WINDOWS_DRIVE = re.compile(r"^[A-Za-z]:[\\/]")


def short(text: str, width: int = 60) -> str:
    """``text`` quoted, cut to ``width`` characters for a one-line message."""
    shown = repr(text)
    return shown if len(shown) <= width else shown[: width - 4] + "...'"


def _kind(value: Any) -> str:
    """What a JSON value is, for messages (``a string 'abc'``, ``true``, ``an array``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, str):
        return f"a string {short(value, 30)}"
    if isinstance(value, (int, float)):
        return f"the number {value!r}" if len(repr(value)) < 30 else "a very long number"
    if isinstance(value, dict):
        return "an object"
    return "an array" if isinstance(value, list) else type(value).__name__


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
        except ValueError as exc:  # an integer beyond Python's digit limit
            raise ClipError(f"not valid glTF JSON: {exc}".split(";")[0], file=source) from None
        except RecursionError:
            raise ClipError("not valid glTF JSON: nested too deep", file=source) from None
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
        return self.array(self.json.get(kind, []), kind)

    def item(self, kind: str, index: Any, where: str) -> dict[str, Any]:
        """``kind[index]``, checked."""
        items = self.items(kind)
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(items):
            raise self.error(where, f"{kind} index {index!r} out of range (the file has {len(items)})")
        return self.obj(items[index], f"{kind}[{index}]")

    # typed fields: each either the value asked for or one ClipError at ``where``

    def obj(self, value: Any, where: str) -> dict[str, Any]:
        """``value`` when it is a JSON object."""
        if not isinstance(value, dict):
            raise self.error(where, f"expected an object, found {_kind(value)}")
        return value

    def array(self, value: Any, where: str) -> list[Any]:
        """``value`` when it is a JSON array."""
        if not isinstance(value, list):
            raise self.error(where, f"expected an array, found {_kind(value)}")
        return value

    def objects(self, value: Any, where: str) -> list[dict[str, Any]]:
        """``value`` when it is an array of objects."""
        return [self.obj(v, f"{where}[{i}]") for i, v in enumerate(self.array(value, where))]

    def integer(self, value: Any, where: str, minimum: int = 0, maximum: int | None = None) -> int:
        """``value`` when it is an integer (not a boolean) from ``minimum`` to ``maximum``."""
        if isinstance(value, float) and value.is_integer() and abs(value) < 2**53:
            value = int(value)  # JSON has one number type: 2.0 is an integer
        if not isinstance(value, int) or isinstance(value, bool):
            raise self.error(where, f"expected an integer, found {_kind(value)}")
        if value < minimum or (maximum is not None and value > maximum):
            top = f" to {maximum}" if maximum is not None else " or more"
            raise self.error(where, f"{value} is out of range ({minimum}{top})")
        return value

    def index(self, value: Any, kind: str, where: str) -> int:
        """``value`` when it indexes the top-level array ``kind``."""
        count = len(self.items(kind))
        if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value < count:
            raise self.error(where, f"{kind} index {value!r} out of range (the file has {count})")
        return value

    def numbers(self, value: Any, where: str, count: int | None = None) -> Array:
        """``value`` when it is an array of ``count`` finite numbers, as floats."""
        items = self.array(value, where)
        if count is not None and len(items) != count:
            raise self.error(where, f"expected {count} numbers, found {len(items)}")
        for i, v in enumerate(items):
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                raise self.error(f"{where}[{i}]", f"expected a number, found {_kind(v)}")
        try:
            out = np.array(items, dtype=np.float64)
        except OverflowError:
            out = np.array([float("inf")])
        if not np.all(np.isfinite(out)):
            raise self.error(where, "holds a number that is not finite (NaN, infinity or beyond a double's range)")
        return out

    def text(self, value: Any, where: str) -> str:
        """``value`` when it is a string."""
        if not isinstance(value, str):
            raise self.error(where, f"expected a string, found {_kind(value)}")
        return value

    def buffer(self, index: int, where: str) -> bytes:
        """The bytes of ``buffers[index]``: the GLB's binary chunk, a data URI or a file inside the
        model's folder (see :meth:`external`), at most ``byteLength`` of them."""
        if index in self._buffers:
            return self._buffers[index]
        buf = self.item("buffers", index, where)
        here = f"buffers[{index}]"
        length = self.integer(buf.get("byteLength"), f"{here}.byteLength", minimum=1)
        uri = buf.get("uri")
        if uri is None:
            if index != 0 or self.bin is None:
                raise self.error(here, "a buffer without a uri is only allowed as buffer 0 of a GLB")
            data = self.bin
        else:
            data = self.uri_bytes(self.text(uri, f"{here}.uri"), f"{here}.uri", length)
        if length > len(data):
            raise self.error(f"{here}.byteLength", f"byteLength {length} but the buffer has {len(data)} bytes")
        self._buffers[index] = data
        return data

    def uri_bytes(self, uri: str, where: str, limit: int) -> bytes:
        """The bytes a buffer's or image's ``uri`` names, at most ``limit`` of them: a base64
        ``data:`` URI, or a relative path (percent-encoded) to a regular file inside the model's
        folder. URLs are not fetched; absolute paths, ``..`` escapes (symlinks included), NUL
        and anything but a regular file are refused, each with one :class:`ClipError`."""
        if uri.startswith("data:"):
            head, _, payload = uri.partition(",")
            if not head.endswith(";base64"):
                raise self.error(where, "only base64 data URIs are supported")
            try:
                return base64.b64decode(payload, validate=True)[:limit]
            except ValueError:
                raise self.error(where, "the data URI is not valid base64") from None
        from urllib.parse import unquote

        name = unquote(uri)
        if "\x00" in name:
            raise self.error(where, "holds a NUL character, which no file name has")
        if URL_SCHEME.match(uri) and not WINDOWS_DRIVE.match(uri):
            scheme = uri.split(":", 1)[0]
            raise self.error(where, f"{short(uri)} is a {scheme}: URL; animcli fetches nothing (it reads data: "
                             "URIs and files inside the model's folder)")  # fmt: skip
        folder = os.path.realpath(os.path.dirname(self.source) if self.source not in ("-", "<stdin>") else ".")
        if os.path.isabs(name) or name.startswith(("/", "\\")) or WINDOWS_DRIVE.match(name):
            raise self.error(where, f"{short(uri)} is an absolute path, outside the model's folder {folder}")
        path = os.path.realpath(os.path.join(folder, name))
        if os.path.commonpath([folder, path]) != folder:
            raise self.error(where, f"{short(uri)} is outside the model's folder {folder}")
        try:
            fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOFOLLOW", 0))
        except OSError as exc:
            raise self.error(where, f"cannot read the buffer file {short(uri)}: {exc.strerror or exc}") from None
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise self.error(where, f"{short(uri)} is not a regular file")
            try:
                return fh.read(limit)
            except OSError as exc:
                raise self.error(where, f"cannot read the file {short(uri)}: {exc.strerror or exc}") from None

    def _view(self, index: Any, where: str) -> tuple[bytes, int, int, int | None]:
        """``(buffer bytes, start, length, stride)`` of a buffer view, bounds-checked."""
        view = self.item("bufferViews", index, where)
        here = f"bufferViews[{index}]"
        buffer = self.index(view.get("buffer"), "buffers", f"{here}.buffer")
        start = self.integer(view.get("byteOffset", 0), f"{here}.byteOffset")
        length = self.integer(view.get("byteLength"), f"{here}.byteLength", minimum=1)
        stride = view.get("byteStride")
        if stride is not None:
            stride = self.integer(stride, f"{here}.byteStride", minimum=4, maximum=252)
        data = self.buffer(buffer, f"{here}.buffer")
        if start + length > len(data):
            raise self.error(here, f"bytes {start} to {start + length} lie beyond its buffer ({len(data)} bytes)")
        return data, start, length, stride

    def accessor(self, index: Any, where: str) -> Array:
        """An accessor's elements as floats ``(count, components)`` (normalised integers mapped
        as the specification says, sparse values substituted). Its count is held to what its
        buffer view holds; one with no buffer view (all zeros but for sparse values) to
        :data:`MAX_ZERO_ELEMENTS`."""
        if isinstance(index, int) and index in self._accessors:
            return self._accessors[index]
        acc = self.item("accessors", index, where)
        here = f"accessors[{index}]"
        kind, ctype = acc.get("type"), acc.get("componentType")
        if not isinstance(kind, str) or kind not in WIDTHS:
            raise self.error(f"{here}.type", f"an animation accessor is SCALAR or VECn, found {_kind(kind)}")
        if not isinstance(ctype, int) or isinstance(ctype, bool) or ctype not in COMPONENTS:
            raise self.error(f"{here}.componentType", f"unknown componentType {_kind(ctype)}")
        count = self.integer(acc.get("count"), f"{here}.count", minimum=1)
        width = WIDTHS[kind]
        dtype, size, scale = COMPONENTS[ctype]
        normalized = acc.get("normalized", False)
        if not isinstance(normalized, bool):
            raise self.error(f"{here}.normalized", f"expected true or false, found {_kind(normalized)}")
        if "bufferView" in acc:
            data, start, length, stride = self._view(acc["bufferView"], f"{here}.bufferView")
            offset = self.integer(acc.get("byteOffset", 0), f"{here}.byteOffset")
            element = size * width
            step = stride or element
            if step < element:
                raise self.error(here, f"byteStride {step} is shorter than one element ({element} bytes)")
            need = offset + step * (count - 1) + element
            if need > length:
                raise self.error(here, f"{count} elements need {need} bytes of a {length}-byte buffer view")
            raw = np.ndarray((count, width), dtype=np.dtype(dtype), buffer=data, offset=start + offset,
                             strides=(step, size))  # fmt: skip
            values = raw.astype(np.float64)
        else:
            if count > MAX_ZERO_ELEMENTS:
                raise self.error(f"{here}.count", f"{count:,} elements with no bufferView (all zeros): more than the "
                                 f"{MAX_ZERO_ELEMENTS:,} animcli reads")  # fmt: skip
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
        sparse = self.obj(sparse, here)
        n = self.integer(sparse.get("count"), f"{here}.count", minimum=1, maximum=len(values))
        idx = self.obj(sparse.get("indices"), f"{here}.indices")
        vals = self.obj(sparse.get("values"), f"{here}.values")
        itype = idx.get("componentType")
        if not isinstance(itype, int) or isinstance(itype, bool) or itype not in (5121, 5123, 5125):
            raise self.error(f"{here}.indices.componentType", "sparse indices are unsigned byte, short or int")
        idtype, isize, _ = COMPONENTS[itype]
        data, start, length, _ = self._view(idx.get("bufferView"), f"{here}.indices.bufferView")
        offset = self.integer(idx.get("byteOffset", 0), f"{here}.indices.byteOffset")
        if offset + isize * n > length:
            raise self.error(f"{here}.indices", f"{n} indices lie beyond their buffer view")
        indices = np.frombuffer(data, dtype=idtype, count=n, offset=start + offset).astype(np.int64)
        if np.any(indices >= len(values)) or np.any(np.diff(indices) <= 0):
            raise self.error(f"{here}.indices", "sparse indices must increase and lie within the accessor's count")
        data, start, length, _ = self._view(vals.get("bufferView"), f"{here}.values.bufferView")
        offset = self.integer(vals.get("byteOffset", 0), f"{here}.values.byteOffset")
        if offset + size * width * n > length:
            raise self.error(f"{here}.values", f"{n} values lie beyond their buffer view")
        sub = np.frombuffer(data, dtype=dtype, count=n * width, offset=start + offset).reshape(n, width)
        out = values.copy()
        out[indices] = sub
        return out


def channel_names(doc: Document) -> list[str]:
    """Each node's name in channel names, by :func:`animcli.clip.channel_names` (an unnamed node
    is ``node<index>``)."""
    nodes = doc.objects(doc.json.get("nodes", []), "nodes")
    written = [doc.text(n["name"], f"nodes[{i}].name") if n.get("name") is not None else None
               for i, n in enumerate(nodes)]  # fmt: skip
    return names_of(written, "node")


def animation(doc: Document, a: int) -> tuple[dict[str, Any], list[dict[str, Any]], list[dict[str, Any]]]:
    """Animation ``a`` with its samplers and channels, each checked to be an array of objects."""
    anim = doc.obj(doc.items("animations")[a], f"animations[{a}]")
    samplers = doc.objects(anim.get("samplers", []), f"animations[{a}].samplers")
    channels = doc.objects(anim.get("channels", []), f"animations[{a}].channels")
    return anim, samplers, channels


def animation_name(doc: Document, a: int) -> str:
    """The name of animation ``a`` ("" when it has none)."""
    name = doc.obj(doc.items("animations")[a], f"animations[{a}]").get("name", "")
    return doc.text(name, f"animations[{a}].name") if name is not None else ""


def animation_list(doc: Document) -> list[tuple[str, int, float]]:
    """``(name, channels, duration)`` of every animation."""
    out = []
    for a in range(len(doc.items("animations"))):
        _, samplers, channels = animation(doc, a)
        duration = 0.0
        for s, sampler in enumerate(samplers):
            t = doc.accessor(sampler.get("input"), f"animations[{a}].samplers[{s}].input")
            duration = max(duration, float(t[-1, 0]))
        out.append((animation_name(doc, a), len(channels), duration))
    return out


def pick_animation(doc: Document, animation: str | int | None) -> int:
    """The index of the animation named or numbered ``animation`` (default 0)."""
    anims = doc.items("animations")
    if not anims:
        raise doc.error("animations", "the file has no animations")
    if animation is None:
        return 0
    names = [animation_name(doc, a) for a in range(len(anims))]
    listed = "; the file has " + ", ".join(f"{i}: {short(n, 40) if n else '(unnamed)'}" for i, n in enumerate(names))
    if isinstance(animation, int) or str(animation).isdigit():
        index = int(animation)
        if not 0 <= index < len(anims):
            raise doc.error("animations", f"no animation {index}{listed}")
        return index
    if animation not in names:
        from ..errors import suggestion

        raise doc.error("animations", f"no animation named {animation!r}{suggestion(str(animation), names)}{listed}")
    return names.index(str(animation))


def read(data: bytes, source: str, animation: str | int | None = None) -> Any:
    """The clip of one animation of a glTF file (``animation``: name or index, default 0)."""
    from ..loader.nodes import collector_paused
    from .gltf_clip import clip_of

    with collector_paused():  # a file of 10⁵ nodes builds 10⁶ small objects, and holds no cycles
        doc = Document(data, source)
        return clip_of(doc, pick_animation(doc, animation))


Keys = tuple[str, str, Array, Array, Any]  # path, interpolation, times, values, tangents


def sampler_keys(doc: Document, a: int, c: int, channel: dict[str, Any], node_weights: int) -> Keys:
    """One channel's ``(path, interpolation, times (K,), values (K, D), tangents (in, out) or None)``,
    checked; rotations as w, x, y, z."""
    _, samplers, _ = animation(doc, a)
    where = f"animations[{a}].channels[{c}]"
    s = channel.get("sampler")
    if not isinstance(s, int) or isinstance(s, bool) or not 0 <= s < len(samplers):
        raise doc.error(f"{where}.sampler", f"sampler {s!r} out of range (the animation has {len(samplers)})")
    sampler = samplers[s]
    here = f"animations[{a}].samplers[{s}]"
    interp = sampler.get("interpolation", "LINEAR")
    if not isinstance(interp, str) or interp not in ("STEP", "LINEAR", "CUBICSPLINE"):
        raise doc.error(f"{here}.interpolation", f"unknown interpolation {_kind(interp)}")
    t = doc.accessor(sampler.get("input"), f"{here}.input")
    if t.shape[1] != 1:
        raise doc.error(f"{here}.input", "the input accessor must be SCALAR times")
    times = t[:, 0]
    if np.any(np.diff(times) <= 0):
        i = int(np.argmax(np.diff(times) <= 0)) + 1
        raise doc.error(f"{here}.input", f"times must increase: element {i} ({times[i]:g}) after {times[i - 1]:g}")
    out = doc.accessor(sampler.get("output"), f"{here}.output")
    path = str(doc.obj(channel.get("target"), f"{where}.target").get("path"))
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
