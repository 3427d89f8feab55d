"""Mesh morphing in Kendall shape space: keyframes in, C1 world-space frames out.

A frame is

    X(t) = c(t) + s(t) · Z(t) · O(t)

with c the weighted centroid (a C1 curve in R^3), s the size (a C1 curve of log s), O an SO(3)
curve, and Z(t) a pre-shape on the C1 shape curve. All four are built by
:func:`morph.interpolate` with the same method, through the keyframes' values.

The gauge (NOTES section 8): the shape curve is defined only up to rotation, and geodesic
de Casteljau with an alignment at each step ends a segment on the next keyframe turned by some
rotation. So the keyframe pre-shapes are first aligned in sequence (each onto the previous one),
which gives the SO(3) keyframes O_j (the rotation back to each keyframe's world orientation), and
every point of the shape curve is turned onto a *reference curve*: the Euclidean cubic spline of
the aligned pre-shapes (no alignment inside). At a keyframe time that returns the aligned keyframe
exactly; in between it is C1 because both curves are.

Fast path: every pre-shape involved lies in the span of the K aligned keyframes, so the curves are
built on :class:`~morph.shapes.span.KeyframeSpan` (3K×3 coefficients, O(K^2) per step), and the
frames come out of one matrix product with a Kronecker-expanded basis (translation folded in).
:func:`reference_frames` is the straightforward implementation on full vertex arrays; the tests
check that both agree.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import CutLocusError, InvalidInputError, KeyframeError
from ..manifolds import SO3, Euclidean, KendallShapes
from ..spline import METHODS, PiecewiseBezier, check_times, interpolate
from .keyframes import as_float_array, load_keyframes, write_sequence
from .span import KeyframeSpan
from .weights import vertex_weights

__all__ = ["MeshMorph", "reference_frames", "BASELINES", "POSES"]

#: Vertex-space baselines, for comparison: they ignore shape space and pose.
BASELINES = ("linear", "vertex-spline")
POSES = ("interpolate", "fixed")


#: The most frames one call may ask for (about an hour at 24 fps).
MAX_FRAMES = 100_000


def _check_dtype(dtype) -> np.dtype:
    try:
        dtype = np.dtype(dtype)
    except TypeError:
        dtype = None
    if dtype not in (np.dtype(np.float64), np.dtype(np.float32)):
        raise InvalidInputError(f"`dtype` must be float64 or float32, got {dtype}")
    return dtype


def _physical_memory() -> int:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return 2**62


#: A pose curve that leaves the keyframes' range by more than this factor (sizes) or this many
#: extents (positions) is an error: it happens with very uneven keyframe times.
MAX_EXCURSION = 10.0
#: Likewise for the blend weights of the vertex baselines (the natural spline's stay below 1.3).
MAX_BLEND_WEIGHT = 10.0


def _check_excursion(curve: PiecewiseBezier, measure, limit: float, what: str) -> None:
    """Sample the curve densely; raise if ``measure`` of a sample exceeds ``limit``."""
    n = 32 * len(curve.segments)
    t0, t1 = curve.times[0], curve.times[-1]
    ts = np.linspace(t0, t1, n + 1)
    worst = measure(curve(ts))
    i = int(np.argmax(worst))
    if worst[i] > limit:
        seg = int(min(np.searchsorted(curve.times, ts[i], side="right") - 1,
                      len(curve.segments) - 1))
        raise InvalidInputError(
            f"the keyframe times are too uneven: between times {curve.times[seg]:g} and "
            f"{curve.times[seg + 1]:g} {what} would reach {worst[i]:.3g} (limit {limit:g}); "
            "space the times more evenly, add keyframes or use method 'geodesic'")


def _align_in_sequence(z: np.ndarray, full: KendallShapes):
    """Turn each pre-shape onto the previous (aligned) one; return the aligned pre-shapes and
    the rotations O_j with z_j = aligned_j @ O_j."""
    aligned = [z[0]]
    rotations = [np.eye(3)]
    for j in range(1, len(z)):
        r, _ = full.kabsch(aligned[-1], z[j])
        aligned.append(z[j] @ r)
        rotations.append(r.T)
    return np.stack(aligned), np.stack(rotations)


class MeshMorph:
    """A C1 morph between keyframe meshes that share connectivity.

    Parameters
    ----------
    keyframes : sequence
        Paths, trimesh / pyvista meshes or (N, 3) vertex arrays (see :func:`load_keyframes`).
    faces : array_like, shape (M, 3), optional
        Needed when the keyframes are plain arrays.
    times : array_like, optional
        Keyframe times, strictly increasing, default 0, 1, ..., K - 1 (closed: K + 1 entries, the
        last being the time of return to the first keyframe).
    method : {"optimal", "alpha", "geodesic", "linear", "vertex-spline"}, default: "optimal"
        The curve method in shape space (see :func:`morph.interpolate`), or one of the two vertex
        baselines: "linear" (piecewise linear blend of vertex positions, what most animation tools
        do) and "vertex-spline" (natural cubic spline of vertex positions).
    closed : bool, default: False
        Loop back to the first keyframe.
    weights : "area", "uniform" or array_like, default: "area"
        Vertex weights of the shape metric (see :func:`vertex_weights`).
    pose : {"interpolate", "fixed"}, default: "interpolate"
        "interpolate": centroid, size (log scale) and orientation (SO(3)) follow C1 curves through
        the keyframes' values, so every keyframe is reproduced in world coordinates. "fixed":
        every frame in the first keyframe's position and orientation; only shape and size change.

    Attributes
    ----------
    keyframes : ndarray (K, N, 3)
    faces : ndarray (M, 3)
    times : ndarray (K,) or (K + 1,) when closed
    weights : ndarray (N,)
        The vertex weights of the shape metric (sum 1).
    shape_curve : PiecewiseBezier
        The C1 curve in shape space, on :class:`KeyframeSpan` coefficients:
        ``span.vertices(shape_curve(t))`` are pre-shapes (before the gauge fix, see
        :meth:`shapes` for the gauge-fixed ones). Not built for the baselines.
    span : KeyframeSpan
    reference_curve, log_size_curve, centroid_curve, orientation_curve : PiecewiseBezier
        The gauge reference and the pose curves (the last two only with pose="interpolate").
    centroids, sizes, orientations, aligned_preshapes : ndarray
        The keyframes' weighted centroids (K, 3), sizes (K,), world rotations O_j (K, 3, 3) and
        sequentially aligned pre-shapes (K, N, 3): keyframe j = c_j + s_j P_j O_j.
    blend_curve : PiecewiseBezier
        Baselines only: the blend weights of the keyframes as a curve in R^K.

    Examples
    --------
    >>> from morph import MeshMorph
    >>> m = MeshMorph.from_files(["a.obj", "b.obj", "c.obj"])   # doctest: +SKIP
    >>> frames = m.frames(m.sample_times(60))                   # doctest: +SKIP
    """

    def __init__(
        self,
        keyframes: Sequence,
        faces=None,
        times=None,
        method: str = "optimal",
        closed: bool = False,
        weights="area",
        pose: str = "interpolate",
    ):
        if method not in METHODS + BASELINES:
            raise InvalidInputError(
                f"`method` must be one of {', '.join(METHODS + BASELINES)}, got {method!r}")
        if pose not in POSES:
            raise InvalidInputError(f"`pose` must be one of {', '.join(POSES)}, got {pose!r}")
        keyframes = list(keyframes)
        vertices, self.faces = load_keyframes(keyframes, faces)
        #: The keyframe files (if given as paths): outputs never overwrite them.
        self.source_paths = tuple(Path(k) for k in keyframes if isinstance(k, str | os.PathLike))
        self.keyframes = np.stack(vertices)
        self.method, self.closed, self.pose = method, bool(closed), pose
        self.times = check_times(times, len(vertices), self.closed)
        self._weights_option = weights
        if isinstance(weights, str):
            if weights not in ("area", "uniform"):
                raise InvalidInputError(
                    f"`weights` must be 'area', 'uniform' or an array, got {weights!r}")
        else:  # arrays are cheap to check: do it now, for every method
            self.weights = vertex_weights(vertices, self.faces, weights)
        if method in BASELINES:
            self._build_baseline()
        else:
            self._build_shape_morph()

    @classmethod
    def from_files(cls, paths: Iterable[str | os.PathLike], **options) -> MeshMorph:
        """Morph between keyframe mesh files (OBJ/PLY/OFF...); options as for the constructor."""
        return cls(list(paths), **options)

    # -- construction ------------------------------------------------------------------------
    def _curve(self, points, manifold, method=None) -> PiecewiseBezier:
        return interpolate(points, manifold, self.times, method or self.method, self.closed)

    def _build_baseline(self) -> None:
        k = len(self.keyframes)
        # Blend weights as a curve through the unit vectors: linear -> hat functions,
        # vertex-spline -> the natural (periodic) cubic spline's cardinal functions.
        self.blend_curve = self._curve(np.eye(k), Euclidean(k),
                                       "geodesic" if self.method == "linear" else "optimal")
        _check_excursion(self.blend_curve, lambda w: np.abs(w).max(axis=1), MAX_BLEND_WEIGHT,
                         "a vertex's blend weight")

    def _build_shape_morph(self) -> None:
        k, n, _ = self.keyframes.shape
        full = KendallShapes(n, weights=self.weights)
        self.centroids = full.centroid(self.keyframes)
        centred = self.keyframes - self.centroids[:, None, :]
        self.sizes = full.centroid_size(centred)
        aligned, self.orientations = _align_in_sequence(centred / self.sizes[:, None, None], full)
        self.aligned_preshapes = aligned
        self.span = KeyframeSpan(aligned, self.weights)
        coeffs = np.stack([self.span.keyframe(j) for j in range(k)])
        try:
            self.shape_curve = self._curve(coeffs, self.span)
        except CutLocusError:
            raise KeyframeError(
                "two consecutive keyframes are at the maximal shape distance, where the "
                "shape-space geodesic is not unique; add a keyframe in between") from None
        self.reference_curve = self._curve(
            coeffs, Euclidean(*self.span.point_shape),
            "geodesic" if self.method == "geodesic" else "optimal")
        self.log_size_curve = self._curve(np.log(self.sizes)[:, None], Euclidean(1))
        lo, hi = np.log(self.sizes.min()), np.log(self.sizes.max())
        _check_excursion(
            self.log_size_curve,
            lambda x: np.exp(np.maximum(x[:, 0] - hi, lo - x[:, 0])), MAX_EXCURSION,
            "the size (relative to the keyframes' range)")
        if self.pose == "interpolate":
            self.centroid_curve = self._curve(self.centroids, Euclidean(3))
            # In units of the largest size (coordinates may be ~1e200: no squares of them).
            unit = float(self.sizes.max())
            box_lo, box_hi = self.centroids.min(axis=0) / unit, self.centroids.max(axis=0) / unit
            reach = float(np.linalg.norm(box_hi - box_lo)) + 1.0
            _check_excursion(
                self.centroid_curve,
                lambda c: np.linalg.norm(np.maximum(c / unit - box_hi, 0)
                                         + np.maximum(box_lo - c / unit, 0), axis=1) / reach,
                MAX_EXCURSION,
                "the position (outside the keyframes' positions, relative to their extent)")
            try:
                self.orientation_curve = self._curve(self.orientations, SO3())
            except CutLocusError:
                raise KeyframeError(
                    "two consecutive keyframes are turned by a half-turn relative to each other: "
                    "the direction of turning is ambiguous; add a keyframe in between or use "
                    "pose='fixed'") from None

    @cached_property
    def weights(self) -> np.ndarray:
        """Vertex weights of the shape metric (sum 1), see :func:`vertex_weights`. Computed on
        first use: the vertex baselines never need them."""
        return vertex_weights(list(self.keyframes), self.faces, self._weights_option)

    # -- evaluation --------------------------------------------------------------------------
    @property
    def n_vertices(self) -> int:
        return self.keyframes.shape[1]

    def sample_times(self, n_frames: int) -> np.ndarray:
        """n_frames equally spaced times over the morph: [t_0, t_n] for an open morph, and
        [t_0, t_n) for a closed one (its last frame would repeat the first)."""
        if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer):
            raise InvalidInputError(f"the number of frames must be an integer, got {n_frames!r}")
        if not 1 <= n_frames <= MAX_FRAMES:
            raise InvalidInputError(
                f"the number of frames must be in 1..{MAX_FRAMES}, got {n_frames}")
        return np.linspace(self.times[0], self.times[-1], int(n_frames), endpoint=not self.closed)

    def _check_ts(self, ts) -> np.ndarray:
        ts = as_float_array(ts, "`ts`") if np.size(ts) else np.empty(0)
        ts = np.atleast_1d(ts)
        if ts.ndim != 1:
            raise InvalidInputError(f"`ts` must be a 1-D array of times, got shape {ts.shape}")
        return ts

    def shape_coefficients(self, ts) -> np.ndarray:
        """Gauge-fixed pre-shapes Z(t) as span coefficients, shape (F, 3K, 3)."""
        a = self.shape_curve(ts)
        r, _ = self.span.kabsch(self.reference_curve(ts), a)
        return a @ r

    def shapes(self, ts) -> np.ndarray:
        """Pre-shapes Z(t) of the frames (centred, unit weighted norm), shape (F, N, 3)."""
        if self.method in BASELINES:
            full = KendallShapes(self.n_vertices, weights=self.weights)
            return full.project(self.frames(ts))
        return self.span.vertices(self.shape_coefficients(self._check_ts(ts)))

    def _pose(self, ts):
        """Size (F,), orientation (F, 3, 3) and centroid (F, 3) at each time."""
        size = np.exp(self.log_size_curve(ts)[:, 0])
        if self.pose == "interpolate":
            return size, self.orientation_curve(ts), self.centroid_curve(ts)
        f = len(ts)
        return size, np.broadcast_to(self.orientations[0], (f, 3, 3)), np.broadcast_to(
            self.centroids[0], (f, 3))

    def _frame_coefficients(self, ts) -> np.ndarray:
        """Rows of the frame GEMM: frame f = row f @ basis, shape (F, n_basis)."""
        if self.method in BASELINES:
            return self.blend_curve(ts)
        z = self.shape_coefficients(ts)
        size, rot, centre = self._pose(ts)
        b = (z @ rot) * size[:, None, None]
        return np.concatenate([b.reshape(len(ts), -1), centre], axis=1)

    #: Above this many bytes the Kronecker-expanded basis is not built (it is (9K + 3) x 3N):
    #: frames then come from three GEMMs on the compact (3K x N) basis, a few times slower.
    EXPANDED_BASIS_MAX_BYTES = 256 * 2**20

    @property
    def _use_expanded_basis(self) -> bool:
        if self.method in BASELINES:
            return True
        rows = 9 * len(self.keyframes) + 3
        return rows * 3 * self.n_vertices * 8 <= self.EXPANDED_BASIS_MAX_BYTES

    @cached_property
    def _compact_basis(self) -> np.ndarray:
        """P^T, shape (3K, N): row 3j + a is coordinate a of keyframe j's aligned pre-shape."""
        return np.ascontiguousarray(self.span.basis_flat.T)

    @cached_property
    def _basis(self) -> np.ndarray:
        """The matrix that turns coefficient rows into flattened frames (F, 3N).

        Baselines: the keyframes themselves, (K, 3N). Shape morph: the Kronecker-expanded span
        basis E[(3j + a, c), (n, b)] = P_j[n, a] δ_cb, plus three rows of ones that add the
        centroid, (9K + 3, 3N): the whole frame, pose included, is one row times this matrix,
        and all frames are one contiguous GEMM.
        """
        n = self.n_vertices
        if self.method in BASELINES:
            return self.keyframes.reshape(len(self.keyframes), 3 * n)
        pf = self.span.basis_flat  # (N, 3K)
        expanded = np.zeros((pf.shape[1], 3, n, 3))
        for c in range(3):
            expanded[:, c, :, c] = pf.T
        ones = np.zeros((3, n, 3))
        for c in range(3):
            ones[c, :, c] = 1.0
        return np.concatenate([expanded.reshape(-1, 3 * n), ones.reshape(3, 3 * n)])

    def _basis_as(self, dtype) -> np.ndarray:
        dtype = np.dtype(dtype)
        if dtype == np.float64:
            return self._basis
        cache = self.__dict__.setdefault("_basis_cache", {})
        if dtype not in cache:
            cache[dtype] = self._basis.astype(dtype)
        return cache[dtype]

    def frames(self, ts, dtype=np.float64) -> np.ndarray:
        """Vertices of the frames at times ts, shape (len(ts), N, 3), in one matrix product.

        ``dtype``: float64 (default) or float32. An empty ``ts`` gives an empty array. For more
        frames than fit in memory use :meth:`iter_frames`.
        """
        ts = self._check_ts(ts)
        dtype = _check_dtype(dtype)
        if len(ts) == 0:
            return np.empty((0, self.n_vertices, 3), dtype=dtype)
        need = len(ts) * self.n_vertices * 3 * dtype.itemsize
        if need > _physical_memory():
            raise InvalidInputError(
                f"{len(ts)} frames of {self.n_vertices} vertices need {need / 2**30:.1f} GiB, "
                "more than this machine's memory; use iter_frames to stream them")
        rows = self._frame_coefficients(ts).astype(dtype, copy=False)
        if self._use_expanded_basis:
            return (rows @ self._basis_as(dtype)).reshape(len(ts), self.n_vertices, 3)
        n_coef = 9 * len(self.keyframes)
        b = rows[:, :n_coef].reshape(len(ts), -1, 3)
        basis = self._compact_basis.astype(dtype, copy=False)
        out = np.empty((len(ts), self.n_vertices, 3), dtype=dtype)
        for c in range(3):
            out[:, :, c] = b[:, :, c] @ basis + rows[:, n_coef + c : n_coef + c + 1]
        return out

    def frame(self, t: float) -> np.ndarray:
        """Vertices of the frame at time t, shape (N, 3)."""
        return self.frames(np.array([float(t)]))[0]

    def iter_frames(self, ts, chunk: int = 16, dtype=np.float64) -> Iterator[np.ndarray]:
        """Frames one at a time, computed ``chunk`` at a time: memory does not grow with len(ts)."""
        ts = self._check_ts(ts)
        if isinstance(chunk, bool) or not isinstance(chunk, int | np.integer) or chunk < 1:
            raise InvalidInputError(f"`chunk` must be a positive integer, got {chunk!r}")
        _check_dtype(dtype)
        for start in range(0, len(ts), chunk):
            yield from self.frames(ts[start : start + chunk], dtype=dtype)

    def export(self, directory, n_frames: int | None = None, ts=None, fmt: str = "ply", *,
               force: bool = False) -> list[Path]:
        """Write the mesh sequence (frames with the keyframes' faces) as PLY or OBJ files
        ``frame-0000.ply``, ... (see :func:`write_sequence`: a previous sequence in the folder is
        replaced whole, other files are never touched, the keyframe files never overwritten)."""
        if ts is None:
            ts = self.sample_times(n_frames if n_frames is not None else 60)
        return write_sequence(directory, self.iter_frames(ts), self.faces, fmt=fmt,
                              inputs=self.source_paths, force=force)

    def __repr__(self) -> str:
        k, n, _ = self.keyframes.shape
        return (f"MeshMorph({k} keyframes, {n} vertices, method={self.method!r}, "
                f"pose={self.pose!r}{', closed' if self.closed else ''})")


def reference_frames(morph: MeshMorph, ts, chunk: int = 8) -> np.ndarray:
    """The frames of a morph computed the straightforward way, on full vertex arrays.

    Same construction as :class:`MeshMorph` but with no span trick: the shape curve is built and
    evaluated with geodesic de Casteljau on (N, 3) pre-shapes in ``KendallShapes(N, weights)``,
    the reference curve on (N, 3) arrays, and the pose applied to the vertex arrays. O(N) per
    de Casteljau step: slow, and the oracle for the fast path. Evaluated ``chunk`` frames at a
    time to bound memory.
    """
    ts = np.atleast_1d(np.asarray(ts, dtype=float))
    n = morph.n_vertices
    if morph.method in BASELINES:
        curve = morph._curve(morph.keyframes, Euclidean(n, 3),
                             "geodesic" if morph.method == "linear" else "optimal")
        return np.concatenate([curve(ts[i : i + chunk]) for i in range(0, len(ts), chunk)])
    full = KendallShapes(n, weights=morph.weights)
    shape = morph._curve(morph.aligned_preshapes, full)
    ref_method = "geodesic" if morph.method == "geodesic" else "optimal"
    reference = morph._curve(morph.aligned_preshapes, Euclidean(n, 3), ref_method)
    out = np.empty((len(ts), n, 3))
    for i in range(0, len(ts), chunk):
        part = ts[i : i + chunk]
        z = shape(part)
        r, _ = full.kabsch(reference(part), z)
        size, rot, centre = morph._pose(part)
        out[i : i + chunk] = centre[:, None, :] + size[:, None, None] * (z @ r @ rot)
    return out
