"""A morph out to other tools as one animation file: glTF morph targets or a USD point cache.

The format comes from the file's extension (:data:`ANIMATION_SUFFIXES`). glTF holds the morph as
morph targets and sampled weights (:mod:`morph.export.targets`, :mod:`morph.export.gltf`): exact for
the Kendall morph and the vertex blends with a size independent of the number of frames,
compressed to a tolerance for the deformation space. USD holds every frame's points
(:mod:`morph.export.usd`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError
from ..io.gltf import GLTF_SUFFIXES
from ..io.meshes import write_sequence
from ..morphs.base import KeyframeMorph
from ..types import ArrayLike
from .gltf import write_gltf
from .targets import MorphTargets, morph_targets
from .usd import USD_SUFFIXES, write_usd

__all__ = ["export_morph", "export_animation", "animation_frame_count", "AnimationExport",
           "ANIMATION_SUFFIXES", "SEQUENCE_FRAMES"]

ANIMATION_SUFFIXES = GLTF_SUFFIXES + USD_SUFFIXES
#: Frames of an exported mesh sequence when no count is given.
SEQUENCE_FRAMES = 60


@dataclass(frozen=True)
class AnimationExport:
    """What :func:`export_animation` wrote.

    Attributes
    ----------
    path : Path
    n_frames : int
        Samples in the file (a closed morph's first frame is repeated at the end).
    targets : MorphTargets or None
        glTF only: the targets, weights and the achieved errors.
    """

    path: Path
    n_frames: int
    targets: MorphTargets | None = None


def export_animation(morph: KeyframeMorph, path: str | os.PathLike, *,
                     n_frames: int | None = None, ts: ArrayLike | None = None,
                     fps: float = 24.0, targets: str = "auto",
                     tolerance: float | None = None) -> AnimationExport:
    """Write the morph as a ``.glb``/``.gltf`` morph-target animation or a
    ``.usd``/``.usda``/``.usdc`` point cache, atomically; the keyframe files are never
    overwritten.

    Parameters
    ----------
    morph : KeyframeMorph
    path : path
    n_frames : int, optional
        Samples, equally spaced (default: one second per keyframe interval at ``fps``).
    ts : array_like, optional
        Morph times of the samples instead.
    fps : float, default: 24.0
        Samples per second of the animation.
    targets : {"auto", "span", "blend", "compressed", "frames"}, default: "auto"
        glTF only (see :func:`~morph.export.targets.morph_targets`).
    tolerance : float, optional
        glTF compressed targets: the largest vertex error, relative to the bounding-box
        diagonal.

    Returns
    -------
    AnimationExport
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise InvalidInputError(f"{path.name}: unknown animation format "
                                f"{path.suffix or '(none)'}; use one of "
                                f"{', '.join(ANIMATION_SUFFIXES)}")
    if not (isinstance(fps, int | float) and np.isfinite(fps) and fps > 0):
        raise InvalidInputError(f"`fps` must be a positive finite number, got {fps!r}")
    if ts is None:
        ts = morph.sample_times(n_frames if n_frames is not None else animation_frame_count(
            len(morph.times) - 1, fps, closed=morph.closed))
    ts = morph.check_ts(ts)
    if suffix in GLTF_SUFFIXES:
        mt = morph_targets(morph, ts, fps, kind=targets, tolerance=tolerance)
        write_gltf(path, mt, morph.faces, texture=morph.texture, name=_name(morph),
                   generator=_generator(), inputs=morph.source_paths)
        return AnimationExport(path, len(mt.seconds), mt)
    frames = morph.iter_frames(ts)
    if morph.closed:
        frames = _and_first_again(frames, morph.frame(ts[0]))
    write_usd(path, frames, morph.faces, morph.n_vertices, fps, texture=morph.texture,
              name=_name(morph), inputs=morph.source_paths)
    return AnimationExport(path, len(ts) + (1 if morph.closed else 0))


def _and_first_again(frames, first):
    yield from frames
    yield first


def _name(morph: KeyframeMorph) -> str:
    """A prim/node name: the first keyframe file's stem, made an identifier."""
    stem = morph.source_paths[0].stem if morph.source_paths else "morph"
    name = "".join(c if c.isalnum() or c == "_" else "_" for c in stem)
    return name if name and not name[0].isdigit() else f"m_{name}"


def _generator() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"morph {version('morph')}"
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "morph"


def animation_frame_count(intervals: int, fps: float, *, closed: bool,
                          duration: float | None = None) -> int:
    """Samples of an animation file when no count is given: ``duration`` seconds (default one
    per keyframe interval) at ``fps``, with both ends for an open morph, at least 2.

    Parameters
    ----------
    intervals : int
        Keyframe intervals (K - 1 open, K closed).
    fps : float
    closed : bool
    duration : float, optional

    Returns
    -------
    int
    """
    seconds = duration or float(max(intervals, 1))
    return max(2, round(seconds * fps) + (0 if closed else 1))


def export_morph(morph: KeyframeMorph, path: str | os.PathLike, n_frames: int | None = None,
                 ts: ArrayLike | None = None, fmt: str = "ply", *, force: bool = False,
                 **animation) -> list[Path]:
    """Write a morph for other tools: one animation file, or a folder of mesh files.

    A path ending in ``.glb``, ``.gltf``, ``.usd``, ``.usda`` or ``.usdc`` gets one animation
    file (glTF morph targets or a USD point cache, see :func:`export_animation`, which takes
    the keyword options ``fps``, ``targets`` and ``tolerance`` and also reports the achieved
    error). Any other path is a folder for the mesh sequence: PLY or OBJ files
    ``frame-0000.ply``, ... (see :func:`~morph.io.write_sequence`: a previous sequence in the
    folder is replaced whole, other files are never touched, the keyframe files never
    overwritten).

    Parameters
    ----------
    morph : KeyframeMorph
    path : path
    n_frames : int, optional
        Default: SEQUENCE_FRAMES (60) for a sequence, :func:`animation_frame_count` for a file.
    ts : array_like, optional
        The times (instead of ``n_frames``).
    fmt : {"ply", "obj"}, default: "ply"
        Mesh format of a sequence.
    force : bool, default: False
        Write into a folder that would otherwise be refused (only morph's own names).
    **animation
        ``fps``, ``targets``, ``tolerance`` for animation files.

    Returns
    -------
    list of Path
        The file written, or the sequence's files.

    Examples
    --------
    >>> from morph import MeshMorph, example_keyframes, export_morph
    >>> m = MeshMorph.from_files(example_keyframes("tube"))
    >>> export_morph(m, "tube.glb", n_frames=48)  # doctest: +SKIP
    """
    if Path(path).suffix.lower() in ANIMATION_SUFFIXES:
        return [export_animation(morph, path, n_frames=n_frames, ts=ts, **animation).path]
    if animation:
        raise InvalidInputError(f"{', '.join(animation)}: options of animation files "
                                f"({', '.join(ANIMATION_SUFFIXES)}) only")
    if ts is None:
        ts = morph.sample_times(n_frames if n_frames is not None else SEQUENCE_FRAMES)
    return write_sequence(path, morph.iter_frames(ts), morph.faces, fmt=fmt,
                          inputs=morph.source_paths, force=force, texture=morph.texture,
                          normals=morph.has_normals)
