"""Reading keyframe meshes that share connectivity, and writing mesh sequences.

Keyframes are read with trimesh, keeping the vertex order as in the file (``process=False,
maintain_order=True``: no merging, no reordering, no dropping of unused vertices), and checked for
shared connectivity: the same vertex count and identical face arrays.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError, KeyframeError
from ..geometry.normals import VertexNormals
from ..geometry.texture import TextureCoordinates
from ..output import AtomicFile, OutputFolder
from ..types import ArrayLike, MeshLike
from .arrays import as_float_array
from .gltf import GLTF_SUFFIXES, check_gltf_references, load_gltf_keyframes
from .safe_read import read_regular_file

__all__ = ["load_keyframes", "keyframe_files", "natural_key", "load_mesh", "keyframe_texture",
           "keyframe_has_normals",
           "write_mesh", "write_sequence", "open_sequence", "folder_resolver", "MESH_SUFFIXES"]


#: Formats that keep the vertex order of the file (STL is a triangle soup: no shared vertices).
MESH_SUFFIXES = (".obj", ".ply", ".off", ".glb", ".gltf")


def natural_key(name: str) -> tuple:
    """Sort key of a file name in natural order: digits as numbers (frame-2 before frame-10).

    Parameters
    ----------
    name : str

    Returns
    -------
    tuple

    Examples
    --------
    >>> sorted(["frame-10.ply", "frame-2.ply", "frame-1.ply"], key=natural_key)
    ['frame-1.ply', 'frame-2.ply', 'frame-10.ply']
    """
    return tuple((0, int(part), "") if part.isdigit() else (1, 0, part.lower())
                 for part in re.split(r"(\d+)", name) if part)


def keyframe_files(folder: str | os.PathLike, suffixes: tuple[str, ...] = MESH_SUFFIXES
                   ) -> list[Path]:
    """The keyframe files of a folder, in natural order of their names (``frame-2`` before
    ``frame-10``): every file with one of ``suffixes``; hidden files are left out.

    Parameters
    ----------
    folder : path
    suffixes : tuple of str, default: MESH_SUFFIXES

    Returns
    -------
    list of Path

    Raises
    ------
    KeyframeError
        No such folder, or no such file in it.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise KeyframeError(f"{folder}: not a folder")
    files = sorted((p for p in folder.iterdir() if p.is_file() and not p.name.startswith(".")
                    and p.suffix.lower() in suffixes), key=lambda p: natural_key(p.name))
    if not files:
        raise KeyframeError(f"{folder}: no keyframe files ({', '.join(suffixes)}) in this "
                            "folder")
    return files


def load_mesh(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) float64 and faces (m, 3) int64 of one triangle mesh file, in file order.

    Parameters
    ----------
    path : path
        OBJ, PLY, OFF or glTF.

    Returns
    -------
    vertices : ndarray, shape (n, 3) float64
    faces : ndarray, shape (m, 3) int64
    """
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
    if path.suffix.lower() in GLTF_SUFFIXES:
        check_gltf_references(path)  # our own checks first: trimesh follows URIs too
    try:
        mesh = trimesh.load(path, process=False, maintain_order=True, force="mesh",
                            resolver=folder_resolver(path))
    except Exception as exc:  # trimesh raises many types on corrupt files
        reason = f"{type(exc).__name__}: {exc}"
        raise KeyframeError(f"{name}: cannot be read as a mesh ({reason})") from None
    vertices = np.asarray(getattr(mesh, "vertices", np.empty((0, 3))), dtype=float)
    faces = np.asarray(getattr(mesh, "faces", np.empty((0, 3))), dtype=np.int64)
    if len(vertices) == 0 or len(faces) == 0:
        raise KeyframeError(f"{name}: no triangles found")
    return vertices, faces


def folder_resolver(path: str | os.PathLike):
    """A trimesh resolver for the files a mesh refers to (an OBJ's ``mtllib`` and textures, a
    glTF's buffers and images) that reads only regular files inside the mesh's own folder,
    symlinks resolved, never a FIFO or a device.

    Parameters
    ----------
    path : path
        The mesh file.

    Returns
    -------
    trimesh.resolvers.FilePathResolver
    """
    from trimesh.resolvers import FilePathResolver

    class FolderResolver(FilePathResolver):
        def get(self, name: str) -> bytes:
            target = self.absolute(name)  # raises ValueError outside the folder
            return read_regular_file(target, label=f"{Path(path).name}: {name}")

    return FolderResolver(os.fspath(path))


def keyframe_texture(item: MeshLike, faces: np.ndarray,
                     n_vertices: int) -> TextureCoordinates | None:
    """The texture coordinates of a keyframe (a path or a trimesh), or None if it has none.

    An OBJ may give a vertex several coordinates (seams): trimesh then reads it twice, once
    keeping the vertex order (the keyframe) and once splitting vertices by coordinates; the
    faces of both come in the same order, which maps every split vertex to its mesh vertex.

    Parameters
    ----------
    item : path or trimesh.Trimesh
    faces : ndarray, shape (M, 3)
        The keyframe's faces (as :func:`load_keyframes` read them).
    n_vertices : int

    Returns
    -------
    TextureCoordinates or None
    """
    import trimesh

    def uv_of(mesh):
        uv = getattr(getattr(mesh, "visual", None), "uv", None)
        return None if uv is None else np.asarray(uv, dtype=float)

    if isinstance(item, str | os.PathLike):
        try:
            resolver = folder_resolver(item)
            kept = trimesh.load(item, process=False, maintain_order=True, force="mesh",
                                resolver=resolver)
            split = (trimesh.load(item, process=False, force="mesh", resolver=resolver)
                     if Path(item).suffix.lower() == ".obj" else kept)
        except Exception:  # read before; a file changed since has no usable coordinates
            return None
    else:
        kept = split = item
    uv = uv_of(split)
    split_faces = np.asarray(getattr(split, "faces", np.empty((0, 3))), dtype=np.int64)
    if uv is None or split_faces.shape != faces.shape or len(uv) != len(split.vertices):
        return None
    if not np.array_equal(np.asarray(kept.faces), faces) or not np.all(np.isfinite(uv)):
        return None
    vertex = np.full(len(uv), -1, dtype=np.int64)
    vertex[split_faces] = faces
    if np.any(vertex[split_faces] != faces):  # not one mesh vertex per split vertex
        return None
    if np.any(vertex < 0):  # split vertices on no face: their own, unused
        if len(uv) != n_vertices:
            return None
        vertex = np.arange(n_vertices)
    return TextureCoordinates(vertex, uv, split_faces)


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


def load_keyframes(
    keyframes: Iterable[MeshLike], faces: ArrayLike | None = None
) -> tuple[list[np.ndarray], np.ndarray]:
    """Keyframe vertex arrays and their shared faces, checked.

    Parameters
    ----------
    keyframes : iterable
        Paths (OBJ/PLY/OFF/glTF), ``trimesh.Trimesh``, ``pyvista.PolyData`` or (N, 3) arrays;
        or a single glTF whose mesh has morph targets (shape keys): the samples of its weight
        animation if it has one, else its base mesh and each target
        (:func:`~morph.io.gltf.load_gltf_keyframes`; :func:`~morph.io.gltf.load_shape_keys`
        chooses targets).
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
    if (len(items) == 1 and isinstance(items[0], str | os.PathLike)
            and Path(items[0]).suffix.lower() in GLTF_SUFFIXES):
        # One glTF: its animation's samples, or its shape keys, are the keyframes.
        vertices, shape_faces, _ = load_gltf_keyframes(items[0])
        items, faces = vertices, shape_faces if faces is None else faces
    if len(items) < 2:
        # A single path that does not exist is most often a pattern the shell did not match
        # (``frames/*.obj``): say that, not only how many keyframes arrived.
        missing = [str(i) for i in items
                   if isinstance(i, str | os.PathLike) and not Path(i).exists()]
        if missing:
            raise KeyframeError(f"{missing[0]}: no such file (and at least two keyframes are "
                                "needed)")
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
    if len(f) == 0:
        raise KeyframeError(f"{label}: no faces; a keyframe mesh needs at least one triangle")
    if not np.issubdtype(f.dtype, np.integer) or f.min() < 0:
        raise KeyframeError(f"{label}: faces must be non-negative integer vertex indices")
    return f.astype(np.int64)


def _check_not_degenerate(v: np.ndarray, label: str) -> None:
    if v.ndim != 2 or v.shape[1] != 3 or len(v) < 3:
        raise KeyframeError(f"{label}: vertices must have shape (N >= 3, 3), got {v.shape}")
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
    :class:`morph.output.AtomicFile`); ``inputs`` are never overwritten.

    Parameters
    ----------
    path : path
        Ending in ``.ply`` or ``.obj``.
    vertices : ndarray, shape (N, 3)
    faces : ndarray, shape (M, 3)
    inputs : iterable of paths, optional

    Returns
    -------
    Path
    """
    path = Path(path)
    with AtomicFile(path, inputs=inputs) as tmp:
        _write_mesh_file(tmp, vertices, faces, path.suffix.lower().lstrip("."))
    return path


def _write_mesh_file(path: Path, vertices: np.ndarray, faces: np.ndarray, kind: str, *,
                     texture: TextureCoordinates | None = None,
                     normals: np.ndarray | None = None) -> None:
    import trimesh

    if kind == "obj" and texture is not None:
        path.write_text(_obj_text(vertices, faces, texture, normals))
        return
    uv = texture.per_vertex if texture is not None else None
    visual = trimesh.visual.TextureVisuals(uv=uv) if uv is not None else None
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, vertex_normals=normals,
                           visual=visual, process=False)
    if kind == "obj":
        # 10 significant digits: a round trip is exact to ~1e-10 relative
        path.write_text(trimesh.exchange.obj.export_obj(
            mesh, digits=10, include_normals=normals is not None, include_texture=False))
    elif normals is not None or uv is not None:
        path.write_bytes(trimesh.exchange.ply.export_ply(mesh, vertex_normal=normals is not None))
    else:
        mesh.export(path, file_type=kind)


def _obj_text(vertices: np.ndarray, faces: np.ndarray, texture: TextureCoordinates,
              normals: np.ndarray | None) -> str:
    """An OBJ with the vertices in order and texture coordinates per face corner (``f v/vt``
    or ``f v/vt/vn``), seams included (trimesh writes one coordinate per vertex)."""
    import io as text_io

    out = text_io.StringIO()
    np.savetxt(out, vertices, fmt="v %.10g %.10g %.10g")
    np.savetxt(out, texture.uv, fmt="vt %.10g %.10g")
    v, t = faces + 1, texture.faces + 1
    if normals is not None:
        np.savetxt(out, normals, fmt="vn %.8g %.8g %.8g")
        corners = np.stack([v, t, v], axis=-1).reshape(len(faces), 9)
        np.savetxt(out, corners, fmt="f %d/%d/%d %d/%d/%d %d/%d/%d")
    else:
        corners = np.stack([v, t], axis=-1).reshape(len(faces), 6)
        np.savetxt(out, corners, fmt="f %d/%d %d/%d %d/%d")
    return out.getvalue()


def keyframe_has_normals(item: MeshLike) -> bool:
    """Whether a keyframe file stores vertex normals (``vn`` lines of an OBJ, ``nx`` of a PLY).

    Parameters
    ----------
    item : path or mesh

    Returns
    -------
    bool
    """
    if not isinstance(item, str | os.PathLike):
        return False
    path = Path(item)
    try:
        with open(path, "rb") as fh:
            if path.suffix.lower() == ".ply":
                head = fh.read(4096).split(b"end_header")[0]
                return re.search(rb"property\s+\w+\s+nx\b", head) is not None
            if path.suffix.lower() == ".obj":
                return any(line.startswith(b"vn ") for line in fh)
    except OSError:
        return False
    return False


def open_sequence(directory: str | os.PathLike, fmt: str = "ply", *, inputs: Iterable = (),
                  force: bool = False) -> OutputFolder:
    """The output folder of a mesh sequence (``frame-0000.{fmt}``, ...), checked and ready,
    before anything is written (see :class:`morph.output.OutputFolder`).

    Parameters
    ----------
    directory : path
    fmt : {"ply", "obj"}, default: "ply"
    inputs : iterable of paths, optional
    force : bool, default: False

    Returns
    -------
    OutputFolder
    """
    fmt = fmt.lower().lstrip(".") if isinstance(fmt, str) else fmt
    if fmt not in ("ply", "obj"):
        raise InvalidInputError(f"`fmt` must be 'ply' or 'obj', got {fmt!r}")
    return OutputFolder(directory, kind=fmt, pattern=rf"frame-\d{{4,}}\.{fmt}",
                        inputs=inputs, force=force)


def write_sequence(
    directory: str | os.PathLike,
    frames: Iterable[np.ndarray],
    faces: np.ndarray,
    fmt: str = "ply",
    *,
    inputs: Iterable = (),
    force: bool = False,
    texture: TextureCoordinates | None = None,
    normals: bool = False,
) -> list[Path]:
    """Write frames as ``frame-0000.{fmt}``, ... into directory (created if needed).

    Frames may be a lazy iterator: they are written one at a time. The folder is written safely
    (:class:`morph.output.OutputFolder`): a previous sequence there is replaced whole (no mix of
    two sequences), other files are never touched, and a folder holding other files, an input or
    the current folder is refused unless ``force``. ``directory`` may also be an
    :class:`~morph.output.OutputFolder` opened earlier (its kind is then the format).

    Parameters
    ----------
    directory : path or OutputFolder
    frames : iterable of ndarray, each (N, 3)
    faces : ndarray, shape (M, 3)
    fmt : {"ply", "obj"}, default: "ply"
    inputs : iterable of paths, optional
        Files never to overwrite (their folders are refused without ``force``).
    force : bool, default: False
    texture : TextureCoordinates, optional
        Texture coordinates written with every frame: OBJ keeps seams (coordinates per face
        corner); PLY has one per vertex, so a PLY of a mesh with seams has none.
    normals : bool, default: False
        Write each frame's (area-weighted) vertex normals.

    Returns
    -------
    list of Path
    """
    normals_of = None
    if isinstance(directory, OutputFolder):
        out, fmt = directory, directory.kind
    else:
        out = open_sequence(directory, fmt, inputs=inputs, force=force)
        fmt = out.kind
    with out:
        for i, v in enumerate(frames):
            if normals and normals_of is None:
                normals_of = VertexNormals(faces, len(v))
            _write_mesh_file(out.path(f"frame-{i:04d}.{fmt}"), v, faces, fmt, texture=texture,
                             normals=None if normals_of is None else normals_of(v))
        if not out.names:
            raise InvalidInputError("no frames to write")
    return [out.target / n for n in out.names]
