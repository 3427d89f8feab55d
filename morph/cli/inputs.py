"""What the commands share: the keyframes named on the command line (files, one glTF's
shape keys, landmark files), the morph built from the options, frame counts, look and workers.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np

from ..errors import InputWarning, MorphError
from ..morphs.base import MAX_FRAMES
from ..morphs.blend import BLENDS
from .options import CAMERA

#: Rough cost of one 640x480 frame on software GL, to refuse renders that would take days.
SECONDS_PER_VGA_FRAME = 0.06


MAX_RENDER_SECONDS = 24 * 3600


DEMO_SET = "starfish"


#: Machines with at most this many cores render in one process by default: on 2 cores llvmpipe's
#: own two threads take the gain, and two workers were measured 1-2% faster, not worth a fork.
#: Larger machines default to one worker per core (benchmarks/RESULTS.md, "Scale").
SERIAL_CORES = 2


def default_jobs() -> int:
    """``--jobs`` when not given: 1 on small machines, else one worker per available core."""
    from .. import machine

    cores = machine.available_cores()
    return 1 if cores <= SERIAL_CORES else cores


def build_compare(args, morph):
    """The morph shown beside: a vertex blend, or the same morph in another space."""
    from ..morphs.blend import VertexBlend
    from ..morphs.mesh_morph import MeshMorph

    if args.compare in BLENDS:
        keyframes = morph.keyframes
        if isinstance(morph, MeshMorph) and morph.pose == "fixed":
            # The same convention on both sides: each keyframe turned and moved into the
            # first one's orientation and position (its size kept), then blended.
            keyframes = morph.fixed_pose_keyframes()
        return VertexBlend(list(keyframes), morph.faces, times=morph.times,
                           method=args.compare, closed=morph.closed)
    method = args.method if args.method not in BLENDS else "optimal"
    return MeshMorph(list(morph.keyframes), morph.faces, times=morph.times, method=method,
                     closed=morph.closed, weights=args.weights, pose=args.pose,
                     space=args.compare, **tension_option(args))


def expand_folders(args) -> None:
    """Keyframes given as a folder: its mesh files (else its landmark files) in natural order
    of their names (frame-2 before frame-10), in place of the folder; and the name of a
    bundled example set (``tube``, ``fish``; ``morph examples`` lists them) where no such file
    or folder exists: its files, wherever morph is installed; likewise ``--links fish``."""
    from ..io.examples import EXAMPLE_SETS, LANDMARK_SETS, example_keyframes, example_landmarks
    from ..io.landmarks import LANDMARK_SUFFIXES
    from ..io.meshes import MESH_SUFFIXES, keyframe_files

    def example(p) -> list | None:
        text = str(p)
        if Path(p).exists() or text not in EXAMPLE_SETS + LANDMARK_SETS:
            return None
        if text in EXAMPLE_SETS:
            return example_keyframes(text)
        return [example_landmarks(text)[0]]

    for name in ("keyframes", "shapes"):
        paths = getattr(args, name, None)
        if not paths or not any(Path(p).is_dir() or example(p) for p in paths):
            continue
        out = []
        for p in paths:
            named = example(p)
            if named is not None:
                out += named
                continue
            if not Path(p).is_dir():
                out.append(p)
                continue
            suffixes = {q.suffix.lower() for q in Path(p).iterdir() if q.is_file()}
            if suffixes & set(MESH_SUFFIXES):
                out += keyframe_files(p, MESH_SUFFIXES)
            else:
                out += keyframe_files(p, LANDMARK_SUFFIXES + MESH_SUFFIXES)
        setattr(args, name, out)
    links = getattr(args, "links", None)
    if links is not None and not Path(links).exists() and str(links) in LANDMARK_SETS:
        args.links = example_landmarks(str(links))[1]  # `--links fish`: the bundled links


def plural(n: int, word: str) -> str:
    """ "1 frame", "2 frames"."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def keyframe_inputs(paths, shape_keys=None) -> tuple[list, np.ndarray | None, list[str]]:
    """The keyframes named on the command line: the files; or one glTF's weight animation
    samples (when it has an animation and no --shape-keys), else its shape keys (its base mesh
    and the targets chosen with --shape-keys, default all); with their faces and names."""
    from ..io.gltf import GLTF_SUFFIXES, load_gltf_keyframes, load_shape_keys

    paths = list(paths)
    if len(paths) == 1 and Path(paths[0]).suffix.lower() in GLTF_SUFFIXES:
        vertices, faces, names = (load_gltf_keyframes(paths[0]) if shape_keys is None
                                  else load_shape_keys(paths[0], shape_keys))
        names = [f"{Path(paths[0]).name}:{n}" for n in names]
        if shape_keys is None:  # the file itself: the morph then also finds its UVs
            return paths, None, names
        return vertices, faces, names
    if shape_keys is not None:
        raise MorphError("--shape-keys: needs a single glTF keyframe file (.glb, .gltf)")
    return paths, None, [Path(p).name for p in paths]


def tension_option(args) -> dict:
    """``--tension`` as a keyword, when given (each morph class has its own default)."""
    return {} if args.tension is None else {"tension": args.tension}


def reader_options(args) -> dict:
    """The landmark reader's options given on the command line."""
    return {"negative_missing": args.negative_missing, "curves": args.curves,
            "dim": args.landmark_dim}


def build_morph(args, keyframes=None):
    from ..morphs.factory import morph_between

    keyframes = keyframes or args.keyframes
    items, faces, _ = keyframe_inputs(keyframes, args.shape_keys)
    expected = len(items) + (1 if args.closed else 0)
    if args.times is not None and len(args.times) != expected:
        raise MorphError(
            f"--times: {len(args.times)} values for {len(items)} keyframes, expected "
            f"{expected}{' (with --closed, one more: the time of return)' if args.closed else ''}")
    morph = morph_between(items, faces, times=args.times, method=args.method,
                          closed=args.closed, weights=args.weights, pose=args.pose,
                          space=args.space, **tension_option(args))
    # Outputs never overwrite the files named on the command line (shape keys included).
    morph.source_paths = tuple(Path(p) for p in keyframes)
    return morph


def space_note(morph) -> str:
    """For a command's summary line: the space a mesh morph runs in (nothing for a blend),
    and that --space auto fell back, if it did."""
    from ..morphs.mesh_morph import REFUSED, MeshMorph

    if not isinstance(morph, MeshMorph):
        return ""
    if morph.space_reason.startswith(REFUSED):
        return (f", {morph.space} space (the deformation space refuses these keyframes: "
                "morph info)")
    return f", {morph.space} space"


def keyframe_count(args) -> int:
    """How many keyframes the command line names (a glTF's shape keys counted), cheaply."""
    if len(args.keyframes) == 1:
        return len(keyframe_inputs(args.keyframes, args.shape_keys)[2])
    return len(args.keyframes)


def frame_count(args, n_keyframes: int) -> int:
    """Frames asked for, checked against what can be rendered, before anything is built."""
    if args.frames:
        n = args.frames
    else:
        intervals = n_keyframes if args.closed else n_keyframes - 1
        seconds = args.duration or float(max(intervals, 1))
        n = max(1, round(seconds * args.fps))
    if n > MAX_FRAMES:
        raise MorphError(f"{n} frames requested, more than {MAX_FRAMES}; ask for fewer "
                         "(--frames, --duration, --fps)")
    w, h = args.size
    seconds = n * w * h / (640 * 480) * SECONDS_PER_VGA_FRAME
    if seconds > MAX_RENDER_SECONDS:
        raise MorphError(f"{n} frames of {w}x{h} would take about {seconds / 3600:.0f} hours to "
                         "render; ask for fewer frames or a smaller --size")
    return n


def camera_and_style(args, labels: tuple[str, ...] = ()):
    """The render camera and style from the "look" options."""
    from ..render import Camera, RenderStyle

    camera = Camera(azimuth=args.azimuth, elevation=args.elevation, zoom=args.zoom, up=args.up,
                    position=args.camera_position)
    style = RenderStyle(size=args.size, background=args.background, color=args.color,
                        smooth=not args.flat, edges=args.edges, labels=labels,
                        floor=args.floor, show_time=args.show_time,
                        transparent=args.transparent)
    return camera, style


def check_color_options(args) -> None:
    """``--cmap``: a matplotlib colour map, and only with ``--color-by``; ``--color-by
    distance`` only with ``--compare`` (animate, still and view)."""
    from ..render.color_fields import check_cmap

    if args.color_by == "distance" and not getattr(args, "compare", None):
        raise MorphError("--color-by distance: the distance is to the other panel's morph; "
                         "give --compare")
    if args.cmap is None:
        return
    if args.color_by is None:
        raise MorphError("--cmap: colours by a value; give --color-by too")
    try:
        check_cmap(args.cmap)
    except MorphError as exc:
        raise MorphError(f"--cmap: {str(exc).removeprefix('`cmap`: ')}") from None


def picture_options(args) -> dict:
    """``framing``, ``color_by`` and ``cmap`` for render_morph / render_landmarks, checked
    against the output and the comparison before any work."""
    from ..render import output_kind

    if args.transparent and output_kind(args.output) != "png":
        raise MorphError(f"--transparent: {args.output} is not PNG output; GIF and MP4 have no "
                         "transparency (write a folder of PNGs)")
    check_color_options(args)
    return {"framing": "steady" if args.camera_position else args.camera,
            "color_by": args.color_by, "cmap": args.cmap}


def worker_count(args) -> int:
    """``--jobs``, at most one worker per available core: more only share the cores, and
    each worker process holds its own renderer (a warning says so)."""
    from ..machine import available_cores

    if args.jobs is None:
        return default_jobs()
    cores = available_cores()
    if args.jobs > cores:
        warnings.warn(InputWarning(f"--jobs {args.jobs}: this machine has {cores} available "
                                   f"cores; using {cores} workers"), stacklevel=2)
        return cores
    return args.jobs


def names_landmark_files(paths) -> bool:
    """Whether the command line names landmark files (all of them; mixing is an error)."""
    from ..io.landmarks import is_landmark_file

    kinds = {is_landmark_file(p) for p in paths}
    if kinds == {True, False}:
        bad = next(p for p in paths if not is_landmark_file(p))
        raise MorphError(f"{bad}: landmark files (.tps, .nts, .csv, .tsv) and meshes cannot be "
                         "mixed")
    return kinds == {True}


def landmark_camera(args, dim: int):
    """The camera for landmarks: 2-D ones seen from above, unless the look options say
    otherwise."""
    camera, _ = camera_and_style(args)
    untouched = (args.azimuth, args.elevation, args.camera_position) == (
        CAMERA.azimuth, CAMERA.elevation, None)
    if dim == 2 and untouched:
        return dataclasses.replace(camera, azimuth=90.0, elevation=0.0, up="y")
    return camera


def output_size(path: Path) -> str:
    """", 1.2 MB" for a file (or a folder of frames)."""
    try:
        size = (path.stat().st_size if path.is_file()
                else sum(p.stat().st_size for p in path.iterdir() if p.is_file()))
    except OSError:
        return ""
    return f", {human_bytes(size)}"


def human_bytes(n: int) -> str:
    for unit in ("bytes", "KB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1000
    return f"{n} bytes"  # pragma: no cover
