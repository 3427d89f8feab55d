"""Shape analysis: distances, alignment, Fréchet mean, tangent PCA, on closed forms and data."""

import time
import warnings

import numpy as np
import pytest
from conftest import bend, pose_paths, small_tube
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from morph import (
    KendallShapes,
    align,
    distance_matrix,
    frechet_mean,
    load_keyframes,
    shape_distance,
    tangent_pca,
)
from morph.analysis import ConvergenceWarning
from morph.errors import ConvergenceError, InvalidInputError
from morph.geometry import vertex_weights


def _similar(x, seed):
    rng = np.random.default_rng(seed)
    d = x.shape[1]
    r = Rotation.random(random_state=rng).as_matrix() if d == 3 else np.array(
        [[np.cos(a := rng.uniform(0, 6)), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return rng.uniform(0.1, 10) * x @ r + rng.normal(size=d) * 3


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), dim=st.sampled_from([2, 3]))
def test_distance_properties(seed, dim):
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(7, dim)), rng.normal(size=(7, dim))
    w = rng.uniform(0.5, 2, size=7)
    rho = shape_distance(a, b, weights=w)
    assert 0 <= rho <= np.pi / 2 + 1e-15
    assert abs(shape_distance(b, a, weights=w) - rho) < 1e-12
    assert abs(shape_distance(_similar(a, seed), _similar(b, seed + 1), weights=w) - rho) < 1e-10
    assert shape_distance(a, _similar(a, seed + 2), weights=w) < 1e-7
    assert abs(shape_distance(a, b, weights=w, kind="partial") - 2 * np.sin(rho / 2)) < 1e-12
    assert abs(shape_distance(a, b, weights=w, kind="full") - np.sin(rho)) < 1e-12


def test_mirror_images_are_not_the_same_shape():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(6, 3))
    mirror = a * [1, 1, -1]
    assert shape_distance(a, mirror) > 1e-2
    # ... unless the shape is mirror symmetric: x -> -x swaps points 0 and 1 and fixes the rest,
    # so the mirror image with those two labels swapped is the same labelled configuration
    sym = np.array([[1, 0, 0.3], [-1, 0, 0.3], [0, 2, 0], [0, -1, 1], [0, -1, -1.0]])
    assert shape_distance(sym, (sym * [-1, 1, 1])[[1, 0, 2, 3, 4]]) < 1e-7
    assert shape_distance(sym, sym * [-1, 1, 1]) > 1e-2


def _planar_triangle_distance(z1, z2):
    """Closed form: planar triangles form a sphere of radius 1/2 (Kendall), rho = angle / 2,
    with cos(angle) = 2 |<u, v>|^2 - 1 for the complex Helmert pre-shapes u, v."""
    def pre(z):
        h = np.array([[1, -1, 0], [1, 1, -2]]) / np.array([[np.sqrt(2)], [np.sqrt(6)]])
        w = h @ (z - z.mean())
        return w / np.linalg.norm(w)
    c = abs(np.vdot(pre(z1), pre(z2)))
    return np.arccos(np.clip(c, -1, 1))  # = half of the angle on the sphere of radius 1/2


def test_triangles_closed_forms():
    rng = np.random.default_rng(2)
    for _ in range(20):
        z1, z2 = rng.normal(size=(2, 3)) + 1j * rng.normal(size=(2, 3))
        a, b = np.c_[z1.real, z1.imag], np.c_[z2.real, z2.imag]
        assert abs(shape_distance(a, b) - _planar_triangle_distance(z1, z2)) < 1e-10
        # in R^3 a triangle and its mirror image are the same shape (a half-turn flips it) ...
        a3, b3 = np.c_[a, np.zeros(3)], np.c_[b, np.zeros(3)]
        assert shape_distance(a3, a3 * [1, -1, 1]) < 1e-7
        # ... so the distance is the smaller of the planar distances to b and to its mirror
        expected = min(_planar_triangle_distance(z1, z2), _planar_triangle_distance(z1, z2.conj()))
        assert abs(shape_distance(a3, b3) - expected) < 1e-10
        # planar mirror: a different shape in 2-D, at the closed form's distance to the conjugate
        assert abs(shape_distance(a, b * [1, -1])
                   - _planar_triangle_distance(z1, z2.conj())) < 1e-10


def test_distance_matrix_matches_pairwise():
    rng = np.random.default_rng(3)
    shapes = rng.normal(size=(6, 20, 3))
    shapes[4] = _similar(shapes[1], 4)  # a duplicate shape: distance 0
    w = rng.uniform(0.5, 2, size=20)
    for kind in ("riemannian", "partial", "full"):
        d = distance_matrix(shapes, weights=w, kind=kind)
        ref = np.array([[shape_distance(a, b, weights=w, kind=kind) for b in shapes]
                        for a in shapes])
        np.testing.assert_allclose(d, ref, atol=1e-12)
        np.testing.assert_array_equal(d, d.T)
        assert np.all(np.diag(d) == 0)
    assert distance_matrix(shapes)[1, 4] < 1e-7


def test_align_recovers_a_similarity():
    rng = np.random.default_rng(5)
    a = rng.normal(size=(30, 3))
    r = Rotation.random(random_state=rng).as_matrix()
    b = 2.5 * a @ r + [1.0, -2.0, 3.0]
    aligned, t = align(a, b)
    np.testing.assert_allclose(aligned, b, atol=1e-12)
    np.testing.assert_allclose(t.rotation, r, atol=1e-12)
    assert abs(t.scale - 2.5) < 1e-12
    np.testing.assert_allclose(t.apply(a), aligned)
    h = t.as_matrix()
    np.testing.assert_allclose((h[:3, :3] @ a.T).T + h[:3, 3], b, atol=1e-12)
    # without scaling, and with a mirror image: rotation stays proper
    aligned, t = align(a, a * [1, 1, -1], scale=False)
    assert t.scale == 1.0 and np.linalg.det(t.rotation) > 0


def test_align_is_the_weighted_least_squares_optimum():
    from scipy.optimize import minimize

    rng = np.random.default_rng(6)
    a, b = rng.normal(size=(12, 3)), rng.normal(size=(12, 3))
    w = rng.uniform(0.2, 3, size=12)
    aligned, _ = align(a, b, weights=w)
    best = np.sum(w[:, None] * (aligned - b) ** 2)

    def cost(p):
        x = np.exp(p[0]) * a @ Rotation.from_rotvec(p[1:4]).as_matrix() + p[4:]
        return np.sum(w[:, None] * (x - b) ** 2)

    for seed in range(5):
        res = minimize(cost, np.random.default_rng(seed).normal(size=7) * 0.5, method="BFGS")
        assert res.fun >= best - 1e-9


def _geodesic_shapes(n=5, seed=7):
    """Shapes spread symmetrically along one geodesic, and its midpoint."""
    m = KendallShapes(10)
    rng = np.random.default_rng(seed)
    x, y = m.project(rng.normal(size=(2, 10, 3)))
    mid = m.geodesic(x, y, 0.5)
    ts = np.linspace(0, 1, n)
    return m, m.geodesic(x, y, ts), mid


def test_frechet_mean_of_a_symmetric_geodesic_sample_is_its_midpoint():
    m, shapes, mid = _geodesic_shapes()
    res = frechet_mean(shapes)
    assert res.converged and res.n_iter < 50
    assert m.dist(res.mean, mid) < 1e-9
    m.check_point(res.mean)


def test_frechet_mean_is_invariant_under_similarities():
    rng = np.random.default_rng(8)
    shapes = rng.normal(size=(6, 15, 3)) * 0.3 + rng.normal(size=(15, 3))
    moved = np.stack([_similar(s, i) for i, s in enumerate(shapes)])
    m = KendallShapes(15)
    assert m.dist(frechet_mean(shapes).mean, frechet_mean(moved).mean) < 1e-9


def test_frechet_mean_reports_non_convergence():
    rng = np.random.default_rng(9)
    shapes = rng.normal(size=(6, 8, 3))
    with pytest.warns(ConvergenceWarning, match="did not converge"):
        res = frechet_mean(shapes, max_iter=1)
    assert not res.converged and res.n_iter == 1
    with pytest.raises(ConvergenceError, match="did not converge"):
        frechet_mean(shapes, max_iter=1, on_failure="raise")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert frechet_mean(shapes).converged


def test_tangent_pca_of_a_geodesic_has_one_mode():
    _, shapes, _ = _geodesic_shapes(n=9)
    pca = tangent_pca(shapes)
    assert pca.explained_variance_ratio[0] > 0.999
    np.testing.assert_allclose(pca.space.norm(pca.mean, pca.components[0]), 1, atol=1e-12)


def test_tangent_pca_of_two_deformations_has_two_modes():
    v, f = small_tube()
    rng = np.random.default_rng(10)
    shapes = []
    for _ in range(12):  # two independent deformations: bend and bulge
        shapes.append(_similar(bend(v, rng.uniform(-0.6, 0.6), 0, rng.uniform(-0.3, 0.3)),
                               int(rng.integers(1e6))))
    pca = tangent_pca(shapes)
    r = pca.explained_variance_ratio
    assert r[0] + r[1] > 0.99 and r[1] > 0.01
    # components are orthonormal and horizontal; scores reproduce the Logs' Gram matrix
    comps = pca.components
    g = np.array([[pca.space.inner(pca.mean, a, b) for b in comps] for a in comps])
    np.testing.assert_allclose(g, np.eye(len(g)), atol=1e-10)
    for c in pca.components[:2]:
        np.testing.assert_allclose(pca.space.to_tangent(pca.mean, c), c, atol=1e-10)
    # shapes along a mode: world-placed vertices, at the expected shape distance from the mean
    along = pca.mode_shape(0, np.array([-2.0, 0.0, 2.0]))
    assert along.shape == (3,) + v.shape
    d = pca.space.dist(pca.mean, pca.space.project(along))
    np.testing.assert_allclose(d, [2 * pca.std[0], 0, 2 * pca.std[0]], atol=1e-9)
    with pytest.raises(InvalidInputError, match="mode"):
        pca.mode_shape(50, 1.0)


def test_bad_inputs():
    with pytest.raises(InvalidInputError, match="same shape"):
        shape_distance(np.zeros((4, 3)), np.zeros((5, 3)))
    with pytest.raises(InvalidInputError, match="kind"):
        shape_distance(np.eye(3), np.eye(3)[::-1] + 1, kind="procrustes")
    with pytest.raises(InvalidInputError, match=r"shapes\[1\]"):
        distance_matrix([np.eye(3), np.ones((4, 3))])
    with pytest.raises(InvalidInputError, match="NaN"):
        shape_distance(np.full((4, 3), np.nan), np.eye(4, 3))


@pytest.mark.parametrize("name", ["cylinder", "cube", "cheburashka", "wolf", "cow"])
def test_pose_sets(name):
    verts, faces = load_keyframes(pose_paths(name))
    w = vertex_weights(verts, faces)
    start = time.perf_counter()
    d = distance_matrix(verts, weights=w)
    pca = tangent_pca(verts, weights=w)
    elapsed = time.perf_counter() - start
    assert d.shape == (len(verts),) * 2 and np.all(d >= 0) and np.all(d <= np.pi / 2)
    assert abs(pca.explained_variance_ratio.sum() - 1) < 1e-9
    m = pca.space
    np.testing.assert_allclose(d[0, 1], m.dist(*m.project(np.stack(verts[:2]))), atol=1e-12)
    assert elapsed < 120  # generous: a sanity bound, the benchmark reports the real figure


def test_analysis_takes_what_the_morph_takes_with_the_same_default_weights():
    """Paths, trimesh meshes and arrays; meshes default to area weights, as `morph info` does."""
    import trimesh

    from morph import example_keyframes, load_keyframes
    from morph.geometry import vertex_weights

    paths = example_keyframes("starfish")
    vertices, faces = load_keyframes(paths)
    area = distance_matrix(vertices, weights=vertex_weights(vertices, faces))
    np.testing.assert_allclose(distance_matrix(paths), area, atol=1e-14)
    meshes = [trimesh.Trimesh(v, faces, process=False) for v in vertices]
    np.testing.assert_allclose(distance_matrix(meshes), area, atol=1e-14)
    uniform = distance_matrix(vertices)  # plain arrays: classical (uniform) landmarks
    np.testing.assert_allclose(distance_matrix(paths, weights="uniform"), uniform, atol=1e-14)
    assert np.abs(area - uniform).max() > 1e-4  # the weights matter: the defaults must agree
    assert abs(shape_distance(paths[0], paths[1]) - distance_matrix(paths[:2])[0, 1]) < 1e-14
    fm = frechet_mean(paths)
    assert fm.converged and fm.mean.shape == vertices[0].shape
    with pytest.raises(InvalidInputError, match="needs meshes"):
        distance_matrix(vertices, weights="area")


def test_consecutive_turns_match_scipy_rotations():
    """The turn between consecutive shapes is the angle of the rotation applied (scipy's
    Rotation as the oracle), whatever the shape's own orientation."""
    from scipy.spatial.transform import Rotation

    from morph.analysis import consecutive_turns

    rng = np.random.default_rng(4)
    x = rng.normal(size=(12, 3))
    rots = Rotation.random(4, random_state=5)
    shapes = [x]
    for r in rots:
        shapes.append(r.apply(shapes[-1]))
    np.testing.assert_allclose(consecutive_turns(shapes), np.degrees(rots.magnitude()),
                               atol=1e-9)


def test_edge_length_spread_ignores_scale_and_sees_stretch():
    from morph.geometry import edge_length_spread

    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    f = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]])
    stretched = v * [2.0, 1, 1]
    out = edge_length_spread([v, 3 * v, stretched], f)
    assert out[0] == 0 and abs(out[1]) < 1e-15 and out[2] > 0.1


def test_group_tests_without_r():
    """Group tests: a shifted sample is detected, a resample of the same population is not;
    the statistics are invariant to similarity transforms of the specimens; permutation
    p-values are reproducible by seed; bad input is refused."""
    from morph.analysis import mean_shape_test, procrustes_anova
    from morph.errors import InvalidInputError

    rng = np.random.default_rng(0)
    base = rng.normal(size=(7, 2))
    same1 = base + 0.05 * rng.normal(size=(15, 7, 2))
    same2 = base + 0.05 * rng.normal(size=(15, 7, 2))
    shifted = base + [[0.25, 0.0]] * (np.arange(7) == 0)[:, None] + 0.05 * rng.normal(
        size=(15, 7, 2))
    t_diff = mean_shape_test(same1, shifted, permutations=99)
    t_same = mean_shape_test(same1, same2, permutations=99)
    assert t_diff.H_table_pvalue < 1e-4 and t_diff.G_pvalue == 1 / 100
    assert t_same.H_table_pvalue > 0.01 and t_same.G_pvalue > 0.05
    c, s = np.cos(0.7), np.sin(0.7)
    moved = 3.0 * shifted @ np.array([[c, -s], [s, c]]) + [5.0, -2.0]
    t_moved = mean_shape_test(same1, moved, permutations=99)
    assert t_moved.H == pytest.approx(t_diff.H, rel=1e-9)
    assert t_moved.G == pytest.approx(t_diff.G, rel=1e-9)
    assert t_moved.G_pvalue == t_diff.G_pvalue  # same seed, same permutations
    groups = ["x"] * 15 + ["y"] * 15 + ["z"] * 15
    anova = procrustes_anova(np.concatenate([same1, same2, shifted]), groups, permutations=99)
    assert anova.df == (2, 42) and anova.groups == ("x", "y", "z")
    assert anova.ss[0] + anova.ss[1] == pytest.approx(anova.ss_total)
    assert anova.p_value == 1 / 100 and anova.r_squared > 0.2
    with pytest.raises(InvalidInputError, match="labels"):
        procrustes_anova(same1, ["a", "b"])
    with pytest.raises(InvalidInputError, match="at least 2"):
        mean_shape_test(same1[:1], same2)
