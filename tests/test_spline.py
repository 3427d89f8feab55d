"""C1 piecewise-Bézier interpolation: data, C1, Euclidean oracles, optimality, energy ranking."""

import numpy as np
import pytest
from _helpers import MANIFOLDS, random_points, relative_jump
from scipy.interpolate import CubicSpline

from morph import Euclidean, interpolate
from morph.curves import acceleration_energy
from morph.errors import InvalidInputError, NotOnManifoldError

CURVED = ["R2", "S2", "SO3", "Kendall2D", "Kendall3D", "Kendall3Dw"]
TIMES = {
    "uniform": lambda n: np.arange(n, dtype=float),
    "nonuniform": lambda n: np.cumsum(
        np.r_[0.0, np.random.default_rng(n).uniform(0.3, 2.5, n - 1)]
    ),
}


def _data(name, npts, seed=0):
    m = MANIFOLDS[name]
    return m, random_points(m, np.random.default_rng(seed), npts, 0.5)


@pytest.mark.parametrize("name", CURVED)
@pytest.mark.parametrize("method", ["optimal", "alpha", "geodesic"])
@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
@pytest.mark.parametrize("timing", list(TIMES))
def test_interpolates_data_and_stays_on_manifold(name, method, closed, timing):
    m, p = _data(name, 6)
    t = TIMES[timing](7 if closed else 6)
    c = interpolate(m, p, times=t, method=method, closed=closed)
    assert len(c.segments) == len(t) - 1
    for i, ti in enumerate(t):
        assert m.dist(c(ti), p[i % len(p)]) < 1e-10
        assert m.dist(c.segments[i - 1][-1] if i else c.segments[0][0], p[i % len(p)]) < 1e-10
    ts = np.linspace(t[0], t[-1], 101)
    pts = c(ts)
    assert pts.shape == (101,) + m.point_shape
    m.check_point(pts)


@pytest.mark.parametrize("name", CURVED)
@pytest.mark.parametrize("method", ["optimal", "alpha"])
@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
@pytest.mark.parametrize("timing", list(TIMES))
def test_c1_at_every_junction(name, method, closed, timing):
    m, p = _data(name, 5, seed=1)
    t = TIMES[timing](6 if closed else 5)
    c = interpolate(m, p, times=t, method=method, closed=closed)
    knots = t if closed else t[1:-1]
    for tk in knots:
        assert relative_jump(c, tk) <= 1e-6, (tk, relative_jump(c, tk))


def test_geodesic_method_is_only_c0():
    m, p = _data("S2", 5, seed=2)
    c = interpolate(m, p, method="geodesic")
    assert max(relative_jump(c, tk) for tk in (1.0, 2.0, 3.0)) > 1e-2


@pytest.mark.parametrize("timing", list(TIMES))
@pytest.mark.parametrize("dim", [1, 3])
def test_optimal_is_the_natural_cubic_spline(timing, dim):
    rng = np.random.default_rng(dim)
    p = rng.normal(size=(8, dim))
    t = TIMES[timing](8)
    c = interpolate(Euclidean(dim), p, times=t)
    ts = np.linspace(t[0], t[-1], 999)
    np.testing.assert_allclose(c(ts), CubicSpline(t, p, bc_type="natural")(ts), atol=1e-10)


@pytest.mark.parametrize("timing", list(TIMES))
def test_optimal_closed_is_the_periodic_cubic_spline(timing):
    rng = np.random.default_rng(5)
    p = rng.normal(size=(6, 2))
    t = TIMES[timing](7)
    c = interpolate(Euclidean(2), p, times=t, closed=True)
    ts = np.linspace(t[0], t[-1], 999)
    ref = CubicSpline(t, np.vstack([p, p[:1]]), bc_type="periodic")
    np.testing.assert_allclose(c(ts), ref(ts), atol=1e-10)
    # periodic evaluation beyond the period
    np.testing.assert_allclose(c(ts[:50] + (t[-1] - t[0])), ref(ts[:50]), atol=1e-10)


def test_manint_data_matches_cubic_spline():
    """The R^2 data of Gousenbourger's MATLAB toolbox (manint, ``cp_interp.m``): its linear
    system gives the natural cubic spline."""
    p = np.array([[0, 0], [1, 0], [1, 1], [2, 1], [2, 2], [3, 2.0]])
    c = interpolate(Euclidean(2), p)
    ts = np.linspace(0, 5, 301)
    np.testing.assert_allclose(c(ts), CubicSpline(np.arange(6), p, bc_type="natural")(ts),
                               atol=1e-12)


def _exact_energy(curve):
    """Exact integral of ||gamma''||^2 of a Euclidean piecewise-Bézier curve (Gauss-Legendre on
    the Bernstein form; independent of the library's own quadratic model)."""
    from math import comb

    x, w = np.polynomial.legendre.leggauss(8)
    u = (x + 1) / 2
    total = 0.0
    for seg, h in zip(curve.segments, np.diff(curve.times), strict=True):
        d = len(seg) - 1
        if d < 2:
            continue
        d2 = seg[:-2] - 2 * seg[1:-1] + seg[2:]
        basis = np.array([[comb(d - 2, j) * s**j * (1 - s) ** (d - 2 - j) for j in range(d - 1)]
                          for s in u])
        acc = d * (d - 1) / h**2 * basis @ d2
        total += np.sum(w / 2 * np.sum(acc**2, axis=1)) * h
    return total


def _alpha_curve(p, times, alpha, v, closed=False):
    """The C1 curve of the 2014 construction for given alpha (reference, Euclidean)."""
    h = np.diff(times)
    n = len(h)
    segs = []
    for i in range(n):
        j = (i + 1) % len(p)
        wi, wj = alpha[i] * v[i], alpha[j] * v[j]
        if not closed and i == 0:
            segs.append(np.stack([p[0], p[1] - h[0] / 2 * wj, p[1]]))
        elif not closed and i == n - 1:
            segs.append(np.stack([p[i], p[i] + h[i] / 2 * wi, p[j]]))
        else:
            segs.append(np.stack([p[i], p[i] + h[i] / 3 * wi, p[j] - h[i] / 3 * wj, p[j]]))
    from morph import PiecewiseBezier
    return PiecewiseBezier(Euclidean(p.shape[1]), times, segs, closed=closed)


@pytest.mark.parametrize("closed", [False, True], ids=["open", "closed"])
@pytest.mark.parametrize("timing", list(TIMES))
def test_alpha_minimises_the_exact_energy(closed, timing):
    rng = np.random.default_rng(11)
    p = rng.normal(size=(6, 2))
    t = TIMES[timing](7 if closed else 6)
    c = interpolate(Euclidean(2), p, times=t, method="alpha", closed=closed)
    ref = _alpha_curve(p, t, c.alpha, c.directions, closed)
    ts = np.linspace(t[0], t[-1], 200)
    np.testing.assert_allclose(c(ts), ref(ts), atol=1e-12)
    e0 = _exact_energy(c)
    free = range(len(p)) if closed else range(1, len(p) - 1)
    for i in free:
        for delta in (1e-3, -1e-3, 0.1, -0.1):
            a = c.alpha.copy()
            a[i] += delta
            assert _exact_energy(_alpha_curve(p, t, a, c.directions, closed)) >= e0 - 1e-12
    # and a brute-force optimiser finds no better alpha
    from scipy.optimize import minimize

    def energy(x):
        a = c.alpha.copy()
        a[list(free)] = x
        return _exact_energy(_alpha_curve(p, t, a, c.directions, closed))

    best = minimize(energy, np.ones(len(free)), method="BFGS")
    assert best.fun >= e0 - 1e-9
    np.testing.assert_allclose(best.x, c.alpha[list(free)], atol=1e-4)


def test_alpha_accepts_user_directions():
    rng = np.random.default_rng(12)
    p = rng.normal(size=(5, 2))
    v = rng.normal(size=(5, 2))
    c = interpolate(Euclidean(2), p, method="alpha", directions=v)
    np.testing.assert_allclose(c.directions, v)
    # the velocity at each inner knot is alpha_i v_i: parallel to v_i
    for i in (1, 2, 3):
        seg = c.segments[i]
        vel = 3 * (seg[1] - seg[0])
        assert abs(vel[0] * v[i, 1] - vel[1] * v[i, 0]) < 1e-12


def test_optimal_energy_is_lowest_in_the_plane():
    rng = np.random.default_rng(13)
    p = rng.normal(size=(7, 2))
    t = TIMES["nonuniform"](7)
    e = {m: _exact_energy(interpolate(Euclidean(2), p, times=t, method=m))
         for m in ("optimal", "alpha")}
    assert e["optimal"] <= e["alpha"]
    # and acceleration_energy estimates the exact integral
    c = interpolate(Euclidean(2), p, times=t)
    assert abs(acceleration_energy(c, 4000) - e["optimal"]) < 1e-3 * e["optimal"]


@pytest.mark.parametrize("name", ["S2", "SO3", "shapes"])
def test_energy_ranking_on_paper_examples(name):
    from morph.paper import paper_examples

    m, p = paper_examples()[name]
    e = {meth: acceleration_energy(interpolate(m, p, method=meth)) for meth in
         ("optimal", "alpha", "geodesic")}
    assert e["optimal"] <= e["alpha"] < e["geodesic"], e


@pytest.mark.parametrize("name", CURVED)
@pytest.mark.parametrize("method", ["optimal", "alpha", "geodesic"])
def test_two_points_give_the_geodesic(name, method):
    m, p = _data(name, 2, seed=3)
    c = interpolate(m, p, times=[1.0, 3.0], method=method)
    ts = np.linspace(1, 3, 9)
    d = m.dist(p[0], p[1])
    np.testing.assert_allclose(m.dist(c(ts), p[0]), (ts - 1) / 2 * d, atol=1e-12)
    np.testing.assert_allclose(m.dist(c(ts), p[1]), (3 - ts) / 2 * d, atol=1e-12)


def test_scalar_and_array_evaluation():
    m, p = _data("S2", 4)
    c = interpolate(m, p)
    assert c(1.5).shape == (3,)
    assert c(np.array([1.5])).shape == (1, 3)
    assert c(np.linspace(0, 3, 10)).shape == (10, 3)
    np.testing.assert_array_equal(c(1.5), c(np.array([1.5]))[0])


def test_bad_input_errors():
    m, p = _data("S2", 4)
    with pytest.raises(InvalidInputError, match="at least 2"):
        interpolate(m, p[:1])
    with pytest.raises(InvalidInputError, match="strictly increasing"):
        interpolate(m, p, times=[0, 1, 1, 2])
    with pytest.raises(InvalidInputError, match="4 entries"):
        interpolate(m, p, times=[0, 1, 2])
    with pytest.raises(InvalidInputError, match="5 entries"):
        interpolate(m, p, times=[0, 1, 2, 3], closed=True)
    with pytest.raises(InvalidInputError, match="NaN"):
        interpolate(m, np.vstack([p, [[np.nan, 0, 1]]]))
    with pytest.raises(InvalidInputError, match="NaN"):
        interpolate(m, p, times=[0, 1, np.nan, 3])
    with pytest.raises(InvalidInputError, match="trailing shape"):
        interpolate(m, p[:, :2])
    with pytest.raises(NotOnManifoldError):
        interpolate(m, 2 * p)
    with pytest.raises(InvalidInputError, match="method"):
        interpolate(m, p, method="spline")
    with pytest.raises(InvalidInputError, match=r"\[0, 3\]"):
        interpolate(m, p)(3.5)
    with pytest.raises(InvalidInputError, match="directions"):
        interpolate(m, p, directions=p)


@pytest.mark.parametrize("name", ["SO3", "PowerSPD", "S2"])
def test_unchecked_points_give_the_same_curve(name):
    """check_points=False skips only the check: the same control points (to rounding: the
    SPD check symmetrises its points)."""
    m, p = _data(name, 5)
    checked, unchecked = interpolate(m, p), interpolate(m, p, check_points=False)
    for a, b in zip(checked.segments, unchecked.segments, strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13)
    bad = 2 * p if name == "S2" else -p  # off the sphere; reflections; negative definite
    with pytest.raises(NotOnManifoldError):
        interpolate(m, bad)


def test_float32_data():
    m, p = _data("S2", 5)
    c32 = interpolate(m, p.astype(np.float32) / np.linalg.norm(p.astype(np.float32), axis=1,
                                                             keepdims=True))
    c64 = interpolate(m, p)
    np.testing.assert_allclose(c32(np.linspace(0, 4, 20)), c64(np.linspace(0, 4, 20)), atol=1e-5)


@pytest.mark.parametrize("name, closed, uneven", [
    ("S2", False, False), ("S2", True, True), ("SO3", False, True), ("Kendall3Dw", True, False),
    ("Kendall2D", False, True), ("PowerSPD", True, True)])
def test_banded_development_is_within_its_bound(name, closed, uneven):
    """The truncated development (a bounded band of neighbours) differs from the full one by at
    most the stated bound E_i <= tol sum_j |W_ij| L_ij, and the band does not grow with n."""
    from morph.curves.velocities import (
        chords,
        developed_velocities,
        development_counts,
        spline_slope_weights,
    )

    m = MANIFOLDS[name]
    rng = np.random.default_rng(3)
    n = 90
    p = random_points(m, rng, n, 0.25)  # a walk: neighbours close, far points spread out
    n_int = n if closed else n - 1
    h = rng.uniform(0.2, 3.0, n_int) if uneven else np.ones(n_int)
    times = np.r_[0.0, np.cumsum(h)]
    wts = spline_slope_weights(times, closed)
    full = developed_velocities(m, p, wts, closed, tol=0.0)
    fwd, _ = chords(m, p, closed)
    lengths = m.norm(p, fwd)[:n_int]
    for tol in (1e-6, 1e-13):
        band = developed_velocities(m, p, wts, closed, tol=tol)
        nf, nb = development_counts(wts, lengths, closed, tol)
        assert max(nf.max(), nb.max()) < n // 2 - 5  # the band is narrower than the data
        err = np.sqrt(np.sum((band - full) ** 2, axis=tuple(range(1, band.ndim))))
        for i in range(n):
            # The bound's scale: sum_j |W_ij| L_ij over the polygon as it is developed.
            nf_max = n // 2 if closed else n - 1 - i
            nb_max = n - 1 - nf_max if closed else i
            lf = np.cumsum(lengths[(i + np.arange(nf_max)) % n_int])
            lb = np.cumsum(lengths[(i - 1 - np.arange(nb_max)) % n_int])
            scale = (np.abs(wts[i, (i + 1 + np.arange(nf_max)) % n]) @ lf
                     + np.abs(wts[i, (i - 1 - np.arange(nb_max)) % n]) @ lb)
            assert err[i] <= tol * scale * (1 + 1e-6) + 1e-14 * scale


@pytest.mark.parametrize("name", ["SO3", "PowerSO3", "PowerSPD", "R3x2", "SPD3flat"])
@pytest.mark.parametrize("closed", [False, True])
def test_banded_products_equal_step_by_step_transports(name, closed):
    """The flat (running sums) and framed (transport matrices composed into frames)
    developments equal Horner's rule with one transport per step, including the blocks that
    bound their memory (a tiny block size forces many)."""
    import morph.curves.velocities as velocities

    m = MANIFOLDS[name]
    rng = np.random.default_rng(5)
    n = 60
    p = random_points(m, rng, n, 0.3)
    times = np.r_[0.0, np.cumsum(rng.uniform(0.3, 2.0, n if closed else n - 1))]
    wts = velocities.spline_slope_weights(times, closed)
    fast = velocities.developed_velocities(m, p, wts, closed)

    class StepByStep(type(m)):  # the same space without its shortcuts
        flat = False
        has_transport_matrices = False

    slow_space = StepByStep.__new__(StepByStep)
    slow_space.__dict__.update(m.__dict__)
    slow_space.__dict__.update(flat=False, has_transport_matrices=False)
    slow = velocities.developed_velocities(slow_space, p, wts, closed)
    scale = np.abs(slow).max()
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-13 * scale)
    old = velocities.FRAMED_BLOCK_BYTES
    try:
        velocities.FRAMED_BLOCK_BYTES = 1  # blocks of 8 points
        blocked = velocities.developed_velocities(m, p, wts, closed)
    finally:
        velocities.FRAMED_BLOCK_BYTES = old
    np.testing.assert_allclose(blocked, slow, rtol=0, atol=1e-13 * scale)


def test_so3_transport_by_direction_and_matrices():
    """SO(3)'s transport given Log_x y equals the one that computes it, and its matrices act
    the same; checked against scipy's Rotation: exp(-[eta]/2) omega."""
    from scipy.spatial.transform import Rotation

    from morph import SO3

    m = SO3()
    rng = np.random.default_rng(2)
    x = Rotation.random(50, random_state=1).as_matrix()
    eta = rng.normal(size=(50, 3)) * np.r_[1e-9, 1e-5, np.ones(48)][:, None]
    y = m.exp(x, eta)
    v = rng.normal(size=(50, 3))
    oracle = Rotation.from_rotvec(-eta / 2).apply(v)
    np.testing.assert_allclose(m.transport(x, y, v), oracle, atol=1e-13)
    np.testing.assert_allclose(m.transport(x, y, v, direction=eta), oracle, atol=1e-14)
    np.testing.assert_allclose((m.transport_matrices(x, eta) @ v[..., None])[..., 0], oracle,
                               atol=1e-14)


@pytest.mark.parametrize("name", ["S2", "Kendall3Dw"])
def test_threaded_development_equals_the_sequential_one(name, monkeypatch):
    """The forward and backward developments run in two threads (one BLAS thread each) for
    large data: the same velocities, bit for bit, as one after the other (and as the small
    data's sequential path), and no thread left running."""
    import threading
    from concurrent.futures import Future

    import morph.curves.velocities as vel

    class InThisThread:  # the executor interface, running each call at once
        def __init__(self, **kwargs):
            pass

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def submit(self, fn, *args):
            future = Future()
            future.set_result(fn(*args))
            return future

        def map(self, fn, *iterables):
            return [self.submit(fn, *args).result() for args in zip(*iterables, strict=True)]

    m = MANIFOLDS[name]
    p = random_points(m, np.random.default_rng(5), 30, 0.3)
    wts = vel.spline_slope_weights(np.arange(31.0), True)
    before = threading.active_count()
    monkeypatch.setattr(vel, "THREADED_DEVELOPMENT_MIN", 0)  # threads even for small data
    threaded = vel.developed_velocities(m, p, wts, True)
    assert threading.active_count() == before
    monkeypatch.setattr(vel, "ThreadPoolExecutor", InThisThread)
    np.testing.assert_array_equal(threaded, vel.developed_velocities(m, p, wts, True))
    monkeypatch.setattr(vel, "THREADED_DEVELOPMENT_MIN", 2**62)  # the sequential path
    np.testing.assert_array_equal(threaded, vel.developed_velocities(m, p, wts, True))
