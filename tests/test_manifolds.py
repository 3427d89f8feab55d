"""The manifold identities, on every space (one property suite), plus each space's own checks."""

import numpy as np
import pytest
from _helpers import MANIFOLDS, random_points, random_tangent
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from morph import SO3, KendallShapes, Sphere
from morph.errors import CutLocusError, InvalidInputError, NotOnManifoldError, SingularShapeError

SPACES = list(MANIFOLDS.values())
IDS = list(MANIFOLDS)


def check_manifold(m, x, y, v, atol=1e-10):
    """Identities that hold on every manifold, for points x, y and a tangent vector v at x."""
    lxy = m.log(x, y)
    # exp(log) = id, log(exp) = id (within the injectivity radius)
    assert m.dist(m.exp(x, lxy), y) <= atol
    np.testing.assert_allclose(m.log(x, m.exp(x, v)), v, atol=atol)
    # log(x, x) = 0, dist = ||log||, dist symmetric
    assert m.norm(x, m.log(x, x)) <= atol
    np.testing.assert_allclose(m.dist(x, y), m.norm(x, lxy), atol=atol)
    np.testing.assert_allclose(m.dist(x, y), m.dist(y, x), atol=atol)
    # constant-speed geodesic: d(g(s), g(u)) = |s - u| d(x, y)
    ts = np.array([0.0, 0.2, 0.5, 0.9, 1.0])
    g = m.geodesic(x, y, ts)
    assert g.shape == (5,) + m.point_shape
    d = m.dist(x, y)
    np.testing.assert_allclose(m.dist(g[:-1], g[1:]), np.diff(ts) * d, atol=atol)
    assert m.dist(g[0], x) <= atol and m.dist(g[-1], y) <= atol
    m.check_point(g)
    # transport maps Log_x y to -Log_y x and keeps the norm of Log_x y
    np.testing.assert_allclose(m.transport(x, y, lxy), -m.log(y, x), atol=atol)


@pytest.mark.parametrize("m", SPACES, ids=IDS)
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), spread=st.sampled_from([1e-9, 1e-4, 0.1, 0.7, 1.2]))
def test_manifold_identities(m, seed, spread):
    rng = np.random.default_rng(seed)
    if isinstance(m, KendallShapes):
        spread = min(spread, 0.7)  # the shape space has diameter pi / 2
    x, y = random_points(m, rng, 2, spread)
    v = 0.5 * spread * random_tangent(m, x, rng)
    check_manifold(m, x, y, v)


@pytest.mark.parametrize("m", SPACES, ids=IDS)
def test_small_distances_are_accurate(m):
    rng = np.random.default_rng(3)
    x = random_points(m, rng, 1)[0]
    for eps in (1e-9, 1e-12):
        v = eps * random_tangent(m, x, rng)
        y = m.exp(x, v)
        # relative accuracy, up to the rounding of the coordinates themselves (|x| ~ 1)
        assert abs(m.dist(x, y) - eps) <= 1e-6 * eps + 1e-15
        np.testing.assert_allclose(m.log(x, y), v, atol=1e-6 * eps + 1e-15)
        # up to the rounding of the coordinates (SPD matrices have entries beyond 1)
        assert m.dist(m.exp(x, m.log(x, y)), y) <= 1e-15 * max(1.0, float(np.abs(x).max()))


@pytest.mark.parametrize("m", SPACES, ids=IDS)
def test_batched_operations_match_single(m):
    rng = np.random.default_rng(4)
    x = random_points(m, rng, 4, 0.5)
    y = random_points(m, rng, 4, 0.5)
    batch = m.log(x, y)
    for i in range(4):
        np.testing.assert_allclose(batch[i], m.log(x[i], y[i]), atol=1e-14)
    single = [m.dist(a, b) for a, b in zip(x, y, strict=True)]
    np.testing.assert_allclose(m.dist(x, y), single, atol=1e-14)


@pytest.mark.parametrize("m", SPACES, ids=IDS)
def test_float32_points_are_accepted(m):
    rng = np.random.default_rng(5)
    x, y = random_points(m, rng, 2, 0.5)
    d = m.dist(x.astype(np.float32), y.astype(np.float32))
    assert abs(d - m.dist(x, y)) < 1e-5


# -- SO(3) against scipy ----------------------------------------------------------------------
def test_so3_agrees_with_scipy_rotation():
    m = SO3()
    r = Rotation.random(50, random_state=6)
    s = Rotation.random(50, random_state=7)
    w = Rotation.random(50, random_state=8).as_rotvec() * 0.9
    np.testing.assert_allclose(m.exp(r.as_matrix(), w), (r * Rotation.from_rotvec(w)).as_matrix(),
                               atol=1e-13)
    np.testing.assert_allclose(m.log(r.as_matrix(), s.as_matrix()), (r.inv() * s).as_rotvec(),
                               atol=1e-12)
    np.testing.assert_allclose(m.dist(r.as_matrix(), s.as_matrix()), (r.inv() * s).magnitude(),
                               atol=1e-12)
    half = m.geodesic(r.as_matrix()[0], s.as_matrix()[0], 0.5)
    from scipy.spatial.transform import Slerp
    ref = Slerp([0, 1], Rotation.concatenate([r[0], s[0]]))(0.5).as_matrix()
    np.testing.assert_allclose(half, ref, atol=1e-12)


def test_so3_near_half_turn_and_cut_locus():
    m = SO3()
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    for angle in (np.pi - 1e-6, np.pi - 1e-3, 1e-10):
        r = Rotation.from_rotvec(angle * axis).as_matrix()
        np.testing.assert_allclose(m.log(np.eye(3), r), angle * axis, atol=1e-9)
    with pytest.raises(CutLocusError, match="half-turn"):
        m.log(np.eye(3), Rotation.from_rotvec(np.pi * axis).as_matrix())


def test_so3_rejects_non_rotations():
    m = SO3()
    with pytest.raises(NotOnManifoldError, match="reflection"):
        m.check_point(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(NotOnManifoldError, match="rotation matrix"):
        m.check_point(np.eye(3) * 1.1)


# -- sphere -----------------------------------------------------------------------------------
def test_sphere_closed_forms_and_errors():
    m = Sphere(2)
    x, y = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    np.testing.assert_allclose(m.log(x, y), [0, np.pi / 2, 0], atol=1e-15)
    np.testing.assert_allclose(m.geodesic(x, y, 1 / 3), [np.cos(np.pi / 6), np.sin(np.pi / 6), 0])
    assert abs(m.dist(x, -y) - np.pi / 2) < 1e-15
    with pytest.raises(CutLocusError, match="antipodal"):
        m.log(x, -x)
    with pytest.raises(NotOnManifoldError, match="norm"):
        m.check_point([1.0, 1.0, 0.0])
    with pytest.raises(InvalidInputError, match="trailing shape"):
        m.check_point([1.0, 0.0])
    with pytest.raises(InvalidInputError, match="NaN"):
        m.check_point([np.nan, 0.0, 1.0])
    # near-antipodal distances stay accurate (arccos would not)
    z = m.exp(x, np.array([0, np.pi - 1e-7, 0]))
    assert abs(m.dist(x, z) - (np.pi - 1e-7)) < 1e-14


# -- Kendall shape space ----------------------------------------------------------------------
def _random_similarity(rng, dim=3):
    r = Rotation.random(random_state=rng).as_matrix() if dim == 3 else np.array(
        [[np.cos(a := rng.uniform(0, 6)), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return r, rng.uniform(0.1, 10.0), rng.normal(size=dim) * 5


@pytest.mark.parametrize("m", [MANIFOLDS["Kendall2D"], MANIFOLDS["Kendall3D"],
                               MANIFOLDS["Kendall3Dw"]], ids=["2D", "3D", "3Dw"])
@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_kendall_invariance_and_horizontality(m, seed):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=m.point_shape)
    b = a + 0.6 * rng.normal(size=m.point_shape)
    x, y = m.project(a), m.project(b)
    d, lg = m.dist(x, y), m.log(x, y)
    r, s, t = _random_similarity(rng, m.ambient_dim)
    # similarity of either argument: same distance; Log at x unchanged when y moves
    assert abs(m.dist(x, m.project(s * b @ r + t)) - d) < 1e-12
    assert abs(m.dist(m.project(s * a @ r + t), y) - d) < 1e-12
    np.testing.assert_allclose(m.log(x, m.project(s * b @ r + t)), lg, atol=1e-12)
    # Log at a rotated x is the rotated Log
    np.testing.assert_allclose(m.log(x @ r, y), lg @ r, atol=1e-12)
    # horizontal: centred, orthogonal to x, x^T M v symmetric
    np.testing.assert_allclose(m.centroid(lg), 0, atol=1e-13)
    assert abs(m.inner(x, x, lg)) < 1e-13
    sym = x.T @ (m.weights[:, None] * lg)
    np.testing.assert_allclose(sym, sym.T, atol=1e-13)
    np.testing.assert_allclose(m.to_tangent(x, lg), lg, atol=1e-13)
    assert 0 <= d <= np.pi / 2


def test_kendall_alignment_is_proper_and_mirror_is_not_free():
    m = KendallShapes(5)
    rng = np.random.default_rng(9)
    x = m.project(rng.normal(size=(5, 3)))
    mirror = x * np.array([1, 1, -1])
    # a reflection would give distance 0; a proper rotation cannot for a chiral shape
    assert m.dist(x, mirror) > 1e-3
    assert np.linalg.det(
        __import__("morph").manifolds.weighted_kabsch(mirror, x, m.weights)[0]) > 0


def test_kendall_triangles_in_the_plane_closed_form():
    """Planar triangles: shape space = sphere of radius 1/2, so rho = 1/2 * (angle on S^2)."""
    m = KendallShapes(3, ambient_dim=2)
    # equilateral triangle vs. a degenerate-ish isoceles: use the Kendall–Bookstein map
    def to_s2(z):  # z: (3,) complex
        zc = z - z.mean()
        u = np.array([[1, -1, 0], [1, 1, -2]]) / np.array([[np.sqrt(2)], [np.sqrt(6)]])
        w = u @ zc  # Helmert coordinates (complex, shape (2,))
        w = w / np.linalg.norm(w)
        a, b = w
        return np.array([abs(a) ** 2 - abs(b) ** 2, 2 * (a * np.conj(b)).real,
                         2 * (a * np.conj(b)).imag])
    rng = np.random.default_rng(10)
    for _ in range(20):
        z1, z2 = rng.normal(size=(2, 3)) + 1j * rng.normal(size=(2, 3))
        p1, p2 = (m.project(np.c_[z.real, z.imag]) for z in (z1, z2))
        ang = np.arccos(np.clip(to_s2(z1) @ to_s2(z2), -1, 1))
        assert abs(m.dist(p1, p2) - ang / 2) < 1e-10


def test_kendall_errors():
    m = KendallShapes(4)
    with pytest.raises(SingularShapeError, match="collinear"):
        m.project(np.outer(np.arange(4.0), [1.0, 2.0, 3.0]))
    with pytest.raises(SingularShapeError, match="coincide"):
        m.project(np.ones((4, 3)))
    with pytest.raises(NotOnManifoldError, match="project"):
        m.check_point(np.arange(12.0).reshape(4, 3))
    with pytest.raises(InvalidInputError, match="weights"):
        KendallShapes(4, weights=[1, 2, 3, -1])
    # a planar shape turned in its plane is the same shape
    sq = m.project(np.array([[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0.0]]))
    assert m.dist(sq, m.project(sq @ Rotation.from_rotvec([0, 0, 0.3]).as_matrix())) < 1e-12


def test_kendall_log_cut_locus():
    """Shapes whose cross-covariance Y^T M X has rank 1 have a circle of optimal rotations."""
    m = KendallShapes(4, ambient_dim=3)
    x = m.project(np.array([[1, 0, 0], [-1, 0, 0], [0, 2, 0], [0, -2, 0.0]]))
    y = m.project(np.array([[3, 0, 0], [-3, 0, 0], [0, 0, 1], [0, 0, 1.0]]))
    assert np.linalg.matrix_rank(y.T @ x, tol=1e-12) == 1
    with pytest.raises(CutLocusError, match="not unique"):
        m.log(x, y)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([1.0, 1e-3, 1e-6, 0.0]),
       st.sampled_from([1.0, -1.0]))
def test_fast_kabsch_rotation_matches_the_svd(seed, smallest, sign):
    """The batched Newton polar factor equals U D V^T from the SVD, also on ill-conditioned,
    singular and reflected cross-covariances (which fall back to the SVD)."""
    from morph.manifolds import kabsch_from_cross, rotation_from_cross
    from morph.manifolds.kendall import NEWTON_MIN_BATCH

    rng = np.random.default_rng(seed)
    n = 2 * NEWTON_MIN_BATCH
    q1, q2 = Rotation.random(n, random_state=seed).as_matrix(), Rotation.random(
        n, random_state=seed + 1).as_matrix()
    c = q1 @ (np.diag([1.0, 0.3, smallest]) * rng.uniform(0.5, 2.0, (n, 1, 1))) @ q2
    c[: n // 4, :, 2] *= sign
    c[-3:] = rng.normal(size=(3, 3, 3))
    r = rotation_from_cross(c)
    np.testing.assert_allclose(r, kabsch_from_cross(c)[0], atol=1e-9 / max(smallest, 1e-3))
    np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=1e-12)
    # Small batches go through the SVD itself.
    np.testing.assert_array_equal(rotation_from_cross(c[:3]), kabsch_from_cross(c[:3])[0])


def test_fast_kabsch_rotation_reports_non_unique_rotations():
    from morph.errors import CutLocusError
    from morph.manifolds import rotation_from_cross

    c = np.tile(np.diag([1.0, 1e-14, 0.0]), (100, 1, 1))
    with pytest.raises(CutLocusError, match="mine"):
        rotation_from_cross(c, "mine")
    rotation_from_cross(c)  # no check asked for: some rotation


def test_quat_to_matrix_matches_scipy():
    """The closed-form quaternion-to-matrix conversion equals scipy's ``Rotation.from_quat``
    (which normalises) on unit and non-unit quaternions, and keeps batch shapes."""
    from morph.manifolds.so3 import quat_to_matrix

    rng = np.random.default_rng(4)
    q = rng.standard_normal((5, 7, 4)) * rng.uniform(0.1, 10, (5, 7, 1))
    expect = Rotation.from_quat(q.reshape(-1, 4)).as_matrix().reshape(5, 7, 3, 3)
    np.testing.assert_allclose(quat_to_matrix(q), expect, atol=1e-14)
    assert quat_to_matrix(np.array([0.0, 0.0, 0.0, 1.0])).shape == (3, 3)


def test_matrix_to_quat_against_scipy():
    """Shepperd's quaternions (w >= 0) equal scipy's, at every pivot: random rotations, tiny
    angles and half-turns about each axis."""
    from morph.manifolds.so3 import matrix_to_quat

    rng = np.random.default_rng(7)
    rotvecs = np.concatenate([
        Rotation.random(2000, random_state=3).as_rotvec(),
        rng.normal(size=(50, 3)) * 1e-9,
        np.pi * np.eye(3), (np.pi - 1e-7) * np.eye(3), -np.pi * np.eye(3)[:, ::-1]])
    r = Rotation.from_rotvec(rotvecs)
    q = matrix_to_quat(r.as_matrix().reshape(-1, 1, 3, 3))[:, 0]
    expected = r.as_quat()
    expected *= np.where(expected[:, 3:] < 0, -1.0, 1.0)
    half = np.abs(expected[:, 3]) < 1e-12  # w = 0: q and -q are the same rotation
    np.testing.assert_allclose(q[~half], expected[~half], atol=2e-16 * 8)
    np.testing.assert_allclose(np.abs(q[half]), np.abs(expected[half]), atol=1e-15)


def test_blocked_products_of_3x3_matrices_equal_numpy():
    """matmul3 against numpy's matmul: several blocks, broadcasting, A^T B, small batches."""
    from morph.manifolds.so3 import matmul3

    rng = np.random.default_rng(9)
    a, b = rng.normal(size=(2, 5000, 3, 3)), rng.normal(size=(5000, 3, 3))
    np.testing.assert_allclose(matmul3(a, b), a @ b, rtol=0, atol=1e-14)
    np.testing.assert_allclose(matmul3(a, b, transpose_a=True),
                               np.swapaxes(a, -1, -2) @ b, rtol=0, atol=1e-14)
    np.testing.assert_allclose(matmul3(a[0, :3], b[:3], True), np.swapaxes(a[0, :3], -1, -2)
                               @ b[:3], rtol=0, atol=1e-14)
    assert matmul3(np.eye(3), np.eye(3)).shape == (3, 3)


def test_positive_definite_by_minors_agrees_with_eigvalsh():
    """Sylvester's closed form equals the eigenvalue test, margins and 3×3 or not."""
    from morph.manifolds.spd import positive_definite

    rng = np.random.default_rng(11)
    a = rng.normal(size=(20000, 3, 3))
    b = (a + np.swapaxes(a, -1, -2)) / 2
    lam = np.linalg.eigvalsh(b)
    for margin in (0.0, 0.3, rng.uniform(-1, 1, 20000)):
        expected = lam[:, 0] > margin
        close = np.abs(lam[:, 0] - margin) < 1e-12  # a tie either way is rounding
        np.testing.assert_array_equal(positive_definite(b, margin)[~close], expected[~close])
    c = rng.normal(size=(50, 4, 4))
    c = c @ np.swapaxes(c, -1, -2)
    np.testing.assert_array_equal(positive_definite(c, 0.5), np.linalg.eigvalsh(c)[:, 0] > 0.5)


def test_closed_form_determinants_and_rotation_defects_match_numpy():
    from morph.manifolds.so3 import det3, rotation_defects

    rng = np.random.default_rng(5)
    m = rng.normal(size=(3, 5000, 3, 3))  # more than one block, any matrices
    np.testing.assert_allclose(det3(m), np.linalg.det(m), rtol=1e-12, atol=1e-12)
    r = Rotation.random(5000, random_state=1).as_matrix()
    r[0] = np.diag([1.0, 1, -1])
    r[1] *= 1.001
    err, det = rotation_defects(r)
    np.testing.assert_allclose(err, np.linalg.norm(np.swapaxes(r, -1, -2) @ r - np.eye(3),
                                                   axis=(-2, -1)), atol=1e-14)
    np.testing.assert_allclose(det, np.linalg.det(r), atol=1e-14)
    assert det[0] < 0 and err[1] > 1e-3 and err[2:].max() < 1e-14
    assert det3(np.eye(3)).shape == ()
