"""A Kendall shape curve with each segment in the span of its own control points.

Geodesic de Casteljau on pre-shapes only ever forms combinations of its inputs and turns them
by rotations, so every point of a Bézier segment with control pre-shapes B_0..B_d is

    X(s) = sum_c B_c A_c(s),        A_c 3×3,

and every weighted product the algorithm needs is a block of the segment's Gram matrix
G = [B_c^T M B_e]. So each segment is evaluated as a :class:`~morph.manifolds.KeyframeSpan` over
its own control points: coefficient arrays of at most 12 × 3 and a 12 × 12 Gram, whatever the
numbers of keyframes and vertices, and the frames of all segments go through one vectorised de
Casteljau (one Gram per frame). The gauge fix of :mod:`morph.morphs.mesh_morph` (turning each point
onto the reference curve) needs only the cross products with the reference segment's control points,
H = [B_c^T M R_e], also 12 × 12. A frame's vertices are the segment's (N × 13) basis (control points
and a column of ones) times its (13 × 3) coefficients and offset; the frames of one segment are one
GEMM, their coefficients (3F × 13) times the basis, written into a (3F, N) array that is handed
out as an (F, N, 3) view (:meth:`SegmentSpans.vertices`).

This is what makes the cost of a frame independent of the number of keyframes K (a span of all
keyframes costs O(K) per vertex and O(K^2) per step).
"""

from __future__ import annotations

import numpy as np

from ..curves import PiecewiseBezier, bernstein, de_casteljau_batch
from ..manifolds import KeyframeSpan, rotation_from_cross
from ..manifolds.base import sinc

__all__ = ["SegmentSpans", "BLOCKS", "ROWS"]

#: Rows of a segment basis: three per control point of a cubic, then the ones of the offset.
ROWS = 13

#: Control points of a cubic segment: the most any segment has (12 coefficient rows; a basis
#: has one more, the ones).
BLOCKS = 4
_COEF_ROWS = 3 * BLOCKS
#: Unit coefficients: control point c of a segment is the identity block at rows 3c..3c+2.
_UNIT = np.zeros((BLOCKS, _COEF_ROWS, 3))
for _c in range(BLOCKS):
    _UNIT[_c, 3 * _c : 3 * _c + 3] = np.eye(3)


class SegmentSpans:
    """The Kendall shape curve and its gauge reference, segment by segment on local spans.

    Parameters
    ----------
    shape_curve : PiecewiseBezier
        The C1 curve on :class:`~morph.manifolds.KendallShapes` (control points (N, 3)
        pre-shapes).
    reference_curve : PiecewiseBezier
        The gauge reference: a Euclidean curve of (N, 3) arrays with the same knots.
    weights : ndarray, shape (N,)
        The weights of the shape metric.

    Attributes
    ----------
    times : ndarray, shape (S + 1,)
    closed : bool
    degrees, reference_degrees : ndarray of int, shape (S,)
    bases : ndarray, shape (S, 13, N)
        Segment k's basis, transposed: row 3c + a is coordinate a of control point c, rows
        up to 12 are zero for segments of lower degree, and row 12 is ones (it adds a frame's
        offset in the same product). A frame is ``bases[k].T @ W``, W of shape (13, 3).
    grams, reference_cross : ndarray, shape (S, 12, 12)
        B^T M B and B^T M R per segment, zero-padded to four blocks.
    """

    def __init__(self, shape_curve: PiecewiseBezier, reference_curve: PiecewiseBezier,
                 weights: np.ndarray):
        self.times, self.closed = shape_curve.times, shape_curve.closed
        n_seg = len(shape_curve.segments)
        self.degrees = np.array([len(b) - 1 for b in shape_curve.segments])
        self.reference_degrees = np.array([len(r) - 1 for r in reference_curve.segments])
        self.grams = np.zeros((n_seg, _COEF_ROWS, _COEF_ROWS))
        self.reference_cross = np.zeros((n_seg, _COEF_ROWS, _COEF_ROWS))
        n = shape_curve.segments[0].shape[1]
        self.bases = np.zeros((n_seg, ROWS, n))  # rows 3c + a, zeros, then the ones
        self.bases[:, -1] = 1.0
        for k, (b, r) in enumerate(zip(shape_curve.segments, reference_curve.segments,
                                       strict=True)):
            nb = 3 * len(b)
            basis = self.bases[k, :nb]
            basis[:] = b.transpose(0, 2, 1).reshape(nb, n)
            weighted = basis * weights
            self.grams[k, :nb, :nb] = weighted @ basis.T
            ref = r.transpose(1, 0, 2).reshape(n, -1)
            self.reference_cross[k, :nb, : ref.shape[1]] = weighted @ ref
        self._float32_bases: np.ndarray | None = None
        # De Casteljau's first level runs along the geodesics between consecutive control
        # points, which do not depend on s: their Logs (coefficients) are computed once.
        self.first_logs = np.zeros((n_seg, BLOCKS - 1, _COEF_ROWS, 3))
        for d in np.unique(self.degrees):
            sel = np.flatnonzero(self.degrees == d)
            span = KeyframeSpan.from_gram(self.grams[sel][:, None])
            self.first_logs[sel, :d] = span.log(_UNIT[None, :d], _UNIT[None, 1 : d + 1])
        self.first_angles = np.sqrt(np.maximum(np.einsum(
            "skij,skij->sk", self.first_logs,
            self.grams[:, None] @ self.first_logs), 0.0))

    @property
    def n_vertices(self) -> int:
        return self.bases.shape[2]

    def control_points(self, k: int) -> np.ndarray:
        """Control pre-shapes of segment k, shape (d + 1, N, 3)."""
        rows = 3 * (self.degrees[k] + 1)
        return self.bases[k, :rows].reshape(-1, 3, self.n_vertices).transpose(0, 2, 1)

    def coefficients(self, idx: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Gauge-fixed coefficients Z (F, 12, 3) of the shape curve at segments idx and local
        parameters s (:func:`~morph.curves.segment_index`): the pre-shape of frame f is
        ``bases[idx[f], :12].T @ Z[f]`` (rows past 3 (d + 1) are zero in both). Vectorised over
        the frames: a few dozen array operations on (F, 12, 3) arrays whatever N is.
        """
        z = np.empty((len(s), _COEF_ROWS, 3))
        deg = self.degrees[idx]
        for d in np.unique(deg):
            sel = np.flatnonzero(deg == d)
            k, t = idx[sel], s[sel][:, None]
            # First level: Exp_{B_c}(t Log_{B_c} B_{c+1}) = cos(t θ) B_c + sinc(t θ) t Log.
            angle = t * self.first_angles[k, :d]
            level = (np.cos(angle)[..., None, None] * _UNIT[:d]
                     + (sinc(angle) * t)[..., None, None] * self.first_logs[k, :d])
            span = KeyframeSpan.from_gram(self.grams[k][:, None])
            z[sel] = de_casteljau_batch(span, level, s[sel])
        # The reference curve's point as coefficients over its own control points (Bernstein
        # weights times identity blocks), then the rotation onto it.
        ref = np.zeros((len(s), _COEF_ROWS, 3))
        rdeg = self.reference_degrees[idx]
        for d in np.unique(rdeg):
            sel = np.flatnonzero(rdeg == d)
            ref[sel] = np.einsum("fc,cij->fij", bernstein(int(d), s[sel]), _UNIT[: d + 1])
        cross = np.swapaxes(z, -1, -2) @ (self.reference_cross[idx] @ ref)
        return z @ rotation_from_cross(cross)

    def vertices(self, idx: np.ndarray, b: np.ndarray, offset: np.ndarray,
                 dtype: np.dtype) -> np.ndarray:
        """Frames ``bases[idx[f]].T @ [b[f]; offset[f]]``, shape (F, N, 3), in ``dtype``.

        b : (F, 12, 3) coefficients (zero below a segment's rows), offset : (F, 3).

        Each run of consecutive frames in one segment is one GEMM: the run's coefficients
        (3G × 13, a frame's three coordinates as rows) times the segment's basis (13 × N),
        written straight into its rows of a (3F, N) array. The frames are that array's
        (F, N, 3) view (strides (24 N, 8, 8 N) in float64; each frame one contiguous block):
        no BLAS product writes the (F, N, 3) layout itself with fewer than 3 times the
        multiply-adds (the Kronecker-expanded basis), and a transposing copy costs more than
        the product (``benchmarks/RESULTS.md``, "Frames").
        """
        n, f = self.n_vertices, len(idx)
        coef = np.concatenate([b, offset[:, None, :]], axis=1).astype(dtype, copy=False)
        bases = self.bases if dtype == np.float64 else self._bases_float32()
        out = np.empty((3 * f, n), dtype=dtype)
        starts = np.flatnonzero(np.diff(idx, prepend=-1))
        for a, e in zip(starts, np.r_[starts[1:], f], strict=True):
            rows = coef[a:e].transpose(0, 2, 1).reshape(3 * (e - a), ROWS)
            np.matmul(rows, bases[idx[a]], out=out[3 * a : 3 * e])
        return out.reshape(f, 3, n).transpose(0, 2, 1)

    def _bases_float32(self) -> np.ndarray:
        if self._float32_bases is None:
            self._float32_bases = self.bases.astype(np.float32)
        return self._float32_bases
