"""Composite Bézier curves on a manifold: one segment per knot interval, evaluated by geodesic
de Casteljau, and the checks of knot times."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InvalidInputError
from ..manifolds import Manifold
from ..types import ArrayLike
from .bezier import de_casteljau_batch

__all__ = ["PiecewiseBezier", "check_times", "segment_index", "inner_control_steps",
           "MIN_INTERVAL", "MIN_SPAN", "MAX_TIME"]

#: Bounds on knot times: no interval shorter than MIN_INTERVAL of the whole span (the curves'
#: velocities scale as 1/interval), a span of at least MIN_SPAN, no time beyond MAX_TIME.
MIN_INTERVAL = 1e-9
MIN_SPAN = 1e-9
MAX_TIME = 1e15


class PiecewiseBezier:
    """A composite Bézier curve on a manifold, one segment per knot interval.

    Parameters
    ----------
    manifold : Manifold
    times : array_like, shape (n_segments + 1,)
    segments : sequence of array_like, each (d_i + 1, *point_shape)
    closed : bool, default: False
    method : str, default: ""
    alpha, directions : ndarray, optional
    knot_velocities : ndarray, optional
        The velocity w_i at each data point, shape (n_points, *tangent_shape), when the
        inner control points are Exp_{p_i}(+-h / d w_i) (see :func:`inner_control_steps`).

    Attributes
    ----------
    manifold : Manifold
    times : ndarray, shape (n_segments + 1,)
        Knot times; segment i runs over [times[i], times[i+1]].
    segments : list of ndarray
        Segment i has shape (d_i + 1, *point_shape); its first and last entries are the data
        points it joins.
    closed : bool
        Whether the curve returns to its first point; then ``c(t)`` is periodic.
    method : str
    alpha, directions : ndarray or None
        ``method="alpha"`` only: the optimal alpha_i and the directions v_i (knot velocity
        alpha_i v_i).
    knot_velocities : ndarray or None
        The curve's velocity at each data point (None for curves not built from one, such
        as the piecewise geodesic).
    """

    def __init__(self, manifold: Manifold, times: ArrayLike, segments: Sequence[ArrayLike], *,
                 closed: bool = False,
                 method: str = "", alpha: np.ndarray | None = None,
                 directions: np.ndarray | None = None, tension: np.ndarray | None = None,
                 tension_choice=None, knot_velocities: np.ndarray | None = None):
        self.manifold = manifold
        self.times = np.asarray(times, dtype=float)
        self.segments = [np.asarray(s, dtype=float) for s in segments]
        self.closed = bool(closed)
        self.method = method
        self.alpha, self.directions = alpha, directions
        self.tension, self.tension_choice = tension, tension_choice
        self.knot_velocities = knot_velocities

    def __repr__(self) -> str:
        degrees = sorted({len(s) - 1 for s in self.segments})
        return (f"PiecewiseBezier({self.manifold!r}, {len(self.segments)} segments of degree "
                f"{degrees}, t in [{self.times[0]:g}, {self.times[-1]:g}]"
                f"{', closed' if self.closed else ''}, method={self.method!r})")

    @property
    def points(self) -> np.ndarray:
        """The data points, shape (n_points, *point_shape)."""
        pts = [s[0] for s in self.segments]
        if not self.closed:
            pts.append(self.segments[-1][-1])
        return np.stack(pts)

    def segment_index(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Segment index and local parameter s in [0, 1] of each time (array in, arrays out)."""
        return segment_index(self.times, self.closed, t)

    def __call__(self, t):
        """Point(s) of the curve: a float gives one point, a 1-D array of m times an array of shape
        (m, *point_shape). One vectorised de Casteljau per distinct segment degree."""
        scalar = np.ndim(t) == 0
        if np.ndim(t) > 1:
            raise InvalidInputError(f"`t` must be a float or a 1-D array, got shape {np.shape(t)}")
        idx, s = self.segment_index(t)
        out = np.empty((len(s),) + self.manifold.point_shape)
        by_degree: dict[int, list[int]] = {}
        for i, seg in enumerate(self.segments):
            by_degree.setdefault(len(seg), []).append(i)
        for seg_ids in by_degree.values():
            stack = np.stack([self.segments[i] for i in seg_ids])
            local = np.full(len(self.segments), -1)
            local[seg_ids] = np.arange(len(seg_ids))
            sel = np.flatnonzero(local[idx] >= 0)
            if sel.size:
                out[sel] = de_casteljau_batch(self.manifold, stack[local[idx[sel]]], s[sel])
        return out[0] if scalar else out



def inner_control_steps(i: int, n_points: int, length: float, degree: int
                        ) -> list[tuple[int, float]]:
    """The inner control points of segment i as (knot k, step c): the point Exp_{p_k}(c w_k).

    Segment i of degree d and length h joins p_i to p_j (j = i + 1, cyclic): a cubic has
    (i, h/3) and (j, -h/3); a quadratic only the one at its inner end, (j, -h/2) for the
    first segment and (i, h/2) for the last, which is how the 2014 method's open curves end.
    """
    j = (i + 1) % n_points
    if degree == 3:
        return [(i, length / 3), (j, -length / 3)]
    if degree == 2:
        return [(j, -length / 2)] if i == 0 else [(i, length / 2)]
    return []


def segment_index(times: np.ndarray, closed: bool, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Segment index and local parameter s in [0, 1] of each time t, for knots ``times``
    (periodic when ``closed``; otherwise t must lie in [times[0], times[-1]]).

    Parameters
    ----------
    times : ndarray, shape (n_segments + 1,)
    closed : bool
    t : float or array_like, shape (m,)

    Returns
    -------
    idx : ndarray of int, shape (m,)
    s : ndarray, shape (m,)
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    t0, t1 = times[0], times[-1]
    if not np.all(np.isfinite(t)):
        raise InvalidInputError("`t` contains NaN or Inf")
    if closed:
        t = t0 + np.mod(t - t0, t1 - t0)
    else:
        slack = 1e-12 * max(1.0, t1 - t0)
        if np.any(t < t0 - slack) or np.any(t > t1 + slack):
            raise InvalidInputError(
                f"`t` must lie in [{t0:g}, {t1:g}], got values in [{t.min():g}, {t.max():g}]")
    idx = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    s = np.clip((t - times[idx]) / (times[idx + 1] - times[idx]), 0.0, 1.0)
    return idx, s


def check_times(times: ArrayLike | None, n_points: int, closed: bool) -> np.ndarray:
    """Knot times as a float array: default 0, 1, ...; else 1-D, finite, strictly increasing,
    with one entry per point (one more when closed: the time of return to the first point).

    Parameters
    ----------
    times : array_like or None
    n_points : int
    closed : bool

    Returns
    -------
    ndarray
    """
    nt = n_points + (1 if closed else 0)
    if times is None:
        return np.arange(nt, dtype=float)
    try:
        t = np.asarray(times, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"`times` must be numbers, got {times!r}") from None
    if t.ndim != 1 or len(t) != nt:
        raise InvalidInputError(
            f"`times` must be 1-D with {nt} entries for {n_points} points"
            f"{' (closed: one more, the time of return)' if closed else ''}, got shape "
            f"{t.shape}"
        )
    if not np.all(np.isfinite(t)):
        raise InvalidInputError("`times` contains NaN or Inf")
    if np.any(np.abs(t) > MAX_TIME):
        raise InvalidInputError(f"`times` must lie within +-{MAX_TIME:g}")
    h = np.diff(t)
    if np.any(h <= 0):
        raise InvalidInputError("`times` must be strictly increasing")
    span = t[-1] - t[0]
    if span < MIN_SPAN:
        raise InvalidInputError(f"`times` span {span:g}, less than {MIN_SPAN:g}: scale them up")
    i = int(np.argmin(h))
    if h[i] < MIN_INTERVAL * span:
        raise InvalidInputError(
            f"`times` {t[i]:g} and {t[i + 1]:g} are too close (interval {h[i]:g} for a span of "
            f"{span:g}); space the keyframe times apart")
    return t
