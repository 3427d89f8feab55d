"""USD point caches: a ``UsdGeom.Mesh`` whose points and normals are sampled at every frame.

Houdini, Blender and Omniverse read these as an animated mesh. The stage is Y-up with the
frame rate as its time codes per second; frame f is time code f. Written through ``pxr``
(the ``usd-core`` package, the optional extra ``morph-shapes[usd]``): in memory, then exported to a
temporary file beside the target (the format by its extension: ``.usda`` text, ``.usdc`` and
``.usd`` binary) and renamed (:class:`morph.output.AtomicFile`). Reference: Pixar, Universal
Scene Description, ``UsdGeom.Mesh`` and ``UsdGeomPointBased``.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import EncoderError, InvalidInputError
from ..geometry.normals import VertexNormals
from ..output import AtomicFile

if TYPE_CHECKING:
    from ..geometry.texture import TextureCoordinates

__all__ = ["write_usd", "USD_SUFFIXES"]

USD_SUFFIXES = (".usd", ".usda", ".usdc")


def _pxr():
    try:
        from pxr import Sdf, Usd, UsdGeom, Vt
    except ImportError:
        raise InvalidInputError("USD output needs the usd-core package: "
                                "pip install 'morph-shapes[usd]'") from None
    return Sdf, Usd, UsdGeom, Vt


def write_usd(path: str | os.PathLike, frames: Iterable[np.ndarray], faces: np.ndarray,
              n_vertices: int, fps: float, *, texture: TextureCoordinates | None = None,
              name: str = "morph", inputs: Iterable = ()) -> Path:
    """Write frames as a USD point cache, atomically; ``inputs`` are never overwritten.

    Parameters
    ----------
    path : path
        ``.usd``, ``.usda`` or ``.usdc``.
    frames : iterable of ndarray, each (N, 3)
        Streamed: one frame in memory at a time (plus the stage's own copy).
    faces : ndarray, shape (M, 3)
    n_vertices : int
    fps : float
    texture : TextureCoordinates, optional
        Texture coordinates: primvar ``st``, per vertex, or per face corner (indexed) when
        there are seams.
    name : str, default: "morph"
    inputs : iterable of paths, optional

    Returns
    -------
    Path
    """
    path = Path(path)
    if path.suffix.lower() not in USD_SUFFIXES:
        raise InvalidInputError(f"{path.name}: a USD file must end in "
                                f"{', '.join(USD_SUFFIXES)}")
    Sdf, Usd, UsdGeom, Vt = _pxr()
    faces = np.asarray(faces)
    stage = Usd.Stage.CreateInMemory()
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    # The keyframes' units are not known; one unit a metre is what DCC tools assume when the
    # metadata is missing, and usdchecker requires it (MissingMetersPerUnitMetadata).
    UsdGeom.SetStageMetersPerUnit(stage, UsdGeom.LinearUnits.meters)
    stage.SetTimeCodesPerSecond(float(fps))
    stage.SetFramesPerSecond(float(fps))
    root = UsdGeom.Xform.Define(stage, f"/{name}")
    stage.SetDefaultPrim(root.GetPrim())
    mesh = UsdGeom.Mesh.Define(stage, f"/{name}/mesh")
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)  # a polygon mesh, shaded by normals
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(faces), 3, np.int32)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(faces.ravel().astype(np.int32)))
    if texture is not None:
        per_vertex = texture.per_vertex
        st = UsdGeom.PrimvarsAPI(mesh).CreatePrimvar(
            "st", Sdf.ValueTypeNames.TexCoord2fArray,
            UsdGeom.Tokens.vertex if per_vertex is not None else UsdGeom.Tokens.faceVarying)
        st.Set(Vt.Vec2fArray.FromNumpy(np.asarray(texture.uv, dtype=np.float32)))
        if per_vertex is None:
            st.SetIndices(Vt.IntArray.FromNumpy(texture.faces.ravel().astype(np.int32)))
    points, normals, extent = (mesh.CreatePointsAttr(), mesh.CreateNormalsAttr(),
                               mesh.CreateExtentAttr())
    mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
    normals_of = VertexNormals(faces, n_vertices)
    count = 0
    for f, x in enumerate(frames):
        x32 = np.asarray(x, dtype=np.float32)
        points.Set(Vt.Vec3fArray.FromNumpy(x32), Usd.TimeCode(f))
        normals.Set(Vt.Vec3fArray.FromNumpy(normals_of(x).astype(np.float32)), Usd.TimeCode(f))
        extent.Set(Vt.Vec3fArray.FromNumpy(np.stack([x32.min(axis=0), x32.max(axis=0)])),
                   Usd.TimeCode(f))
        count += 1
    if count == 0:
        raise InvalidInputError("no frames to write")
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(count - 1)
    with AtomicFile(path, inputs=inputs, check=_check_readable) as tmp:
        try:
            written = stage.GetRootLayer().Export(str(tmp))
        except Exception as exc:  # pxr.Tf.ErrorException: disk full, permissions, ...
            reason = str(exc).strip().splitlines()[-1].strip() if str(exc).strip() else exc
            raise EncoderError(f"{path.name}: USD could not write the file ({reason})") from None
        if not written:
            raise EncoderError(f"{path.name}: USD could not write the file")
    return path


def _check_readable(path: Path) -> None:
    _, Usd, _, _ = _pxr()
    try:
        stage = Usd.Stage.Open(str(path))
    except Exception:  # pxr.Tf.ErrorException
        stage = None
    if stage is None:
        raise EncoderError(f"{path.name}: the USD file written cannot be read back")
