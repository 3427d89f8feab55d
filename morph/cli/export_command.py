"""``morph export``: animation files (glTF, USD), mesh sequences, landmark files.
"""

from __future__ import annotations

import math

from ..errors import MorphError
from ..morphs.base import MAX_FRAMES
from .inputs import (
    build_morph,
    human_bytes,
    keyframe_count,
    names_landmark_files,
    plural,
    reader_options,
    space_note,
)


def cmd_export(args) -> int:
    from ..export.animation import ANIMATION_SUFFIXES

    if names_landmark_files(args.keyframes):
        return _export_landmarks(args)
    suffix = args.output.suffix.lower()
    if suffix in ANIMATION_SUFFIXES:
        return _export_animation(args)
    if suffix and not args.output.is_dir():
        raise MorphError(f"{args.output}: unknown output format {args.output.suffix}; give a "
                         f"folder (a mesh sequence) or a file ending in "
                         f"{', '.join(ANIMATION_SUFFIXES)}")
    for option in ("targets", "tolerance", "duration"):
        if getattr(args, option) is not None:
            raise MorphError(f"--{option}: only for animation files "
                             f"({', '.join(ANIMATION_SUFFIXES)})")
    return _export_sequence(args)


def _export_frames(args, n_keyframes: int) -> int:
    """Samples of an exported animation: ``--frames``, else ``--duration`` (default one second
    per keyframe interval) at ``--fps``, with both ends for an open morph; checked against
    MAX_FRAMES before anything is built."""
    from ..export.animation import animation_frame_count

    n_frames = args.frames or animation_frame_count(
        n_keyframes - (0 if args.closed else 1), args.fps, closed=args.closed,
        duration=args.duration)
    if n_frames > MAX_FRAMES:
        raise MorphError(f"{n_frames} frames requested, more than {MAX_FRAMES}; ask for fewer "
                         "(--frames, --duration, --fps)")
    return n_frames


def _export_landmarks(args) -> int:
    """The landmark morph's configurations as one landmark file (a specimen per frame)."""
    from ..io import landmark_shapes
    from ..io.landmarks import write_landmarks_csv, write_tps
    from ..morphs.landmark import LandmarkMorph
    from ..output import AtomicFile

    suffix = args.output.suffix.lower()
    if suffix not in (".tps", ".csv", ".tsv"):
        raise MorphError(f"{args.output}: landmark morphs are written as .tps, .csv or .tsv")
    if args.space == "deformation" or args.targets is not None or args.tolerance is not None:
        raise MorphError("--space, --targets and --tolerance are for meshes")
    AtomicFile(args.output, inputs=args.keyframes).discard()  # checked before any work
    configs, _ = landmark_shapes(args.keyframes, **reader_options(args))
    morph = LandmarkMorph(configs, times=args.times, method=args.method, closed=args.closed)
    frames = morph.frames(morph.sample_times(_export_frames(args, len(configs))))
    write = write_tps if suffix == ".tps" else write_landmarks_csv
    ids = [f"frame-{f:04d}" for f in range(len(frames))]
    write(args.output, frames, ids, inputs=args.keyframes)
    print(f"wrote {args.output} ({len(frames)} configurations of {morph.n_landmarks} landmarks)")
    return 0


def _export_sequence(args) -> int:
    import shutil

    from ..io.meshes import open_sequence, write_sequence

    fmt = args.format
    n_frames = args.frames or 60
    out = open_sequence(args.output, fmt, inputs=args.keyframes, force=args.force)
    try:
        morph = build_morph(args)
        # A binary PLY is ~12 bytes a vertex and 13 a face, an OBJ about three times that.
        per_frame = (12 * morph.n_vertices + 13 * len(morph.faces)) * (3 if fmt == "obj" else 1)
        need, free = n_frames * per_frame, shutil.disk_usage(out.staging).free
        if need > free:
            raise MorphError(f"{args.output}: {n_frames} frames need about "
                             f"{need / 2**20:.0f} MiB, only {free / 2**20:.0f} MiB free")
        ts = morph.sample_times(n_frames)
    except BaseException:
        out.discard()
        raise
    paths = write_sequence(out, morph.iter_frames(ts), morph.faces, fmt=fmt,
                           texture=morph.texture,
                           normals=morph.has_normals)
    print(f"wrote {len(paths)} {fmt.upper()} files to {args.output}")
    return 0


def _export_animation(args) -> int:
    from ..export.animation import export_animation
    from ..io.gltf import GLTF_SUFFIXES
    from ..output import AtomicFile

    is_gltf = args.output.suffix.lower() in GLTF_SUFFIXES
    if not is_gltf:
        for option in ("targets", "tolerance"):
            if getattr(args, option) is not None:
                raise MorphError(f"--{option}: only for glTF output (.glb, .gltf)")
    n_frames = _export_frames(args, keyframe_count(args))
    # The output is checked before anything is built (then written atomically at the end).
    AtomicFile(args.output, inputs=args.keyframes).discard()
    morph = build_morph(args)
    info = export_animation(morph, args.output, n_frames=n_frames,
                            fps=args.fps, targets=args.targets or "auto",
                            tolerance=args.tolerance)
    size = info.path.stat().st_size
    line = (f"wrote {info.path} ({plural(info.n_frames, 'frame')} at {args.fps:g} fps, "
            f"{human_bytes(size)}{space_note(morph)}")
    mt = info.targets
    if mt is not None:
        exact = mt.kind != "compressed"
        line += (f"; {plural(len(mt.targets), 'morph target')}, {mt.kind}"
                 f"{' (exact)' if exact else ''}: largest vertex error {mt.error:.2g} "
                 f"(tolerance {mt.tolerance:.2g}); normals as a player shows them within "
                 f"{math.degrees(mt.normal_error_p999):.2g} degrees for 99.9% of the vertices, "
                 f"{math.degrees(mt.normal_error):.2g} at most")
    print(line + ")")
    return 0
