"""Tension (knot velocities scaled by 1 - tau) and its leave-one-out choice (issue 23)."""

import numpy as np
import pytest
from _helpers import MANIFOLDS, knot_velocities, random_points, relative_jump
from scipy.interpolate import CubicSpline

from morph import Euclidean, MeshMorph, Sphere, interpolate
from morph.curves.tension import MAX_PROBES, leave_one_out_tension
from morph.errors import InvalidInputError


def _times(rng, n, closed):
    return np.r_[0.0, np.cumsum(rng.uniform(0.4, 2.0, n - 1 + closed))]


def test_tension_zero_is_the_method_exactly():
    rng = np.random.default_rng(0)
    for name in ("S2", "SO3", "Kendall3Dw"):
        m = MANIFOLDS[name]
        p = random_points(m, rng, 6, 0.4)
        for method in ("optimal", "alpha"):
            a = interpolate(m, p, method=method)
            b = interpolate(m, p, method=method, tension=0.0)
            for sa, sb in zip(a.segments, b.segments, strict=True):
                assert np.array_equal(sa, sb)


@pytest.mark.parametrize("name", ["S2", "SO3", "Kendall3D", "PowerSPD"])
@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("tension", [0.35, 1.0, "per-knot"])
def test_every_tension_interpolates_and_is_c1(name, closed, tension):
    m = MANIFOLDS[name]
    rng = np.random.default_rng(1)
    n = 6
    p = random_points(m, rng, n, 0.4)
    t = _times(rng, n, closed)
    tau = rng.uniform(0, 0.9, n) if tension == "per-knot" else tension
    c = interpolate(m, p, times=t, closed=closed, tension=tau)
    for i in range(n):
        assert float(m.dist(c(t[i]), p[i])) < 1e-10
    knots = t[:-1] if closed else t[1:-1]
    for tk in knots:
        if tension == 1.0:  # zero velocity at the knots: C1 as both sides vanish
            x, left, right = knot_velocities(c, tk)
            assert float(m.norm(x, left)) < 1e-6 and float(m.norm(x, right)) < 1e-6
        else:
            assert relative_jump(c, tk) < 1e-5


def test_tension_scales_the_spline_velocities_against_scipy():
    """In R^2, the knot velocities are (1 - tau) times scipy's natural cubic spline's."""
    rng = np.random.default_rng(2)
    p = rng.normal(size=(7, 2))
    t = _times(rng, 7, False)
    tau = rng.uniform(0, 1, 7)
    c = interpolate(Euclidean(2), p, times=t, tension=tau)
    spline = CubicSpline(t, p, bc_type="natural").derivative()
    for i, tk in enumerate(t):
        seg = min(i, len(t) - 2)
        h = t[seg + 1] - t[seg]
        b = c.segments[seg]
        v = 3 / h * (b[1] - b[0]) if i < len(t) - 1 else 3 / h * (b[3] - b[2])
        np.testing.assert_allclose(v, (1 - tau[i]) * spline(tk), atol=1e-12)


def test_full_tension_runs_along_the_geodesics():
    """tau = 1: every point of segment i lies on the great circle arc from p_i to p_i+1."""
    rng = np.random.default_rng(3)
    p = random_points(Sphere(2), rng, 5, 0.8)
    c = interpolate(Sphere(2), p, tension=1.0)
    for i in range(4):
        x = c(np.linspace(i, i + 1, 17))
        assert np.abs(np.linalg.det(np.stack(np.broadcast_arrays(p[i], p[i + 1], x), axis=-2))
                      ).max() < 1e-12
        d = Sphere(2).dist(p[i], x) + Sphere(2).dist(x, p[i + 1])
        np.testing.assert_allclose(d, Sphere(2).dist(p[i], p[i + 1]), atol=1e-12)


def test_bad_tension_is_refused():
    p = np.eye(3)
    for bad in (-0.1, 1.5, np.nan, [0.1, 0.2], "tight", None):
        with pytest.raises(InvalidInputError, match="tension"):
            interpolate(Sphere(2), p, tension=bad)


def _brute_force_loo(x, times, closed, tau, probes):
    """RMS left-out error by building each left-out curve with interpolate."""
    n, period, err = len(x), times[-1] - times[0], 0.0
    for j in probes:
        keep = np.r_[0:j, j + 1 : n]
        tk = np.r_[times[:-1][keep], times[:-1][keep][0] + period] if closed else times[keep]
        c = interpolate(Euclidean(x.shape[1]), x[keep], times=tk, closed=closed, tension=tau)
        tj = times[j] + (period if closed and times[j] < tk[0] else 0.0)
        err += float(((c(tj) - x[j]) ** 2).sum())
    return np.sqrt(err / len(probes))


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("n", [6, 9, 20, 70])
def test_auto_tension_is_the_brute_force_leave_one_out_optimum(closed, n):
    """The closed-form criterion equals left-out curves built one by one (within the window:
    far keyframes weigh below 3e-5), and its tension beats every tension of a grid."""
    rng = np.random.default_rng(n + 10 * closed)
    x = np.cumsum(rng.normal(size=(n, 4)), axis=0) + np.sin(np.arange(n))[:, None]
    times = _times(rng, n, closed)
    choice = leave_one_out_tension(x @ x.T, times, closed)
    probes = np.arange(n) if closed else np.arange(2, n - 2)
    if len(probes) > MAX_PROBES:
        probes = probes[np.linspace(0, len(probes) - 1, MAX_PROBES).round().astype(int)]
    assert choice.probes == len(probes) and choice.informative
    rtol = 1e-9 if n <= 17 else 1e-3
    np.testing.assert_allclose(choice.error_spline,
                               _brute_force_loo(x, times, closed, 0.0, probes), rtol=rtol)
    np.testing.assert_allclose(choice.error_eased,
                               _brute_force_loo(x, times, closed, 1.0, probes), rtol=rtol)
    best = _brute_force_loo(x, times, closed, choice.tension, probes)
    for tau in np.linspace(0, 1, 11):
        assert _brute_force_loo(x, times, closed, tau, probes) >= best * (1 - 2 * rtol)
    again = leave_one_out_tension(x @ x.T, times, closed)
    assert again == choice  # reproducible: no randomness


def test_too_few_keyframes_cannot_tell_and_take_the_fallback():
    """Open curves of fewer than five keyframes keep the method (0); a loop of three even
    keyframes, whose left-out prediction is the same for every tension, is eased (1)."""
    rng = np.random.default_rng(4)
    for closed, times, expected in (
            (False, [0, 1, 2], 0.0), (False, [0, 1, 2.5, 3], 0.0), (True, [0, 1, 2, 3], 1.0)):
        x = rng.normal(size=(len(times) - closed, 5))
        choice = leave_one_out_tension(x @ x.T, np.array(times, float), closed)
        assert not choice.informative and choice.tension == expected
    x = rng.normal(size=(3, 5))
    assert leave_one_out_tension(x @ x.T, np.arange(4.0), True, fallback=0.25).tension == 0.25


def test_auto_tension_of_a_mesh_morph(generated):
    keys, faces = generated
    m = MeshMorph(keys, faces, tension="auto", closed=False, space="kendall")
    assert set(m.tension_choices) >= {"shape", "size", "position", "orientation"}
    for i, t in enumerate(m.times):
        np.testing.assert_allclose(m.frame(t), keys[i], atol=1e-9 * np.abs(keys[i]).max())
    m2 = MeshMorph(keys, faces, tension="auto", closed=False, space="kendall")
    np.testing.assert_array_equal(m.frames([0.3, 1.7]), m2.frames([0.3, 1.7]))
    d = MeshMorph(keys, faces, tension="auto", space="deformation")
    assert "shape" in d.tension_choices  # one tension for the field, from its vertices
    # Reproducible, though the field builds its curves in two threads: the same choices in
    # the same order, the same frames.
    assert list(d.tension_choices)[:4] == ["shape", "rotations", "stretches", "components"]
    for _ in range(3):
        d2 = MeshMorph(keys, faces, tension="auto", space="deformation")
        assert list(d2.tension_choices.items()) == list(d.tension_choices.items())
        np.testing.assert_array_equal(d.frames([0.3, 1.7]), d2.frames([0.3, 1.7]))
    with pytest.raises(InvalidInputError, match="tension"):
        MeshMorph(keys, faces, tension="loose", space="kendall")
