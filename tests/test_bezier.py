"""Geodesic de Casteljau: Bernstein closed form in R^n, end velocities, vectorisation."""

from math import comb

import numpy as np
import pytest
from _helpers import MANIFOLDS, random_points

from morph import Euclidean, Sphere
from morph.curves import bernstein_gram, de_casteljau
from morph.errors import InvalidInputError


@pytest.mark.parametrize("degree", [0, 1, 2, 3, 5])
def test_euclidean_matches_bernstein_form(degree):
    rng = np.random.default_rng(degree)
    b = rng.normal(size=(degree + 1, 3))
    s = np.linspace(0, 1, 17)
    bern = np.array([[comb(degree, j) * u**j * (1 - u) ** (degree - j) for j in range(degree + 1)]
                     for u in s])
    np.testing.assert_allclose(de_casteljau(Euclidean(3), b, s), bern @ b, atol=1e-14)
    # a float gives one point, equal to the array call
    single = de_casteljau(Euclidean(3), b, 0.3)
    assert single.shape == (3,)
    np.testing.assert_array_equal(single, de_casteljau(Euclidean(3), b, np.array([0.3]))[0])


@pytest.mark.parametrize("name", ["S2", "SO3", "Kendall3D"])
def test_end_velocities_and_end_points(name):
    """beta'(0) = d Log_{b0} b1 and beta'(1) = -d Log_{b3} b2, by central differences."""
    m = MANIFOLDS[name]
    b = random_points(m, np.random.default_rng(1), 4, 0.4)
    assert m.dist(de_casteljau(m, b, 0.0), b[0]) < 1e-14
    assert m.dist(de_casteljau(m, b, 1.0), b[-1]) < 1e-14
    eps = 1e-6
    for s0, base, nxt, sign in ((0.0, 0, 1, 1), (1.0, 3, 2, -1)):
        x = de_casteljau(m, b, s0)
        plus, minus = de_casteljau(m, b, np.array([s0 + eps, s0 - eps]))
        fd = (m.log(x, plus) - m.log(x, minus)) / (2 * eps)
        expected = sign * 3 * m.log(b[base], b[nxt])
        # the velocity at an end point is the same tangent vector whatever the gauge
        np.testing.assert_allclose(m.norm(x, fd), m.norm(b[base], expected), rtol=1e-7)


def test_sphere_collinear_control_points_give_the_geodesic():
    m = Sphere(2)
    x, y = np.array([1.0, 0, 0]), np.array([0, 0.6, 0.8])
    b = m.geodesic(x, y, np.array([0, 1 / 3, 2 / 3, 1]))
    s = np.linspace(0, 1, 11)
    np.testing.assert_allclose(de_casteljau(m, b, s), m.geodesic(x, y, s), atol=1e-14)


def test_vectorised_shapes_and_errors():
    m = Sphere(2)
    b = random_points(m, np.random.default_rng(2), 3, 0.3)
    assert de_casteljau(m, b, 0.5).shape == (3,)
    assert de_casteljau(m, b, np.linspace(0, 1, 7)).shape == (7, 3)
    with pytest.raises(InvalidInputError, match="control_points"):
        de_casteljau(m, b[0], 0.5)
    with pytest.raises(InvalidInputError, match="`s`"):
        de_casteljau(m, b, np.nan)


def test_bernstein_gram_matches_quadrature():
    x, w = np.polynomial.legendre.leggauss(10)
    u, w = (x + 1) / 2, w / 2
    for n in range(4):
        basis = np.array([[comb(n, j) * t**j * (1 - t) ** (n - j) for j in range(n + 1)]
                          for t in u])
        np.testing.assert_allclose(bernstein_gram(n), basis.T @ (w[:, None] * basis), atol=1e-15)
