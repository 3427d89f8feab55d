"""Export to other tools (issue 12): glTF morph-target animations, USD point caches, glTF shape
keys in, mesh sequences with UVs and normals.

Every file written is read back by an independent reader (VTK's glTF reader, which plays
morph-target animations; pygltflib; pxr) and compared with ``frames()``.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
import trimesh
from conftest import bend, small_tube

from morph import MeshMorph, VertexBlend, export_morph
from morph.cli import main
from morph.errors import KeyframeError, MorphError
from morph.export.animation import export_animation
from morph.export.targets import NORMAL_TOLERANCE, morph_targets
from morph.geometry.normals import VertexNormals
from morph.io.gltf import load_shape_keys, read_gltf
from morph.io.meshes import load_keyframes

FPS = 24.0


def _keys(n: int = 4):
    v, f = small_tube(8, 6)
    keys = [bend(v, 0.9 * j, 0.4 * j, 0.1 * j) for j in range(n)]
    keys[-1] = keys[-1] @ np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]]) * 1.3 + [1, 0, 0]
    return keys, f


def _uv(v):
    return np.c_[(np.arctan2(v[:, 1], v[:, 0]) / (2 * np.pi)) % 1.0, v[:, 2] / 2.0]


@pytest.fixture(scope="module")
def key_files(tmp_path_factory):
    """Keyframe PLYs with per-vertex texture coordinates and normals."""
    folder = tmp_path_factory.mktemp("keys")
    keys, f = _keys()
    uv = _uv(keys[0])
    paths = []
    for j, k in enumerate(keys):
        mesh = trimesh.Trimesh(k, f, process=False,
                               visual=trimesh.visual.TextureVisuals(uv=uv))
        p = folder / f"key-{j}.ply"
        p.write_bytes(trimesh.exchange.ply.export_ply(
            mesh, vertex_normal=True))
        paths.append(p)
    return paths, uv


def _vtk_frames(path: Path, times) -> tuple[np.ndarray, np.ndarray]:
    """Points and normals that VTK's glTF reader computes at each time (seconds)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOGeometry import vtkGLTFReader

    reader = vtkGLTFReader()
    reader.SetFileName(str(path))
    reader.ApplyDeformationsToGeometryOn()
    reader.UpdateInformation()
    assert reader.GetNumberOfAnimations() == 1
    reader.EnableAnimation(0)
    points, normals = [], []
    for t in times:
        reader.UpdateTimeStep(float(t))
        it = reader.GetOutput().NewIterator()
        it.InitTraversal()
        data = it.GetCurrentDataObject()
        points.append(vtk_to_numpy(data.GetPoints().GetData()).astype(float))
        normals.append(vtk_to_numpy(data.GetPointData().GetNormals()).astype(float))
    return np.stack(points), np.stack(normals)


def _angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1))


# -- glTF ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_kendall_morph_plays_back_exactly_in_vtk(tmp_path, key_files, suffix):
    """Span targets: VTK's player reproduces frames() at every sample time to float32
    precision, with at most 9K + 3 position targets, and the normals within tolerance."""
    paths, _ = key_files
    m = MeshMorph.from_files(paths, space="kendall")
    ts = m.sample_times(40)
    info = export_animation(m, tmp_path / f"a{suffix}", n_frames=40, fps=FPS)
    mt = info.targets
    assert mt.kind == "span" and info.n_frames == 40
    n_position = int(np.sum(np.any(mt.targets != 0, axis=(1, 2))))
    assert n_position <= 9 * len(paths) + 3
    frames = m.frames(ts)
    extent = np.ptp(frames.reshape(-1, 3), axis=0).max()
    points, normals = _vtk_frames(info.path, np.arange(40) / FPS)
    assert np.abs(points - frames).max() <= 2e-6 * extent
    assert mt.error <= 2e-6 * extent
    angles = _angles(normals, VertexNormals(m.faces, m.n_vertices)(frames))
    assert angles.max() <= 1.5 * NORMAL_TOLERANCE


def test_span_file_size_does_not_grow_with_frames(tmp_path, key_files):
    """The targets are fixed: more frames only add their weights (4 bytes per target)."""
    paths, _ = key_files
    m = MeshMorph.from_files(paths, space="kendall")
    a = export_animation(m, tmp_path / "a.glb", n_frames=100, fps=FPS, targets="span")
    b = export_animation(m, tmp_path / "b.glb", n_frames=400, fps=FPS, targets="span")
    ta, tb = a.targets, b.targets
    pa = np.any(ta.targets != 0, axis=(1, 2)).sum()
    assert pa == np.any(tb.targets != 0, axis=(1, 2)).sum()
    extra = len(tb.targets) - len(ta.targets)  # normal-only targets may differ
    growth = b.path.stat().st_size - a.path.stat().st_size
    per_vertex = 12 * m.n_vertices
    assert growth <= 300 * (len(tb.targets) + 1) * 4 + 1024 + max(extra, 0) * 2 * per_vertex


def test_gltf_is_valid_per_the_specification(tmp_path, key_files):
    """Read with pygltflib: asset version, POSITION min/max equal to the data, aligned buffer
    views, one LINEAR weights channel, UVs flipped to glTF's origin; decoded, the targets and
    weights give the frames."""
    pygltflib = pytest.importorskip("pygltflib")
    paths, uv = key_files
    m = MeshMorph.from_files(paths, space="kendall")
    info = export_animation(m, tmp_path / "a.glb", n_frames=30, fps=FPS, targets="span")
    g = pygltflib.GLTF2().load(str(info.path))
    assert g.asset.version == "2.0"
    blob = g.binary_blob()

    def read(i):
        acc = g.accessors[i]
        view = g.bufferViews[acc.bufferView]
        assert view.byteOffset % 4 == 0
        width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[acc.type]
        dtype = {5126: np.float32, 5123: np.uint16, 5125: np.uint32}[acc.componentType]
        data = np.frombuffer(blob, dtype=dtype, count=acc.count * width,
                             offset=view.byteOffset + (acc.byteOffset or 0))
        return data.reshape(acc.count, width).astype(float), acc

    prim = g.meshes[0].primitives[0]
    base, acc = read(prim.attributes.POSITION)
    np.testing.assert_array_equal(acc.min, base.min(axis=0))
    np.testing.assert_array_equal(acc.max, base.max(axis=0))
    st, _ = read(prim.attributes.TEXCOORD_0)
    np.testing.assert_allclose(st, np.c_[uv[:, 0], 1 - uv[:, 1]], atol=1e-6)
    faces, _ = read(prim.indices)
    np.testing.assert_array_equal(faces.reshape(-1, 3), m.faces)
    targets = []
    for t in prim.targets:
        d, acc = read(t["POSITION"])
        np.testing.assert_array_equal(acc.min, d.min(axis=0))
        targets.append(d)
    sampler = g.animations[0].samplers[0]
    channel = g.animations[0].channels[0]
    assert sampler.interpolation == "LINEAR" and channel.target.path == "weights"
    times, acc = read(sampler.input)
    np.testing.assert_allclose(times.ravel(), np.arange(30) / FPS, rtol=1e-6)
    assert acc.min == [0.0] and acc.max[0] == pytest.approx(29 / FPS)
    weights, _ = read(sampler.output)
    weights = weights.reshape(30, len(targets))
    assert np.abs(weights).max() <= 1.0
    shown = base + np.tensordot(weights, np.stack(targets), axes=1)
    frames = m.frames(m.sample_times(30))
    np.testing.assert_allclose(shown, frames, atol=2e-6 * np.ptp(frames))
    assert g.meshes[0].extras["targetNames"][0] == "span 0 x"


def test_vertex_blend_targets_are_the_keyframe_differences(tmp_path, key_files):
    """A vertex blend: K - 1 position targets, the keyframes' differences (Blender's shape keys),
    read back as the keyframes themselves."""
    paths, _ = key_files
    m = VertexBlend.from_files(paths, method="vertex-spline")
    info = export_animation(m, tmp_path / "b.glb", n_frames=30, fps=FPS)
    mt = info.targets
    assert mt.kind == "blend"
    keys, _, names = load_shape_keys(info.path, select=range(len(paths) - 1))
    assert names[1:] == [f"keyframe {j}" for j in range(1, len(paths))]
    np.testing.assert_allclose(np.stack(keys), m.keyframes, atol=1e-5)
    points, _ = _vtk_frames(info.path, [0.5 / FPS * 2 * 7])
    np.testing.assert_allclose(points[0], m.frame(m.sample_times(30)[7]), atol=1e-5)


def test_deformation_space_is_compressed_to_the_tolerance(tmp_path, key_files):
    """No fixed span: the fewest principal targets within the tolerance, checked against
    VTK's playback; a smaller tolerance takes more targets; frames targets are exact with at
    most two weights active at once."""
    paths, _ = key_files
    m = MeshMorph.from_files(paths, space="deformation")
    ts = m.sample_times(60)
    frames = m.frames(ts)
    diag = np.linalg.norm(np.ptp(frames.reshape(-1, 3), axis=0))
    counts = []
    for rel in (1e-3, 1e-5):
        info = export_animation(m, tmp_path / f"d{rel}.glb", ts=ts, fps=FPS, tolerance=rel)
        mt = info.targets
        assert mt.kind == "compressed" and mt.tolerance == pytest.approx(rel * diag)
        points, _ = _vtk_frames(info.path, np.arange(60) / FPS)
        err = np.linalg.norm(points - frames, axis=-1).max()
        assert err <= mt.tolerance * 1.01 + 1e-6 and mt.error <= mt.tolerance
        counts.append(int(np.any(mt.targets != 0, axis=(1, 2)).sum()))
    assert counts[0] < counts[1] < 60
    info = export_animation(m, tmp_path / "f.glb", ts=ts, fps=FPS, targets="frames")
    w = info.targets.weights
    assert (np.count_nonzero(w, axis=1) <= 1).all()  # samples: one; in between: two
    points, _ = _vtk_frames(info.path, [10 / FPS, 10.5 / FPS])
    np.testing.assert_allclose(points[0], frames[10], atol=2e-6 * diag)
    np.testing.assert_allclose(points[1], (frames[10] + frames[11]) / 2, atol=2e-6 * diag)


def test_closed_morph_repeats_its_first_frame_to_loop(tmp_path, key_files):
    paths, _ = key_files
    m = MeshMorph.from_files(paths, closed=True)
    info = export_animation(m, tmp_path / "c.glb", n_frames=20, fps=FPS)
    assert info.n_frames == 21
    points, _ = _vtk_frames(info.path, [0.0, 20 / FPS])
    np.testing.assert_allclose(points[1], points[0], atol=1e-5)


# -- shape keys in ------------------------------------------------------------------------------
def _hand_built(path: Path, base, deltas, faces, names=None, sparse_last=False,
                counts=None):
    """A glTF written with pygltflib (not morph's writer), optionally with a sparse target."""
    pygltflib = pytest.importorskip("pygltflib")
    blob = bytearray()
    views, accessors = [], []

    def add(arr, kind, ctype=pygltflib.FLOAT, minmax=False):
        arr = np.ascontiguousarray(arr)
        views.append(pygltflib.BufferView(buffer=0, byteOffset=len(blob),
                                          byteLength=arr.nbytes))
        blob.extend(arr.tobytes())
        blob.extend(b"\0" * (-len(blob) % 4))
        extra = {}
        if minmax:
            flat = arr.reshape(len(arr), -1)
            extra = {"min": flat.min(0).tolist(), "max": flat.max(0).tolist()}
        accessors.append(pygltflib.Accessor(bufferView=len(views) - 1, componentType=ctype,
                                            count=len(arr), type=kind, **extra))
        return len(accessors) - 1

    pos = add(base.astype(np.float32), "VEC3", minmax=True)
    idx = add(faces.astype(np.uint32).ravel(), "SCALAR", pygltflib.UNSIGNED_INT)
    targets = []
    for j, d in enumerate(deltas):
        d = d.astype(np.float32)
        if sparse_last and j == len(deltas) - 1:
            moved = np.flatnonzero(np.any(d != 0, axis=1)).astype(np.uint32)
            iv = add(moved, "SCALAR", pygltflib.UNSIGNED_INT)
            vv = add(d[moved], "VEC3")
            accessors.append(pygltflib.Accessor(
                componentType=pygltflib.FLOAT, count=len(d), type="VEC3",
                min=d.min(0).tolist(), max=d.max(0).tolist(),
                sparse=pygltflib.Sparse(
                    count=len(moved),
                    indices=pygltflib.AccessorSparseIndices(
                        bufferView=accessors[iv].bufferView,
                        componentType=pygltflib.UNSIGNED_INT),
                    values=pygltflib.AccessorSparseValues(
                        bufferView=accessors[vv].bufferView))))
            targets.append({"POSITION": len(accessors) - 1})
        else:
            n = counts[j] if counts else len(d)
            targets.append({"POSITION": add(d[:n], "VEC3", minmax=True)})
    prim = pygltflib.Primitive(attributes=pygltflib.Attributes(POSITION=pos), indices=idx,
                               targets=targets)
    mesh = pygltflib.Mesh(primitives=[prim], extras={"targetNames": names} if names else {})
    g = pygltflib.GLTF2(scene=0, scenes=[pygltflib.Scene(nodes=[0])],
                        nodes=[pygltflib.Node(mesh=0)], meshes=[mesh], accessors=accessors,
                        bufferViews=views, buffers=[pygltflib.Buffer(byteLength=len(blob))])
    g.set_binary_blob(bytes(blob))
    g.save(str(path))
    return path


def test_shape_keys_of_a_hand_built_gltf_are_keyframes(tmp_path):
    keys, f = _keys(3)
    deltas = [keys[1] - keys[0], keys[2] - keys[0]]
    deltas[1][10:] = 0.0  # sparse: only some vertices move
    path = _hand_built(tmp_path / "h.glb", keys[0], deltas, f, names=["bend", "twist"],
                       sparse_last=True)
    got, faces, names = load_shape_keys(path)
    assert names == ["base", "bend", "twist"]
    np.testing.assert_array_equal(faces, f)
    np.testing.assert_allclose(got[1], keys[1], atol=1e-6)
    np.testing.assert_allclose(got[2], keys[0] + deltas[1], atol=1e-6)
    picked, _, names = load_shape_keys(path, ["twist", 0])
    assert names == ["base", "twist", "bend"]
    m = MeshMorph([path])  # a single glTF path: its shape keys
    assert len(m.keyframes) == 3
    np.testing.assert_allclose(m.frames(m.times), np.stack(got), atol=1e-9)


def test_shape_key_errors(tmp_path, capsys):
    keys, f = _keys(2)
    plain = tmp_path / "plain.glb"
    trimesh.Trimesh(keys[0], f, process=False).export(plain)
    with pytest.raises(KeyframeError, match="plain.glb: a single keyframe file must hold"):
        load_keyframes([plain])
    bad = _hand_built(tmp_path / "bad.glb", keys[0], [keys[1] - keys[0]], f, counts=[10])
    with pytest.raises(KeyframeError,
                       match=r"targets\[0\].POSITION \(accessors\[\d+\]\) has 10 elements"):
        load_shape_keys(bad)
    good = _hand_built(tmp_path / "good.glb", keys[0], [keys[1] - keys[0]], f, names=["a"])
    with pytest.raises(KeyframeError, match="no morph target 'b'"):
        load_shape_keys(good, ["b"])
    (tmp_path / "junk.glb").write_bytes(b"glTF\x02\x00\x00\x00junk")
    with pytest.raises(KeyframeError, match="junk.glb: not a valid glTF"):
        load_shape_keys(tmp_path / "junk.glb")
    assert main(["animate", str(plain), "-o", str(tmp_path / "x.gif")]) == 2
    assert "single keyframe file must hold morph targets" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()


def test_export_round_trip_through_shape_keys(tmp_path, key_files):
    """morph's own frames-target glb read back as keyframes gives the sampled frames."""
    paths, _ = key_files
    m = MeshMorph.from_files(paths)
    ts = m.sample_times(6)
    out = export_animation(m, tmp_path / "r.glb", ts=ts, fps=FPS, targets="frames").path
    got, _, names = load_shape_keys(out)
    assert names[1:] == [f"frame {f}" for f in range(6)]
    np.testing.assert_allclose(np.stack(got[1:]), m.frames(ts), atol=1e-5)


# -- USD ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".usd", ".usda", ".usdc"])
def test_usd_point_cache_reads_back_with_pxr(tmp_path, key_files, suffix):
    pytest.importorskip("pxr")
    from pxr import Usd, UsdGeom

    paths, uv = key_files
    m = MeshMorph.from_files(paths, closed=True)
    info = export_animation(m, tmp_path / f"a{suffix}", n_frames=12, fps=30.0)
    stage = Usd.Stage.Open(str(info.path))
    assert stage.GetTimeCodesPerSecond() == 30.0
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0, 12)
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    mesh = UsdGeom.Mesh(stage.GetDefaultPrim().GetChildren()[0])
    frames = m.frames(m.sample_times(12))
    for f in (0, 5, 11, 12):
        pts = np.array(mesh.GetPointsAttr().Get(f))
        np.testing.assert_allclose(pts, frames[f % 12], atol=1e-5)
        normals = np.array(mesh.GetNormalsAttr().Get(f))
        np.testing.assert_allclose(normals, VertexNormals(m.faces, m.n_vertices)(frames[f % 12]),
                                   atol=1e-6)
    np.testing.assert_array_equal(np.array(mesh.GetFaceVertexIndicesAttr().Get()),
                                  m.faces.ravel())
    st = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("st")
    np.testing.assert_allclose(np.array(st.Get()), uv, atol=1e-6)


# -- the command line ---------------------------------------------------------------------------
def test_export_command(tmp_path, key_files, capsys):
    paths, _ = key_files
    args = ["export", *map(str, paths)]
    assert main([*args, "-o", str(tmp_path / "a.glb"), "--duration", "5", "--fps", "10",
                 "--space", "kendall"]) == 0
    out = capsys.readouterr().out
    assert "51 frames at 10 fps" in out and "span (exact)" in out
    assert main([*args, "-o", str(tmp_path / "d.glb"), "--space", "deformation",
                 "--tolerance", "1e-3"]) == 0
    assert "compressed" in capsys.readouterr().out
    assert main([*args, "-o", str(tmp_path / "auto.glb")]) == 0  # auto: deformation here
    assert "compressed" in capsys.readouterr().out
    assert main([*args, "-o", str(tmp_path / "x.fbx")]) == 2
    assert "unknown output format .fbx" in capsys.readouterr().err
    assert main([*args, "-o", str(tmp_path / "seq"), "--targets", "frames"]) == 2
    assert "--targets: only for animation files" in capsys.readouterr().err
    assert not (tmp_path / "seq").exists() and not (tmp_path / "x.fbx").exists()
    # one glTF with shape keys in, any output
    assert main(["animate", str(tmp_path / "a.glb"), "--shape-keys", "span 0 x,span 1 y",
                 "-o", str(tmp_path / "k.gif"), "--size", "48x32", "-q"]) == 0
    assert main(["info", str(tmp_path / "a.glb"), "--shape-keys", "0,3"]) == 0
    assert "a.glb:span 1 x" in capsys.readouterr().out


def test_sequences_keep_uvs_and_normals(tmp_path, key_files):
    paths, uv = key_files
    m = MeshMorph.from_files(paths)
    assert m.has_normals and m.texture.per_vertex is not None
    for fmt in ("ply", "obj"):
        files = export_morph(m, tmp_path / fmt, n_frames=3, fmt=fmt)
        back = trimesh.load(files[1], process=False, maintain_order=True)
        np.testing.assert_allclose(back.visual.uv, uv, atol=1e-6)
        frame = m.frame(m.sample_times(3)[1])
        np.testing.assert_allclose(back.vertex_normals,
                                   VertexNormals(m.faces, m.n_vertices)(frame), atol=1e-5)
    plain, f = _keys(2)
    files = export_morph(MeshMorph(plain, f), tmp_path / "plain", n_frames=2)
    assert b"nx" not in files[0].read_bytes()[:400]


def test_animation_options_rejected_for_folders(tmp_path, key_files):
    paths, _ = key_files
    with pytest.raises(MorphError, match="options of animation files"):
        export_morph(MeshMorph.from_files(paths), tmp_path / "seq", n_frames=2, fps=10)
    with pytest.raises(MorphError, match="unknown animation format"):
        export_animation(MeshMorph.from_files(paths), tmp_path / "a.fbx")
    with pytest.raises(MorphError, match="`targets` must be one of"):
        morph_targets(MeshMorph.from_files(paths), [0.0, 1.0], FPS, kind="best")
    with pytest.raises(MorphError, match="no fixed span"):
        morph_targets(MeshMorph.from_files(paths, space="deformation"), [0.0, 1.0], FPS,
                      kind="span")


def test_glb_container_layout(tmp_path, key_files):
    """The GLB header's length is the file's, chunks are 4-byte aligned, the JSON parses."""
    paths, _ = key_files
    path = export_animation(MeshMorph.from_files(paths), tmp_path / "a.glb", n_frames=5).path
    raw = path.read_bytes()
    magic, version, length = struct.unpack_from("<4sII", raw)
    assert (magic, version, length) == (b"glTF", 2, len(raw))
    jlen, jkind = struct.unpack_from("<II", raw, 12)
    assert jlen % 4 == 0 and jkind == 0x4E4F534A
    doc = json.loads(raw[20 : 20 + jlen])
    blen, bkind = struct.unpack_from("<II", raw, 20 + jlen)
    assert blen % 4 == 0 and bkind == 0x004E4942 and 28 + jlen + blen == len(raw)
    assert doc["buffers"][0]["byteLength"] <= blen
    assert read_gltf(path)[0] == doc


# -- texture seams ------------------------------------------------------------------------------
def _seamed_obj(path: Path, v: np.ndarray, n_around: int, n_along: int) -> None:
    """A tube OBJ whose texture wraps around: the first column of vertices has u = 0 and, on the
    faces that close the ring, u = 1 (a seam: two coordinates for one vertex)."""
    lines = [f"v {x:.10g} {y:.10g} {z:.10g}" for x, y, z in v]
    uv = [(j / n_around, i / (n_along - 1)) for i in range(n_along) for j in range(n_around)]
    uv += [(1.0, i / (n_along - 1)) for i in range(n_along)]  # the seam's second copies
    uv += [(0.5, 0.0), (0.5, 1.0)]  # the caps' centres
    lines += [f"vt {a:.10g} {b:.10g}" for a, b in uv]
    ring = n_around * n_along

    def t(vertex: int, wrap: bool) -> int:
        if vertex >= ring:
            return ring + n_along + (vertex - ring)
        i, j = divmod(vertex, n_around)
        return ring + i if (wrap and j == 0) else vertex

    for face in small_tube(n_around, n_along)[1]:
        wrap = any(x < ring and x % n_around == n_around - 1 for x in face)
        lines.append("f " + " ".join(f"{x + 1}/{t(x, wrap) + 1}" for x in face))
    path.write_text("\n".join(lines) + "\n")


def test_texture_seams_are_kept(tmp_path):
    pytest.importorskip("pxr")
    from pxr import Usd, UsdGeom

    keys, f = _keys(3)
    paths = []
    for j, k in enumerate(keys):
        paths.append(tmp_path / f"s-{j}.obj")
        _seamed_obj(paths[-1], k, 8, 6)
    m = MeshMorph.from_files(paths, space="kendall")
    np.testing.assert_array_equal(m.faces, f)
    tex = m.texture
    assert tex is not None and tex.per_vertex is None and len(tex.vertex) == m.n_vertices + 6
    corner_u = tex.uv[tex.faces][..., 0]
    assert corner_u.max() == 1.0  # the ring is closed by u = 1, not back to 0
    np.testing.assert_allclose(tex.uv[:m.n_vertices - 2, 0] * 8 % 1, 0, atol=1e-9)
    ts = m.sample_times(50)
    frames = m.frames(ts)
    # glTF: seam vertices split, each with its position, normal and targets
    out = export_animation(m, tmp_path / "s.glb", ts=ts, fps=FPS).path
    points, _ = _vtk_frames(out, [0.0, 17 / FPS])
    np.testing.assert_allclose(points[1], frames[17][tex.vertex], atol=1e-5)
    doc, _ = read_gltf(out)
    assert doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"]][
        "count"] == len(tex.vertex)
    # USD: the mesh's own vertices, coordinates per face corner
    out = export_animation(m, tmp_path / "s.usda", ts=ts, fps=FPS).path
    stage = Usd.Stage.Open(str(out))
    mesh = UsdGeom.Mesh(stage.GetDefaultPrim().GetChildren()[0])
    st = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("st")
    assert st.GetInterpolation() == UsdGeom.Tokens.faceVarying
    np.testing.assert_allclose(np.array(st.ComputeFlattened()).reshape(-1, 3, 2),
                               tex.uv[tex.faces], atol=1e-6)
    # OBJ sequence: vertices in order, coordinates per corner, read back the same
    files = export_morph(m, tmp_path / "seq", n_frames=2, fmt="obj")
    back = MeshMorph.from_files([files[0], files[1]], space="kendall")
    np.testing.assert_allclose(back.keyframes, frames[[0, -1]], atol=1e-8)
    np.testing.assert_allclose(back.texture.uv[back.texture.faces], tex.uv[tex.faces],
                               atol=1e-9)


def test_requests_beyond_the_machine_fail_before_work(tmp_path, key_files, capsys, monkeypatch):
    import morph.machine

    paths, _ = key_files
    assert main(["export", *map(str, paths), "-o", str(tmp_path / "a.glb"), "--duration",
                 "86400", "--fps", "240"]) == 2
    assert "more than 100000" in capsys.readouterr().err
    monkeypatch.setattr(morph.machine, "physical_memory", lambda: 10**4)  # a tiny machine
    assert main(["export", *map(str, paths), "-o", str(tmp_path / "a.glb")]) == 2
    err = capsys.readouterr().err
    assert "of this machine's 10.0 KB" in err and len(err.splitlines()) == 1
    assert not list(tmp_path.iterdir())
