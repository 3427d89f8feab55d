"""A sampled morph as morph targets: a base mesh, fixed displacement fields and their weights.

What glTF players and shape-key editors (Blender, three.js, game engines) show is

    X(t_f) = B + sum_j w_fj T_j,

with B the base mesh, T_j the targets and w_f the weights sampled at the frame times (players
interpolate the weights linearly in between). Every weight lies in [0, 1] (see below), and B is
the mesh at which every weight is 0: the first keyframe, moved by the targets whose weights had
to be rebased. Four ways to choose the targets:

- ``"blend"`` (vertex blends): a frame is sum_j b_j(t) X_j with sum_j b_j = 1, so the targets are
  the keyframes' differences X_j - X_0 and the weights b_j (j >= 1): K - 1 targets, exact.
- ``"span"`` (the Kendall morph): every coordinate column of every frame lies in the column span
  of [1, X_1, ..., X_K] (N × (3K + 1)), because geodesic de Casteljau only forms combinations of
  its inputs turned by rotations and the pose is a similarity. With U (N × r) an orthonormal basis
  of that span, target (c, i) is U[:, c] in coordinate i and frame f's weights are
  U^T (X_f - B): 3r <= 9K + 3 targets, exact at every sample whatever the number of frames.
- ``"compressed"`` (the deformation space, whose frames have no fixed span): the fewest principal
  displacement fields of the samples — the SVD of the F × 3N differences D = X_f - B, by the
  method of snapshots (eigenvectors V of D D^T; targets V_r^T D, weights V_r) — such that every
  vertex of every sample is within a tolerance.
- ``"frames"``: one target per sample, X_f - B; between two samples only their two weights are
  non-zero (for players that limit active targets).

Every weight is then brought into [0, 1]: a target whose weights span [a, b] outside it becomes
(b - a) T_j with weights (w - a) / (b - a), and a T_j moves into the base. Blender's glTF
importer sets each shape key's slider range from the first sample only and clamps the weights to
it (KhronosGroup/glTF-Blender-IO #1364); with weights in [0, 1] it plays the file as written.
Normals are not linear in the positions, and fitting normal targets to the position weights is
ill-conditioned, so the position targets carry no normals: normal-only targets (zero
displacement), the fewest principal fields of the normals' differences within
:data:`NORMAL_TOLERANCE`, carry them. The errors reported are what a player shows, from the
float32 values of the file: vertex positions, and the angle of the renormalised normal sum.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InputWarning, InvalidInputError
from ..geometry.normals import VertexNormals
from ..machine import check_memory
from ..morphs.base import KeyframeMorph
from ..morphs.protocols import BlendMorph, SpanMorph

__all__ = ["MorphTargets", "morph_targets", "TARGET_KINDS", "DEFAULT_TOLERANCE"]

#: The ways of choosing targets ("auto": exact when the morph allows it — blend or span, or
#: frames when there are fewer samples than those need — else compressed).
TARGET_KINDS = ("auto", "span", "blend", "compressed", "frames")
#: Bytes per weight of frame targets while they are made and written (float64 and float32),
#: and copies of the frames held at once while they are made, checked and written (measured:
#: 7.5 GB at the peak for 5,000 frames of 3,900 vertices).
FRAME_WEIGHT_BYTES, FRAME_TARGET_COPIES = 16, 16
#: Default tolerance of compressed targets, relative to the diagonal of the frames' bounding box.
DEFAULT_TOLERANCE = 1e-4
#: The smallest tolerance taken: float32 storage alone rounds vertices by ~6e-8 of their
#: coordinates' magnitude, which for a mesh away from the origin is more of its diagonal.
MIN_TOLERANCE = 1e-6
#: Largest difference of a (unit) normal from the frame's that targets leave (~1.1 degrees).
NORMAL_TOLERANCE = 0.02
#: Singular values of the span's columns below this (relative) are dependent columns.
SPAN_RCOND = 1e-12


@dataclass(frozen=True)
class MorphTargets:
    """A base mesh, targets and sampled weights (see the module docstring).

    Attributes
    ----------
    base : ndarray, shape (N, 3)
    targets : ndarray, shape (T, N, 3)
    weights : ndarray, shape (F, T)
    seconds : ndarray, shape (F,)
        Sample times in seconds, from 0.
    normals, normal_targets : ndarray, shapes (N, 3) and (T, N, 3)
    kind : str
    error : float
        Largest distance of a vertex of a sample from the morph's, float32 rounding included.
    normal_error : float
        Largest angle (radians) between the normal a player shows (the float32 NORMAL plus the
        weighted float32 normal targets, renormalised) and the frame's own vertex normal, over
        every vertex of every sample.
    tolerance : float
        The position tolerance asked for (compressed targets), absolute.
    names : tuple of str
        One name per target.
    normal_error_p999 : float
        The 99.9th percentile of those angles over every vertex of every sample (radians).
    """

    base: np.ndarray
    targets: np.ndarray
    weights: np.ndarray
    seconds: np.ndarray
    normals: np.ndarray
    normal_targets: np.ndarray
    kind: str
    error: float
    normal_error: float
    tolerance: float
    names: tuple[str, ...]
    normal_error_p999: float = 0.0

    def positions(self, f: int) -> np.ndarray:
        """The vertices a player shows at sample f, computed from the float32 values a file
        holds, shape (N, 3)."""
        w = self.weights[f].astype(np.float32).astype(float)
        t = self.targets.astype(np.float32).astype(float)
        return self.base.astype(np.float32) + np.tensordot(w, t, axes=1)


def morph_targets(morph: KeyframeMorph, ts: np.ndarray, fps: float, *, kind: str = "auto",
                  tolerance: float | None = None) -> MorphTargets:
    """The morph's frames at times ``ts`` as morph targets, sampled ``fps`` times a second.

    Parameters
    ----------
    morph : KeyframeMorph
    ts : ndarray, shape (F,)
        Morph times of the samples (e.g. :meth:`~KeyframeMorph.sample_times`). A closed morph
        gets one more sample, its first frame again, so that a looping player closes the loop.
    fps : float
    kind : {"auto", "span", "blend", "compressed", "frames"}, default: "auto"
    tolerance : float, optional
        Largest vertex error of compressed targets, relative to the diagonal of the frames'
        bounding box (default :data:`DEFAULT_TOLERANCE`).

    Returns
    -------
    MorphTargets
    """
    if kind not in TARGET_KINDS:
        raise InvalidInputError(f"`targets` must be one of {', '.join(TARGET_KINDS)}, "
                                f"got {kind!r}")
    rel = DEFAULT_TOLERANCE if tolerance is None else tolerance
    if not (isinstance(rel, int | float) and np.isfinite(rel) and rel > 0):
        raise InvalidInputError(f"`tolerance` must be a positive number, got {tolerance!r}")
    if rel < MIN_TOLERANCE:
        raise InvalidInputError(f"`tolerance` {rel:g} cannot be met by a file of float32 "
                                f"values; the smallest is {MIN_TOLERANCE:g}")
    ts = morph.check_ts(ts)
    if len(ts) == 0:
        raise InvalidInputError("no frames to export")
    # The samples, their differences and normals are held at once (about six copies).
    check_memory(6 * (len(ts) + 1) * morph.n_vertices * 3 * 8,
                 f"morph targets of {len(ts):,} frames of {morph.n_vertices:,} vertices",
                 "ask for fewer frames (or write USD, which streams them)")
    if kind == "frames":  # before any work
        # One weight per frame and target: the animation itself is F^2 numbers.
        n = len(ts) + bool(morph.closed)
        check_memory(FRAME_WEIGHT_BYTES * n**2 + FRAME_TARGET_COPIES * n * morph.n_vertices * 24,
                     f"{n:,} frame targets of {morph.n_vertices:,} vertices",
                     "ask for fewer frames, or use span or compressed targets")
    frames = morph.frames(ts)
    weights_blend = morph.blend_weights(ts) if isinstance(morph, BlendMorph) else None
    if morph.closed:
        frames = np.concatenate([frames, frames[:1]])
        if weights_blend is not None:
            weights_blend = np.concatenate([weights_blend, weights_blend[:1]])
    seconds = np.arange(len(frames)) / float(fps)
    base = morph.keyframes[0]
    diff = frames - base
    lo, hi = frames.min(axis=(0, 1)), frames.max(axis=(0, 1))
    tol = rel * float(np.linalg.norm(hi - lo))
    u = (_basis(morph.frame_span())
         if isinstance(morph, SpanMorph) and kind in ("auto", "span") else None)
    if kind == "auto":  # exact whenever the morph allows it, with the fewer targets
        if weights_blend is not None:
            kind = "blend" if len(morph.keyframes) - 1 < len(frames) else "frames"
        elif u is not None:
            kind = "span" if 3 * u.shape[1] < len(frames) else "frames"
        else:
            kind = "compressed"
    if kind == "blend":
        if weights_blend is None:
            raise InvalidInputError("blend targets need a vertex blend (--method linear or "
                                    "vertex-spline)")
        targets = morph.keyframes[1:] - base
        weights = weights_blend[:, 1:]
        names = [f"keyframe {j}" for j in range(1, len(morph.keyframes))]
    elif kind == "span":
        if u is None:
            raise InvalidInputError(f"the frames of a {type(morph).__name__} have no fixed "
                                    "span; use compressed or frames targets")
        coef = np.einsum("nc,fni->fci", u, diff)  # (F, r, 3)
        weights = coef.reshape(len(frames), -1)
        targets = np.zeros((3 * u.shape[1], len(base), 3))
        for i in range(3):
            targets[i::3, :, i] = u.T
        names = [f"span {c} {'xyz'[i]}" for c in range(u.shape[1]) for i in range(3)]
    elif kind == "frames":
        targets, weights = diff, np.eye(len(frames))
        names = [f"frame {f}" for f in range(len(frames))]
    else:
        weights, targets = _compressed(diff, tol)
        names = [f"component {j}" for j in range(len(targets))]
    if kind != "blend":  # blend targets stay the keyframes' differences (shape keys)
        weights, targets = _unit_weights(weights, targets)
    normals_of = VertexNormals(morph.faces, morph.n_vertices)
    base_normals = normals_of(base)
    frame_normals = normals_of(frames)
    dn = frame_normals - base_normals
    if kind == "frames":  # one weight 1 per sample: the normals' differences themselves
        normal_targets = dn
    else:
        # Normals are not linear in the positions, and least squares on the position weights
        # is ill-conditioned (span weights: condition ~5e11, normal targets of size 5e7 that
        # float32 storage turns into 174° errors). So the position targets carry no normals,
        # and normal-only targets (zero displacement), the fewest principal fields of the
        # normals' differences within NORMAL_TOLERANCE, carry them all.
        normal_targets = np.zeros_like(targets)
        if np.linalg.norm(dn, axis=-1).max() > NORMAL_TOLERANCE:
            extra_w, extra_t = _unit_weights(*_compressed(dn, NORMAL_TOLERANCE))
            weights = np.concatenate([weights, extra_w], axis=1)
            targets = np.concatenate([targets, np.zeros_like(extra_t)])
            normal_targets = np.concatenate([normal_targets, extra_t])
            names += [f"normals {j}" for j in range(len(extra_t))]
    if kind == "blend":  # shape keys stay the keyframes' differences: overshoot split off
        n_keys = len(morph.keyframes) - 1
        kw, kt, kn, knames = _split_overshoot(weights[:, :n_keys], targets[:n_keys],
                                              normal_targets[:n_keys], names[:n_keys])
        weights = np.concatenate([kw, weights[:, n_keys:]], axis=1)
        targets = np.concatenate([kt, targets[n_keys:]])
        normal_targets = np.concatenate([kn, normal_targets[n_keys:]])
        names = knames + names[n_keys:]
    base, targets, weights, base_normals, normal_targets = _unit_interval(
        base, targets, weights, base_normals, normal_targets)
    if kind == "frames":
        error = _frame_target_error(base, targets, frames)
    else:
        error = _position_error(base, targets, weights, frames)
    angles = _shown_normal_angles(base_normals, normal_targets, weights, frame_normals,
                                  identity=kind == "frames")
    normal_error = float(angles.max()) if angles.size else 0.0
    normal_p999 = float(np.quantile(angles, 0.999)) if angles.size else 0.0
    if error > tol:
        warnings.warn(InputWarning(
            f"the largest vertex error of the {kind} targets, {error:.2g}, exceeds the "
            f"tolerance {tol:.2g} ({rel:g} of the diagonal): float32 storage rounds "
            "coordinates far from the origin"), stacklevel=2)
    return MorphTargets(base, targets, weights, seconds, base_normals, normal_targets, kind,
                        error, normal_error, tol, tuple(names), normal_p999)


def _split_overshoot(weights, targets, normal_targets, names):
    """Targets whose weights leave [0, 1] (a vertex spline's overshoot), split so that every
    weight is in [0, 1] and the targets themselves stay (shape keys that are the keyframes'
    differences): w = clip(w, 0, 1) + sum_k clip(w - 1 - k, 0, 1) - sum_k clip(-w - k, 0, 1),
    the extra pieces as copies of +T ("over") and -T ("under").

    Returns
    -------
    weights, targets, normal_targets, names
    """
    cols, ts, ns = [np.clip(weights, 0.0, 1.0)], [targets], [normal_targets]
    out_names = list(names)
    for j, name in enumerate(names):  # the extra pieces after the shape keys themselves
        w = weights[:, j]
        for sign, label in ((1.0, "over"), (-1.0, "under")):
            excess = sign * w - (1.0 if sign > 0 else 0.0)
            k = 0
            while excess.max() - k > 0:
                cols.append(np.clip(excess - k, 0.0, 1.0)[:, None])
                ts.append(sign * targets[j : j + 1])
                ns.append(sign * normal_targets[j : j + 1])
                out_names.append(f"{name} ({label}{' ' + str(k + 1) if k else ''})")
                k += 1
    return (np.concatenate(cols, axis=1), np.concatenate(ts), np.concatenate(ns), out_names)


def _unit_interval(base, targets, weights, normals, normal_targets):
    """Every weight in [0, 1], the same frames: a target whose weights span [a, b] outside
    [0, 1] becomes (b - a) T with weights (w - a) / (b - a), and a T moves into the base
    (base + a T + (w - a) T = base + w T). Blender's glTF importer takes each shape key's
    slider range from the first sample only and clamps to it (KhronosGroup/glTF-Blender-IO
    #1364): with weights in [0, 1] it plays every weight. The base normals move the same way and
    are renormalised per vertex, the normal targets divided by the same length, so that the
    renormalised sum a player shows keeps its direction.

    Returns
    -------
    base, targets, weights, normals, normal_targets
    """
    lo, hi = weights.min(axis=0), weights.max(axis=0)
    inside = (lo >= 0) & (hi <= 1)
    lo = np.where(inside, 0.0, lo)
    width = np.where(inside, 1.0, hi - lo)
    width = np.where(width > 0, width, 1.0)  # a constant weight: all of it in the base
    base = base + np.tensordot(lo, targets, axes=1)
    moved = normals + np.tensordot(lo, normal_targets, axes=1)
    length = np.maximum(np.linalg.norm(moved, axis=-1, keepdims=True), 1e-12)
    return (base, targets * width[:, None, None], (weights - lo) / width, moved / length,
            normal_targets * width[:, None, None] / length)


def _shown_normal_angles(normals, normal_targets, weights, frame_normals, *,
                         identity: bool, chunk: int = 16) -> np.ndarray:
    """Angles (radians, one per vertex of every sample whose frame normal is defined)
    between what a player shows, the float32 NORMAL plus the weighted float32 normal targets,
    renormalised, and the frame's own vertex normals."""
    n32 = normals.astype(np.float32).astype(float)
    t32 = normal_targets.astype(np.float32).astype(float)
    w32 = weights.astype(np.float32).astype(float)
    out = []
    for i in range(0, len(frame_normals), chunk):
        truth = frame_normals[i : i + chunk]
        shown = (n32 + t32[i : i + chunk] if identity
                 else n32 + np.tensordot(w32[i : i + chunk], t32, axes=1))
        shown /= np.maximum(np.linalg.norm(shown, axis=-1, keepdims=True), 1e-300)
        cos = np.clip(np.sum(shown * truth, axis=-1), -1.0, 1.0)
        sin = np.linalg.norm(np.cross(shown, truth), axis=-1)
        has = np.linalg.norm(truth, axis=-1) > 0
        out.append(np.arctan2(sin, cos)[has])
    return np.concatenate(out) if out else np.empty(0)


def _frame_target_error(base, targets, frames) -> float:
    """:func:`_position_error` for frame targets (sample f shows base + target f)."""
    b = base.astype(np.float32).astype(float)
    return max(float(np.linalg.norm(b + t.astype(np.float32) - x, axis=-1).max())
               for t, x in zip(targets, frames, strict=True))


def _position_error(base, targets, weights, frames, chunk: int = 16) -> float:
    """Largest vertex distance between what a player computes from the float32 values and the
    frames."""
    b = base.astype(np.float32).astype(float)
    t = targets.astype(np.float32).astype(float).reshape(len(targets), -1)
    w = weights.astype(np.float32).astype(float)
    worst = 0.0
    for i in range(0, len(frames), chunk):
        shown = (w[i : i + chunk] @ t).reshape(-1, *base.shape) + b
        worst = max(worst, float(np.linalg.norm(shown - frames[i : i + chunk], axis=-1).max()))
    return worst


def _basis(span: np.ndarray) -> np.ndarray:
    """An orthonormal basis (N, r) of the span of the columns (each scaled to unit length
    first: the SVD then sees their directions, not their sizes)."""
    scaled = span / np.maximum(np.linalg.norm(span, axis=0), 1e-300)
    u, s, _ = np.linalg.svd(scaled, full_matrices=False)
    return u[:, s > SPAN_RCOND * s[0]]


def _compressed(diff: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """The fewest principal displacement fields with every sample's vertices within tol."""
    f = len(diff)
    d = diff.reshape(f, -1)
    lam, v = np.linalg.eigh(d @ d.T)
    v = v[:, np.argsort(lam)[::-1]]
    proj = v.T @ d  # (F, 3N): row j = sigma_j times right singular vector j

    def error(r: int) -> float:
        rest = d - v[:, :r].astype(np.float32).astype(float) @ (
            proj[:r].astype(np.float32).astype(float))
        return float(np.sqrt((rest.reshape(f, -1, 3) ** 2).sum(axis=-1)).max())

    lo, hi = 0, f  # error(f) is rounding only
    while lo < hi:
        mid = (lo + hi) // 2
        if error(mid) <= tol:
            hi = mid
        else:
            lo = mid + 1
    r = max(lo, 1)
    return v[:, :r], proj[:r].reshape(r, *diff.shape[1:])


def _unit_weights(weights: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scale each target so that its weights span at most [-1, 1]."""
    scale = np.abs(weights).max(axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    return weights / scale, targets * scale[:, None, None]
