"""The knot velocities of each interpolation method, and the Euclidean systems behind them.

See :mod:`morph.curves.interpolate` for how a velocity w_i at each data point becomes the
control points of a C1 curve. ``optimal`` develops the data polygon into each tangent space and
applies the natural (or periodic) cubic spline's slope weights; ``alpha`` solves the 2014
method's tridiagonal problem for scalars alpha_i along fixed directions v_i.

References
----------
P.-Y. Gousenbourger, C. Samir, P.-A. Absil, *Piecewise-Bézier C1 interpolation on Riemannian
manifolds with application to 2D shape morphing*, ICPR 2014.
P.-Y. Gousenbourger, E. Massart, P.-A. Absil, *Data fitting on manifolds with composite Bézier-like
curves and blended cubic splines*, J. Math. Imaging Vis. 61 (2019).
"""

from __future__ import annotations

import contextlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from ..machine import blas_threads
from ..manifolds import Manifold
from ..manifolds.so3 import matmul3
from .bezier import bernstein_gram

__all__ = ["KnotVelocities", "VELOCITY_BUILDERS", "spline_slope_weights", "chords",
           "developed_velocities", "development_counts", "DEVELOPMENT_TOL",
           "developed_coordinates", "composed_frames",
           "default_directions", "alpha_coefficients",
           "segment_energy_terms", "along_tangent"]


#: Relative truncation bound of the development (see :func:`development_counts`).
DEVELOPMENT_TOL = 1e-13


def along_tangent(manifold: Manifold, a: np.ndarray) -> np.ndarray:
    """Scalars a, shape (n,), reshaped to multiply a batch of tangent vectors (n, *tangent)."""
    a = np.asarray(a, dtype=float)
    return a.reshape(a.shape + (1,) * len(manifold.tangent_shape))


def spline_slope_weights(times: np.ndarray, closed: bool) -> np.ndarray:
    """Matrix W with w = W p the knot velocities of the natural (or periodic) cubic spline.

    Open, n + 1 points, h_i = t_{i+1} - t_i, delta_i = (p_{i+1} - p_i) / h_i::

        2 w_0 + w_1                                          = 3 delta_0
        w_{i-1}/h_{i-1} + 2 (1/h_{i-1} + 1/h_i) w_i + w_{i+1}/h_i
                                         = 3 (delta_{i-1}/h_{i-1} + delta_i/h_i)
        w_{n-1} + 2 w_n                                      = 3 delta_{n-1}

    Closed, n points (indices mod n): the inner row for every i. Returns W = A^{-1} C, shape
    (n_points, n_points); its rows sum to zero (a constant has zero velocity). Built on times
    scaled to [0, 1] (W scales as 1/span), so that neither tiny nor huge times overflow.
    """
    span = times[-1] - times[0]
    h = np.diff(times) / span
    npts = len(h) if closed else len(h) + 1
    a = np.zeros((npts, npts))
    c = np.zeros((npts, npts))
    rows = range(npts) if closed else range(1, npts - 1)
    for i in rows:
        im, ip = (i - 1) % npts, (i + 1) % npts
        hl, hr = h[i - 1], h[i % len(h)]
        # np.add.at semantics by hand: with two closed points the neighbours coincide.
        a[i, im] += 1.0 / hl
        a[i, i] += 2.0 * (1.0 / hl + 1.0 / hr)
        a[i, ip] += 1.0 / hr
        c[i, im] -= 3.0 / hl**2
        c[i, i] += 3.0 / hl**2 - 3.0 / hr**2
        c[i, ip] += 3.0 / hr**2
    if not closed:
        a[0, :2] = 2.0, 1.0
        c[0, :2] = -3.0 / h[0], 3.0 / h[0]
        a[-1, -2:] = 1.0, 2.0
        c[-1, -2:] = -3.0 / h[-1], 3.0 / h[-1]
    return np.linalg.solve(a, c) / span


def chords(manifold: Manifold, p: np.ndarray, closed: bool):
    """Delta_k = Log_{p_k} p_{k+1} and nabla_k = Log_{p_k} p_{k-1}, cyclic when closed.

    On an open curve the wrap-around chords are not defined (p_n and p_0 may well be antipodal):
    they are left as zeros and never used.
    """
    fwd = manifold.zero_vector(p)
    bwd = manifold.zero_vector(p)
    # nabla_{k+1} = -T_{p_k -> p_{k+1}} Delta_k (a geodesic's velocity transported along
    # it): one transport along the known direction instead of a second Log.
    if closed:
        fwd[:] = manifold.log(p, np.roll(p, -1, axis=0))
        prev = np.roll(fwd, 1, axis=0)
        bwd[:] = -manifold.transport(np.roll(p, 1, axis=0), p, prev, direction=prev)
    else:
        fwd[:-1] = manifold.log(p[:-1], p[1:])
        bwd[1:] = -manifold.transport(p[:-1], p[1:], fwd[:-1], direction=fwd[:-1])
    return fwd, bwd


def developed_coordinates(manifold: Manifold, p: np.ndarray, closed: bool) -> np.ndarray:
    """The data polygon developed into the first point's tangent space, shape
    (K, *tangent_shape): running sums of the chords, each transported back along the polygon.

    Exact for flat spaces (the points minus the first) and for spaces with transport matrices
    (SO(3), composed into frames as in the framed development); elsewhere (spheres, Kendall's
    aligned pre-shapes) the points' own coordinates minus the first, which agree with the
    development to second order in the chords. Used to choose a tension
    (:mod:`morph.curves.tension`), with the manifold's inner product at the first point.
    """
    n = len(p)
    if not (manifold.flat or manifold.has_transport_matrices):
        return manifold.to_tangent(p[0], p - p[:1])
    fwd, bwd = chords(manifold, p, closed)
    g = fwd[: n - 1]
    if manifold.has_transport_matrices:
        # g_m = F_m Delta_m, one frame at a time (K frames of F faces would not fit).
        steps = manifold.transport_matrices(p[1 : n - 1], bwd[1 : n - 1])
        g = np.stack([np.einsum("...ij,...j->...i", frame, chord)
                      for frame, chord in zip(composed_frames(steps), g, strict=True)])
    return np.concatenate([np.zeros((1,) + fwd.shape[1:]), np.cumsum(g, axis=0)])


def composed_frames(steps: np.ndarray):
    """The frames F_0 = I, F_{m+1} = F_m T_m of transport matrices ``steps`` (M, ..., d, d),
    one at a time (M + 1 of them): F_m carries T_{p_m}M into the first point's tangent space
    along the polygon (see :func:`_develop_framed`)."""
    frame = np.broadcast_to(np.eye(steps.shape[-1]), steps.shape[1:]).copy()
    yield frame
    for step in steps:
        frame = matmul3(frame, step) if frame.shape[-2:] == (3, 3) else frame @ step
        yield frame


def development_counts(wts: np.ndarray, lengths: np.ndarray, closed: bool,
                       tol: float = DEVELOPMENT_TOL) -> tuple[np.ndarray, np.ndarray]:
    r"""How far each data point's development must reach: chords forwards and backwards.

    The spline's slope weights decay geometrically away from the diagonal: A is tridiagonal with
    every row dominated twice over (2 (1/h_l + 1/h_r) against 1/h_l + 1/h_r, and 2 against 1
    at the ends), so :math:`|A^{-1}_{ij}| \le 2^{1 - |i - j|} / a_{jj}` whatever the times, and
    about :math:`(2 - \sqrt 3)^{|i - j|}` for even ones. Developing p_j into T_{p_i}M costs
    |i - j| transports, and transports do not lengthen vectors, so the developed point has norm at
    most the polygon's length between them, :math:`L_{ij} = \sum \ell_k` (chord lengths
    :math:`\ell_k = \|\mathrm{Log}_{p_k} p_{k+1}\|`). Leaving out every j beyond the counts
    (nf_i, nb_i) therefore changes w_i by at most

    .. math::

        E_i = \sum_{j \text{ left out}} |W_{ij}| L_{ij}
        \;\le\; \mathrm{tol} \sum_j |W_{ij}| L_{ij},

    the right-hand side being the bound of w_i itself: the counts are the smallest with this
    property. In R^n the truncation is exact only for tol = 0; :func:`developed_velocities`
    uses DEVELOPMENT_TOL = 1e-13, so that a few dozen neighbours are developed whatever the
    number of points, and the build is linear in it.

    Parameters
    ----------
    wts : ndarray, shape (n, n)
        The slope weights (:func:`spline_slope_weights`).
    lengths : ndarray, shape (n - 1,) or (n,) when closed
        Chord lengths l_k = dist(p_k, p_{k+1}).
    closed : bool
    tol : float

    Returns
    -------
    nf, nb : ndarray of int, shape (n,)
        Chords developed forwards and backwards from each point; a closed curve is developed at
        most half-way round in each direction.
    """
    n = len(wts)
    nf_max = np.full(n, n // 2) if closed else n - 1 - np.arange(n)
    nb_max = n - 1 - nf_max if closed else np.arange(n)
    nf, nb = np.empty(n, dtype=int), np.empty(n, dtype=int)
    for i in range(n):
        # Terms of the bound at steps 1, 2, ... in each direction: |W_{i,i+-s}| L_{i,i+-s}.
        cols_f = (i + np.arange(1, nf_max[i] + 1)) % n
        cols_b = (i - np.arange(1, nb_max[i] + 1)) % n
        len_f = np.cumsum(lengths[(i + np.arange(nf_max[i])) % len(lengths)])
        len_b = np.cumsum(lengths[(i - 1 - np.arange(nb_max[i])) % len(lengths)])
        term_f, term_b = np.abs(wts[i, cols_f]) * len_f, np.abs(wts[i, cols_b]) * len_b
        budget = tol * (term_f.sum() + term_b.sum())
        # Tails: what is left out when stopping after s steps; split the budget evenly.
        tail_f = np.r_[np.cumsum(term_f[::-1])[::-1], 0.0]
        tail_b = np.r_[np.cumsum(term_b[::-1])[::-1], 0.0]
        nf[i] = int(np.argmax(tail_f <= budget / 2))
        nb[i] = int(np.argmax(tail_b <= budget / 2))
    return nf, nb


def developed_velocities(manifold: Manifold, p: np.ndarray, wts: np.ndarray, closed: bool,
                         tol: float = DEVELOPMENT_TOL):
    """w_i = sum_j W_ij q_j^(i), with q^(i) the data polygon developed into T_{p_i}M.

    Forward, q_{i+s} = sum_{u<s} T_{i+u -> i} Log_{p_{i+u}} p_{i+u+1}; regrouped as
    sum_u C_u T_{i+u -> i} Delta_{i+u} with C_u the tail sums of W, and evaluated by Horner's
    rule so that each step is one transport between neighbouring data points. Backward likewise.
    Only as many neighbours as :func:`development_counts` says are developed (relative error
    at most ``tol``; ``tol=0`` develops all of them): a bounded number, so that the cost is
    linear in the number of points. Step u of Horner's rule is one batched transport for all
    points at once.
    """
    npts = len(p)
    fwd, bwd = chords(manifold, p, closed)
    # Relative chord lengths are all the bound needs: scaled so that huge coordinates
    # (positions at 1e200) do not overflow when squared.
    scale = float(np.abs(fwd).max())
    lengths = manifold.norm(p, fwd / (scale or 1.0))[: npts if closed else npts - 1]
    nf, nb = development_counts(wts, lengths, closed, tol)
    if manifold.flat:
        return _develop_framed(manifold, fwd, bwd, wts, nf, nb, closed, None)
    if manifold.has_transport_matrices:
        return _develop_framed(manifold, fwd, bwd, wts, nf, nb, closed,
                               lambda k: manifold.transport_matrices(p[(k + 1) % npts],
                                                                     bwd[(k + 1) % npts]))
    out = manifold.zero_vector(p)
    # Blocks of points, so that a batch of tangent vectors stays within ~32 MB.
    block = max(1, 2**22 // int(np.prod(manifold.tangent_shape)))
    directions = ((1, nf, fwd, bwd), (-1, nb, bwd, fwd))

    def develop(items: np.ndarray, direction: tuple) -> np.ndarray:
        sign, counts, steps, back = direction
        return _develop(manifold, p, (steps, back), wts, items, counts[items], sign, closed)

    with contextlib.ExitStack() as stack:
        run = map  # each direction in turn
        if p.size >= THREADED_DEVELOPMENT_MIN:
            # The forward and backward developments are independent: in two threads (their
            # batched transports are numpy array passes and BLAS products, which release the
            # GIL), each with one BLAS thread (two threads each oversubscribe the cores: no
            # gain). Crane, 25 keyframes of 10k vertices, Kendall build: 1.41 -> 1.13 s
            # (benchmarks/RESULTS.md). Small data stay in this thread: the set-up would cost
            # more than the work.
            stack.enter_context(blas_threads(1))
            run = stack.enter_context(ThreadPoolExecutor(
                max_workers=2, thread_name_prefix="morph-develop")).map
        for start in range(0, npts, block):
            items = np.arange(start, min(start + block, npts))
            forward, backward = run(develop, (items, items), directions)
            out[items] += forward + backward
    return out


#: Data of at least this many numbers (points times their size) are developed in two threads;
#: below it the threads' set-up (a few ms, mostly the BLAS thread limit) outweighs the work.
THREADED_DEVELOPMENT_MIN = 2**16


#: Working memory of one block of the framed development (see :func:`_develop_framed`).
FRAMED_BLOCK_BYTES = 2**28


def _develop_framed(manifold: Manifold, fwd: np.ndarray, bwd: np.ndarray, wts: np.ndarray,
                    nf: np.ndarray, nb: np.ndarray, closed: bool, matrices) -> np.ndarray:
    r"""The development as one banded product, when transports compose as matrices.

    With :math:`T_k` the transport :math:`p_{k+1} \to p_k` and the frames
    :math:`F_0 = I`, :math:`F_{k+1} = F_k T_k` (:math:`F_k` carries :math:`T_{p_k}M` into the
    origin's tangent space along the polygon), the transport :math:`p_j \to p_i` along the
    polygon is :math:`F_i^{-1} F_j` in both directions (a backward chord is minus the
    transported forward one). So with :math:`g_m = F_m \Delta_m` and the running sums
    :math:`G_j = \sum_{m<j} g_m`,

    .. math::  w_i = F_i^{-1} \sum_j W_{ij} (G_j - G_i),

    one sparse banded matrix times the (positions, dim) array G: no step-by-step transports.
    Flat manifolds have :math:`F = I` (``matrices`` None). The frames are products of
    isometries, so that the origin can be any position: each block of points takes its own
    (the first of its window), which bounds the memory. On a closed curve the positions run
    past the end (or before the start), the frames continuing round the loop.
    """
    import scipy.sparse as sp

    n = len(fwd)
    tshape = fwd.shape[1:]
    size = int(np.prod(tshape))
    per_position = 8 * (2 * size + (size * tshape[-1] if matrices is not None else 0))
    reach = int(nf.max(initial=0) + nb.max(initial=0))
    block = max(8, FRAMED_BLOCK_BYTES // per_position - reach)
    out = np.empty_like(fwd)
    for a in range(0, n, block):
        b = min(a + block, n)
        lo, hi = a - int(nb[a:b].max(initial=0)), b - 1 + int(nf[a:b].max(initial=0))
        if not closed:
            lo, hi = max(lo, 0), min(hi, n - 1)
        pos = np.arange(lo, hi + 1)
        g = fwd[pos[:-1] % n]  # the chord from position u to u + 1
        frames = None
        if matrices is not None:
            # T_k = transport p_{k+1} -> p_k, in the direction Log_{p_{k+1}} p_k
            frames = np.stack(list(composed_frames(matrices(pos[:-1] % n))))
            g = np.einsum("...ij,...j->...i", frames[:-1], g)  # (matmul: twice slower)
        running = np.concatenate([np.zeros((1, size)), np.cumsum(g.reshape(len(g), size),
                                                                  axis=0)])
        rows, cols, vals = [], [], []
        for i in range(a, b):
            s = np.r_[np.arange(-nb[i], 0), np.arange(1, nf[i] + 1)]
            w = wts[i, (i + s) % n]
            rows.append(np.full(len(s) + 1, i - a))
            cols.append(np.r_[i + s, i] - lo)
            vals.append(np.r_[w, -w.sum()])
        band = sp.csr_matrix((np.concatenate(vals),
                              (np.concatenate(rows), np.concatenate(cols))),
                             shape=(b - a, len(pos)))
        dev = np.asarray(band @ running).reshape((b - a,) + tshape)
        if frames is not None:  # back into each point's own tangent space: F_i^T (isometries)
            dev = np.einsum("...ji,...j->...i", frames[np.arange(a, b) - lo], dev)
        out[a:b] = dev
    return out


def _develop(manifold: Manifold, p: np.ndarray, chords: tuple[np.ndarray, np.ndarray],
             wts: np.ndarray, items: np.ndarray, counts: np.ndarray, sign: int,
             closed: bool) -> np.ndarray:
    """sum_{s=1}^{c_i} W_{i, i + sign s} q_{i + sign s}^(i) for the points ``items`` (counts
    c_i), by Horner's rule from the farthest chord inwards, one batched transport per step.

    ``chords`` are (steps, back): the chords Log_{p_k} p_{k + sign} walked along, and the
    reverse ones Log_{p_k} p_{k - sign}, which are the directions of the transports back
    (p_{k + sign} -> p_k), so that no transport computes a Log again.

    A point with fewer steps than the longest has zero tails beyond its own: its part stays
    zero until its own steps begin (indices past an open curve's end are clamped and unused).
    """
    n, c = len(p), int(counts.max(initial=0))
    if c == 0:
        return manifold.zero_vector(p[items])
    s = np.arange(1, c + 1)
    w = np.where(s <= counts[:, None], wts[items[:, None], (items[:, None] + sign * s) % n], 0.0)
    tails = np.cumsum(w[:, ::-1], axis=1)[:, ::-1]  # tails[:, u] = sum_{u < s <= c_i} W_{i,i+-s}

    def at(u: int) -> np.ndarray:
        k = items + sign * u
        return k % n if closed else np.clip(k, 0, n - 1)

    steps, back = chords
    part = along_tangent(manifold, tails[:, c - 1]) * steps[at(c - 1)]
    for u in range(c - 2, -1, -1):
        k, k1 = at(u), at(u + 1)
        part = (along_tangent(manifold, tails[:, u]) * steps[k]
                + manifold.transport(p[k1], p[k], part, direction=back[k1]))
    return part


def segment_energy_terms(e: np.ndarray, f: np.ndarray, h: float, inner) -> tuple:
    """Exact integral of ||gamma''||^2 over a Bézier segment whose control points are affine in
    parameters a: b_j = e_j + sum_a alpha_a f_{j,a}. Returns (Q, g, c) with
    E(alpha) = alpha^T Q alpha + 2 g^T alpha + c, via
    E = (d (d - 1))^2 / h^3 sum_{j,l} G_jl <D2 b_j, D2 b_l>, G the Bernstein Gram of degree d - 2.

    e : (d + 1, *tangent_shape); f : (d + 1, P, *tangent_shape); inner(u, v) -> float.
    """
    d = len(e) - 1
    d2e = e[:-2] - 2 * e[1:-1] + e[2:]
    d2f = f[:-2] - 2 * f[1:-1] + f[2:]
    gram = bernstein_gram(d - 2) * (d * (d - 1)) ** 2 / h**3
    npar = f.shape[1]
    q = np.zeros((npar, npar))
    g = np.zeros(npar)
    c = 0.0
    for j in range(d - 1):
        for k in range(d - 1):
            c += gram[j, k] * inner(d2e[j], d2e[k])
            for a in range(npar):
                g[a] += gram[j, k] * inner(d2e[j], d2f[k, a])
                for b in range(npar):
                    q[a, b] += gram[j, k] * inner(d2f[j, a], d2f[k, b])
    return q, g, c


def default_directions(manifold, p, times, closed):
    """Central chord velocities (Log_{p_i} p_{i+1} - Log_{p_i} p_{i-1}) / (t_{i+1} - t_{i-1})."""
    fwd, bwd = chords(manifold, p, closed)
    h = np.diff(times)
    span = h + np.roll(h, 1) if closed else np.r_[h[0], h[:-1] + h[1:], h[-1]]
    v = (fwd - bwd) / along_tangent(manifold, span)
    if not closed:  # end directions are unused by the method (quadratic end segments)
        v[0] = fwd[0] / h[0]
        v[-1] = -bwd[-1] / h[-1]
    return v


def alpha_coefficients(manifold, p, times, v, closed):
    """Solve for the alpha_i of the 2014 method (see the module docstring)."""
    npts = len(p)
    h = np.diff(times)
    nseg = len(h)
    zero = np.zeros(manifold.tangent_shape)
    # Unknowns: alpha at the inner points (open) or at every point (closed).
    unknown = list(range(npts)) if closed else list(range(1, npts - 1))
    col = {i: j for j, i in enumerate(unknown)}
    q = np.zeros((len(unknown), len(unknown)))
    g = np.zeros(len(unknown))
    for s in range(nseg):
        i, j = s, (s + 1) % npts
        first, last = not closed and s == 0, not closed and s == nseg - 1
        if first:  # quadratic, modelled at p_1: [Log_{p1} p0, -h/2 a_1 v_1, 0]
            base = j
            e = np.stack([manifold.log(p[j], p[i]), zero, zero])
            f = np.stack([zero, -h[s] / 2 * v[j], zero])[:, None]
            params = [j]
        elif last:  # quadratic, modelled at p_{n-1}: [0, h/2 a v, Log p_n]
            base = i
            e = np.stack([zero, zero, manifold.log(p[i], p[j])])
            f = np.stack([zero, h[s] / 2 * v[i], zero])[:, None]
            params = [i]
        else:  # cubic, modelled at p_i, v_{i+1} transported there
            base = i
            delta = manifold.log(p[i], p[j])
            vj = manifold.transport(p[j], p[i], v[j])
            e = np.stack([zero, zero, delta, delta])
            f = np.zeros((4, 2) + manifold.tangent_shape)
            f[1, 0] = h[s] / 3 * v[i]
            f[2, 1] = -h[s] / 3 * vj
            params = [i, j]
        inner = lambda a, b, x=p[base]: manifold.inner(x, a, b)  # noqa: E731
        qs, gs, _ = segment_energy_terms(e, f, h[s], inner)
        for a, pa in enumerate(params):
            g[col[pa]] += gs[a]
            for b, pb in enumerate(params):
                q[col[pa], col[pb]] += qs[a, b]
    alpha = np.ones(npts)
    if unknown:
        # Minimum-norm least squares: a zero direction (e.g. p_{i-1} = p_{i+1}) leaves its
        # alpha undetermined; it then stays 0 rather than failing.
        alpha[unknown] = np.linalg.lstsq(q, -g, rcond=1e-12)[0]
    return alpha



@dataclass(frozen=True)
class KnotVelocities:
    """What a method chooses: one velocity per data point and the degree of each segment
    (and, for ``alpha``, the scalars and directions with ``w = alpha * v``)."""

    w: np.ndarray
    degrees: tuple[int, ...]
    alpha: np.ndarray | None = None
    directions: np.ndarray | None = None


def optimal_velocities(manifold: Manifold, p: np.ndarray, times: np.ndarray, closed: bool,
                       directions=None) -> KnotVelocities:
    """The natural (periodic when closed) cubic spline's velocities, lifted to the manifold."""
    w = developed_velocities(manifold, p, spline_slope_weights(times, closed), closed)
    return KnotVelocities(w, (3,) * (len(times) - 1))


def alpha_velocities(manifold: Manifold, p: np.ndarray, times: np.ndarray, closed: bool,
                     directions=None) -> KnotVelocities:
    """The 2014 method: w_i = alpha_i v_i with the alpha_i of least acceleration; quadratic end
    segments on open curves. ``directions`` (checked by the caller) default to the central chord
    velocities."""
    v = default_directions(manifold, p, times, closed) if directions is None else directions
    alpha = alpha_coefficients(manifold, p, times, v, closed)
    n_seg = len(times) - 1
    degrees = (3,) * n_seg if closed else (2,) + (3,) * (n_seg - 2) + (2,)
    return KnotVelocities(along_tangent(manifold, alpha) * v, degrees, alpha, v)


#: The velocity builder of each smooth method (``geodesic`` needs none).
VELOCITY_BUILDERS = {"optimal": optimal_velocities, "alpha": alpha_velocities}
