"""MeshMorph: keyframes reproduced, C1 vertex trajectories, equivariance, geodesics, pose."""

import numpy as np
import pytest
from conftest import BUNDLED_SETS, bundled_paths, pose_paths, small_tube
from scipy.spatial.transform import Rotation

from morph import KendallShapes, MeshMorph, VertexBlend, export_morph, morph_between
from morph.errors import InvalidInputError, KeyframeError
from morph.io import load_keyframes

SHAPE_METHODS = ["optimal", "alpha", "geodesic"]
ALL_METHODS = SHAPE_METHODS + ["linear", "vertex-spline"]


def rel_rms(a, b):
    return np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean((b - b.mean(axis=0)) ** 2))


def velocity_jump(morph, t, eps=1e-4):
    """Relative jump of the one-sided vertex velocities at t (second-order one-sided FD)."""
    x = morph.frames([t - 2 * eps, t - eps, t, t + eps, t + 2 * eps])
    right = (-3 * x[2] + 4 * x[3] - x[4]) / (2 * eps)
    left = (3 * x[2] - 4 * x[1] + x[0]) / (2 * eps)
    return np.linalg.norm(right - left) / max(np.linalg.norm(right), np.linalg.norm(left))


def _sets(request_name):
    if request_name == "generated":
        return None
    if request_name in BUNDLED_SETS:
        return bundled_paths(request_name)
    return pose_paths(request_name)


SETS = ["generated", "tube", "starfish", "cylinder", "cube", "cheburashka", "wolf", "cow"]


_LOADED: dict[str, tuple] = {}


def _load_set(name: str, generated):
    """Each set loaded once per session (a few of them are large), reused by every test."""
    if name not in _LOADED:
        paths = _sets(name)
        _LOADED[name] = generated if paths is None else load_keyframes(paths)
    return _LOADED[name]


@pytest.fixture(params=SETS)
def keyframe_set(request, generated):
    return _load_set(request.param, generated)


def _nonuniform(k, closed):
    return np.cumsum(np.r_[0.0, np.linspace(0.6, 1.7, k - 1 + closed)])


@pytest.mark.parametrize("method", ALL_METHODS)
@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_keyframes_are_reproduced(keyframe_set, method, closed):
    keys, faces = keyframe_set
    times = _nonuniform(len(keys), closed)
    m = morph_between(keys, faces, times=times, method=method, closed=closed)
    for i, t in enumerate(times):
        assert rel_rms(m.frame(t), keys[i % len(keys)]) <= 1e-9


#: C1 on every set with both cubic methods and timings; the large pose sets with one of each.
C1_CASES = [(name, method, timing) for name in SETS for method in ("optimal", "alpha")
            for timing in ("uniform", "nonuniform")
            if name not in ("cheburashka", "wolf", "cow")
            or (method, timing) in (("optimal", "nonuniform"), ("alpha", "uniform"))]


@pytest.mark.parametrize(("set_name", "method", "timing"), C1_CASES,
                         ids=["-".join(c) for c in C1_CASES])
@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_vertex_trajectories_are_c1(set_name, method, closed, timing, generated):
    keys, faces = _load_set(set_name, generated)
    times = _nonuniform(len(keys), closed) if timing == "nonuniform" else None
    m = morph_between(keys, faces, times=times, method=method, closed=closed)
    knots = m.times if closed else m.times[1:-1]
    for t in knots:
        assert velocity_jump(m, t) <= 1e-5, t


@pytest.mark.parametrize("method", SHAPE_METHODS)
@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_frames_equal_the_full_array_oracle(generated, method, closed):
    """frames() (each segment's frames one GEMM on its local span) equals the straightforward
    evaluation on full vertex arrays, in float64 and float32, for sorted times, shuffled
    times (runs of one frame per segment), the knots, and one frame at a time."""
    m = MeshMorph(*generated, method=method, closed=closed, space="kendall")
    rng = np.random.default_rng(3)
    ts = np.concatenate([m.times, np.linspace(m.times[0], m.times[-1], 61)])
    shuffled = rng.permutation(ts)
    reference = m.reference_frames(ts)
    scale = np.abs(reference).max()
    np.testing.assert_allclose(m.frames(ts), reference, atol=1e-12 * scale, rtol=0)
    order = np.argsort(shuffled)
    np.testing.assert_allclose(m.frames(shuffled)[order], m.frames(np.sort(shuffled)),
                               atol=1e-13 * scale, rtol=0)
    f32 = m.frames(ts, dtype=np.float32)
    assert f32.dtype == np.float32
    np.testing.assert_allclose(f32, reference, atol=1e-5 * scale, rtol=0)
    np.testing.assert_allclose(m.frame(ts[7]), reference[7], atol=1e-12 * scale, rtol=0)
    np.testing.assert_allclose(list(m.iter_frames(ts, chunk=5)), reference,
                               atol=1e-12 * scale, rtol=0)


def test_frames_are_a_view_that_behaves_as_an_array(generated):
    """The (F, N, 3) frames are a strided view of one (3F, N) product: indexing, copying and
    writing behave as for any array, and a frame is the same as its contiguous copy."""
    m = MeshMorph(*generated)
    fr = m.frames(m.sample_times(9))
    assert fr.shape == (9, m.n_vertices, 3)
    dense = np.ascontiguousarray(fr)
    np.testing.assert_array_equal(dense, fr)
    np.testing.assert_allclose(fr[4], m.frame(m.sample_times(9)[4]), atol=1e-14, rtol=1e-13)
    fr[0] += 1.0  # writable, and only that frame changes
    np.testing.assert_array_equal(fr[1:], dense[1:])


def test_linear_baseline_is_not_c1(generated):
    m = VertexBlend(*generated, method="linear")
    assert velocity_jump(m, 1.0) > 1e-2


#: The large shared pose sets run the reference comparison with one cubic and one geodesic
#: shape method and one blend: the evaluation path does not depend on the method otherwise.
LARGE_SETS = ("cheburashka", "wolf", "cow")
FAST_PATH_CASES = [(name, method) for name in SETS for method in ALL_METHODS
                   if name not in LARGE_SETS or method in ("optimal", "geodesic", "linear")]


@pytest.mark.parametrize(("set_name", "method"), FAST_PATH_CASES,
                         ids=[f"{n}-{m}" for n, m in FAST_PATH_CASES])
@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_fast_path_equals_reference(set_name, method, closed, generated):
    keys, faces = _load_set(set_name, generated)
    m = morph_between(keys, faces, method=method, closed=closed, space="kendall")
    ts = np.linspace(m.times[0], m.times[-1], 23)
    ref = m.reference_frames(ts)
    scale = np.abs(ref).max()
    np.testing.assert_allclose(m.frames(ts), ref, atol=1e-10 * scale, rtol=0)
    lazy = np.stack(list(m.iter_frames(ts, chunk=5)))
    # chunks are separate matrix products: equal up to BLAS rounding
    np.testing.assert_allclose(lazy, m.frames(ts), atol=1e-13 * scale, rtol=0)


def _similarity(seed):
    rng = np.random.default_rng(seed)
    return Rotation.random(random_state=rng).as_matrix(), rng.uniform(0.2, 5.0), rng.normal(size=3)


@pytest.mark.parametrize("method", SHAPE_METHODS + ["linear", "vertex-spline"])
@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_similarity_equivariance(generated, method, closed):
    keys, faces = generated
    r, s, b = _similarity(1)
    m1 = morph_between(keys, faces, method=method, closed=closed)
    m2 = morph_between([s * k @ r + b for k in keys], faces, method=method, closed=closed)
    ts = np.linspace(m1.times[0], m1.times[-1], 17)
    f1, f2 = m1.frames(ts), m2.frames(ts)
    scale = np.abs(f2).max()
    np.testing.assert_allclose(f2, s * f1 @ r + b, atol=1e-9 * scale, rtol=0)


@pytest.mark.parametrize("method", SHAPE_METHODS)
def test_fixed_pose_shapes_ignore_rigid_motions(generated, method):
    keys, faces = generated
    moved = []
    for j, k in enumerate(keys):
        r, _, b = _similarity(10 + j)
        moved.append(k @ r + 5 * b)
    m1 = MeshMorph(keys, faces, method=method, pose="fixed", space="kendall")
    m2 = MeshMorph(moved, faces, method=method, pose="fixed", space="kendall")
    space = KendallShapes(len(keys[0]), weights=m1.weights)
    ts = np.linspace(0, 3, 19)
    f1, f2 = m1.frames(ts), m2.frames(ts)
    assert np.max(space.dist(space.project(f1), space.project(f2))) <= 1e-9
    # every frame in the first keyframe's place: its centroid and orientation
    np.testing.assert_allclose(space.centroid(f2), np.broadcast_to(space.centroid(moved[0]),
                                                                   (19, 3)), atol=1e-12)
    z = space.project(f2)
    for zi in z[::6]:
        r, _ = space.kabsch(zi, space.project(moved[0]))
        assert Rotation.from_matrix(r).magnitude() < 1.0  # not flipped away from keyframe 0


@pytest.mark.parametrize("method", SHAPE_METHODS)
@pytest.mark.parametrize("pose", ["interpolate", "fixed"])
def test_two_keyframes_follow_the_shape_geodesic(generated, method, pose):
    keys, faces = generated
    m = MeshMorph([keys[0], keys[3]], faces, method=method, pose=pose, space="kendall")
    space = KendallShapes(len(keys[0]), weights=m.weights)
    k0, k1 = space.project(keys[0]), space.project(keys[3])
    d = space.dist(k0, k1)
    ts = np.linspace(0, 1, 21)
    np.testing.assert_allclose(space.dist(space.project(m.frames(ts)), k0), ts * d, atol=1e-8)


def _weighted_rms_radius(frames, w):
    c = np.einsum("n,fnd->fd", w, frames) / w.sum()
    return np.sqrt(np.einsum("n,fnd->f", w, (frames - c[:, None]) ** 2) / w.sum())


def test_half_turn_keeps_size_while_linear_collapses(generated):
    keys, faces = generated
    k0 = keys[0]
    # a half-turn about an axis across the tube: a linear blend squashes it onto that axis
    k1 = Rotation.from_rotvec([np.pi, 0, 0]).apply(keys[1] - keys[1].mean(0)) + [0.5, 0, 0]
    ts = np.linspace(0, 1, 41)
    m = MeshMorph([k0, k1], faces, space="kendall")
    lin = VertexBlend([k0, k1], faces, method="linear")
    radii = _weighted_rms_radius(np.stack([k0, k1]), m.weights)
    r_morph = _weighted_rms_radius(m.frames(ts), m.weights)
    assert np.all(r_morph >= radii.min() * (1 - 1e-9))
    assert np.all(r_morph <= radii.max() * (1 + 1e-9))
    r_lin = _weighted_rms_radius(lin.frames(ts), m.weights)
    assert r_lin.min() < 0.6 * radii.min()  # the linear blend collapses half-way


def test_exact_half_turn_is_a_clear_error(generated):
    keys, faces = generated
    k1 = Rotation.from_rotvec([np.pi, 0, 0]).apply(keys[1])  # keys[1] has no symmetry
    with pytest.raises(KeyframeError, match="half-turn"):
        MeshMorph([keys[1], k1], faces)
    # with pose="fixed" the orientation is not interpolated: fine
    MeshMorph([keys[1], k1], faces, pose="fixed")


def test_large_turns_do_not_flip_or_shrink():
    """The starfish turns by ~110 degrees between keyframes: sizes stay in range throughout."""
    m = MeshMorph.from_files(bundled_paths("starfish"))
    frames = m.frames(m.sample_times(200))
    r = _weighted_rms_radius(frames, m.weights)
    assert r.min() > 0.95 * m.sizes.min() and r.max() < 1.05 * m.sizes.max()
    lin = VertexBlend.from_files(bundled_paths("starfish"), method="linear")
    assert _weighted_rms_radius(lin.frames(m.sample_times(200)), m.weights).min() < 0.9 * r.min()


def test_weights_options(generated):
    keys, faces = generated
    area = MeshMorph(keys, faces).weights
    uniform = MeshMorph(keys, faces, weights="uniform").weights
    assert abs(area.sum() - 1) < 1e-12 and np.all(area > 0)
    np.testing.assert_allclose(uniform, 1 / len(keys[0]))
    custom = MeshMorph(keys, faces, weights=np.arange(1.0, len(keys[0]) + 1)).weights
    assert custom[-1] > custom[0]
    # area weights do not depend on the keyframes' sizes
    scaled = MeshMorph([k * (j + 1) for j, k in enumerate(keys)], faces).weights
    np.testing.assert_allclose(scaled, area, rtol=1e-12)
    with pytest.raises(InvalidInputError, match="weights"):
        MeshMorph(keys, faces, weights="volume")
    with pytest.raises(InvalidInputError, match="weights"):
        MeshMorph(keys, faces, weights=np.ones(3))


def test_options_are_checked(generated):
    keys, faces = generated
    with pytest.raises(InvalidInputError, match="method"):
        MeshMorph(keys, faces, method="cubic")
    with pytest.raises(InvalidInputError, match="pose"):
        MeshMorph(keys, faces, pose="free")
    with pytest.raises(InvalidInputError, match="strictly increasing"):
        MeshMorph(keys, faces, times=[0, 1, 1, 2])
    with pytest.raises(InvalidInputError, match=r"\[0, 3\]"):
        MeshMorph(keys, faces).frame(4.0)


def test_closed_morph_is_periodic(generated):
    m = MeshMorph(*generated, closed=True)
    assert len(m.times) == 5
    np.testing.assert_allclose(m.frame(4.0), m.frame(0.0), atol=1e-12)
    assert len(m.sample_times(10)) == 10 and m.sample_times(10)[-1] < 4.0


def test_float32_and_mesh_objects_are_accepted(generated):
    import pyvista as pv
    import trimesh

    keys, faces = generated
    ref = MeshMorph(keys, faces).frames([0.5, 1.5])
    m32 = MeshMorph([k.astype(np.float32) for k in keys], faces.astype(np.int32))
    np.testing.assert_allclose(m32.frames([0.5, 1.5]), ref, atol=1e-5)
    tm = [trimesh.Trimesh(k, faces, process=False) for k in keys]
    np.testing.assert_allclose(MeshMorph(tm).frames([0.5, 1.5]), ref, atol=1e-12)
    pvm = [pv.PolyData(k, np.c_[np.full(len(faces), 3), faces].ravel()) for k in keys]
    np.testing.assert_allclose(MeshMorph(pvm).frames([0.5, 1.5]), ref, atol=1e-12)


def test_frames_in_float32(generated):
    m = MeshMorph(*generated)
    ts = np.linspace(0, 3, 7)
    f32 = m.frames(ts, dtype=np.float32)
    assert f32.dtype == np.float32
    np.testing.assert_allclose(f32, m.frames(ts), atol=1e-5)


def test_export_writes_readable_sequence(tmp_path, generated):
    keys, faces = generated
    m = MeshMorph(keys, faces)
    for fmt in ("ply", "obj"):
        paths = export_morph(m, tmp_path / fmt, n_frames=7, fmt=fmt)
        assert len(paths) == 7 and all(p.suffix == f".{fmt}" for p in paths)
        verts, f = load_keyframes(paths)
        np.testing.assert_array_equal(f, faces)
        np.testing.assert_allclose(verts[3], m.frame(m.sample_times(7)[3]), atol=1e-6)
        assert not list((tmp_path / fmt).glob(".*part"))


def test_shapes_are_preshapes(generated):
    m = MeshMorph(*generated)
    space = KendallShapes(len(generated[0][0]), weights=m.weights)
    space.check_point(m.shapes(np.linspace(0, 3, 5)))


def test_small_generated_mesh_helper_is_valid():
    v, f = small_tube()
    assert f.max() == len(v) - 1


def test_attributes_decompose_each_keyframe(generated):
    keys, faces = generated
    m = MeshMorph(keys, faces, space="kendall")
    for j, k in enumerate(keys):
        rebuilt = m.centroids[j] + m.sizes[j] * m.aligned_preshapes[j] @ m.orientations[j]
        np.testing.assert_allclose(rebuilt, k, atol=1e-12)
    z = m.shape_curve(1.0)
    space = KendallShapes(len(keys[0]), weights=m.weights)
    assert space.dist(z, space.project(keys[1])) < 1e-12


def test_one_frame_at_a_time_equals_the_batch(generated):
    """A few frames come from a segment's compact basis, many from the expanded one."""
    m = MeshMorph(*generated)
    ts = np.linspace(0, 3, 61)
    batch = m.frames(ts)
    np.testing.assert_allclose(np.stack([m.frame(t) for t in ts]), batch, atol=1e-12)
    np.testing.assert_allclose(m.frames(ts[:3], dtype=np.float32), batch[:3], atol=1e-5)


@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
def test_pose_curves_against_scipy(generated, closed):
    """The pose curves against independent oracles built from the keyframes alone: the
    weighted centroid and log-size curves of method "optimal" are scipy's natural (periodic)
    cubic splines, method "geodesic" gives np.interp and scipy's Slerp of the orientations,
    and the orientations at the keyframes are scipy's weighted Kabsch (align_vectors) chain."""
    from scipy.interpolate import CubicSpline
    from scipy.spatial.transform import Slerp

    keys, faces = generated
    times = np.array([0.0, 0.7, 1.5, 2.0, 3.1][: len(keys) + closed])
    dense = np.linspace(times[0], times[-1], 97)
    for method in ("optimal", "geodesic"):
        m = MeshMorph(keys, faces, times=times, method=method, closed=closed, space="kendall")
        w = m.weights
        x = np.stack(keys)
        c = np.einsum("n,knd->kd", w, x)
        s = np.sqrt(np.einsum("n,knd->k", w, (x - c[:, None]) ** 2))
        if closed:
            c, s = np.vstack([c, c[:1]]), np.r_[s, s[:1]]
        size, rot, centre = m.pose_at(dense)
        if method == "optimal":
            bc = "periodic" if closed else "natural"
            expect_c = CubicSpline(times, c, bc_type=bc)(dense)
            expect_s = np.exp(CubicSpline(times, np.log(s), bc_type=bc)(dense))
        else:
            expect_c = np.stack([np.interp(dense, times, c[:, i]) for i in range(3)], axis=1)
            expect_s = np.exp(np.interp(dense, times, np.log(s)))
        np.testing.assert_allclose(centre, expect_c, atol=1e-12 * np.abs(c).max() + 1e-14)
        np.testing.assert_allclose(size, expect_s, rtol=1e-12)
        knots = m.pose_at(times)[1]
        z = (x - np.einsum("n,knd->kd", w, x)[:, None]) / s[: len(x), None, None]
        for j in range(1, len(x)):
            r, _ = Rotation.align_vectors(z[j - 1], z[j], weights=w)
            np.testing.assert_allclose(knots[j - 1].T @ knots[j], r.as_matrix(), atol=1e-9)
        if method == "geodesic":
            slerp = Slerp(times, Rotation.from_matrix(knots))
            np.testing.assert_allclose(rot, slerp(dense).as_matrix(), atol=1e-12)
