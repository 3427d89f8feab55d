r"""Choosing the tension from the data: leave-one-out prediction of the keyframes themselves.

With tension tau the knot velocities are (1 - tau) times the natural (periodic) cubic spline's
(:func:`morph.interpolate`). How much velocity the data support is measured without any ground
truth: leave keyframe j out, build the curve through the others, and compare its value at t_j
with p_j (the classical leave-one-out criterion of cross-validation; Craven & Wahba 1979 for
smoothing splines). The criterion is evaluated on the keyframes as flat vectors (vertex
positions), where it has a closed form: the prediction of p_j is linear in the data,

.. math::

    \hat p_j(u) = \sum_k (c^0_{jk} + u\, c^1_{jk})\, p_k, \qquad u = 1 - \tau,

c^0 the cubic Hermite end-point weights of the segment of the remaining keyframes that holds
t_j, and c^1 its velocity weights (the spline's slope weights of the remaining times). The error
summed over the probes is a quadratic in u,

.. math::

    E(u) = \sum_j \lVert \hat p_j(u) - p_j \rVert^2 = A + 2 B u + C u^2,

of the keyframes' Gram matrix only (G = X M X^T with the vertex weights M), so that the best
tension is exact: u* = clip(-B / C, 0, 1). Each probe uses the keyframes within WINDOW of it
(the spline's weights decay by ~0.27 a keyframe) and at most MAX_PROBES probes are taken,
evenly spread: the cost does not grow with the number of keyframes beyond that.

On a manifold the criterion is applied to the data polygon developed into one tangent space
(:func:`~morph.curves.velocities.developed_coordinates`), where the curve is, to first order,
the Euclidean one: every curve of a morph (shape, size, position, orientation, per-face
rotations and stretches) chooses its own tension from its own data.

On an open curve only keyframes with two others on each side are left out (the left-out
segment is then an inner one; next to the ends the natural end conditions, not the data,
shape it): an open curve needs five keyframes to be judged. When leaving keyframes out cannot
tell (fewer keyframes, or C = 0: three keyframes evenly spaced round a loop, whose left-out
prediction is the same for every tension), the tension is ``fallback``: by default 0 (the
method itself) for an open curve, and 1 for a loop of three keyframes: a cycle sampled three
times is at the edge of what any curve can resolve, and the one that assumes least never
leaves the geodesics between its keyframes (measured on captured gallops sampled three times
a cycle: every cubic overshoots, the eased curve does best; ``benchmarks/RESULTS.md``).

References
----------
D. H. U. Kochanek, R. H. Bartels, *Interpolating splines with local tension, continuity, and
bias control*, SIGGRAPH 1984.
P. Craven, G. Wahba, *Smoothing noisy data with spline functions*, Numer. Math. 31 (1979).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..manifolds import Manifold
from .velocities import developed_coordinates, spline_slope_weights

__all__ = ["TensionChoice", "leave_one_out_tension", "curve_tension", "WINDOW", "MAX_PROBES"]

#: Keyframes on each side of a probe that its left-out curve is built from (the spline's
#: weights beyond are below 0.27^8 = 3e-5 of the nearest: enough to choose a tension).
WINDOW = 8
#: At most this many keyframes are left out in turn (evenly spread).
MAX_PROBES = 24


@dataclass(frozen=True)
class TensionChoice:
    """The chosen tension and the figures it was chosen by.

    Attributes
    ----------
    tension : float
    error : float
        RMS leave-one-out error at that tension (data units, per vertex, weighted).
    error_spline : float
        The same at tension 0 (the spline).
    error_eased : float
        The same at tension 1.
    informative : bool
        False when the keyframes cannot tell (the fallback was taken).
    probes : int
        How many keyframes were left out in turn.
    """

    tension: float
    error: float
    error_spline: float
    error_eased: float
    informative: bool
    probes: int


def _hermite(s: float, h: float) -> tuple[float, float, float, float]:
    """Cubic Hermite basis at local parameter s of a segment of length h: weights of the start
    value, start velocity, end value, end velocity."""
    return (2 * s**3 - 3 * s**2 + 1, h * (s**3 - 2 * s**2 + s), -2 * s**3 + 3 * s**2,
            h * (s**3 - s**2))


def _probe(times: np.ndarray, closed: bool, j: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The keyframes a probe uses (indices into the data) and the weights c0, c1 on them of
    the left-out prediction of keyframe j (see the module docstring), minus e_j in c0."""
    n = len(times) - 1 if closed else len(times)
    period = times[-1] - times[0] if closed else 0.0
    if closed and n <= 2 * WINDOW + 1:  # the whole loop, periodic
        rest = np.r_[np.arange(j + 1, n), np.arange(0, j)]  # from j's successor round
        t = times[rest].astype(float)
        t = np.where(t <= times[j], t + period, t)  # unwrapped after t_j
        t_rest = np.r_[t, t[0] + period]  # back to the first
        slopes = spline_slope_weights(t_rest, closed=True)
        # t_j + period lies on the last segment: from rest[-1] back round to rest[0]
        a, b, tj = len(rest) - 1, 0, times[j] + period
        h = t_rest[-1] - t_rest[-2]
        s = (tj - t_rest[-2]) / h
        used = rest
    else:  # a window of the keyframes, unwrapped on a closed curve, as an open curve
        offsets = np.arange(-WINDOW, WINDOW + 1)
        lo, hi = (offsets[0], offsets[-1]) if closed else (max(-j, -WINDOW),
                                                             min(n - 1 - j, WINDOW))
        offsets = np.r_[np.arange(lo, 0), np.arange(1, hi + 1)]
        used = (j + offsets) % n
        t = times[used] + np.floor_divide(j + offsets, n) * period if closed else times[used]
        slopes = spline_slope_weights(t, closed=False)
        a = int(np.searchsorted(offsets, 0)) - 1  # the last keyframe before j
        b = a + 1
        if a < 0 or b >= len(used):  # an open curve's end keyframe: not a probe
            raise ValueError("end keyframe")
        tj = times[j]
        h = t[b] - t[a]
        s = (tj - t[a]) / h
    h00, h10, h01, h11 = _hermite(s, h)
    c0 = np.zeros(len(used))
    c0[a] += h00
    c0[b] += h01
    c1 = h10 * slopes[a] + h11 * slopes[b]
    if not closed and len(used) == 2:  # two points make the geodesic, whatever the tension
        c0, c1 = np.array([1 - s, s]), np.zeros(2)
    return used, c0, c1


def leave_one_out_tension(gram, times: np.ndarray, closed: bool,
                          fallback: float | None = None) -> TensionChoice:
    """The tension whose left-out predictions of the keyframes are best (module docstring).

    Parameters
    ----------
    gram : ndarray, shape (K, K), or callable
        Inner products of the keyframes as flat vectors, G_jk = <X_j, X_k> (weighted), in
        any units (centred or not: the predictions' weights sum to one); or a function of an
        index array giving that block of it (only blocks of nearby keyframes are asked for).
    times : ndarray
        The knot times (K + 1 entries when closed).
    closed : bool
    fallback : float, optional
        The tension when the keyframes cannot tell; default 1 for a closed curve, 0 for an
        open one (see the module docstring).

    Returns
    -------
    TensionChoice
    """
    times = np.asarray(times, dtype=float)
    n = len(times) - 1 if closed else len(times)
    if callable(gram):
        block = gram
    else:
        full = np.asarray(gram, dtype=float)

        def block(idx: np.ndarray) -> np.ndarray:
            return full[np.ix_(idx, idx)]
    if fallback is None:
        fallback = 1.0 if closed else 0.0
    # Open curves: only keyframes with two others on each side, so that the left-out segment
    # is an inner one of the remaining curve (not shaped by the natural end conditions).
    candidates = np.arange(n) if closed else np.arange(2, n - 2)
    if (closed and n < 3) or len(candidates) == 0:
        return TensionChoice(float(fallback), 0.0, 0.0, 0.0, False, 0)
    if len(candidates) > MAX_PROBES:
        candidates = candidates[np.linspace(0, len(candidates) - 1, MAX_PROBES).round()
                                .astype(int)]
    a_sum = b_sum = c_sum = 0.0
    for j in candidates:
        used, c0, c1 = _probe(times, closed, int(j))
        idx = np.r_[used, j]
        d0 = np.r_[c0, -1.0]  # prediction minus p_j
        d1 = np.r_[c1, 0.0]
        g = block(idx)
        a_sum += d0 @ g @ d0
        b_sum += d0 @ g @ d1
        c_sum += d1 @ g @ d1
    informative = c_sum > 1e-12 * max(abs(a_sum), abs(c_sum), 1e-300)
    u = float(np.clip(-b_sum / c_sum, 0.0, 1.0)) if informative else 1.0 - float(fallback)

    def rms(u: float) -> float:
        return float(np.sqrt(max(a_sum + 2 * b_sum * u + c_sum * u * u, 0.0)
                             / len(candidates)))

    return TensionChoice(1.0 - u, rms(u), rms(1.0), rms(0.0), bool(informative),
                         len(candidates))


def curve_tension(manifold: Manifold, points: np.ndarray, times: np.ndarray,
                  closed: bool) -> TensionChoice:
    """The leave-one-out tension of data points on a manifold: the criterion on the data
    developed into T_{p_0}M (:func:`~morph.curves.velocities.developed_coordinates`), with the
    manifold's inner product there. What ``interpolate(..., tension="auto")`` uses."""
    p = np.asarray(points, dtype=float)
    coords = developed_coordinates(manifold, p, closed)
    # Each inner product once: the probes' blocks of nearby keyframes overlap (a keyframe is
    # in up to 2 WINDOW + 1 of them), and one product is a pass over every face.
    known = np.full((len(p), len(p)), np.nan)

    def gram(idx: np.ndarray) -> np.ndarray:
        for a in idx:
            missing = idx[np.isnan(known[a, idx])]
            if missing.size:
                known[a, missing] = known[missing, a] = manifold.inner(p[0], coords[a],
                                                                       coords[missing])
        return known[np.ix_(idx, idx)]

    return leave_one_out_tension(gram, np.asarray(times, dtype=float), closed)
