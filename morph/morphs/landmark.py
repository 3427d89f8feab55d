"""Morphs of landmark configurations (2-D or 3-D): the paper's own application, from files.

The same construction as :class:`~morph.morphs.mesh_morph.MeshMorph` on k points in R^d,
without faces or vertex weights (uniform, the classical Kendall metric): the configurations are
centred, scaled to unit centroid size and aligned in sequence, the C1 curve runs through them in
Kendall shape space (SO(d) quotient), each point is turned onto the reference curve (the
Euclidean spline of the aligned configurations) to fix the gauge, and the centroid size follows a
C1 curve of its logarithm. The frame is steady: the configurations are shown in the first one's
orientation, centred at its centroid. ``method="linear"`` or ``"vertex-spline"`` blends the
aligned configurations instead (the baseline).

Reference: P.-Y. Gousenbourger, C. Samir, P.-A. Absil, *Piecewise-Bézier C1 interpolation on
Riemannian manifolds with application to 2D shape morphing*, ICPR 2014.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence

import numpy as np

from ..curves import METHODS, check_times, interpolate
from ..errors import InvalidInputError, KeyframeError
from ..io.arrays import as_float_array
from ..io.landmarks import Landmarks, load_landmarks
from ..machine import check_memory
from ..manifolds import Euclidean, KendallShapes
from ..types import ArrayLike
from .base import sample_times
from .blend import BLENDS
from .kendall import gauge_curves
from .pose import align_in_sequence

__all__ = ["LandmarkMorph"]

#: Arrays of the frames' size that frames() holds at once (shape curve, reference, result).
FRAME_TEMPORARIES = 6


class LandmarkMorph:
    """A C1 morph through landmark configurations in Kendall shape space.

    Parameters
    ----------
    configurations : Landmarks, path(s) of landmark files, or array_like (K, k, d)
        K >= 2 configurations of k >= 3 landmarks in d = 2 or 3 dimensions, in order.
    times : array_like, optional
        As for :class:`~morph.MeshMorph`.
    method : str, default: "optimal"
        A curve method (``"optimal"``, ``"alpha"``, ``"geodesic"``) or a blend of the aligned
        configurations (``"linear"``, ``"vertex-spline"``).
    closed : bool, default: False

    Attributes
    ----------
    keyframes : ndarray, shape (K, k, d)
        The configurations as drawn: aligned in sequence, at their centroid sizes, centred at
        the first one's centroid ``origin``.
    ids : tuple of str
    times : ndarray
    """

    def __init__(self, configurations, *, times: ArrayLike | None = None,
                 method: str = "optimal", closed: bool = False):
        ids = None
        if isinstance(configurations, Landmarks):
            xs, ids = configurations.coords, configurations.ids
        elif isinstance(configurations, str | os.PathLike) or (
                isinstance(configurations, Sequence) and configurations
                and all(isinstance(c, str | os.PathLike) for c in configurations)):
            paths = ([configurations] if isinstance(configurations, str | os.PathLike)
                     else list(configurations))
            sets = [load_landmarks(p) for p in paths]
            if len({s.coords.shape[1:] for s in sets}) > 1:
                raise KeyframeError("the landmark files differ in landmark count or dimension")
            xs = np.concatenate([s.coords for s in sets])
            ids = tuple(i for s in sets for i in s.ids)
        else:
            xs = as_float_array(configurations, "`configurations`")
        if xs.ndim != 3 or xs.shape[2] not in (2, 3) or xs.shape[1] < 3:
            raise InvalidInputError(f"landmark configurations must have shape (K, k >= 3, 2 or "
                                    f"3), got {xs.shape}")
        if len(xs) < 2:
            raise KeyframeError(f"at least two configurations are needed, got {len(xs)}")
        if not np.all(np.isfinite(xs)):
            raise InvalidInputError("the configurations contain NaN or Inf")
        if method not in METHODS + BLENDS:
            raise InvalidInputError(f"`method` must be one of {', '.join(METHODS + BLENDS)}, "
                                    f"got {method!r}")
        self.method, self.closed = method, bool(closed)
        self.ids = tuple(ids) if ids is not None else tuple(str(i + 1) for i in range(len(xs)))
        k, d = xs.shape[1:]
        self.space = KendallShapes(k, d)
        self.times = check_times(times, len(xs), self.closed)
        centred = xs - self.space.centroid(xs)[:, None, :]
        sizes = self.space.centroid_size(centred)
        if np.any(sizes <= 1e-12 * np.abs(xs).max()):
            bad = int(np.argmin(sizes))
            raise KeyframeError(f"configuration {self.ids[bad]!r}: all landmarks coincide")
        aligned, _ = align_in_sequence(centred / sizes[:, None, None], self.space)
        # At the first configuration's centroid: digitised coordinates stay positive.
        self.origin = self.space.centroid(xs[:1])[0]
        self.keyframes = aligned * sizes[:, None, None] + self.origin
        flat = Euclidean(k, d)
        if method in BLENDS:
            self._blend = interpolate(flat, self.keyframes, times=self.times, closed=self.closed,
                                      method="geodesic" if method == "linear" else "optimal")
        else:
            self._blend = None
            self._shape, self._reference = gauge_curves(
                self.space, aligned, lambda x, space, how=method, name="": interpolate(
                    space, x, times=self.times, method=how, closed=self.closed), method)
            self._log_size = interpolate(Euclidean(1), np.log(sizes)[:, None],
                                         times=self.times, method=method, closed=self.closed)

    @property
    def n_landmarks(self) -> int:
        return self.keyframes.shape[1]

    @property
    def dim(self) -> int:
        return self.keyframes.shape[2]

    def sample_times(self, n_frames: int) -> np.ndarray:
        """n_frames equally spaced times (see :func:`~morph.morphs.base.sample_times`)."""
        return sample_times(self.times, self.closed, n_frames)

    def frames(self, ts: ArrayLike) -> np.ndarray:
        """Configurations at times ts, shape (F, k, d)."""
        ts = np.atleast_1d(as_float_array(ts, "`ts`"))
        if ts.ndim != 1:
            raise InvalidInputError(f"`ts` must be 1-D, got shape {ts.shape}")
        k, d = self.keyframes.shape[1:]
        # the frames and a few (F, k, d) temporaries of the shape and pose curves
        check_memory(FRAME_TEMPORARIES * len(ts) * k * d * 8, f"{len(ts):,} frames of {k} "
                     "landmarks", "ask for fewer frames, or use iter_frames to stream them")
        if self._blend is not None:
            return self._blend(ts)
        z = self._shape(ts)
        r, _ = self.space.kabsch(z, self._reference(ts))
        return (z @ r) * np.exp(self._log_size(ts))[:, :, None] + self.origin

    def frame(self, t: float) -> np.ndarray:
        """The configuration at time t, shape (k, d)."""
        return self.frames([float(t)])[0]

    def iter_frames(self, ts: ArrayLike, chunk: int = 64) -> Iterator[np.ndarray]:
        """Configurations one at a time, ``chunk`` computed at once."""
        ts = np.atleast_1d(as_float_array(ts, "`ts`"))
        for start in range(0, len(ts), chunk):
            yield from self.frames(ts[start : start + chunk])

    def __repr__(self) -> str:
        k, n, d = self.keyframes.shape
        return (f"LandmarkMorph({k} configurations, {n} landmarks in {d}-D, "
                f"method={self.method!r}{', closed' if self.closed else ''})")
