"""Reading keyframe meshes that share connectivity, and writing mesh sequences.

Keyframes are read with trimesh, keeping the vertex order as in the file (``process=False,
maintain_order=True``: no merging, no reordering, no dropping of unused vertices), and checked for
shared connectivity: the same vertex count and identical face arrays.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError, KeyframeError
from ..output import AtomicFile, OutputFolder

__all__ = ["load_keyframes", "load_mesh", "write_mesh", "write_sequence", "MESH_SUFFIXES"]

#: Formats that keep the vertex order of the file (STL is a triangle soup: no shared vertices).
MESH_SUFFIXES = (".obj", ".ply", ".off", ".glb", ".gltf")


def load_mesh(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) float64 and faces (m, 3) int64 of one triangle mesh file, in file order."""
    import trimesh

    path = Path(path)
    name = path.name
    if not path.is_file():
        raise KeyframeError(f"{name}: no such file" if not path.exists() else f"{name}: not a file")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise KeyframeError(
            f"{name}: unsupported format {path.suffix or '(none)'}; use one of "
            f"{', '.join(MESH_SUFFIXES)} (STL does not keep shared vertices)"
        )
    try:
        mesh = trimesh.load(path, process=False, maintain_order=True, force="mesh")
    except Exception as exc:  # trimesh raises many types on corrupt files
        reason = f"{type(exc).__name__}: {exc}"
        raise KeyframeError(f"{name}: cannot be read as a mesh ({reason})") from None
    vertices = np.asarray(getattr(mesh, "vertices", np.empty((0, 3))), dtype=float)
    faces = np.asarray(getattr(mesh, "faces", np.empty((0, 3))), dtype=np.int64)
    if len(vertices) == 0 or len(faces) == 0:
        raise KeyframeError(f"{name}: no triangles found")
    return vertices, faces


def _as_arrays(item, faces, label: str) -> tuple[np.ndarray, np.ndarray | None]:
    """Vertices and faces of one keyframe given as a path, a trimesh / pyvista mesh or an array."""
    if isinstance(item, str | os.PathLike):
        return load_mesh(item)
    if hasattr(item, "vertices") and hasattr(item, "faces"):  # trimesh.Trimesh
        return np.asarray(item.vertices, dtype=float), np.asarray(item.faces, dtype=np.int64)
    if hasattr(item, "points") and hasattr(item, "faces") and hasattr(item, "n_cells"):  # pyvista
        flat = np.asarray(item.faces)
        if flat.size % 4 or np.any(flat.reshape(-1, 4)[:, 0] != 3):
            raise KeyframeError(f"{label}: only triangle meshes are supported (triangulate first)")
        return np.asarray(item.points, dtype=float), flat.reshape(-1, 4)[:, 1:].astype(np.int64)
    return as_float_array(item, label, KeyframeError), None


def as_float_array(item, label: str, error=InvalidInputError) -> np.ndarray:
    """A real numeric array as float64; raise ``error`` (naming ``label``) on complex, boolean,
    object or string data, or on an empty array."""
    try:
        raw = np.asarray(item)
    except (TypeError, ValueError):
        raw = None
    if raw is None or raw.dtype.kind not in "iuf":
        kind = "no array" if raw is None else f"{raw.dtype} data"
        raise error(f"{label}: expected real numbers (vertex coordinates), got {kind}")
    if raw.size == 0:
        raise error(f"{label}: the array is empty")
    return raw.astype(float)


def load_keyframes(
    keyframes: Iterable, faces=None
) -> tuple[list[np.ndarray], np.ndarray]:
    """Keyframe vertex arrays and their shared faces, checked.

    Parameters
    ----------
    keyframes : iterable
        Paths (OBJ/PLY/OFF/glTF), ``trimesh.Trimesh``, ``pyvista.PolyData`` or (N, 3) arrays.
    faces : array_like, shape (M, 3), optional
        Faces, required when every keyframe is a plain array.

    Returns
    -------
    vertices : list of ndarray, each (N, 3) float64
    faces : ndarray, shape (M, 3) int64

    Raises
    ------
    KeyframeError
        Fewer than two keyframes; a missing or unreadable file; a vertex count or face array that
        differs from the first keyframe's; NaN/Inf coordinates; a degenerate keyframe (all vertices
        equal, or all on one line). The message names the keyframe (file name or index).
    """
    items = list(keyframes)
    if len(items) < 2:
        raise KeyframeError(f"at least two keyframes are needed, got {len(items)}")
    labels = [Path(i).name if isinstance(i, str | os.PathLike) else f"keyframe {n}"
              for n, i in enumerate(items)]
    ref_faces = None if faces is None else _check_faces(np.asarray(faces), "`faces`")
    vertices: list[np.ndarray] = []
    for item, label in zip(items, labels, strict=True):
        v, f = _as_arrays(item, faces, label)
        if v.ndim != 2 or v.shape[1] != 3:
            raise KeyframeError(f"{label}: vertices must have shape (N, 3), got {v.shape}")
        if vertices and len(v) != len(vertices[0]):
            raise KeyframeError(f"{label}: {len(v)} vertices, expected {len(vertices[0])}")
        if not np.all(np.isfinite(v)):
            bad = int(np.flatnonzero(~np.all(np.isfinite(v), axis=1))[0])
            raise KeyframeError(f"{label}: vertex {bad} has a NaN or Inf coordinate")
        _check_not_degenerate(v, label)
        if f is not None:
            f = _check_faces(f, label)
            if f.max() >= len(v):
                bad = int(np.flatnonzero(f.max(axis=1) >= len(v))[0])
                raise KeyframeError(f"{label}: face {bad} refers to vertex {f[bad].max()}, but "
                                    f"there are only {len(v)} vertices")
            if ref_faces is None:
                ref_faces = f
            elif f.shape != ref_faces.shape:
                raise KeyframeError(
                    f"{label}: {len(f)} faces, expected {len(ref_faces)} as in the first keyframe"
                )
            elif not np.array_equal(f, ref_faces):
                bad = int(np.flatnonzero(np.any(f != ref_faces, axis=1))[0])
                raise KeyframeError(f"{label}: faces differ from the first keyframe at face {bad}")
        vertices.append(v)
    if ref_faces is None:
        raise KeyframeError("`faces` is required when the keyframes are plain vertex arrays")
    if ref_faces.max() >= len(vertices[0]):
        raise KeyframeError(
            f"faces refer to vertex {ref_faces.max()}, but the keyframes have {len(vertices[0])}"
        )
    return vertices, ref_faces


def _check_faces(f: np.ndarray, label: str) -> np.ndarray:
    if f.ndim != 2 or f.shape[1] != 3:
        raise KeyframeError(f"{label}: faces must be triangles of shape (M, 3), got {f.shape}")
    if not np.issubdtype(f.dtype, np.integer) or f.min() < 0:
        raise KeyframeError(f"{label}: faces must be non-negative integer vertex indices")
    return f.astype(np.int64)


def _check_not_degenerate(v: np.ndarray, label: str) -> None:
    centred = v - v.mean(axis=0)
    scale = np.abs(centred).max()
    # Relative to the coordinates' own scale (valid shapes may be 1e-30 or 1e200 across):
    # normalise before the SVD, whose squares would under- or overflow.
    if scale <= 1e-13 * np.abs(v).max() or scale == 0:
        raise KeyframeError(f"{label}: degenerate keyframe, all vertices are equal")
    s = np.linalg.svd(centred / scale, compute_uv=False)
    if s[1] <= 1e-10 * s[0]:
        raise KeyframeError(f"{label}: degenerate keyframe, all vertices lie on one line")


def write_mesh(path: str | os.PathLike, vertices: np.ndarray, faces: np.ndarray, *,
               inputs: Iterable = ()) -> Path:
    """Write one mesh (PLY or OBJ by suffix), vertex order kept, atomically (see
    :class:`morph.output.AtomicFile`); ``inputs`` are never overwritten."""
    path = Path(path)
    with AtomicFile(path, inputs=inputs) as tmp:
        _write_mesh_file(tmp, vertices, faces, path.suffix.lower().lstrip("."))
    return path


def _write_mesh_file(path: Path, vertices: np.ndarray, faces: np.ndarray, kind: str) -> None:
    import trimesh

    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    if kind == "obj":
        # 10 significant digits: a round trip is exact to ~1e-10 relative
        path.write_text(trimesh.exchange.obj.export_obj(mesh, digits=10, include_normals=False,
                                                        include_texture=False))
    else:
        mesh.export(path, file_type=kind)


def write_sequence(
    directory: str | os.PathLike,
    frames: Iterable[np.ndarray],
    faces: np.ndarray,
    fmt: str = "ply",
    *,
    inputs: Iterable = (),
    force: bool = False,
) -> list[Path]:
    """Write frames as ``frame-0000.{fmt}``, ... into directory (created if needed).

    Frames may be a lazy iterator: they are written one at a time. The folder is written safely
    (:class:`morph.output.OutputFolder`): a previous sequence there is replaced whole (no mix of
    two sequences), other files are never touched, and a folder holding other files, an input or
    the current folder is refused unless ``force``. ``directory`` may also be an
    :class:`~morph.output.OutputFolder` opened earlier (its kind is then the format).
    """
    if isinstance(directory, OutputFolder):
        out, fmt = directory, directory.kind
    else:
        fmt = fmt.lower().lstrip(".") if isinstance(fmt, str) else fmt
        if fmt not in ("ply", "obj"):
            raise InvalidInputError(f"`fmt` must be 'ply' or 'obj', got {fmt!r}")
        out = OutputFolder(directory, kind=fmt, pattern=rf"frame-\d{{4,}}\.{fmt}",
                           inputs=inputs, force=force)
    with out:
        for i, v in enumerate(frames):
            _write_mesh_file(out.path(f"frame-{i:04d}.{fmt}"), v, faces, fmt)
        if not out.names:
            raise InvalidInputError("no frames to write")
    return [out.target / n for n in out.names]
