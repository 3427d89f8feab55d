"""glTF 2.0 morph-target animations out, glTF shape keys in.

Written (:func:`write_gltf`): one mesh whose primitive has the base mesh (POSITION with min/max,
NORMAL, TEXCOORD_0 when there are UVs, indices) and the morph targets of a
:class:`~morph.mesh.targets.MorphTargets` (POSITION and NORMAL displacements; the normal-only
targets' POSITION accessors share one buffer view of zeros), one node, and one animation
whose channel drives the node's ``weights`` with LINEAR interpolation at the sample times.
Target names go in ``mesh.extras.targetNames`` (Blender reads them as shape-key names).
``.glb`` is the binary container (a JSON chunk and a BIN chunk, each 4-byte aligned);
``.gltf`` is the JSON with the buffer embedded as a base64 data URI, so that either is one
self-contained file. Reference: the glTF 2.0 specification, Khronos, 2021.

Read (:func:`load_shape_keys`): the base mesh of a glTF (``.glb`` / ``.gltf``) and its morph
targets as keyframes, the way Blender exports shape keys: every triangle primitive of the first
mesh that has targets, joined; accessors decoded with their byte strides, normalised integer
types and sparse substitutions.
"""

from __future__ import annotations

import base64
import json
import os
import struct
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import KeyframeError
from ..output import AtomicFile

if TYPE_CHECKING:
    from .io import TextureCoordinates
    from .targets import MorphTargets

__all__ = ["write_gltf", "load_shape_keys", "read_gltf", "GLTF_SUFFIXES"]

GLTF_SUFFIXES = (".glb", ".gltf")

_GLB_MAGIC, _JSON, _BIN = b"glTF", 0x4E4F534A, 0x004E4942
_FLOAT, _UINT, _USHORT = 5126, 5125, 5123
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16,
               5125: np.uint32, 5126: np.float32}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_TRIANGLES = 4


class _Builder:
    """Buffer views and accessors appended to one binary buffer (each view 4-byte aligned)."""

    def __init__(self):
        self.chunks: list[bytes] = []
        self.size = 0
        self.views: list[dict] = []
        self.accessors: list[dict] = []
        self.zero_view: int | None = None

    def add(self, data: np.ndarray, kind: str, *, target: int | None = None,
            bounds: bool = False) -> int:
        data = np.ascontiguousarray(data)
        raw = data.tobytes()
        view = {"buffer": 0, "byteOffset": self.size, "byteLength": len(raw)}
        if target is not None:
            view["target"] = target
        self.views.append(view)
        pad = -len(raw) % 4
        self.chunks.append(raw + b"\0" * pad)
        self.size += len(raw) + pad
        component = {np.dtype(np.float32): _FLOAT, np.dtype(np.uint32): _UINT,
                     np.dtype(np.uint16): _USHORT}[data.dtype]
        count = data.shape[0] if kind != "SCALAR" or data.ndim > 1 else data.size
        accessor = {"bufferView": len(self.views) - 1, "componentType": component,
                    "count": int(count), "type": kind}
        if bounds:
            flat = data.reshape(int(count), -1)
            accessor["min"] = flat.min(axis=0).astype(float).tolist()
            accessor["max"] = flat.max(axis=0).astype(float).tolist()
        self.accessors.append(accessor)
        return len(self.accessors) - 1

    def zeros(self, count: int) -> int:
        """A VEC3 float accessor of zeros; all of them share one buffer view. (The
        specification also allows an accessor without a buffer view for zeros, but VTK's
        reader, for one, rejects it.)"""
        if self.zero_view is None:
            self.add(np.zeros((count, 3), np.float32), "VEC3", target=_ARRAY_BUFFER)
            self.accessors.pop()
            self.zero_view = len(self.views) - 1
        self.accessors.append({"bufferView": self.zero_view, "componentType": _FLOAT,
                               "count": int(count), "type": "VEC3",
                               "min": [0.0, 0.0, 0.0], "max": [0.0, 0.0, 0.0]})
        return len(self.accessors) - 1

    def blob(self) -> bytes:
        return b"".join(self.chunks)


def write_gltf(path: str | os.PathLike, targets: MorphTargets, faces: np.ndarray, *,
               texture: TextureCoordinates | None = None, name: str = "morph",
               generator: str = "morph", inputs: Iterable = ()) -> Path:
    """Write a morph-target animation as ``.glb`` or ``.gltf``, atomically (see
    :class:`morph.output.AtomicFile`); ``inputs`` are never overwritten.

    Parameters
    ----------
    path : path
        Ending in ``.glb`` (binary) or ``.gltf`` (JSON, buffer embedded).
    targets : MorphTargets
    faces : ndarray, shape (M, 3)
    texture : TextureCoordinates, optional
        Texture coordinates (origin at the bottom left, as in OBJ/PLY; written flipped to
        glTF's top-left origin). glTF has one set per vertex: vertices on seams are written
        once per coordinate, with their positions, normals and targets.
    name : str, default: "morph"
    generator : str, default: "morph"
    inputs : iterable of paths, optional

    Returns
    -------
    Path
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in GLTF_SUFFIXES:
        raise KeyframeError(f"{path.name}: a glTF file must end in .glb or .gltf")
    split = slice(None) if texture is None else texture.vertex
    if texture is not None:
        faces = texture.faces
    base = targets.base[split]
    n = len(base)
    b = _Builder()
    attributes = {"POSITION": b.add(base.astype(np.float32), "VEC3",
                                    target=_ARRAY_BUFFER, bounds=True),
                  "NORMAL": b.add(targets.normals[split].astype(np.float32), "VEC3",
                                  target=_ARRAY_BUFFER)}
    if texture is not None:
        st = np.asarray(texture.uv, dtype=np.float32).copy()
        st[:, 1] = 1.0 - st[:, 1]
        attributes["TEXCOORD_0"] = b.add(st, "VEC2", target=_ARRAY_BUFFER)
    index_type = np.uint16 if n <= 65535 else np.uint32
    indices = b.add(np.asarray(faces, dtype=index_type).ravel(), "SCALAR",
                    target=_ELEMENT_ARRAY_BUFFER)
    prim_targets = []
    for t, nt in zip(targets.targets, targets.normal_targets, strict=True):
        pos = (b.add(t[split].astype(np.float32), "VEC3", target=_ARRAY_BUFFER, bounds=True)
               if np.any(t) else b.zeros(n))
        prim_targets.append({"POSITION": pos,
                             "NORMAL": b.add(nt[split].astype(np.float32), "VEC3",
                                             target=_ARRAY_BUFFER)})
    times = b.add(targets.seconds.astype(np.float32), "SCALAR", bounds=True)
    weights = b.add(targets.weights.astype(np.float32).ravel(), "SCALAR")
    n_targets = len(targets.targets)
    doc = {
        "asset": {"version": "2.0", "generator": generator},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": name}],
        "meshes": [{"name": name,
                    "primitives": [{"attributes": attributes, "indices": indices,
                                    "mode": _TRIANGLES, "targets": prim_targets}],
                    "weights": [0.0] * n_targets,
                    "extras": {"targetNames": list(targets.names)}}],
        "animations": [{"name": name,
                        "samplers": [{"input": times, "output": weights,
                                      "interpolation": "LINEAR"}],
                        "channels": [{"sampler": 0,
                                      "target": {"node": 0, "path": "weights"}}]}],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.size}],
    }
    if not prim_targets:  # a morph target list must not be empty
        del doc["meshes"][0]["primitives"][0]["targets"], doc["meshes"][0]["weights"]
        del doc["animations"]
    blob = b.blob()
    with AtomicFile(path, inputs=inputs, check=_check_readable) as tmp:
        if suffix == ".glb":
            tmp.write_bytes(_glb(doc, blob))
        else:
            doc["buffers"][0]["uri"] = ("data:application/octet-stream;base64,"
                                        + base64.b64encode(blob).decode("ascii"))
            tmp.write_text(json.dumps(doc, separators=(",", ":")))
    return path


def _glb(doc: dict, blob: bytes) -> bytes:
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    total = 12 + 8 + len(text) + 8 + len(blob)
    return (struct.pack("<4sII", _GLB_MAGIC, 2, total) + struct.pack("<II", len(text), _JSON)
            + text + struct.pack("<II", len(blob), _BIN) + blob)


def _check_readable(path: Path) -> None:
    doc, buffers = read_gltf(path)
    if sum(len(b) for b in buffers) < sum(v["byteLength"] for v in doc["bufferViews"]):
        raise KeyframeError(f"{path.name}: written incompletely")


# -- reading ------------------------------------------------------------------------------------
def read_gltf(path: str | os.PathLike) -> tuple[dict, list[bytes]]:
    """The JSON document and the buffers of a ``.glb`` or ``.gltf`` file.

    Buffers may be the GLB's BIN chunk, base64 data URIs or files beside the glTF.
    """
    path = Path(path)
    name = path.name
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise KeyframeError(f"{name}: cannot be read ({exc.strerror})") from None
    blob = None
    try:
        if raw[:4] == _GLB_MAGIC:
            _, version, length = struct.unpack_from("<4sII", raw)
            if version != 2 or length > len(raw):
                raise ValueError("not a complete glTF 2.0 binary")
            size, kind = struct.unpack_from("<II", raw, 12)
            if kind != _JSON:
                raise ValueError("the first chunk is not JSON")
            doc = json.loads(raw[20 : 20 + size])
            at = 20 + size
            if at + 8 <= length:
                bsize, bkind = struct.unpack_from("<II", raw, at)
                if bkind == _BIN:
                    blob = raw[at + 8 : at + 8 + bsize]
        else:
            doc = json.loads(raw)
        if not isinstance(doc, dict):
            raise ValueError("the JSON is not an object")
        buffers = []
        for i, buf in enumerate(doc.get("buffers", [])):
            uri = buf.get("uri")
            if uri is None:
                if blob is None:
                    raise ValueError(f"buffer {i} has no data")
                buffers.append(blob)
            elif uri.startswith("data:"):
                buffers.append(base64.b64decode(uri.split(",", 1)[1]))
            else:
                buffers.append((path.parent / uri).read_bytes())
    except (ValueError, KeyError, IndexError, TypeError, struct.error, OSError) as exc:
        raise KeyframeError(f"{name}: not a valid glTF file ({exc})") from None
    return doc, buffers


def _accessor(doc: dict, buffers: list[bytes], index: int) -> np.ndarray:
    """Accessor ``index`` as a float array (count, width): strides, normalised integers and
    sparse substitutions applied."""
    acc = doc["accessors"][index]
    dtype = np.dtype(_COMPONENTS[acc["componentType"]]).newbyteorder("<")
    width, count = _WIDTH[acc["type"]], acc["count"]
    if "bufferView" in acc:
        view = doc["bufferViews"][acc["bufferView"]]
        data = buffers[view["buffer"]]
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        stride = view.get("byteStride") or width * dtype.itemsize
        out = np.ndarray((count, width), dtype=dtype, buffer=data, offset=start,
                         strides=(stride, dtype.itemsize)).astype(float)
    else:
        out = np.zeros((count, width))
    if acc.get("normalized") and dtype.kind in "iu":
        out = np.maximum(out / np.iinfo(dtype).max, -1.0)
    sparse = acc.get("sparse")
    if sparse:
        k = sparse["count"]
        iv, vv = sparse["indices"], sparse["values"]
        idt = np.dtype(_COMPONENTS[iv["componentType"]]).newbyteorder("<")
        iview = doc["bufferViews"][iv["bufferView"]]
        idx = np.frombuffer(buffers[iview["buffer"]], dtype=idt, count=k,
                            offset=iview.get("byteOffset", 0) + iv.get("byteOffset", 0))
        vview = doc["bufferViews"][vv["bufferView"]]
        vals = np.frombuffer(buffers[vview["buffer"]], dtype=dtype, count=k * width,
                             offset=vview.get("byteOffset", 0) + vv.get("byteOffset", 0))
        vals = vals.reshape(k, width).astype(float)
        if acc.get("normalized") and dtype.kind in "iu":
            vals = np.maximum(vals / np.iinfo(dtype).max, -1.0)
        out[idx.astype(np.int64)] = vals
    return out


def load_shape_keys(path: str | os.PathLike, select: Sequence[str | int] | None = None
                    ) -> tuple[list[np.ndarray], np.ndarray, list[str]]:
    """Keyframes from a glTF's shape keys: its base mesh, then base + each morph target.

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
        count differs from the base's, an unknown target name or index.
    """
    name = Path(path).name
    doc, buffers = read_gltf(path)
    try:
        meshes = [m for m in doc.get("meshes", [])
                  if any(p.get("targets") for p in m.get("primitives", []))]
        if not meshes:
            raise KeyframeError(
                f"{name}: a single keyframe file must hold morph targets (shape keys), and this "
                "glTF has none; give two or more keyframe files")
        mesh = meshes[0]
        bases, deltas, faces, offset = [], [], [], 0
        n_targets = None
        for p, prim in enumerate(mesh["primitives"]):
            if prim.get("mode", _TRIANGLES) != _TRIANGLES:
                raise KeyframeError(f"{name}: primitive {p} is not made of triangles")
            base = _accessor(doc, buffers, prim["attributes"]["POSITION"])
            tlist = prim.get("targets", [])
            if n_targets is None:
                n_targets = len(tlist)
            elif len(tlist) != n_targets:
                raise KeyframeError(f"{name}: primitive {p} has {len(tlist)} morph targets, "
                                    f"expected {n_targets}")
            prim_deltas = []
            for j, t in enumerate(tlist):
                d = (_accessor(doc, buffers, t["POSITION"]) if "POSITION" in t
                     else np.zeros_like(base))
                if len(d) != len(base):
                    raise KeyframeError(f"{name}: morph target {j} has {len(d)} vertices, "
                                        f"the base mesh {len(base)}")
                prim_deltas.append(d)
            if "indices" in prim:
                tri = _accessor(doc, buffers, prim["indices"]).astype(np.int64).reshape(-1, 3)
            else:
                tri = np.arange(len(base)).reshape(-1, 3)
            bases.append(base)
            deltas.append(prim_deltas)
            faces.append(tri + offset)
            offset += len(base)
    except (KeyError, IndexError, TypeError, ValueError) as exc:
        if isinstance(exc, KeyframeError):
            raise
        raise KeyframeError(f"{name}: not a valid glTF mesh ({type(exc).__name__}: {exc})"
                            ) from None
    base = np.concatenate(bases)
    targets = [np.concatenate([d[j] for d in deltas]) for j in range(n_targets)]
    names = mesh.get("extras", {}).get("targetNames")
    if not (isinstance(names, list) and len(names) == n_targets):
        names = [f"target {j}" for j in range(n_targets)]
    names = [str(x) for x in names]
    chosen = list(range(n_targets)) if select is None else [
        _pick(name, names, s) for s in select]
    return ([base] + [base + targets[j] for j in chosen], np.concatenate(faces),
            ["base"] + [names[j] for j in chosen])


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
