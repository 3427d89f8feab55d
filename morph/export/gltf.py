"""glTF 2.0 morph-target animations out, glTF shape keys in.

Written (:func:`write_gltf`): one mesh whose primitive has the base mesh (POSITION with min/max,
NORMAL, TEXCOORD_0 when there are UVs, indices) and the morph targets of a
:class:`~morph.export.targets.MorphTargets` (POSITION and NORMAL displacements; the normal-only
targets' POSITION accessors share one buffer view of zeros), one node, and one animation
whose channel drives the node's ``weights`` with LINEAR interpolation at the sample times.
Target names go in ``mesh.extras.targetNames`` (Blender reads them as shape-key names).
``.glb`` is the binary container (a JSON chunk and a BIN chunk, each 4-byte aligned);
``.gltf`` is the JSON with the buffer embedded as a base64 data URI, so that either is one
self-contained file. Reference: the glTF 2.0 specification, Khronos, 2021.

Reading is :mod:`morph.io.gltf`.
"""

from __future__ import annotations

import base64
import json
import os
import struct
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import KeyframeError
from ..io.gltf import GLB_MAGIC, GLTF_SUFFIXES, read_gltf
from ..output import AtomicFile

if TYPE_CHECKING:
    from ..geometry.texture import TextureCoordinates
    from .targets import MorphTargets

__all__ = ["write_gltf"]


_JSON, _BIN = 0x4E4F534A, 0x004E4942
_FLOAT, _UINT, _USHORT = 5126, 5125, 5123
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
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
            # Several accessors of one primitive share it: glTF then requires the stride
            # (Khronos validator: MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE).
            self.views[self.zero_view]["byteStride"] = 12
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
    return (struct.pack("<4sII", GLB_MAGIC, 2, total) + struct.pack("<II", len(text), _JSON)
            + text + struct.pack("<II", len(blob), _BIN) + blob)


def _check_readable(path: Path) -> None:
    doc, buffers = read_gltf(path)
    if sum(len(b) for b in buffers) < sum(v["byteLength"] for v in doc["bufferViews"]):
        raise KeyframeError(f"{path.name}: written incompletely")
