"""The gauge-fixed shape coefficients of :class:`~morph.morphs.segments.SegmentSpans`, compiled
(numba), for the calls that also multiply out through :mod:`morph.morphs.basis_kernel`.

The same arithmetic as :meth:`SegmentSpans.coefficients <morph.morphs.segments.SegmentSpans.
coefficients>`, one frame at a time on (12 × 3) coefficient arrays with the segment's (12 × 12)
Gram G: geodesic de Casteljau in the span, each step

    Log_X Y = θ / ||W|| W,   W = Y* − <X, Y*> X,   θ = atan2(||W||, <X, Y*>),   Y* = Y R,
    Exp_X V = cos ||V|| X + sinc ||V|| V   (then scaled back to unit norm),

with R the Kabsch rotation of C = Y^T G X and <A, B> = tr(A^T G B); then the turn onto the
reference curve (Bernstein weights of its control points, cross products H). The Kabsch
rotations are the polar factors of C by the same scaled Newton iteration as
:func:`~morph.manifolds.rotation_from_cross` uses on batches, where it applies
(det C > 1e-12 ||C||_F^3, converged to an orthogonal matrix): then the rotation is unique.
Frames where it does not apply (near the cut locus, or reflected) are flagged and the caller
recomputes the call with numpy, which takes the SVD and raises the error that names them.

Everything is loops over preallocated (12 × 3) arrays: vectorised numpy spends ~15–25 µs a
frame on a few hundred calls over such tiny arrays, nearly all of it per-call overhead.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from .basis_kernel import compiled

__all__ = ["shape_coefficients"]

#: As :data:`morph.manifolds.kendall.NEWTON_MIN_DET` and ``NEWTON_MAX_ITER``.
_MIN_DET = 1e-12
_MAX_ITER = 12
#: Rows of a coefficient array: three per control point of a cubic.
_ROWS = 12


def _sinc(x):  # pragma: no cover - compiled by numba
    if abs(x) < 1e-4:
        return 1.0 - x * x / 6.0
    return np.sin(x) / x


def _gram_times(g, x, out):  # pragma: no cover - compiled by numba
    """out = g @ x for a (12, 12) g and a (12, 3) x."""
    for i in range(_ROWS):
        a0 = a1 = a2 = 0.0
        for k in range(_ROWS):
            gik = g[i, k]
            a0 += gik * x[k, 0]
            a1 += gik * x[k, 1]
            a2 += gik * x[k, 2]
        out[i, 0], out[i, 1], out[i, 2] = a0, a1, a2


def _dot(a, b):  # pragma: no cover - compiled by numba
    """sum(a * b) over (12, 3) arrays: tr(a^T G x) with b = G x."""
    acc = 0.0
    for i in range(_ROWS):
        for j in range(3):
            acc += a[i, j] * b[i, j]
    return acc


def _transpose_times(a, b, out):  # pragma: no cover - compiled by numba
    """out = a^T b, (3, 3), for (12, 3) a and b."""
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(_ROWS):
                acc += a[k, i] * b[k, j]
            out[i, j] = acc


def _times_rotation(a, r, out):  # pragma: no cover - compiled by numba
    """out = a @ r for a (12, 3) a and a (3, 3) r (out may not be a)."""
    for i in range(_ROWS):
        for j in range(3):
            out[i, j] = a[i, 0] * r[0, j] + a[i, 1] * r[1, j] + a[i, 2] * r[2, j]


def _polar(c, r):  # pragma: no cover - compiled by numba
    """r = the orthogonal polar factor of the 3x3 c by Higham's scaled Newton iteration
    X <- (γ X + (γ X)^-T) / 2; False where it does not apply (det c <= 1e-12 ||c||^3, or no
    convergence to an orthogonal matrix). On nine scalars: no arrays in the loop."""
    norm = np.sqrt(np.sum(c * c))
    if norm == 0.0:
        return False
    a, b, cc = c[0, 0] / norm, c[0, 1] / norm, c[0, 2] / norm
    d, e, f = c[1, 0] / norm, c[1, 1] / norm, c[1, 2] / norm
    g, h, i = c[2, 0] / norm, c[2, 1] / norm, c[2, 2] / norm
    if not a * (e * i - f * h) - b * (d * i - f * g) + cc * (d * h - e * g) > _MIN_DET:
        return False
    for _ in range(_MAX_ITER):
        # The cofactors: X^-T = cof / det.
        c0, c1, c2 = e * i - f * h, f * g - d * i, d * h - e * g
        c3, c4, c5 = cc * h - b * i, a * i - cc * g, b * g - a * h
        c6, c7, c8 = b * f - cc * e, cc * d - a * f, a * e - b * d
        det = a * c0 + b * c1 + cc * c2
        cof2 = (c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3 + c4 * c4 + c5 * c5
                + c6 * c6 + c7 * c7 + c8 * c8)
        x2 = a * a + b * b + cc * cc + d * d + e * e + f * f + g * g + h * h + i * i
        gam = (cof2 / (det * det) / x2) ** 0.25  # γ^4 = ||X^-1||^2 / ||X||^2
        p, q = 0.5 * gam, 0.5 / (gam * det)
        na, nb, nc = p * a + q * c0, p * b + q * c1, p * cc + q * c2
        nd, ne, nf = p * d + q * c3, p * e + q * c4, p * f + q * c5
        ng, nh, ni = p * g + q * c6, p * h + q * c7, p * i + q * c8
        step = max(abs(na - a), abs(nb - b), abs(nc - cc), abs(nd - d), abs(ne - e),
                   abs(nf - f), abs(ng - g), abs(nh - h), abs(ni - i))
        a, b, cc, d, e, f, g, h, i = na, nb, nc, nd, ne, nf, ng, nh, ni
        if step < 1e-15:
            break
    r[0, 0], r[0, 1], r[0, 2] = a, b, cc
    r[1, 0], r[1, 1], r[1, 2] = d, e, f
    r[2, 0], r[2, 1], r[2, 2] = g, h, i
    # Converged iff X is orthogonal to rounding.
    for m in range(3):
        for n in range(3):
            dot = r[m, 0] * r[n, 0] + r[m, 1] * r[n, 1] + r[m, 2] * r[n, 2]
            if not abs(dot - (1.0 if m == n else 0.0)) < 1e-12:
                return False
    return True


def _geodesic(g, x, y, t, out, work, c3, r):  # pragma: no cover - compiled by numba
    """out = Exp_x(t Log_x y) in the span of Gram g; False where a rotation is not handled.
    Scratch: work (4, 12, 3), c3 and r (3, 3); out may be x."""
    gx, ys, w, gw = work[0], work[1], work[2], work[3]
    _gram_times(g, x, gx)
    _transpose_times(y, gx, c3)  # C = Y^T G X
    if not _polar(c3, r):
        return False
    _times_rotation(y, r, ys)
    c = _dot(ys, gx)
    for m in range(_ROWS):
        for n in range(3):
            w[m, n] = ys[m, n] - c * x[m, n]
    _gram_times(g, w, gw)
    nw = np.sqrt(max(_dot(w, gw), 0.0))
    scale = t * np.arctan2(nw, c) / nw if nw > 0.0 else t
    theta = abs(scale) * nw  # ||V||, V = scale W
    cos, sin = np.cos(theta), _sinc(theta) * scale
    for m in range(_ROWS):
        for n in range(3):
            w[m, n] = cos * x[m, n] + sin * w[m, n]  # the point, before its normalisation
    _gram_times(g, w, gw)
    unit = 1.0 / np.sqrt(_dot(w, gw))
    for m in range(_ROWS):
        for n in range(3):
            out[m, n] = unit * w[m, n]
    return True


def _coefficients(grams, cross_ref, first_logs, first_angles, degrees, ref_degrees,
                  idx, s, out, handled):  # pragma: no cover - compiled by numba
    pts = np.zeros((4, _ROWS, 3))
    ref = np.zeros((_ROWS, 3))
    work = np.empty((4, _ROWS, 3))
    hz = np.empty((_ROWS, 3))
    c3 = np.empty((3, 3))
    r = np.empty((3, 3))
    for f in range(idx.shape[0]):
        k, t = idx[f], s[f]
        d = degrees[k]
        g = grams[k]
        pts[:] = 0.0
        if d == 0:
            for j in range(3):
                pts[0, j, j] = 1.0
        for c in range(d):  # first level, from the precomputed Logs
            a = t * first_angles[k, c]
            sin = _sinc(a) * t
            for m in range(_ROWS):
                for j in range(3):
                    pts[c, m, j] = sin * first_logs[k, c, m, j]
            for j in range(3):
                pts[c, 3 * c + j, j] += np.cos(a)
        ok = True
        for m in range(d, 1, -1):
            for c in range(m - 1):
                ok = ok and _geodesic(g, pts[c], pts[c + 1], t, pts[c], work, c3, r)
        z = pts[0]
        dr = ref_degrees[k]
        ref[:] = 0.0
        binom = 1.0
        for e in range(dr + 1):
            weight = binom * t**e * (1.0 - t) ** (dr - e)
            binom = binom * (dr - e) / (e + 1)
            for j in range(3):
                ref[3 * e + j, j] = weight
        _gram_times(cross_ref[k], ref, hz)
        _transpose_times(z, hz, c3)
        ok = ok and _polar(c3, r)
        _times_rotation(z, r, out[f])
        handled[f] = ok


@cache
def _kernel():
    return compiled(_coefficients, _sinc, _gram_times, _dot, _transpose_times, _times_rotation,
                    _polar, _geodesic)


def shape_coefficients(grams: np.ndarray, cross_ref: np.ndarray, first_logs: np.ndarray,
                       first_angles: np.ndarray, degrees: np.ndarray, ref_degrees: np.ndarray,
                       idx: np.ndarray, s: np.ndarray) -> np.ndarray | None:
    """Coefficients Z (F, 12, 3) as :meth:`SegmentSpans.coefficients
    <morph.morphs.segments.SegmentSpans.coefficients>` computes them, from its arrays; None where
    some frame's rotation is not handled here (recompute with numpy) or numba is missing."""
    kernel = _kernel()
    if kernel is None:  # pragma: no cover - numba is a dependency
        return None
    out = np.empty((len(s), _ROWS, 3))
    handled = np.zeros(len(s), dtype=np.bool_)
    kernel(grams, cross_ref, first_logs, first_angles, degrees.astype(np.int64),
           ref_degrees.astype(np.int64), np.ascontiguousarray(idx, dtype=np.int64),
           np.ascontiguousarray(s, dtype=float), out, handled)
    return out if handled.all() else None
