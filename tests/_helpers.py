"""Shared test helpers: random points on each manifold and finite-difference velocities."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from morph import SO3, Euclidean, KendallShapes, Sphere
from morph.manifolds import SPD, KeyframeSpan, Power


def random_points(manifold, rng: np.random.Generator, n: int, spread: float = 1.0) -> np.ndarray:
    """n points of the manifold, each a random step (of size ~spread) from the previous one."""
    if isinstance(manifold, Euclidean):
        return np.cumsum(rng.normal(size=(n,) + manifold.point_shape) * spread, axis=0)
    if isinstance(manifold, Power):  # independent walks in each component
        parts = [random_points(manifold.manifold, rng, n, spread) for _ in range(manifold.count)]
        return np.stack(parts, axis=1)
    if isinstance(manifold, SPD):
        a = rng.normal(size=manifold.point_shape)
        # flat metric: start well inside the cone, so that steps of ~1 stay in it
        start = 4 * np.eye(manifold.n) if manifold.metric == "euclidean" else np.eye(manifold.n)
        pts = [manifold.exp(start, (a + a.T) / 4)]
    elif isinstance(manifold, Sphere):
        x = rng.normal(size=manifold.point_shape)
        pts = [x / np.linalg.norm(x)]
    elif isinstance(manifold, SO3):
        pts = [Rotation.random(random_state=rng).as_matrix()]
    elif isinstance(manifold, KeyframeSpan):  # a random unit combination of the keyframes
        a = rng.normal(size=manifold.point_shape)
        pts = [a / manifold.norm(a, a)]
    elif isinstance(manifold, KendallShapes):
        pts = [manifold.project(rng.normal(size=manifold.point_shape))]
    else:
        raise TypeError(manifold)
    for _ in range(n - 1):
        v = random_tangent(manifold, pts[-1], rng)
        pts.append(manifold.exp(pts[-1], spread * v))
    return np.stack(pts)


def random_tangent(manifold, x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A random tangent vector at x of unit norm."""
    v = rng.normal(size=manifold.tangent_shape)
    if hasattr(manifold, "to_tangent"):
        v = manifold.to_tangent(x, v)
    return v / manifold.norm(x, v)


def knot_velocities(curve, t: float, eps: float = 1e-5):
    """One-sided velocities at t by second-order one-sided differences, in T_{c(t)}M."""
    m = curve.manifold
    x = curve(t)
    right = (4 * m.log(x, curve(t + eps)) - m.log(x, curve(t + 2 * eps))) / (2 * eps)
    left = -(4 * m.log(x, curve(t - eps)) - m.log(x, curve(t - 2 * eps))) / (2 * eps)
    return x, left, right


def relative_jump(curve, t: float) -> float:
    """|v_right - v_left| / max(|v_left|, |v_right|) at t."""
    x, left, right = knot_velocities(curve, t)
    m = curve.manifold
    scale = max(float(m.norm(x, left)), float(m.norm(x, right)), 1e-300)
    return float(m.norm(x, right - left)) / scale


def _span() -> KeyframeSpan:
    """The span of 4 random pre-shapes of 9 weighted points (the mesh morph's fast path)."""
    rng = np.random.default_rng(11)
    w = np.linspace(0.5, 2.0, 9)
    full = KendallShapes(9, weights=w)
    return KeyframeSpan(full.project(rng.normal(size=(4, 9, 3))), w)


MANIFOLDS = {
    "R2": Euclidean(2),
    "R3x2": Euclidean(3, 2),
    "S2": Sphere(2),
    "S5": Sphere(5),
    "SO3": SO3(),
    "Kendall2D": KendallShapes(5, ambient_dim=2),
    "Kendall3D": KendallShapes(6),
    "Kendall3Dw": KendallShapes(7, weights=np.linspace(0.5, 2.0, 7)),
    "KeyframeSpan": _span(),
    "SPD3": SPD(3),
    "PowerSO3": Power(SO3(), 4),
    "PowerSPD": Power(SPD(3), 3),
    "SPD3flat": SPD(3, metric="euclidean"),
    "PowerKendall": Power(KendallShapes(5, ambient_dim=2), 2),
}
