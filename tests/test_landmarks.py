"""Landmark data (issue 13): TPS/NTS/CSV readers and writers, generalised Procrustes analysis
against closed forms and its defining property, analysis on landmark files."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from morph import (
    KendallShapes,
    distance_matrix,
    frechet_mean,
    load_landmarks,
    procrustes,
    tangent_pca,
)
from morph.errors import InvalidInputError, LandmarkFileError
from morph.io import write_landmarks_csv, write_tps

TPS = """LM=4
10 20
30 20
30 40
10 45
IMAGE=fish-a.jpg
ID=a
SCALE=0.5

LM=4
12 21
33 19
29 42
11 44
CURVES=1
POINTS=0
IMAGE=fish-b.jpg
ID=b
SCALE=0.5
"""


def test_tps_with_scale_ids_and_images(tmp_path):
    p = tmp_path / "fish.tps"
    p.write_text(TPS)
    lm = load_landmarks(p)
    assert lm.coords.shape == (2, 4, 2) and lm.dim == 2
    assert lm.ids == ("a", "b") and lm.images == ("fish-a.jpg", "fish-b.jpg")
    np.testing.assert_array_equal(lm.coords[0, 2], [15.0, 20.0])  # SCALE applied
    np.testing.assert_array_equal(lm.coords[1, 0], [6.0, 10.5])


def test_tps_3d_curves_and_missing(tmp_path):
    p = tmp_path / "a.tps"
    p.write_text("LM3=3\n1 2 3\n-4 5 6\n7 8 -9\nCURVES=1\nPOINTS=2\n1 1 1\n2 2 2\nID=s1\n"
                 "LM3=3\n1 2 3\n4 5 6\n7 8 9\nCURVES=1\nPOINTS=2\n0 1 1\n2 0 2\nID=s2\n")
    lm = load_landmarks(p)  # 3-D: negative coordinates are coordinates
    assert lm.coords.shape == (2, 5, 3) and lm.n_curve_points == 2
    with pytest.raises(LandmarkFileError, match="has curves"):
        load_landmarks(p, curves="reject")
    q = tmp_path / "missing.tps"
    q.write_text("LM=3\n1 2\n3 4\n5 6\nID=ok\nLM=3\n1 2\n-1 -1\n5 6\nID=broken\n")
    with pytest.raises(LandmarkFileError, match="specimen 'broken', landmark 2 is missing"):
        load_landmarks(q, negative_missing=True)
    assert load_landmarks(q).coords[1, 1, 0] == -1  # negatives are coordinates by default
    r = tmp_path / "na.tps"
    r.write_text("LM=3\n1 2\n3 NA\n5 6\n")
    with pytest.raises(LandmarkFileError, match=r"specimen 1, landmark 2 \(line 3\) is missing"):
        load_landmarks(r)
    s = tmp_path / "count.tps"
    s.write_text("LM=3\n1 2\n3 4\n5 6\nLM=4\n1 2\n3 4\n5 6\n7 8\nID=x\n")
    with pytest.raises(LandmarkFileError,
                       match="specimen 'x' has 4 landmarks, 1 of the 2 specimens have 3"):
        load_landmarks(s)


def test_nts(tmp_path):
    p = tmp_path / "a.nts"
    p.write_text('" two triangles\n1 2L 6 0 DIM=2\nt1 t2\n0 0 1 0 0 1\n0 0 2 0 0 1.5\n')
    lm = load_landmarks(p)
    assert lm.ids == ("t1", "t2") and lm.coords.shape == (2, 3, 2)
    np.testing.assert_array_equal(lm.coords[1, 2], [0, 1.5])
    q = tmp_path / "m.nts"
    q.write_text("1 2 6 1 -999 dim=2\n0 0 1 0 0 1\n0 0 -999 0 0 1\n")
    with pytest.raises(LandmarkFileError, match="specimen '2', landmark 2 is missing"):
        load_landmarks(q)
    r = tmp_path / "m3.nts"
    r.write_text("1 1 9 0 dim=3\n0 0 0 1 0 0 0 1 0\n")
    assert load_landmarks(r).coords.shape == (1, 3, 3)


def test_csv_wide_long_and_tsv(tmp_path):
    p = tmp_path / "w.csv"
    p.write_text("id,x1,y1,x2,y2,x3,y3\nA,0,0,1,0,0,1\nB,0,0,2,0,0,1\n")
    lm = load_landmarks(p)
    assert lm.ids == ("A", "B") and lm.coords.shape == (2, 3, 2)
    q = tmp_path / "noheader.csv"
    q.write_text("s1,0,0,0,1,0,0,0,1,0\n")  # 9 values: 3-D
    assert load_landmarks(q).coords.shape == (1, 3, 3)
    amb = tmp_path / "amb.csv"
    amb.write_text("0,0,1,0,0,1\n")  # 6 values: 2-D or 3-D
    with pytest.raises(LandmarkFileError, match="could be 2-D or 3-D"):
        load_landmarks(amb)
    assert load_landmarks(amb, dim=2).coords.shape == (1, 3, 2)
    long = tmp_path / "long.tsv"
    long.write_text("specimen\tlandmark\tx\ty\tz\n" + "".join(
        f"s{s}\t{k}\t{s + k}\t{k * k}\t{s}\n" for s in (1, 2) for k in (1, 2, 3)))
    lm = load_landmarks(long)
    assert lm.ids == ("s1", "s2") and lm.coords.shape == (2, 3, 3)
    np.testing.assert_array_equal(lm.coords[1, 2], [5, 9, 2])
    na = tmp_path / "na.csv"
    na.write_text("id,x1,y1,x2,y2,x3,y3\nA,0,0,1,NA,0,1\n")
    with pytest.raises(LandmarkFileError, match="specimen 'A', landmark 2 is missing"):
        load_landmarks(na)
    gap = tmp_path / "gap.csv"
    gap.write_text("specimen,landmark,x,y\na,1,0,0\na,2,1,0\na,3,0,1\nb,1,0,0\nb,3,1,1\n")
    with pytest.raises(LandmarkFileError, match="specimen 'b', landmark 2 is missing"):
        load_landmarks(gap)


@pytest.mark.parametrize("suffix", [".tps", ".csv", ".tsv"])
@pytest.mark.parametrize("dim", [2, 3])
def test_writers_round_trip(tmp_path, suffix, dim):
    rng = np.random.default_rng(dim)
    coords = rng.normal(size=(4, 7, dim)) * 100
    path = tmp_path / f"out{suffix}"
    write = write_tps if suffix == ".tps" else write_landmarks_csv
    write(path, coords, ids=["p", "q", "r", "s"])
    lm = load_landmarks(path, negative_missing=False)
    assert lm.ids == ("p", "q", "r", "s")
    np.testing.assert_allclose(lm.coords, coords, rtol=1e-9)


# -- GPA ----------------------------------------------------------------------------------------
def _complex(z: np.ndarray) -> np.ndarray:
    return z[..., 0] + 1j * z[..., 1]


@pytest.mark.parametrize("k", [3, 5])
def test_full_gpa_of_planar_shapes_is_the_complex_eigenvector(k):
    """Full Procrustes mean in 2-D = dominant eigenvector of sum z z^* (Kent 1994): triangles
    (k = 3) and pentagons."""
    rng = np.random.default_rng(k)
    base = rng.normal(size=(k, 2))
    xs = [Rotation.from_rotvec([0, 0, a]).as_matrix()[:2, :2] @ (base + 0.3 * rng.normal(
        size=(k, 2))).T * s for a, s in zip(rng.uniform(0, 6, 12), rng.uniform(0.5, 3, 12),
                                          strict=True)]
    xs = [x.T + rng.normal(size=2) for x in xs]
    gpa = procrustes(xs, scaling="full")
    space = KendallShapes(k, 2)
    z = _complex(space.project(np.stack(xs)))
    vals, vecs = np.linalg.eigh(z.T @ z.conj())  # sum_i z_i z_i^*
    m = vecs[:, -1]
    mean = np.c_[m.real, m.imag]
    assert space.dist(gpa.consensus, mean) < 1e-9
    assert gpa.converged


def test_partial_gpa_defining_property_and_two_shapes():
    """Each aligned configuration is its pre-shape turned optimally onto the consensus, the
    consensus is the normalised mean of them; for two shapes it is the geodesic midpoint, the
    Fréchet mean."""
    rng = np.random.default_rng(1)
    xs = rng.normal(size=(9, 8, 3))
    gpa = procrustes(xs)
    space = KendallShapes(8, 3)
    z = space.project(xs)
    for zi, ai, ri in zip(z, gpa.aligned, gpa.rotations, strict=True):
        r, _ = space.kabsch(zi, gpa.consensus)
        np.testing.assert_allclose(zi @ r, ai, atol=1e-10)
        np.testing.assert_allclose(r, ri, atol=1e-10)
    np.testing.assert_allclose(space.project(gpa.aligned.mean(axis=0)), gpa.consensus,
                               atol=1e-10)
    np.testing.assert_allclose(gpa.centroid_sizes, space.centroid_size(xs))
    np.testing.assert_allclose(gpa.distances, space.dist(gpa.consensus, z), atol=1e-12)
    # tangent coordinates: orthogonal to the consensus, and A = T + <A, M> M
    inner = space.inner(gpa.consensus, gpa.tangent, gpa.consensus)
    np.testing.assert_allclose(inner, 0, atol=1e-12)
    two = procrustes(xs[:2])
    mid = space.exp(z[0], 0.5 * space.log(z[0], z[1]))
    assert space.dist(two.consensus, mid) < 1e-9
    assert space.dist(two.consensus, frechet_mean(xs[:2]).mean) < 1e-9


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([2, 3]), st.floats(0.005, 0.08))
def test_gpa_and_frechet_mean_agree_to_third_order(seed, dim, spread):
    """Concentrated data: the GPA consensus (partial and full) is within O(ρ^3) of the Fréchet
    mean (the criteria agree to second order); invariant under similarity of the inputs."""
    rng = np.random.default_rng(seed)
    base = rng.normal(size=(7, dim))
    xs = base + spread * rng.normal(size=(10, 7, dim))
    space = KendallShapes(7, dim)
    mean = frechet_mean(xs).mean
    for scaling in ("partial", "full"):
        gpa = procrustes(xs, scaling=scaling)
        rho = gpa.distances.max()
        assert space.dist(gpa.consensus, mean) <= 0.5 * rho**3 + 1e-10
    rot = (Rotation.random(random_state=seed).as_matrix() if dim == 3
           else Rotation.from_rotvec([0, 0, 1.0]).as_matrix()[:2, :2])
    moved = procrustes(xs @ rot.T * 3.0 + 1.0)
    assert space.dist(moved.consensus, procrustes(xs).consensus) < 1e-9
    np.testing.assert_allclose(moved.centroid_sizes, 3.0 * procrustes(xs).centroid_sizes)


def test_analysis_accepts_landmark_files(tmp_path):
    """distance_matrix, frechet_mean, tangent_pca and procrustes read TPS/CSV files (every
    specimen of each), and the distances equal an independent Kendall distance (2-D: the
    complex formula ρ = arccos |<z_1, z_2>|)."""
    rng = np.random.default_rng(3)
    coords = rng.uniform(10, 200, size=(5, 6, 2))  # positive: tpsDig reads negatives as missing
    write_tps(tmp_path / "a.tps", coords[:3])
    write_landmarks_csv(tmp_path / "b.csv", coords[3:])
    files = [tmp_path / "a.tps", tmp_path / "b.csv"]
    d = distance_matrix(files)
    z = _complex(KendallShapes(6, 2).project(coords))
    expected = np.arccos(np.clip(np.abs(z.conj() @ z.T), 0, 1))
    np.testing.assert_allclose(d, expected, atol=1e-7)
    assert frechet_mean(files).mean.shape == (6, 2)
    assert tangent_pca(files).scores.shape[0] == 5
    np.testing.assert_allclose(procrustes(files).centroid_sizes,
                               KendallShapes(6, 2).centroid_size(coords))
    with pytest.raises(InvalidInputError, match="nope.ply: landmark files and meshes cannot"):
        distance_matrix([tmp_path / "a.tps", tmp_path / "nope.ply"])


# -- landmark morphs ----------------------------------------------------------------------------
def _specimens(n=5, k=8, dim=2, seed=0):
    rng = np.random.default_rng(seed)
    base = rng.uniform(20, 80, size=(k, dim))
    out = []
    for j in range(n):
        x = base + rng.normal(0, 4, size=(k, dim))
        if dim == 2:
            a = 0.4 * j
            x = x @ np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])
        out.append(x * (1 + 0.1 * j) + 200 + 10 * j)  # positive: tpsDig's convention
    return np.stack(out)


@pytest.mark.parametrize("dim", [2, 3])
def test_landmark_morph_interpolates_and_is_c1(dim):
    from morph.morphs.landmark import LandmarkMorph

    xs = _specimens(dim=dim)
    m = LandmarkMorph(xs)
    space = KendallShapes(8, dim)
    # the data: every configuration's shape and size at its time
    np.testing.assert_allclose(space.dist(space.project(m.frames(m.times)), space.project(xs)),
                               0, atol=1e-7)
    np.testing.assert_allclose(space.centroid_size(m.frames(m.times)),
                               space.centroid_size(xs - xs.mean(axis=1, keepdims=True)),
                               rtol=1e-10)
    h = 1e-6
    for t in m.times[1:-1]:  # one-sided velocities agree at the junctions
        left = (m.frame(t) - m.frame(t - h)) / h
        right = (m.frame(t + h) - m.frame(t)) / h
        assert np.abs(left - right).max() < 1e-3 * np.abs(left).max()


def test_3d_landmark_morph_equals_the_mesh_morph_of_the_points():
    """An independent oracle: MeshMorph (full arrays, its own gauge and pose) of the same points
    with uniform weights gives the same shapes along the curve."""
    from morph import MeshMorph
    from morph.morphs.landmark import LandmarkMorph

    xs = _specimens(dim=3, k=10)
    faces = np.array([[0, i, i + 1] for i in range(1, 9)])  # a fan over every point
    mm = MeshMorph(list(xs), faces, weights="uniform", pose="fixed", space="kendall")
    lm = LandmarkMorph(xs)
    ts = np.linspace(0, 4, 23)
    space = KendallShapes(10, 3)
    np.testing.assert_allclose(
        space.dist(space.project(lm.frames(ts)), space.project(mm.shapes(ts))), 0, atol=1e-8)


def test_2d_shapes_keep_their_handedness():
    """In 2-D a reflection is not a rotation: a configuration and its mirror image are far apart
    in 2-D Kendall space (they would be equal in 3-D)."""
    from morph.morphs.landmark import LandmarkMorph

    x = _specimens(n=1, k=5)[0]
    mirror = x * [-1, 1]
    m = LandmarkMorph(np.stack([x, mirror]))
    assert KendallShapes(5, 2).dist(*KendallShapes(5, 2).project(m.keyframes)) > 0.1


def test_animate_and_modes_on_a_tps_file(tmp_path, capsys):
    import imageio.v3 as iio

    from morph.cli import main

    tps = tmp_path / "s.tps"
    write_tps(tps, _specimens())
    links = tmp_path / "links.txt"
    links.write_text("# outline\n" + "".join(f"{i} {i % 8 + 1}\n" for i in range(1, 9)))
    out = tmp_path / "s.gif"
    assert main(["animate", str(tps), "-o", str(out), "--frames", "12", "--size", "160x120",
                 "--links", str(links), "--compare", "linear", "-q"]) == 0
    frames = iio.imread(out, index=None)
    assert frames.shape[:3] == (12, 120, 160)
    assert np.ptp(frames[0].astype(int)) > 50  # something is drawn
    assert not np.array_equal(frames[0], frames[6])  # and it moves
    assert main(["modes", str(tps), "-o", str(tmp_path / "m.gif"), "--frames", "6",
                 "--size", "160x120", "--links", str(links), "-q"]) == 0
    bad = tmp_path / "bad.txt"
    bad.write_text("1 99\n")
    assert main(["animate", str(tps), "-o", str(tmp_path / "x.gif"), "--links", str(bad)]) == 2
    assert "landmark 99 out of 1..8" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()


def test_info_json_and_csv(tmp_path, capsys):
    import csv
    import io
    import json

    from morph.cli import main

    tps = tmp_path / "s.tps"
    write_tps(tps, _specimens(), ids=list("abcde"))
    assert main(["info", str(tps), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["shapes"] == list("abcde") and doc["kind"] == "landmarks"
    np.testing.assert_allclose(doc["distances"], distance_matrix([tps]), atol=1e-11)
    assert main(["info", str(tps), "--csv"]) == 0
    rows = list(csv.reader(io.StringIO(capsys.readouterr().out)))
    assert rows[0] == ["shape", *"abcde", "distance_to_mean", "centroid_size"]
    np.testing.assert_allclose(np.array([r[1:6] for r in rows[1:]], float),
                               distance_matrix([tps]), atol=1e-10)


# -- plots --------------------------------------------------------------------------------------
def test_classical_mds_recovers_planar_points():
    from morph.render import classical_mds

    rng = np.random.default_rng(0)
    p = rng.normal(size=(7, 2))
    d = np.linalg.norm(p[:, None] - p[None], axis=-1)
    xy, lam = classical_mds(d)
    np.testing.assert_allclose(np.linalg.norm(xy[:, None] - xy[None], axis=-1), d, atol=1e-10)
    assert np.all(np.abs(lam[2:]) < 1e-10)


@pytest.mark.parametrize("kind", ["distances", "mds", "pca", "scree", "modes"])
def test_plots_are_written_and_not_blank(tmp_path, kind):
    from PIL import Image

    from morph.cli import main

    tps = tmp_path / "s.tps"
    write_tps(tps, _specimens(n=6))
    out = tmp_path / f"{kind}.png"
    extra = ["--curve"] if kind == "pca" else []
    assert main(["plot", kind, str(tps), "-o", str(out), *extra]) == 0
    img = np.asarray(Image.open(out).convert("L"), dtype=float)
    assert img.shape[0] > 300 and img.std() > 5  # drawn on, not a blank page
    assert (img < 100).mean() > 0.002  # dark ink: labels, points, lines


def test_plot_vector_formats_mesh_modes_and_errors(tmp_path, capsys):
    from morph.cli import main
    from morph.io.examples import example_keyframes

    limb = [str(p) for p in example_keyframes("limb")]
    for suffix in (".svg", ".pdf"):
        out = tmp_path / f"d{suffix}"
        assert main(["plot", "distances", *limb, "-o", str(out)]) == 0
        head = out.read_bytes()[:5]
        assert head == (b"%PDF-" if suffix == ".pdf" else b"<?xml")
    assert main(["plot", "modes", *limb, "-o", str(tmp_path / "m.png"), "--modes", "2"]) == 0
    capsys.readouterr()
    assert main(["plot", "pca", *limb, "-o", str(tmp_path / "p.jpg")]) == 2
    assert "must end in .png, .svg, .pdf" in capsys.readouterr().err
    assert main(["plot", "pca", *limb[:2], "-o", str(tmp_path / "p.png")]) == 2
    assert "at least 3 shapes" in capsys.readouterr().err
    assert main(["plot", "pca", *limb, "-o", str(tmp_path / "p.png"), "--components",
                 "1,5"]) == 2
    assert "1..4" in capsys.readouterr().err  # 5 shapes: 4 components carry variance
    assert not (tmp_path / "p.png").exists() and not (tmp_path / "p.jpg").exists()


def test_tangent_pca_keeps_at_most_n_minus_1_modes():
    rng = np.random.default_rng(0)
    pca = tangent_pca(rng.normal(size=(4, 9, 3)))
    assert len(pca.components) == 3


def test_bundled_fish_morph_exports_and_reads_back(tmp_path, capsys):
    """The bundled 2-D set (the paper's kind of example, from a file): the morph's
    configurations written as TPS and CSV read back as the same frames."""
    from morph import example_landmarks
    from morph.cli import main
    from morph.io.landmarks import load_links
    from morph.morphs.landmark import LandmarkMorph

    tps, links = example_landmarks("fish")
    lm = load_landmarks(tps)
    assert lm.coords.shape == (5, 20, 2)
    assert load_links(links, 20).shape == (20, 2)
    m = LandmarkMorph(lm)
    frames = m.frames(m.sample_times(15))
    for suffix in (".tps", ".csv"):
        out = tmp_path / f"f{suffix}"
        assert main(["export", str(tps), "-o", str(out), "--frames", "15"]) == 0
        np.testing.assert_allclose(load_landmarks(out).coords, frames, rtol=1e-9)
    assert main(["export", str(tps), "-o", str(tmp_path / "f.glb")]) == 2
    assert "written as .tps, .csv or .tsv" in capsys.readouterr().err


def test_pair_functions_take_single_specimen_files(tmp_path):
    from morph import align, shape_distance

    c = _specimens()
    write_tps(tmp_path / "one.tps", c[:1])
    write_tps(tmp_path / "two.tps", c[1:2])
    write_tps(tmp_path / "all.tps", c)
    space = KendallShapes(8, 2)
    assert shape_distance(tmp_path / "one.tps", tmp_path / "two.tps") == pytest.approx(
        float(space.dist(*space.project(c[:2]))), abs=1e-9)
    moved, _ = align(tmp_path / "one.tps", tmp_path / "two.tps")
    assert moved.shape == (8, 2)
    with pytest.raises(InvalidInputError, match="hold 6 specimens"):
        shape_distance(tmp_path / "all.tps", tmp_path / "two.tps")


CORRUPT = {
    "a.tps": b"LM=abc\n1 2\n", "b.tps": b"LM=3\n1 2\n", "c.tps": bytes(range(256)),
    "d.nts": b"1 3L 6\n", "e.nts": b"1 2 6 0 dim=2\na b\n1 2 3\n",
    "f.csv": b"x1,y1,x2,y2,x3,y3\n1,2,3\n", "g.csv": b"specimen,landmark,x,y\na,one,1,2\n",
    "h.csv": b"", "i.tps": b"LM=3\n1 2\n3 4\n5 6\nSCALE=abc\n", "j.tps": b"LM=-3\n",
    "k.nts": b"1 2 6 0 dim=4\n1 2 3 4 5 6\n1 2 3 4 5 6\n", "l.csv": b"id,x1,y1\nA,1,2\n",
    "m.nts": b"\xff\xfe\x00garbage", "n.tps": b"LM3=3\n1 2\n3 4\n5 6\n",
    "o.glb": bytes(range(255, -1, -1)), "p.glb": b"glTF\x02\x00\x00\x00\xff\x00\x00\x00",
    "q.gltf": b'{"meshes":[{"primitives":[{"attributes":{"POSITION":5},"targets":[{}]}]}]}',
}


@pytest.mark.parametrize("name", sorted(CORRUPT))
def test_corrupt_landmark_and_gltf_files_give_one_line(tmp_path, capsys, name):
    from morph.cli import main

    path = tmp_path / name
    path.write_bytes(CORRUPT[name])
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err and name in err


def test_procrustes_command_writes_aligned_coordinates_that_read_back(tmp_path, capsys):
    """Aligned coordinates are centred (negatives everywhere): written as TPS they read back as
    coordinates, not as missing landmarks; equal to procrustes() of the file."""
    from morph import example_landmarks
    from morph.cli import main

    tps = example_landmarks("fish")[0]
    for suffix, extra in ((".tps", []), (".csv", ["--scaling", "full", "--tangent"])):
        out = tmp_path / f"a{suffix}"
        assert main(["procrustes", str(tps), "-o", str(out), *extra]) == 0
        back = load_landmarks(out)
        gpa = procrustes([tps], scaling="full" if extra else "partial")
        expected = gpa.tangent + gpa.consensus if extra else gpa.aligned
        np.testing.assert_allclose(back.coords, expected, atol=1e-9)
        assert back.ids == load_landmarks(tps).ids
    assert "converged" in capsys.readouterr().out
    assert main(["procrustes", str(tps), "-o", str(tmp_path / "a.png")]) == 2


def test_info_takes_uniform_weights_for_landmarks_and_refuses_areas(tmp_path, capsys):
    from morph import example_landmarks
    from morph.cli import main

    tps = example_landmarks("fish")[0]
    assert main(["info", str(tps), "--weights", "uniform", "--csv"]) == 0
    uniform = capsys.readouterr().out
    assert main(["info", str(tps), "--csv"]) == 0
    assert capsys.readouterr().out == uniform  # what landmarks use anyway
    assert main(["info", str(tps), "--weights", "area"]) == 2
    assert "landmarks have no areas" in capsys.readouterr().err


@pytest.mark.parametrize("command", [
    ["info"], ["procrustes", "-o", "{out}.tps"], ["plot", "pca", "-o", "{out}.png"],
    ["export", "-o", "{out}.tps", "--frames", "4"], ["test", "--by-file", "--permutations", "9"]])
def test_reader_options_reach_every_command(tmp_path, command, capsys):
    """--negative-missing (and the reader's other options) on every command that reads
    landmark files: by default negatives are coordinates; with the option, a one-line error
    naming the specimen and landmark, exit 2, nothing written."""
    from morph.cli import main

    rng = np.random.default_rng(1)
    coords = rng.normal(size=(6, 5, 2)) + [3.0, 3.0]
    coords[2, 1] = [-1.0, 2.0]  # one negative coordinate
    a, b = tmp_path / "a.tps", tmp_path / "b.tps"
    write_tps(a, coords, [f"s{i}" for i in range(6)])
    write_tps(b, coords + 0.01 * rng.normal(size=coords.shape), [f"t{i}" for i in range(6)])
    cmd = [c.format(out=tmp_path / "out") for c in command]
    files = [str(a), str(b)] if command[0] == "test" else [str(a)]
    args = cmd[:2] + files + cmd[2:] if command[0] == "plot" else cmd[:1] + files + cmd[1:]
    assert main(args) == 0
    for out in tmp_path.glob("out*"):
        out.unlink()
    capsys.readouterr()
    assert main([*args, "--negative-missing"]) == 2
    err = capsys.readouterr().err.strip()
    assert "s2" in err and "landmark 2" in err and len(err.splitlines()) == 1
    assert not list(tmp_path.glob("out*"))


def test_landmarks_read_with_options_go_wherever_paths_go(tmp_path):
    """A Landmarks object (a file read with any reader option) is accepted by the analysis
    functions like the path itself."""
    from morph import distance_matrix, load_landmarks, procrustes

    coords = np.random.default_rng(2).normal(size=(4, 5, 3))
    path = tmp_path / "x.csv"
    write_landmarks_csv(path, coords, ["a", "b", "c", "d"])
    lm = load_landmarks(path, dim=3)
    np.testing.assert_allclose(distance_matrix(lm), distance_matrix([path]), atol=1e-15)
    np.testing.assert_allclose(procrustes([lm]).consensus, procrustes(coords).consensus,
                               atol=1e-15)


def test_group_plots_colour_by_group_with_legend_outlines_and_equal_aspect(tmp_path):
    """plot_pca / plot_mds with groups: one colour per group, a legend naming each with its
    count, hulls or ellipses, labels optional; the PCA plot has equal scales on both axes."""
    import matplotlib
    from imageio.v3 import imread

    from morph.cli import main
    from morph.render import plot_mds, plot_pca

    rng = np.random.default_rng(3)
    base = rng.normal(size=(6, 2))
    coords = np.concatenate([base + [[0.3 * g, 0]] * (np.arange(6) == 0)[:, None]
                             + 0.03 * rng.normal(size=(8, 6, 2)) for g in range(3)])
    groups = ["a"] * 8 + ["b"] * 8 + ["c"] * 8
    for plot in (plot_pca, plot_mds):
        for outline in ("none", "hull", "ellipse"):
            fig = plot(list(coords), groups=groups, outline=outline, show_labels=False)
            ax = fig.axes[0]
            assert [t.get_text() for t in ax.get_legend().get_texts()] == [
                "a (8)", "b (8)", "c (8)"]
            assert len(ax.texts) == 0  # no labels
            colours = {tuple(c.get_facecolor()[0]) for c in ax.collections
                       if len(c.get_offsets()) == 8}
            assert len(colours) == 3
            if outline != "none":
                assert len(ax.lines) >= 3
            assert ax.get_aspect() == 1.0
    labelled = plot_pca(list(coords), groups=groups)
    assert len(labelled.axes[0].texts) == 24
    write_tps(tmp_path / "x.tps", coords, [f"s{i}" for i in range(24)])
    (tmp_path / "g.csv").write_text("".join(f"s{i},{g}\n" for i, g in enumerate(groups)))
    out = tmp_path / "pca.png"
    assert main(["plot", "pca", str(tmp_path / "x.tps"), "--groups", str(tmp_path / "g.csv"),
                 "--outline", "hull", "-o", str(out)]) == 0
    img = imread(out)[..., :3].reshape(-1, 3).astype(int)
    tab10 = (np.array([matplotlib.colormaps["tab10"](i)[:3] for i in range(3)]) * 255).round()
    for colour in tab10:  # every group's colour is drawn
        assert (np.abs(img - colour).sum(axis=1) < 6).sum() > 50
    assert main(["plot", "scree", str(tmp_path / "x.tps"), "--groups", str(tmp_path / "g.csv"),
                 "-o", str(tmp_path / "s.png")]) == 2
