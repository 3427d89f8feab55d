"""What every morph between keyframe meshes offers: frames, lazily or at once.

Each morph says how frames come out of its curves (:meth:`KeyframeMorph._compute_frames`):

- :class:`~morph.morphs.blend.VertexBlend`: blends of the keyframes' vertex positions, a row of
  blend weights times the keyframes, all frames in one GEMM;
- :class:`~morph.morphs.kendall.KendallMorph`: the C1 curve in Kendall shape space (each
  segment's frames one product with that segment's basis, :mod:`morph.morphs.segments`), pose
  included;
- :class:`~morph.morphs.deformation_morph.DeformationMorph`: per-face rotations and stretches.

What an exporter may ask of a morph beyond this is in :mod:`morph.morphs.protocols`.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable, Iterator, Sequence
from functools import cached_property
from pathlib import Path

import numpy as np
from numpy.typing import DTypeLike

from ..curves import PiecewiseBezier, check_times, interpolate
from ..curves.interpolate import check_tension
from ..curves.tension import TensionChoice, leave_one_out_tension
from ..errors import InputWarning, InvalidInputError
from ..geometry.texture import TextureCoordinates
from ..geometry.weights import vertex_weights
from ..io.inputs import as_float_array
from ..io.meshes import keyframe_has_normals, keyframe_texture, load_keyframes
from ..machine import blas_threads, check_memory
from ..manifolds import KendallShapes, Manifold
from ..types import ArrayLike, MeshLike, Weights

__all__ = ["KeyframeMorph", "MAX_FRAMES", "WEIGHTS", "DEFAULT_FRAMES", "sample_times"]

#: The most frames one call may ask for (about an hour at 24 fps).
MAX_FRAMES = 100_000
#: The named vertex weights of the shape metric (or an array of N non-negative numbers).
WEIGHTS = ("area", "uniform")
#: Frames of a rendered or exported morph when no count is given.
DEFAULT_FRAMES = 72


def _check_dtype(dtype) -> np.dtype:
    try:
        dtype = np.dtype(dtype)
    except TypeError:
        dtype = None
    if dtype not in (np.dtype(np.float64), np.dtype(np.float32)):
        raise InvalidInputError(f"`dtype` must be float64 or float32, got {dtype}")
    return dtype


def sample_times(times: np.ndarray, closed: bool, n_frames: int) -> np.ndarray:
    """n_frames equally spaced times over knots ``times``: [t_0, t_n] for an open curve, and
    [t_0, t_n) for a closed one (its last frame would repeat the first).

    Parameters
    ----------
    times : ndarray, shape (K,)
    closed : bool
    n_frames : int
        In 1..MAX_FRAMES.

    Returns
    -------
    ndarray, shape (n_frames,)
    """
    if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer):
        raise InvalidInputError(f"the number of frames must be an integer, got {n_frames!r}")
    if not 1 <= n_frames <= MAX_FRAMES:
        raise InvalidInputError(
            f"the number of frames must be in 1..{MAX_FRAMES}, got {n_frames}")
    return np.linspace(times[0], times[-1], int(n_frames), endpoint=not closed)


def warn_input(messages) -> None:
    """Warn (:class:`~morph.errors.InputWarning`) with each message that is not None."""
    for text in messages:
        if text is not None:
            warnings.warn(InputWarning(text), stacklevel=3)


def check_excursion(curve: PiecewiseBezier, measure, limit: float, what: str, hint: str, *,
                    warn_at: float | None = None) -> str | None:
    """Sample the curve densely; raise if ``measure`` of a sample exceeds ``limit``; return
    the text of a warning if it exceeds ``warn_at`` (the caller warns once every check has
    passed, so that an error is never preceded by a warning), else None.

    Very uneven keyframe times make cubic curves overshoot wildly (a size 10^7 times the
    keyframes'): this turns that into a clear error naming the interval, and a milder
    overshoot (frames 7 times as wide as the keyframes for times 0, 0.01, 1) into a warning.
    """
    n = 32 * len(curve.segments)
    ts = np.linspace(curve.times[0], curve.times[-1], n + 1)
    worst = measure(curve(ts))
    i = int(np.argmax(worst))
    seg = int(min(np.searchsorted(curve.times, ts[i], side="right") - 1,
                  len(curve.segments) - 1))
    where = f"between times {curve.times[seg]:g} and {curve.times[seg + 1]:g}"
    if worst[i] > limit:
        raise InvalidInputError(
            f"the keyframe times are too uneven: {where} {what} would reach {worst[i]:.3g} "
            f"(limit {limit:g}); space the times more evenly, add keyframes or use {hint}")
    if warn_at is not None and worst[i] > warn_at:
        times = ", ".join(f"{t:g}" for t in curve.times)
        return (f"keyframe times {times}: {where} {what} reaches {worst[i]:.3g}; uneven times "
                f"make the curve overshoot (space them more evenly or use {hint})")
    return None


class KeyframeMorph:
    """Base of the morphs: keyframes, times, and the frame interface.

    Parameters
    ----------
    keyframes : sequence
        Paths, trimesh / pyvista meshes or (N, 3) vertex arrays (see
        :func:`~morph.io.meshes.load_keyframes`).
    faces : array_like, shape (M, 3), optional
        Needed when the keyframes are plain arrays.
    times : array_like, optional
        Keyframe times, strictly increasing, default 0, 1, ..., K - 1 (closed: K + 1 entries, the
        last being the time of return to the first keyframe).
    closed : bool, default: False
        Loop back to the first keyframe.
    weights : "area", "uniform" or array_like, default: "area"
        Vertex weights of the shape metric (see :func:`~morph.geometry.weights.vertex_weights`).
    tension : float, array_like or "auto", default: 0
        Knot velocities scaled by (1 - tension), globally or per keyframe, in [0, 1]
        (:func:`morph.interpolate`); "auto": every curve of the morph chooses its own by
        leave-one-out prediction of its keyframe values (:mod:`morph.curves.tension`).

    Attributes
    ----------
    keyframes : ndarray, shape (K, N, 3)
    faces : ndarray, shape (M, 3)
    times : ndarray, shape (K,) or (K + 1,) when closed
    closed : bool
    method : str
    source_paths : tuple of Path
        The keyframe files, if given as paths: outputs never overwrite them.
    tension : ndarray, shape (K,), or "auto"
        The tension given; with "auto" each curve chooses its own (its ``tension`` and
        ``tension_choice``).
    tension_choices : dict of str to TensionChoice
        With "auto": each curve's choice, by the curve's name ("shape", "orientation", ...).
    """

    method: str = ""

    def __init__(self, keyframes: Sequence[MeshLike], faces: ArrayLike | None = None, *,
                 times: ArrayLike | None = None, closed: bool = False,
                 weights: Weights = "area", tension: float | ArrayLike | str = 0.0):
        keyframes = list(keyframes)
        vertices, self.faces = load_keyframes(keyframes, faces)
        self.source_paths = tuple(Path(k) for k in keyframes if isinstance(k, str | os.PathLike))
        first = keyframes[0] if keyframes else None
        self._first = first if isinstance(first, str | os.PathLike) or hasattr(
            first, "visual") else None
        self.keyframes = np.stack(vertices)
        self.closed = bool(closed)
        self.times = check_times(times, len(vertices), self.closed)
        if isinstance(weights, str):
            if weights not in WEIGHTS:
                raise InvalidInputError(
                    f"`weights` must be 'area', 'uniform' or an array, got {weights!r}")
            self._weights_option = weights
        else:  # an array: cheap, so checked (and normalised) now
            self._weights_option = weights
            self.__dict__["weights"] = vertex_weights(vertices, self.faces, weights)
        self.tension_choices: dict[str, TensionChoice] = {}
        if isinstance(tension, str):
            if tension != "auto":
                raise InvalidInputError(
                    f"`tension` must be 'auto' or numbers in [0, 1], got {tension!r}")
            self.tension: np.ndarray | str = tension
        else:
            self.tension = check_tension(tension, len(vertices))

    @classmethod
    def from_files(cls, paths: Iterable[str | os.PathLike], **options):
        """The morph between keyframe mesh files (OBJ/PLY/OFF...); options as for the class."""
        return cls(list(paths), **options)

    @cached_property
    def texture(self) -> TextureCoordinates | None:
        """The first keyframe's texture coordinates, if it has them (read on first use, for
        export; see :func:`~morph.io.meshes.keyframe_texture`)."""
        if self._first is None:
            return None
        return keyframe_texture(self._first, self.faces, self.n_vertices)

    @cached_property
    def has_normals(self) -> bool:
        """Whether the first keyframe file stores vertex normals (exports then write them)."""
        return self._first is not None and keyframe_has_normals(self._first)

    @cached_property
    def weights(self) -> np.ndarray:
        """Vertex weights of the shape metric (sum 1), computed on first use."""
        return vertex_weights(list(self.keyframes), self.faces, self._weights_option)

    def curve_through(self, points: ArrayLike, manifold: Manifold,
                      method: str | None = None, name: str = "",
                      tension: float | ArrayLike | str | None = None,
                      check_points: bool = True) -> PiecewiseBezier:
        """The C1 curve through ``points`` at the keyframe times (this morph's method,
        closure and tension unless given); a tension chosen for it is recorded in
        ``tension_choices[name]``. ``check_points=False`` for points made on the manifold
        (see :func:`~morph.curves.interpolate`)."""
        curve = interpolate(manifold, points, times=self.times, method=method or self.method,
                            closed=self.closed,
                            tension=self.tension if tension is None else tension,
                            check_points=check_points)
        if curve.tension_choice is not None:
            self.tension_choices[name or repr(manifold)] = curve.tension_choice
        return curve

    def vertex_tension(self, vertices: np.ndarray) -> TensionChoice:
        """The leave-one-out tension of vertex positions (K, N, 3) under this morph's vertex
        weights (:func:`~morph.curves.tension.leave_one_out_tension`): for curves whose own
        coordinates are not what users see (blend weights, per-face rotations)."""
        k = len(vertices)
        rows = (vertices * np.sqrt(self.weights)[:, None]).reshape(k, -1)
        rows = rows - rows.mean(axis=0)  # differences only: no large offsets squared

        def gram(idx: np.ndarray) -> np.ndarray:
            return rows[idx] @ rows[idx].T

        return leave_one_out_tension(gram, self.times, self.closed)

    # -- evaluation ------------------------------------------------------------------------------
    @property
    def n_vertices(self) -> int:
        return self.keyframes.shape[1]

    def sample_times(self, n_frames: int) -> np.ndarray:
        """n_frames equally spaced times over the morph (see :func:`sample_times`)."""
        return sample_times(self.times, self.closed, n_frames)

    def check_ts(self, ts: ArrayLike) -> np.ndarray:
        """Times as a 1-D float array (a float gives one time); raise on anything else."""
        ts = as_float_array(ts, "`ts`") if np.size(ts) else np.empty(0)
        ts = np.atleast_1d(ts)
        if ts.ndim != 1:
            raise InvalidInputError(f"`ts` must be a 1-D array of times, got shape {ts.shape}")
        return ts

    def frames(self, ts: ArrayLike, dtype: DTypeLike = np.float64) -> np.ndarray:
        """Vertices of the frames at times ts, shape (len(ts), N, 3).

        ``dtype``: float64 (default) or float32. An empty ``ts`` gives an empty array. For more
        frames than fit in memory use :meth:`iter_frames`. The result may be a strided view
        (the Kendall morph's frames of one product, see
        :meth:`~morph.morphs.segments.SegmentSpans.vertices`); ``np.ascontiguousarray`` makes a
        dense copy where one is needed. The products run on one BLAS thread
        (:data:`~morph.machine.FRAME_BLAS_THREADS`).
        """
        ts = self.check_ts(ts)
        dtype = _check_dtype(dtype)
        if len(ts) == 0:
            return np.empty((0, self.n_vertices, 3), dtype=dtype)
        check_memory(len(ts) * self.n_vertices * 3 * dtype.itemsize,
                     f"{len(ts):,} frames of {self.n_vertices:,} vertices",
                     "use iter_frames to stream them")
        with blas_threads():  # memory-bound products: more threads only contend (machine.py)
            return self._compute_frames(ts, dtype)

    def _compute_frames(self, ts: np.ndarray, dtype: np.dtype) -> np.ndarray:
        """Frames at checked times (F, N, 3) in ``dtype``: what each morph provides."""
        raise NotImplementedError  # pragma: no cover - interface

    def frame(self, t: float) -> np.ndarray:
        """Vertices of the frame at time t, shape (N, 3)."""
        return self.frames(np.array([float(t)]))[0]

    def iter_frames(self, ts: ArrayLike, chunk: int = 16,
                    dtype: DTypeLike = np.float64) -> Iterator[np.ndarray]:
        """Frames one at a time, computed ``chunk`` at a time: memory does not grow with len(ts)."""
        ts = self.check_ts(ts)
        if isinstance(chunk, bool) or not isinstance(chunk, int | np.integer) or chunk < 1:
            raise InvalidInputError(f"`chunk` must be a positive integer, got {chunk!r}")
        _check_dtype(dtype)
        for start in range(0, len(ts), chunk):
            yield from self.frames(ts[start : start + chunk], dtype=dtype)

    def shapes(self, ts: ArrayLike) -> np.ndarray:
        """Pre-shapes of the frames (centred, unit weighted norm), shape (F, N, 3)."""
        return KendallShapes(self.n_vertices, weights=self.weights).project(self.frames(ts))

    def __repr__(self) -> str:
        k, n, _ = self.keyframes.shape
        return (f"{type(self).__name__}({k} keyframes, {n} vertices, method={self.method!r}"
                f"{', closed' if self.closed else ''})")
