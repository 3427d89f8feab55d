"""Keyframe loading: vertex order kept, shared connectivity checked, every failure named."""

import numpy as np
import pytest
import trimesh
from conftest import bundled_paths, pose_paths, small_tube

from morph import MeshMorph, load_keyframes
from morph.errors import KeyframeError
from morph.io.meshes import write_mesh


@pytest.fixture
def tube_files(tmp_path):
    v, f = small_tube()
    paths = []
    for j in range(3):
        p = tmp_path / f"tube-{j}.obj"
        write_mesh(p, v * (1 + 0.1 * j) + j, f)
        paths.append(p)
    return paths, v, f


def test_vertex_order_is_kept(tube_files):
    paths, v, f = tube_files
    verts, faces = load_keyframes(paths)
    np.testing.assert_allclose(verts[0], v, atol=1e-9)
    np.testing.assert_array_equal(faces, f)
    assert verts[0].dtype == np.float64 and faces.dtype == np.int64


def test_formats_round_trip(tmp_path):
    v, f = small_tube()
    for suffix in ("ply", "obj", "off"):
        p = tmp_path / f"a.{suffix}"
        trimesh.Trimesh(v, f, process=False).export(p)
        verts, faces = load_keyframes([p, p])
        np.testing.assert_allclose(verts[0], v, atol=1e-7)
        np.testing.assert_array_equal(faces, f)


def test_unused_vertices_are_not_dropped(tmp_path):
    v, f = small_tube()
    v = np.vstack([v, [[5.0, 5.0, 5.0]]])  # a vertex no face uses
    p = tmp_path / "extra.obj"
    write_mesh(p, v, f)
    verts, _ = load_keyframes([p, p])
    assert len(verts[0]) == len(v)


def test_vertex_count_mismatch_names_the_file(tmp_path, tube_files):
    paths, v, f = tube_files
    bad = tmp_path / "wolf-3.obj"
    write_mesh(bad, np.vstack([v, [[9.0, 9.0, 9.0]]]), f)
    expected = rf"wolf-3.obj: {len(v) + 1} vertices, expected {len(v)}"
    with pytest.raises(KeyframeError, match=expected):
        load_keyframes([paths[0], bad])


def test_different_faces_name_the_first_one(tmp_path, tube_files):
    paths, v, f = tube_files
    g = f.copy()
    g[17] = g[17][[1, 0, 2]]
    bad = tmp_path / "other.obj"
    write_mesh(bad, v, g)
    expected = "other.obj: faces differ from the first keyframe at face 17"
    with pytest.raises(KeyframeError, match=expected):
        load_keyframes([paths[0], bad])
    h = tmp_path / "fewer.obj"
    write_mesh(h, v, f[:-2])
    with pytest.raises(KeyframeError, match="fewer.obj: .* faces, expected"):
        load_keyframes([paths[0], h])


def test_bad_coordinates_and_degenerate_keyframes(tube_files):
    paths, v, f = tube_files
    nan = v.copy()
    nan[5, 1] = np.nan
    with pytest.raises(KeyframeError, match="keyframe 1: vertex 5 has a NaN"):
        load_keyframes([v, nan], f)
    with pytest.raises(KeyframeError, match="keyframe 1: degenerate.*equal"):
        load_keyframes([v, np.ones_like(v)], f)
    line = np.outer(np.linspace(0, 1, len(v)), [1.0, 2.0, 3.0])
    with pytest.raises(KeyframeError, match="keyframe 0: degenerate.*one line"):
        load_keyframes([line, v], f)


def test_missing_unreadable_and_too_few(tmp_path, tube_files):
    paths, v, f = tube_files
    with pytest.raises(KeyframeError, match="nope.obj: no such file"):
        load_keyframes([paths[0], tmp_path / "nope.obj"])
    junk = tmp_path / "junk.ply"
    junk.write_bytes(b"this is not a ply file\x00\x01")
    with pytest.raises(KeyframeError, match="junk.ply: "):
        load_keyframes([paths[0], junk])
    stl = tmp_path / "soup.stl"
    stl.write_text("solid x\nendsolid x\n")
    with pytest.raises(KeyframeError, match="soup.stl: unsupported format"):
        load_keyframes([paths[0], stl])
    with pytest.raises(KeyframeError, match="at least two keyframes"):
        load_keyframes([paths[0]])
    # A pattern the shell did not match arrives as one missing path: named as such.
    with pytest.raises(KeyframeError, match=r"frames/\*\.obj: no such file \(and at least "
                                            "two keyframes"):
        load_keyframes([str(tmp_path / "frames/*.obj")])
    with pytest.raises(KeyframeError, match="`faces` is required"):
        load_keyframes([v, v])
    with pytest.raises(KeyframeError, match="at least two keyframes"):
        MeshMorph([v], f)


def test_bundled_example_sets_share_connectivity():
    for name in ("tube", "starfish"):
        paths = bundled_paths(name)
        assert len(paths) >= 3
        verts, faces = load_keyframes(paths)
        assert 2000 <= len(verts[0]) <= 10000


@pytest.mark.parametrize("name", ["cylinder", "cube", "cheburashka", "wolf", "cow"])
def test_shared_pose_sets_load(name):
    verts, faces = load_keyframes(pose_paths(name))
    assert len(verts) >= 4 and faces.shape[1] == 3
