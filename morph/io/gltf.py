"""glTF 2.0 files in, checked before anything is allocated: shape keys and weight animations.

A glTF file is untrusted input. What this reader guarantees:

- **No file outside the glTF's own folder is read.** A buffer's ``uri`` is a ``data:`` URI or a
  relative reference (percent-decoded, RFC 3986) to a regular file inside the folder of the
  glTF, after resolving symbolic links; absolute paths, ``..`` out of the folder, other schemes,
  devices and FIFOs are refused. An external buffer is read up to the ``byteLength`` it declares
  and must hold that many bytes. Image URIs (read by trimesh for textures) obey the same rule.
- **Every declared count is checked against the bytes present** before an array is made: an
  accessor's ``count`` × its element size must fit its buffer view, the view its buffer; an
  accessor without a buffer view (zeros, possibly with sparse values) must have the count its
  use implies (the base mesh's vertex count); sparse indices are unsigned and within the count.
- **Every JSON value has the type the specification gives it**; anything else is a
  :class:`~morph.errors.KeyframeError` naming the file and the JSON path.

Reference: the glTF 2.0 specification, Khronos, 2021, sections 3.6 (buffers, accessors) and
3.7 (morph targets).
"""

from __future__ import annotations

import base64
import binascii
import json
import os
import struct
import urllib.parse
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import KeyframeError
from .safe_read import read_regular_file

__all__ = ["GLTF_SUFFIXES", "read_gltf", "load_shape_keys", "load_weight_animation",
           "load_gltf_keyframes",
           "WeightAnimation",
           "check_gltf_references", "GLB_MAGIC"]

#: The glTF file suffixes: binary container and JSON.
GLTF_SUFFIXES = (".glb", ".gltf")
GLB_MAGIC = b"glTF"
_JSON_CHUNK, _BIN_CHUNK = 0x4E4F534A, 0x004E4942
_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16,
               5125: np.uint32, 5126: np.float32}
_INDEX_TYPES = (5121, 5123, 5125)
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_TRIANGLES = 4


class _Doc:
    """The JSON of a glTF file with typed, path-naming accessors for its fields."""

    def __init__(self, data: dict, name: str):
        self.data = data
        self.name = name

    def fail(self, message: str) -> KeyframeError:
        return KeyframeError(f"{self.name}: not a valid glTF file ({message})")

    def get(self, obj: dict, key: str, kind, where: str, default=...):
        """``obj[key]`` checked to be of ``kind`` (int excludes bool); ``default`` if absent."""
        if key not in obj:
            if default is ...:
                raise self.fail(f"{where}.{key} is missing")
            return default
        value = obj[key]
        ok = (isinstance(value, int) and not isinstance(value, bool) if kind is int
              else isinstance(value, int | float) and not isinstance(value, bool)
              if kind is float else isinstance(value, kind))
        if not ok:
            names = {int: "an integer", float: "a number", str: "a string", list: "an array",
                     dict: "an object", bool: "true or false"}
            raise self.fail(f"{where}.{key} must be {names.get(kind, kind.__name__)}, got "
                            f"{type(value).__name__}")
        return value

    def count(self, obj: dict, key: str, where: str, default=..., lo: int = 0) -> int:
        value = self.get(obj, key, int, where, default)
        if value < lo:
            raise self.fail(f"{where}.{key} is {value}, must be at least {lo}")
        return value

    def item(self, key: str, index, where: str) -> dict:
        """``data[key][index]``: the index an integer within the array, the item an object."""
        items = self.get(self.data, key, list, "", [])
        if isinstance(index, bool) or not isinstance(index, int):
            raise self.fail(f"{where} must be an index into {key}, got {index!r}")
        if not 0 <= index < len(items):
            raise self.fail(f"{where} is {index}; {key} has {len(items)} entries")
        value = items[index]
        if not isinstance(value, dict):
            raise self.fail(f"{key}[{index}] must be an object")
        return value


def _parse_json(raw: bytes, name: str) -> dict:
    try:
        doc = json.loads(raw)
    except RecursionError:  # the C parser recurses per level and stops cleanly
        raise KeyframeError(f"{name}: not a valid glTF file (JSON nested too deeply)"
                            ) from None
    except ValueError as exc:
        raise KeyframeError(f"{name}: not a valid glTF file ({exc})") from None
    if not isinstance(doc, dict):
        raise KeyframeError(f"{name}: not a valid glTF file (the JSON is not an object)")
    return doc


def _split_glb(raw: bytes, name: str) -> tuple[dict, bytes | None]:
    def fail(why: str) -> KeyframeError:
        return KeyframeError(f"{name}: not a valid glTF file ({why})")

    if len(raw) < 20:
        raise fail("shorter than a GLB header")
    _, version, length = struct.unpack_from("<4sII", raw)
    if version != 2:
        raise fail(f"GLB version {version}, expected 2")
    if length > len(raw):
        raise fail(f"the GLB header declares {length} bytes, the file holds {len(raw)}")
    size, kind = struct.unpack_from("<II", raw, 12)
    if kind != _JSON_CHUNK:
        raise fail("the first chunk is not JSON")
    if 20 + size > length:
        raise fail(f"the JSON chunk declares {size} bytes past the end of the file")
    doc = _parse_json(raw[20 : 20 + size], name)
    at = 20 + size + (-size % 4)
    blob = None
    if at + 8 <= length:
        bsize, bkind = struct.unpack_from("<II", raw, at)
        if bkind == _BIN_CHUNK:
            if at + 8 + bsize > length:
                raise fail(f"the BIN chunk declares {bsize} bytes past the end of the file")
            blob = raw[at + 8 : at + 8 + bsize]
    return doc, blob


def _data_uri(uri: str, size: int, where: str, doc: _Doc) -> bytes:
    head, comma, payload = uri.partition(",")
    if not comma:
        raise doc.fail(f"{where}: a data URI without ','")
    if head.endswith(";base64"):
        if len(payload) // 4 * 3 < size - 2:  # before decoding: enough characters at all
            raise doc.fail(f"{where}: the data URI holds fewer than the {size} bytes declared")
        try:
            data = base64.b64decode(payload, validate=True)
        except (binascii.Error, ValueError) as exc:
            raise doc.fail(f"{where}: bad base64 ({exc})") from None
    else:
        data = urllib.parse.unquote_to_bytes(payload)
    if len(data) < size:
        raise doc.fail(f"{where}: the data URI holds {len(data)} bytes, {size} declared")
    return data[:size]


def resolve_reference(folder: Path, uri: str, where: str, doc: _Doc) -> Path:
    """The file a relative URI names, which must lie inside ``folder`` (symlinks resolved).

    Parameters
    ----------
    folder : Path
        The folder of the glTF file.
    uri : str
        A URI reference (percent-encoded, RFC 3986).
    where : str
        JSON path, for messages.
    doc : _Doc

    Returns
    -------
    Path
    """
    parts = urllib.parse.urlsplit(uri)
    if parts.scheme or parts.netloc or uri.startswith(("/", "\\")) or parts.query:
        raise doc.fail(f"{where}: {uri!r} is not a relative reference; only data: URIs and "
                       "files in the glTF's folder are read")
    relative = urllib.parse.unquote(parts.path)
    if not relative or "\0" in relative or os.path.isabs(relative):
        raise doc.fail(f"{where}: {uri!r} is not a file name in the glTF's folder")
    base = folder.resolve()
    target = (base / relative).resolve()
    if not target.is_relative_to(base):
        raise doc.fail(f"{where}: {uri!r} lies outside the glTF's folder; only files in that "
                       "folder are read")
    return target


def _buffers(doc: _Doc, folder: Path, blob: bytes | None) -> list[bytes]:
    out = []
    for i, buf in enumerate(doc.get(doc.data, "buffers", list, "", [])):
        where = f"buffers[{i}]"
        if not isinstance(buf, dict):
            raise doc.fail(f"{where} must be an object")
        size = doc.count(buf, "byteLength", where, lo=1)
        uri = doc.get(buf, "uri", str, where, None)
        if uri is None:
            if blob is None or i != 0:
                raise doc.fail(f"{where} has no uri and no GLB BIN chunk")
            if len(blob) < size:
                raise doc.fail(f"{where} declares {size} bytes, the BIN chunk holds "
                               f"{len(blob)}")
            out.append(blob[:size])
        elif uri.startswith("data:"):
            out.append(_data_uri(uri, size, where, doc))
        else:
            target = resolve_reference(folder, uri, where, doc)
            out.append(read_regular_file(target, size=size, label=f"{doc.name}: {where} "
                                         f"({target.name})"))
    return out


def _check_images(doc: _Doc, folder: Path) -> None:
    for i, image in enumerate(doc.get(doc.data, "images", list, "", [])):
        where = f"images[{i}]"
        if not isinstance(image, dict):
            raise doc.fail(f"{where} must be an object")
        uri = doc.get(image, "uri", str, where, None)
        if uri is not None and not uri.startswith("data:"):
            target = resolve_reference(folder, uri, where, doc)
            read_regular_file(target, size=0, label=f"{doc.name}: {where} ({target.name})")


def _load(path: str | os.PathLike) -> tuple[_Doc, list[bytes]]:
    path = Path(path)
    raw = read_regular_file(path)
    if raw[:4] == GLB_MAGIC:
        data, blob = _split_glb(raw, path.name)
    else:
        data, blob = _parse_json(raw, path.name), None
    doc = _Doc(data, path.name)
    return doc, _buffers(doc, path.parent, blob)


def read_gltf(path: str | os.PathLike) -> tuple[dict, list[bytes]]:
    """The JSON document and the buffers of a ``.glb`` or ``.gltf`` file, read safely (see the
    module docstring).

    Parameters
    ----------
    path : path

    Returns
    -------
    doc : dict
    buffers : list of bytes
        Each exactly its declared ``byteLength``.

    Raises
    ------
    KeyframeError
        Unreadable or malformed file, a URI outside the glTF's folder, a buffer shorter than it
        declares.
    """
    doc, buffers = _load(path)
    return doc.data, buffers


def check_gltf_references(path: str | os.PathLike) -> None:
    """Check a glTF that another reader (trimesh) will open: every buffer and image it refers
    to is a ``data:`` URI or a regular file in its folder, and every buffer holds its declared
    size.

    Parameters
    ----------
    path : path

    Raises
    ------
    KeyframeError
    """
    doc, _ = _load(path)
    _check_images(doc, Path(path).parent)


def _accessor(doc: _Doc, buffers: list[bytes], index, where: str,
              expected: int | None = None) -> np.ndarray:
    """Accessor ``index`` as a float array (count, width), every size checked first: strides,
    normalised integers and sparse substitutions applied.

    ``expected`` is the count its use implies (a morph target's is the base's vertex count);
    an accessor without a buffer view must have it.
    """
    acc = doc.item("accessors", index, where)
    at = f"accessors[{index}]"
    component = doc.get(acc, "componentType", int, at)
    if component not in _COMPONENTS:
        raise doc.fail(f"{at}.componentType {component} is not a glTF component type")
    kind = doc.get(acc, "type", str, at)
    if kind not in _WIDTH:
        raise doc.fail(f"{at}.type {kind!r} is not a glTF accessor type")
    count = doc.count(acc, "count", at, lo=1)
    if expected is not None and count != expected:
        raise doc.fail(f"{where} ({at}) has {count} elements, {expected} expected")
    dtype = np.dtype(_COMPONENTS[component]).newbyteorder("<")
    width = _WIDTH[kind]
    normalized = doc.get(acc, "normalized", bool, at, False)
    if "bufferView" in acc:
        data, start, stride = _view(doc, buffers, acc["bufferView"], f"{at}.bufferView")
        offset = doc.count(acc, "byteOffset", at, 0)
        element = width * dtype.itemsize
        stride = stride or element
        if stride < element:
            raise doc.fail(f"{at}: byteStride {stride} is smaller than an element "
                           f"({element} bytes)")
        needed = offset + stride * (count - 1) + element
        if needed > len(data) - start:
            raise doc.fail(f"{at} needs {needed} bytes, its buffer view holds "
                           f"{len(data) - start}")
        out = np.ndarray((count, width), dtype=dtype, buffer=data, offset=start + offset,
                         strides=(stride, dtype.itemsize)).astype(float)
    elif expected is None:
        raise doc.fail(f"{at} has no bufferView")
    else:
        out = np.zeros((count, width))
    if normalized and dtype.kind in "iu":
        out = np.maximum(out / np.iinfo(dtype).max, -1.0)
    sparse = doc.get(acc, "sparse", dict, at, None)
    if sparse is not None:
        _apply_sparse(doc, buffers, sparse, out, dtype, normalized, f"{at}.sparse")
    if not np.all(np.isfinite(out)):
        raise doc.fail(f"{at} holds values that are not finite numbers")
    return out


def _view(doc: _Doc, buffers: list[bytes], index, where: str) -> tuple[bytes, int, int]:
    """The buffer, the start and the stride (0: tightly packed) of a checked buffer view."""
    view = doc.item("bufferViews", index, where)
    at = f"bufferViews[{index}]"
    b = doc.get(view, "buffer", int, at)
    if not 0 <= b < len(buffers):
        raise doc.fail(f"{at}.buffer is {b}; there are {len(buffers)} buffers")
    start = doc.count(view, "byteOffset", at, 0)
    length = doc.count(view, "byteLength", at, lo=1)
    if start + length > len(buffers[b]):
        raise doc.fail(f"{at} ends at byte {start + length}, its buffer holds "
                       f"{len(buffers[b])}")
    stride = doc.count(view, "byteStride", at, 0)
    return buffers[b][: start + length], start, stride


def _apply_sparse(doc: _Doc, buffers: list[bytes], sparse: dict, out: np.ndarray,
                  dtype: np.dtype, normalized: bool, at: str) -> None:
    k = doc.count(sparse, "count", at, lo=1)
    if k > len(out):
        raise doc.fail(f"{at}.count {k} exceeds the accessor's count {len(out)}")
    width = out.shape[1]
    iv = doc.get(sparse, "indices", dict, at)
    vv = doc.get(sparse, "values", dict, at)
    icomp = doc.get(iv, "componentType", int, f"{at}.indices")
    if icomp not in _INDEX_TYPES:
        raise doc.fail(f"{at}.indices.componentType {icomp} is not an unsigned integer type")
    idt = np.dtype(_COMPONENTS[icomp]).newbyteorder("<")

    def read(spec: dict, dt: np.dtype, n: int, where: str) -> np.ndarray:
        data, start, _ = _view(doc, buffers, doc.get(spec, "bufferView", int, where),
                               f"{where}.bufferView")
        offset = start + doc.count(spec, "byteOffset", where, 0)
        if offset + n * dt.itemsize > len(data):
            raise doc.fail(f"{where} needs {n * dt.itemsize} bytes past its offset, its "
                           f"buffer view holds {max(len(data) - offset, 0)}")
        return np.frombuffer(data, dtype=dt, count=n, offset=offset)

    idx = read(iv, idt, k, f"{at}.indices").astype(np.int64)
    if idx.max() >= len(out) or np.any(np.diff(idx) <= 0):
        raise doc.fail(f"{at}.indices must increase strictly and stay below {len(out)}")
    vals = read(vv, dtype, k * width, f"{at}.values").reshape(k, width).astype(float)
    if normalized and dtype.kind in "iu":
        vals = np.maximum(vals / np.iinfo(dtype).max, -1.0)
    out[idx] = vals


def _mesh_with_targets(doc: _Doc) -> tuple[int, dict]:
    meshes = doc.get(doc.data, "meshes", list, "", [])
    for m, mesh in enumerate(meshes):
        if not isinstance(mesh, dict):
            raise doc.fail(f"meshes[{m}] must be an object")
        prims = doc.get(mesh, "primitives", list, f"meshes[{m}]")
        for p, prim in enumerate(prims):
            if not isinstance(prim, dict):
                raise doc.fail(f"meshes[{m}].primitives[{p}] must be an object")
            if doc.get(prim, "targets", list, f"meshes[{m}].primitives[{p}]", []):
                return m, mesh
    raise KeyframeError(
        f"{doc.name}: a single keyframe file must hold morph targets (shape keys), and this "
        "glTF has none; give two or more keyframe files")


def load_shape_keys(path: str | os.PathLike, select: Sequence[str | int] | None = None
                    ) -> tuple[list[np.ndarray], np.ndarray, list[str]]:
    """Keyframes from a glTF's shape keys: its base mesh, then base + each morph target.

    Every triangle primitive of the first mesh that has targets is used, joined; accessors
    are decoded with their byte strides, normalised integer types and sparse substitutions.

    Parameters
    ----------
    path : path
        ``.glb`` or ``.gltf``.
    select : sequence of str or int, optional
        The targets to use, by name (``mesh.extras.targetNames``) or index, in this order
        (default: all). The base mesh always comes first.

    Returns
    -------
    vertices : list of ndarray, each (N, 3)
    faces : ndarray, shape (M, 3)
    names : list of str
        "base", then the targets' names.

    Raises
    ------
    KeyframeError
        No mesh with morph targets, a primitive that is not triangles, targets whose vertex
        count differs from the base's, an unknown target name or index, any malformed value.
    """
    return _shape_keys(*_load(path), select)


def _shape_keys(doc: _Doc, buffers: list[bytes], select: Sequence[str | int] | None = None
                ) -> tuple[list[np.ndarray], np.ndarray, list[str]]:
    """:func:`load_shape_keys` of a file already read."""
    name = doc.name
    m, mesh = _mesh_with_targets(doc)
    bases, deltas, faces, offset = [], [], [], 0
    n_targets = None
    for p, prim in enumerate(mesh["primitives"]):
        at = f"meshes[{m}].primitives[{p}]"
        if doc.get(prim, "mode", int, at, _TRIANGLES) != _TRIANGLES:
            raise KeyframeError(f"{name}: primitive {p} is not made of triangles")
        attributes = doc.get(prim, "attributes", dict, at)
        base = _accessor(doc, buffers, doc.get(attributes, "POSITION", int, f"{at}.attributes"),
                         f"{at}.attributes.POSITION")
        tlist = doc.get(prim, "targets", list, at, [])
        if n_targets is None:
            n_targets = len(tlist)
        elif len(tlist) != n_targets:
            raise KeyframeError(f"{name}: primitive {p} has {len(tlist)} morph targets, "
                                f"expected {n_targets}")
        prim_deltas = []
        for j, t in enumerate(tlist):
            if not isinstance(t, dict):
                raise doc.fail(f"{at}.targets[{j}] must be an object")
            prim_deltas.append(
                _accessor(doc, buffers, t["POSITION"], f"{at}.targets[{j}].POSITION",
                          expected=len(base)) if "POSITION" in t else np.zeros_like(base))
        if "indices" in prim:
            acc = doc.item("accessors", prim["indices"], f"{at}.indices")
            if acc.get("componentType") not in _INDEX_TYPES or acc.get("type") != "SCALAR":
                raise doc.fail(f"{at}.indices must be unsigned integer scalars")
            tri = _accessor(doc, buffers, prim["indices"], f"{at}.indices").astype(np.int64)
        else:
            tri = np.arange(len(base))
        if tri.size % 3 or tri.size == 0:
            raise doc.fail(f"{at} has {tri.size} indices, not a positive multiple of 3")
        if tri.max() >= len(base):
            raise doc.fail(f"{at}: index {int(tri.max())} is past the {len(base)} vertices")
        bases.append(base[:, :3])
        deltas.append([d[:, :3] for d in prim_deltas])
        faces.append(tri.reshape(-1, 3) + offset)
        offset += len(base)
    if bases[0].shape[1] != 3:
        raise doc.fail("POSITION accessors must be VEC3")
    base = np.concatenate(bases)
    targets = [np.concatenate([d[j] for d in deltas]) for j in range(n_targets)]
    extras = mesh.get("extras")
    names = extras.get("targetNames") if isinstance(extras, dict) else None
    if not (isinstance(names, list) and len(names) == n_targets):
        names = [f"target {j}" for j in range(n_targets)]
    names = [str(x) for x in names]
    chosen = list(range(n_targets)) if select is None else [
        _pick(name, names, s) for s in select]
    return ([base] + [base + targets[j] for j in chosen], np.concatenate(faces),
            ["base"] + [names[j] for j in chosen])


@dataclass(frozen=True)
class WeightAnimation:
    """The morph-target weight animation of a glTF mesh.

    Attributes
    ----------
    times : ndarray, shape (S,)
        Key times in seconds, increasing.
    weights : ndarray, shape (S, T)
        The weight of each of the T targets at each key (CUBICSPLINE: the values only).
    interpolation : str
        "LINEAR", "STEP" or "CUBICSPLINE".
    """

    times: np.ndarray
    weights: np.ndarray
    interpolation: str


def load_weight_animation(path: str | os.PathLike) -> WeightAnimation | None:
    """The first animation channel that drives the weights of the node of the mesh with
    morph targets, or None when the file has none.

    Parameters
    ----------
    path : path

    Returns
    -------
    WeightAnimation or None

    Raises
    ------
    KeyframeError
        A malformed animation.
    """
    return _weight_animation(*_load(path))


def _weight_animation(doc: _Doc, buffers: list[bytes]) -> WeightAnimation | None:
    """:func:`load_weight_animation` of a file already read."""
    m, mesh = _mesh_with_targets(doc)
    n_targets = max(len(p.get("targets", [])) for p in mesh["primitives"])
    nodes = doc.get(doc.data, "nodes", list, "", [])
    mesh_nodes = {i for i, node in enumerate(nodes)
                  if isinstance(node, dict) and node.get("mesh") == m}
    for a, anim in enumerate(doc.get(doc.data, "animations", list, "", [])):
        at = f"animations[{a}]"
        if not isinstance(anim, dict):
            raise doc.fail(f"{at} must be an object")
        samplers = doc.get(anim, "samplers", list, at)
        for c, channel in enumerate(doc.get(anim, "channels", list, at)):
            cat = f"{at}.channels[{c}]"
            if not isinstance(channel, dict):
                raise doc.fail(f"{cat} must be an object")
            target = doc.get(channel, "target", dict, cat)
            if target.get("path") != "weights" or target.get("node") not in mesh_nodes:
                continue
            s = doc.get(channel, "sampler", int, cat)
            if not 0 <= s < len(samplers) or not isinstance(samplers[s], dict):
                raise doc.fail(f"{cat}.sampler is {s}; {at} has {len(samplers)} samplers")
            sampler = samplers[s]
            sat = f"{at}.samplers[{s}]"
            interpolation = doc.get(sampler, "interpolation", str, sat, "LINEAR")
            if interpolation not in ("LINEAR", "STEP", "CUBICSPLINE"):
                raise doc.fail(f"{sat}.interpolation {interpolation!r} is not glTF's")
            times = _accessor(doc, buffers, doc.get(sampler, "input", int, sat),
                              f"{sat}.input")[:, 0]
            if np.any(np.diff(times) <= 0):
                raise doc.fail(f"{sat}.input: key times must increase strictly")
            per_key = 3 if interpolation == "CUBICSPLINE" else 1
            values = _accessor(doc, buffers, doc.get(sampler, "output", int, sat),
                               f"{sat}.output")[:, 0]
            if len(values) != len(times) * per_key * n_targets:
                raise doc.fail(f"{sat}.output has {len(values)} values, expected "
                               f"{len(times)} keys × {per_key} × {n_targets} targets")
            w = values.reshape(len(times), per_key, n_targets)[:, per_key // 2]
            return WeightAnimation(times, w, interpolation)
    return None


def load_gltf_keyframes(path: str | os.PathLike
                        ) -> tuple[list[np.ndarray], np.ndarray, list[str]]:
    """The keyframes a single glTF file holds: the samples of its weight animation when it has
    one (what a player shows at each key: base + sum_j w_j T_j), else its base mesh and each
    morph target (:func:`load_shape_keys`).

    Parameters
    ----------
    path : path

    Returns
    -------
    vertices : list of ndarray, each (N, 3)
    faces : ndarray, shape (M, 3)
    names : list of str
        "key 0 (0 s)", ... for an animation; "base" and the targets' names otherwise.
    """
    doc, buffers = _load(path)  # read and checked once for both
    keys, faces, names = _shape_keys(doc, buffers)
    animation = _weight_animation(doc, buffers)
    if animation is None or len(animation.times) < 2:
        return keys, faces, names
    base = keys[0]
    targets = np.stack([k - base for k in keys[1:]])
    vertices = [base + np.tensordot(w, targets, axes=1) for w in animation.weights]
    return vertices, faces, [f"key {i} ({t:g} s)" for i, t in enumerate(animation.times)]


def _pick(file: str, names: list[str], key: str | int) -> int:
    if isinstance(key, str) and key in names:
        return names.index(key)
    try:
        j = int(key)
    except (TypeError, ValueError):
        j = None
    if j is None or not 0 <= j < len(names):
        raise KeyframeError(f"{file}: no morph target {key!r}; it has "
                            f"{', '.join(names) or 'none'}")
    return j
