"""The ``morph`` command line: animate, export, info, modes, view, procrustes, plot, demo,
figures.

Every error is one line on stderr and exit code 2, with no traceback and no partial output.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import logging
import math
import os
import signal
import sys
import warnings
from pathlib import Path

import numpy as np

from . import __version__
from .errors import InputWarning, InvalidInputError, MorphError, Terminated
from .mesh import ALL_METHODS, BLENDS, MAX_FRAMES, POSES, SPACES, WEIGHTS
from .mesh.targets import DEFAULT_TOLERANCE, TARGET_KINDS
from .output import clear_signals, note_signal
from .render import PLOT_KINDS, UP_AXES, Camera, RenderStyle


def _defaults(cls) -> argparse.Namespace:
    """A dataclass's field defaults (read without making one: RenderStyle checks its colours
    with pyvista, which the command line imports only when it renders)."""
    return argparse.Namespace(**{f.name: f.default for f in dataclasses.fields(cls)})


#: The library's defaults, which the command line shows and uses.
CAMERA, STYLE = _defaults(Camera), _defaults(RenderStyle)

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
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
    from .render.parallel import available_cores

    cores = available_cores()
    return 1 if cores <= SERIAL_CORES else cores


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (argparse's own prints the whole usage first)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Shows each option's default once, sizes as WxH, and nothing for unset options."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if (default in (None, False, argparse.SUPPRESS) or "default" in text
                or not action.option_strings):
            return text
        if isinstance(default, tuple) and len(default) == 2:
            default = f"{default[0]}x{default[1]}"
        return f"{text} (default: {str(default).replace('%', '%%')})"


# -- argument types -----------------------------------------------------------------------------
def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT such as 640x480, got {text!r}") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise argparse.ArgumentTypeError(f"width and height must be in 16..8192, got {text!r}")
    return w, h


def _pair(text: str) -> tuple[int, int]:
    try:
        a, b = (int(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers I,J, got {text!r}") from None
    return a, b


def _times(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, got {text!r}") from None


def _number(kind=float, lo: float = -math.inf, hi: float = math.inf, *,
            open_lo: bool = False):
    """An argument type: a finite number of ``kind`` in [lo, hi] (or (lo, hi] with open_lo)."""

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
        if (value <= lo if open_lo else value < lo) or value > hi:
            left = "(" if open_lo else "["
            raise argparse.ArgumentTypeError(f"must be in {left}{lo:g}, {hi:g}], got {text}")
        return value

    parse.__name__ = kind.__name__
    return parse


def _positive(kind, hi: float = math.inf):
    return _number(kind, 0, hi, open_lo=True)


def _color(text: str) -> str:
    from .render import check_color

    try:
        check_color(text)
    except InvalidInputError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a colour (a name such as 'white' or a hex code such as "
            "'#d8a47f')") from None
    return text


def _camera_position(text: str):
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 9:
        raise argparse.ArgumentTypeError(
            "expected 9 comma-separated numbers: eye x,y,z, focal point x,y,z, view-up x,y,z")
    position = tuple(tuple(values[i : i + 3]) for i in (0, 3, 6))
    from .render import Camera

    try:
        Camera(position=position)
    except InvalidInputError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("Camera: ")) from None
    return position


# -- options shared by the commands -------------------------------------------------------------
def _add_morph_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("morph")
    g.add_argument("--method", default=ALL_METHODS[0], choices=ALL_METHODS,
                   help="curve method in shape space, or a vertex-space baseline")
    g.add_argument("--times", type=_times, metavar="T0,T1,...",
                   help="keyframe times (default 0,1,2,...; one more with --closed)")
    g.add_argument("--closed", action="store_true", help="loop back to the first keyframe")
    g.add_argument("--space", default=SPACES[0], choices=SPACES,
                   help="shape space: kendall (global similarity removed) or deformation "
                        "(per-face rotations and stretches: limbs keep their length)")
    g.add_argument("--pose", default=POSES[0], choices=POSES,
                   help="interpolate position/size/orientation, or keep the first keyframe's")
    _add_weights_option(g)
    _add_shape_keys_option(g)


def _add_shape_keys_option(group) -> None:
    group.add_argument("--shape-keys", type=lambda t: [x.strip() for x in t.split(",")],
                       metavar="NAME,...",
                       help="with one glTF keyframe file: the morph targets (shape keys) to "
                            "use after its base mesh, by name or index (default: all)")


def _add_weights_option(group) -> None:
    group.add_argument("--weights", default=WEIGHTS[0], choices=WEIGHTS,
                       help="vertex weights of the shape metric")


def _add_render_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("animation")
    _add_output_options(g)
    length = g.add_mutually_exclusive_group()
    length.add_argument("--duration", type=_positive(float, 86400.0), metavar="S",
                        help="length in seconds (default: 1 s per keyframe interval)")
    length.add_argument("--frames", type=_positive(int, MAX_FRAMES), metavar="N",
                        help="number of frames")
    g.add_argument("--compare", choices=BLENDS + SPACES,
                   help="render side by side: a vertex blend, or the morph in another space")
    _add_look_options(p)
    _add_parallel_options(p)


def _add_parallel_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("parallel")
    g.add_argument("--jobs", type=_number(int, 0, 1024), metavar="N",
                   help="render worker processes, each rendering chunks of frames (0: one per "
                        "available core; default: 1 on up to 2 cores, else one per core)")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="render on the workers of this dask.distributed scheduler, e.g. "
                        "tcp://host:8786")


def _add_output_options(g) -> None:
    g.add_argument("-o", "--output", required=True, type=Path, metavar="OUT",
                   help="output: .gif (looping), .mp4 (H.264) or a folder of PNGs")
    _add_force_option(g)
    g.add_argument("--fps", type=_number(float, 0.1, 240.0), default=24.0,
                   help="frames per second")
    g.add_argument("--size", type=_size, default=STYLE.size, metavar="WxH", help="frame size")
    g.add_argument("--colors", type=_number(int, 2, 256), default=255, metavar="N",
                   help="GIF palette size (fewer: smaller files)")
    g.add_argument("--crf", type=_number(int, 0, 51), default=15, metavar="Q",
                   help="MP4 quality: x264's constant rate factor, 0 (lossless) .. 51 (lower: "
                        "better and larger; +6 about halves the file)")


def _add_look_options(p: argparse.ArgumentParser) -> None:
    v = p.add_argument_group("look")
    v.add_argument("--background", type=_color, default=STYLE.background,
                   help="background colour")
    v.add_argument("--color", type=_color, default=STYLE.color, help="mesh colour")
    v.add_argument("--flat", action="store_true", help="flat shading (default: smooth)")
    v.add_argument("--edges", action="store_true", help="draw mesh edges")
    v.add_argument("--floor", action="store_true",
                   help="a floor under the lowest point along the up axis")
    v.add_argument("--show-time", action="store_true",
                   help="write each frame's time and number in a corner")
    v.add_argument("--azimuth", type=_number(float, -360, 360), default=CAMERA.azimuth,
                   help="camera azimuth, degrees")
    v.add_argument("--elevation", type=_number(float, -90, 90), default=CAMERA.elevation,
                   help="camera elevation, degrees")
    v.add_argument("--zoom", type=_positive(float, 1000.0), default=CAMERA.zoom,
                   help="camera zoom (>1: closer)")
    v.add_argument("--up", default=CAMERA.up, choices=tuple(UP_AXES),
                   help="world axis pointing up")
    v.add_argument("--camera-position", type=_camera_position, metavar="EX,EY,EZ,FX,FY,FZ,UX,UY,UZ",
                   help="explicit camera (overrides azimuth/elevation/zoom)")
    v.add_argument("--links", type=Path, metavar="FILE",
                   help="landmark files: pairs of landmark numbers (from 1) to draw as lines, "
                        "one pair per line")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")


def _add_force_option(g) -> None:
    g.add_argument("--force", action="store_true",
                   help="write a folder output even into a folder holding other files (only "
                        "morph's own file names are written there)")


def _build_compare(args, morph):
    """The morph shown beside: a vertex blend, or the same morph in another space."""
    from .mesh import MeshMorph, VertexBlend

    if args.compare in BLENDS:
        keyframes = morph.keyframes
        if getattr(morph, "pose", None) == "fixed":
            # The same convention on both sides: each keyframe turned and moved into the
            # first one's orientation and position (its size kept), then blended.
            keyframes = fixed_pose_keyframes(morph)
        return VertexBlend(list(keyframes), morph.faces, times=morph.times,
                           method=args.compare, closed=morph.closed)
    method = args.method if args.method not in BLENDS else "optimal"
    return MeshMorph(list(morph.keyframes), morph.faces, times=morph.times, method=method,
                     closed=morph.closed, weights=args.weights, pose=args.pose,
                     space=args.compare)


def _keyframe_inputs(paths, shape_keys=None) -> tuple[list, np.ndarray | None, list[str]]:
    """The keyframes named on the command line: the files, or one glTF's shape keys (its base
    mesh and the targets chosen with --shape-keys, default all), with their faces and names."""
    from .mesh.gltf import GLTF_SUFFIXES
    from .mesh.gltf_reader import load_shape_keys

    paths = list(paths)
    if len(paths) == 1 and Path(paths[0]).suffix.lower() in GLTF_SUFFIXES:
        vertices, faces, names = load_shape_keys(paths[0], shape_keys)
        names = [f"{Path(paths[0]).name}:{n}" for n in names]
        if shape_keys is None:  # the file itself: the morph then also finds its UVs
            return paths, None, names
        return vertices, faces, names
    if shape_keys is not None:
        raise MorphError("--shape-keys: needs a single glTF keyframe file (.glb, .gltf)")
    return paths, None, [Path(p).name for p in paths]


def fixed_pose_keyframes(morph) -> np.ndarray:
    """A MeshMorph's keyframes in the first one's position and orientation, each at its own
    size: c_0 + s_j P_j O_0 (the frames of ``pose="fixed"`` at the keyframe times)."""
    return (morph.centroids[0] + morph.sizes[:, None, None] * morph.aligned_preshapes
            @ morph.orientations[0])


def _build_morph(args, keyframes=None):
    from .mesh import morph_between

    keyframes = keyframes or args.keyframes
    items, faces, _ = _keyframe_inputs(keyframes, getattr(args, "shape_keys", None))
    expected = len(items) + (1 if args.closed else 0)
    if args.times is not None and len(args.times) != expected:
        raise MorphError(
            f"--times: {len(args.times)} values for {len(items)} keyframes, expected "
            f"{expected}{' (with --closed, one more: the time of return)' if args.closed else ''}")
    morph = morph_between(items, faces, times=args.times, method=args.method,
                          closed=args.closed, weights=args.weights, pose=args.pose,
                          space=getattr(args, "space", SPACES[0]))
    # Outputs never overwrite the files named on the command line (shape keys included).
    morph.source_paths = tuple(Path(p) for p in keyframes)
    return morph


def _n_keyframes(args) -> int:
    """How many keyframes the command line names (a glTF's shape keys counted), cheaply."""
    if len(args.keyframes) == 1:
        return len(_keyframe_inputs(args.keyframes, getattr(args, "shape_keys", None))[2])
    return len(args.keyframes)


def _n_frames(args, n_keyframes: int) -> int:
    """Frames asked for, checked against what can be rendered, before anything is built."""
    if args.frames:
        n = args.frames
    else:
        intervals = n_keyframes if getattr(args, "closed", False) else n_keyframes - 1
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


def _camera_and_style(args, labels: tuple[str, ...] = ()):
    """The render camera and style from the "look" options."""
    from .render import Camera, RenderStyle

    camera = Camera(azimuth=args.azimuth, elevation=args.elevation, zoom=args.zoom, up=args.up,
                    position=args.camera_position)
    style = RenderStyle(size=args.size, background=args.background, color=args.color,
                        smooth=not args.flat, edges=args.edges, labels=labels,
                        floor=getattr(args, "floor", False),
                        show_time=getattr(args, "show_time", False))
    return camera, style


def _jobs(args) -> int:
    """``--jobs``, at most one worker per available core: more only share the cores, and
    each worker process holds its own renderer (a warning says so)."""
    from .render.parallel import available_cores

    if args.jobs is None:
        return default_jobs()
    cores = available_cores()
    if args.jobs > cores:
        warnings.warn(InputWarning(f"--jobs {args.jobs}: this machine has {cores} available "
                                   f"cores; using {cores} workers"), stacklevel=2)
        return cores
    return args.jobs


def _animate(args, keyframes=None) -> int:
    from .render import open_writer, render_morph

    keyframes = keyframes or args.keyframes
    n_frames = _n_frames(args, len(keyframes) if len(keyframes) > 1 else _n_keyframes(args))
    camera, style = _camera_and_style(args)
    # The output is checked (and its temporary file made) before anything expensive is built.
    writer = open_writer(args.output, args.fps, inputs=keyframes, force=args.force,
                         colors=args.colors, crf=args.crf)
    try:
        morph = _build_morph(args, keyframes)
        compare = None
        if args.compare:
            compare = _build_compare(args, morph)
        info = render_morph(morph, writer, n_frames=n_frames, fps=args.fps,
                            compare=compare, camera=camera, style=style, quiet=args.quiet,
                            jobs=_jobs(args), scheduler=args.scheduler)
    except BaseException:
        writer.discard()
        raise
    if not args.quiet:
        print(f"wrote {info.path} ({info.n_frames} frames, {info.size[0]}x{info.size[1]}"
              f"{_output_size(info.path)})")
    return 0


def _output_size(path: Path) -> str:
    """", 1.2 MB" for a file (or a folder of frames)."""
    try:
        size = (path.stat().st_size if path.is_file()
                else sum(p.stat().st_size for p in path.iterdir() if p.is_file()))
    except OSError:
        return ""
    return f", {_bytes(size)}"


def cmd_animate(args) -> int:
    if _landmark_inputs(args.keyframes):
        return _animate_landmarks(args)
    if args.links is not None:
        raise MorphError("--links: only for landmark files (.tps, .nts, .csv, .tsv)")
    return _animate(args)


def _landmark_camera(args, dim: int):
    """The camera for landmarks: 2-D ones seen from above, unless the look options say
    otherwise."""
    camera, _ = _camera_and_style(args)
    untouched = (args.azimuth, args.elevation, args.camera_position) == (
        CAMERA.azimuth, CAMERA.elevation, None)
    if dim == 2 and untouched:
        return dataclasses.replace(camera, azimuth=90.0, elevation=0.0, up="y")
    return camera


def _animate_landmarks(args) -> int:
    from .analysis import landmark_shapes
    from .mesh import LandmarkMorph, load_links
    from .render import open_writer, render_landmarks

    if args.space != SPACES[0] or args.compare == "deformation":
        raise MorphError("the deformation space needs meshes (faces); landmarks morph in "
                         "Kendall shape space")
    if args.shape_keys is not None:
        raise MorphError("--shape-keys: needs a single glTF keyframe file (.glb, .gltf)")
    configs, _ = landmark_shapes(args.keyframes)
    n_frames = _n_frames(args, len(configs))
    inputs = [*args.keyframes, *([args.links] if args.links else [])]
    writer = open_writer(args.output, args.fps, inputs=inputs, force=args.force,
                         colors=args.colors, crf=args.crf)
    try:
        options = {"times": args.times, "closed": args.closed}
        morph = LandmarkMorph(configs, method=args.method, **options)
        compare = None
        if args.compare:
            method = args.compare if args.compare in BLENDS else (
                args.method if args.method not in BLENDS else "optimal")
            compare = LandmarkMorph(configs, method=method, **options)
        links = load_links(args.links, morph.n_landmarks) if args.links else None
        _, style = _camera_and_style(args)
        info = render_landmarks(morph, writer, links=links, n_frames=n_frames, fps=args.fps,
                                compare=compare, camera=_landmark_camera(args, morph.dim),
                                style=style, quiet=args.quiet, jobs=_jobs(args),
                                scheduler=args.scheduler)
    except BaseException:
        writer.discard()
        raise
    if not args.quiet:
        print(f"wrote {info.path} ({info.n_frames} frames, {info.size[0]}x{info.size[1]}, "
              f"{len(configs)} configurations of {morph.n_landmarks} landmarks"
              f"{_output_size(info.path)})")
    return 0


def cmd_export(args) -> int:
    from .mesh.export import ANIMATION_SUFFIXES

    if _landmark_inputs(args.keyframes):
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
    if args.frames:
        n_frames = args.frames
    else:
        intervals = n_keyframes - (0 if args.closed else 1)
        seconds = args.duration or float(max(intervals, 1))
        n_frames = max(2, round(seconds * args.fps) + (0 if args.closed else 1))
    if n_frames > MAX_FRAMES:
        raise MorphError(f"{n_frames} frames requested, more than {MAX_FRAMES}; ask for fewer "
                         "(--frames, --duration, --fps)")
    return n_frames


def _export_landmarks(args) -> int:
    """The landmark morph's configurations as one landmark file (a specimen per frame)."""
    from .analysis import landmark_shapes
    from .mesh import LandmarkMorph, write_landmarks_csv, write_tps
    from .output import AtomicFile

    suffix = args.output.suffix.lower()
    if suffix not in (".tps", ".csv", ".tsv"):
        raise MorphError(f"{args.output}: landmark morphs are written as .tps, .csv or .tsv")
    if args.space != SPACES[0] or args.targets is not None or args.tolerance is not None:
        raise MorphError("--space, --targets and --tolerance are for meshes")
    AtomicFile(args.output, inputs=args.keyframes).discard()  # checked before any work
    configs, _ = landmark_shapes(args.keyframes)
    morph = LandmarkMorph(configs, times=args.times, method=args.method, closed=args.closed)
    frames = morph.frames(morph.sample_times(_export_frames(args, len(configs))))
    write = write_tps if suffix == ".tps" else write_landmarks_csv
    ids = [f"frame-{f:04d}" for f in range(len(frames))]
    write(args.output, frames, ids, inputs=args.keyframes)
    print(f"wrote {args.output} ({len(frames)} configurations of {morph.n_landmarks} landmarks)")
    return 0


def _export_sequence(args) -> int:
    import shutil

    from .mesh import open_sequence, write_sequence

    fmt = args.format
    n_frames = args.frames or 60
    out = open_sequence(args.output, fmt, inputs=args.keyframes, force=args.force)
    try:
        morph = _build_morph(args)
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
    from .mesh.export import export_animation
    from .mesh.gltf import GLTF_SUFFIXES
    from .output import AtomicFile

    is_gltf = args.output.suffix.lower() in GLTF_SUFFIXES
    if not is_gltf:
        for option in ("targets", "tolerance"):
            if getattr(args, option) is not None:
                raise MorphError(f"--{option}: only for glTF output (.glb, .gltf)")
    n_frames = _export_frames(args, _n_keyframes(args))
    # The output is checked before anything is built (then written atomically at the end).
    AtomicFile(args.output, inputs=args.keyframes).discard()
    morph = _build_morph(args)
    info = export_animation(morph, args.output, n_frames=n_frames,
                            fps=args.fps, targets=args.targets or "auto",
                            tolerance=args.tolerance)
    size = info.path.stat().st_size
    line = f"wrote {info.path} ({info.n_frames} frames at {args.fps:g} fps, {_bytes(size)}"
    mt = info.targets
    if mt is not None:
        exact = mt.kind != "compressed"
        line += (f"; {len(mt.targets)} morph targets, {mt.kind}"
                 f"{' (exact)' if exact else ''}: largest vertex error {mt.error:.2g} "
                 f"(tolerance {mt.tolerance:.2g}), normals within "
                 f"{math.degrees(mt.normal_error):.2g} degrees")
    print(line + ")")
    return 0


def _bytes(n: int) -> str:
    for unit in ("bytes", "KB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1000
    return f"{n} bytes"  # pragma: no cover


def _landmark_inputs(paths) -> bool:
    """Whether the command line names landmark files (all of them; mixing is an error)."""
    from .mesh import is_landmark_file

    kinds = {is_landmark_file(p) for p in paths}
    if kinds == {True, False}:
        bad = next(p for p in paths if not is_landmark_file(p))
        raise MorphError(f"{bad}: landmark files (.tps, .nts, .csv, .tsv) and meshes cannot be "
                         "mixed")
    return kinds == {True}


def cmd_info(args) -> int:
    from .analysis import distance_matrix, frechet_mean, landmark_shapes
    from .manifolds import KendallShapes
    from .mesh import load_keyframes, vertex_weights

    landmarks = _landmark_inputs(args.keyframes)
    if landmarks:
        if args.weights != "area" or args.shape_keys:
            raise MorphError("--weights and --shape-keys are for meshes; landmarks are "
                             "weighted uniformly")
        configs, names = landmark_shapes(args.keyframes)
        vertices, faces, w, weighting = list(configs), None, None, "uniform"
    else:
        items, faces, names = _keyframe_inputs(args.keyframes, args.shape_keys)
        vertices, faces = load_keyframes(items, faces)
        w, weighting = vertex_weights(vertices, faces, args.weights), args.weights
    # The n x n table is printed only for a readable number of shapes (or asked for in full
    # with --json / --csv): no quadratic work for a table nobody can read.
    table = args.json or args.csv or len(vertices) <= INFO_TABLE_MAX
    d = distance_matrix(vertices, weights=w) if table or not landmarks else None
    mean = frechet_mean(vertices, weights=w)
    k, dim = vertices[0].shape
    space = KendallShapes(k, dim, weights=w)
    stack = np.stack(vertices)
    to_mean = space.dist(mean.mean, space.project(stack))
    sizes = space.centroid_size(stack - space.centroid(stack)[:, None, :])
    spread = None if landmarks else edge_length_spread(vertices, faces)
    turns = consecutive_turns(space, stack)
    if args.json or args.csv:
        return _info_table(args, names, d, to_mean, sizes, mean, spread, landmarks, k, dim,
                           faces, weighting, turns)
    if landmarks:
        print(f"{len(vertices)} specimens, {k} landmarks in {dim}-D")
    else:
        print(f"{len(vertices)} keyframes, {k} vertices, {len(faces)} faces each; "
              "connectivity shared (same vertex count, identical faces)")
    width = max(len(n) for n in names)
    if table:
        print(f"\nRiemannian shape distances (radians, {weighting} weights); the last column "
              "is the distance to the mean, then the shape's number:")
        print(" " * (width + 1) + " ".join(f"{i:>7d}" for i in range(len(names)))
              + "    to mean")
        for i, (name, row) in enumerate(zip(names, d, strict=True)):
            print(f"{name:>{width}s} " + " ".join(f"{v:7.4f}" for v in row)
                  + f"    {to_mean[i]:7.4f}   ({i})")
    else:
        print(f"\nRiemannian shape distance to the mean (radians, {weighting} weights); the "
              f"table of all pairs is shown for at most {INFO_TABLE_MAX} shapes (--csv or "
              "--json write it):")
        for name, dm in zip(names, to_mean, strict=True):
            print(f"{name:>{width}s} {dm:7.4f}")
    state = "converged" if mean.converged else "NOT converged"
    print(f"\nFrechet mean: {state} in {mean.n_iter} iterations, "
          f"variance {mean.variance:.4g} rad^2")
    if len(turns) <= INFO_TABLE_MAX:
        print("\nTurn between consecutive keyframes (degrees): "
              + " ".join(f"{t:.0f}" for t in turns))
    large = np.flatnonzero(turns > TURN_WARNING)
    if len(large) > MAX_TURN_WARNINGS:
        print(f"Warning: {len(large)} consecutive pairs turn by more than {TURN_WARNING:.0f} "
              f"degrees (the first: {names[large[0]]} -> {names[large[0] + 1]}); the morph "
              "turns the shorter way round, which may not be the way you expect")
        large = ()
    for i in large:
        print(f"Warning: {names[i]} -> {names[i + 1]} turns by {turns[i]:.0f} degrees; the "
              "morph turns the shorter way round, which may not be the way you expect (add a "
              "keyframe in between to choose)")
    if spread is not None:
        print("\nEdge lengths against the first keyframe (mean |l/l0 - 1|): "
              + " ".join(f"{100 * x:.1f}%" for x in spread))
        print(f"Suggested space: {suggest_space(spread, d)}")
    return 0


#: ``info`` prints the table of all pairwise distances for at most this many shapes.
INFO_TABLE_MAX = 60
#: Beyond this many large turns, ``info`` sums them up in one line.
MAX_TURN_WARNINGS = 5
#: Consecutive keyframes turned by more than this many degrees get a warning from ``info``.
TURN_WARNING = 150.0


def consecutive_turns(space, stack: np.ndarray) -> np.ndarray:
    """Angle (degrees) of the rotation that best turns each keyframe onto the next."""
    from scipy.spatial.transform import Rotation

    z = space.project(stack)
    r, _ = space.kabsch(z[:-1], z[1:])
    if r.shape[-1] == 2:
        return np.degrees(np.abs(np.arctan2(r[:, 0, 1], r[:, 0, 0])))
    return np.degrees(Rotation.from_matrix(r).magnitude())


def _info_table(args, names, d, to_mean, sizes, mean, spread, landmarks, k, dim, faces,
                weighting, turns) -> int:
    """``info --json`` (everything, one object) or ``--csv`` (one row per shape)."""
    import csv
    import json

    if args.json:
        doc = {"shapes": list(names), "kind": "landmarks" if landmarks else "meshes",
               "points": k, "dimension": dim, "faces": None if faces is None else len(faces),
               "weights": weighting, "distances": np.round(d, 12).tolist(),
               "distance_to_mean": np.round(to_mean, 12).tolist(),
               "centroid_size": sizes.tolist(), "turns_degrees": turns.tolist(),
               "frechet_mean": {"converged": bool(mean.converged), "iterations": mean.n_iter,
                                "variance": mean.variance}}
        if spread is not None:
            doc["edge_length_spread"] = spread.tolist()
            doc["suggested_space"] = suggest_space(spread, d).split(" ")[0]
        print(json.dumps(doc, indent=2))
        return 0
    w = csv.writer(sys.stdout, lineterminator="\n")
    w.writerow(["shape", *names, "distance_to_mean", "centroid_size"])
    for name, row, dm, size in zip(names, d, to_mean, sizes, strict=True):
        w.writerow([name, *(f"{v:.12g}" for v in row), f"{dm:.12g}", f"{size:.12g}"])
    return 0


#: Keyframes whose edges change by less than this (mean relative change) while their shapes
#: differ by more than SHAPE_CHANGE radians move nearly isometrically: articulated motion.
ISOMETRIC_SPREAD, SHAPE_CHANGE = 0.10, 0.05


def edge_length_spread(vertices, faces) -> np.ndarray:
    """Mean relative change of the edge lengths of each keyframe against the first."""
    e = np.r_[faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]
    e = np.unique(np.sort(e, axis=1), axis=0)
    lengths = np.stack([np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1) for v in vertices])
    keep = lengths[0] > 0
    # scale removed: a keyframe that only grows is not a deformation
    ratio = lengths[:, keep] / lengths[0, keep]
    ratio /= np.median(ratio, axis=1, keepdims=True)
    return np.abs(ratio - 1).mean(axis=1)


def suggest_space(spread: np.ndarray, distances: np.ndarray) -> str:
    if spread.max() < ISOMETRIC_SPREAD and distances.max() > SHAPE_CHANGE:
        return ("deformation (edges nearly keep their lengths while the shape changes: "
                "articulated motion; --space deformation keeps limbs from shrinking)")
    return "kendall (the default)"


def cmd_modes(args) -> int:
    from .analysis import tangent_pca
    from .mesh import load_keyframes, vertex_weights
    from .render import open_writer, render_frames
    from .render.framing import fit_view

    _n_frames(args, 2)  # the size and frame-count bounds of animate
    landmarks = _landmark_inputs(args.keyframes)
    if not landmarks and args.links is not None:
        raise MorphError("--links: only for landmark files (.tps, .nts, .csv, .tsv)")
    inputs = [*args.keyframes, *([args.links] if args.links else [])]
    if args.grid is not None:
        from .output import AtomicFile
        from .render.plots import FIGURE_SUFFIXES

        if args.grid.suffix.lower() not in FIGURE_SUFFIXES:
            raise MorphError(f"--grid: {args.grid} must end in {', '.join(FIGURE_SUFFIXES)}")
        AtomicFile(args.grid, inputs=inputs).discard()  # checked before any work
    writer = open_writer(args.output, args.fps, inputs=inputs, force=args.force,
                         colors=args.colors, crf=args.crf)
    try:
        if landmarks:
            from .analysis import landmark_shapes
            from .mesh import load_links

            configs, _ = landmark_shapes(args.keyframes)
            vertices, w = list(configs), None
            faces = (load_links(args.links, configs.shape[1]) if args.links
                     else np.empty((0, 2), np.int64))
        else:
            items, faces, _ = _keyframe_inputs(args.keyframes, args.shape_keys)
            vertices, faces = load_keyframes(items, faces)
            w = vertex_weights(vertices, faces, args.weights)
        if len(vertices) < 3:
            raise MorphError(f"modes of variation need at least 3 shapes, got {len(vertices)}")
        pca = tangent_pca(vertices, weights=w)
        n_modes = min(args.modes, len(pca.components))
        amplitude = args.sigma * np.sin(2 * np.pi * np.arange(args.frames) / args.frames)
        dim = vertices[0].shape[1]

        def mode_frames():  # lazily, 16 frames at a time: memory does not grow with --frames
            for start in range(0, args.frames, 16):
                chunk = [pca.mode_shape(i, amplitude[start : start + 16])
                         for i in range(n_modes)]
                if dim == 2:  # landmarks in the z = 0 plane
                    chunk = [np.concatenate([c, np.zeros(c.shape[:-1] + (1,))], axis=-1)
                             for c in chunk]
                yield from zip(*chunk, strict=True)

        used = None if landmarks else np.unique(faces)
        labels = tuple(f"mode {i + 1} ({100 * pca.explained_variance_ratio[i]:.1f}%)"
                       for i in range(n_modes))
        camera, style = _camera_and_style(args, labels)
        if landmarks:
            camera = _landmark_camera(args, dim)
        width, height = style.size
        camera, bounds = fit_view((x for frame in mode_frames() for x in frame), camera,
                                  width / n_modes / height, used)
        info = render_frames(mode_frames(), faces, writer, n_frames=args.frames, bounds=bounds,
                             fps=args.fps, camera=camera, style=style, quiet=args.quiet,
                             jobs=_jobs(args), scheduler=args.scheduler)
    except BaseException:
        writer.discard()
        raise
    if not args.quiet:
        print(f"wrote {info.path} ({n_modes} modes, {info.n_frames} frames, +-{args.sigma:g} "
              f"standard deviations{_output_size(info.path)})")
    if args.grid is not None:
        from .render import plot_modes, save_figure

        sig = args.sigma
        fig = plot_modes(vertices, n_modes=n_modes, sigmas=(-sig, -sig / 2, 0, sig / 2, sig),
                         weights=w, faces=None if landmarks else faces,
                         links=faces if landmarks and len(faces) else None)
        save_figure(fig, args.grid, inputs=inputs)
        if not args.quiet:
            print(f"wrote {args.grid}")
    return 0


def cmd_view(args) -> int:
    from .render.preview import Preview, display_problem

    problem = display_problem()  # before anything is built, and before VTK touches it
    if problem is not None:
        raise MorphError(f"morph view needs a display: {problem}; write an animation with "
                         "morph animate instead")
    if _landmark_inputs(args.keyframes):
        raise MorphError("morph view shows meshes; for landmark files use morph animate")
    morph = _build_morph(args)
    compare = _build_compare(args, morph) if args.compare else None
    camera, style = _camera_and_style(args)
    preview = Preview([morph] + ([compare] if compare is not None else []),
                      n_frames=args.frames, fps=args.fps, camera=camera, style=style)
    try:
        preview.show()
    finally:
        preview.close()
    return 0


def cmd_procrustes(args) -> int:
    from .analysis import landmark_shapes, procrustes
    from .mesh import write_landmarks_csv, write_tps
    from .output import AtomicFile

    suffix = args.output.suffix.lower()
    if suffix not in (".tps", ".csv", ".tsv"):
        raise MorphError(f"{args.output}: aligned coordinates are written as .tps, .csv or "
                         ".tsv")
    if not _landmark_inputs(args.shapes):
        raise MorphError("procrustes takes landmark files (.tps, .nts, .csv, .tsv)")
    AtomicFile(args.output, inputs=args.shapes).discard()  # checked before any work
    configs, names = landmark_shapes(args.shapes)
    gpa = procrustes(configs, scaling=args.scaling)
    coords = gpa.tangent + gpa.consensus if args.tangent else gpa.aligned
    write = write_tps if suffix == ".tps" else write_landmarks_csv
    write(args.output, coords, names, inputs=args.shapes)
    state = "converged" if gpa.converged else "NOT converged"
    print(f"wrote {args.output} ({len(coords)} aligned configurations, {args.scaling} "
          f"Procrustes, {state} in {gpa.n_iter} iterations; distances to the consensus "
          f"{gpa.distances.min():.4f}..{gpa.distances.max():.4f} rad)")
    return 0


def cmd_plot(args) -> int:
    from .analysis import landmark_shapes
    from .mesh import LandmarkMorph, MeshMorph, load_keyframes, load_links, vertex_weights
    from .output import AtomicFile
    from .render import plot_distances, plot_mds, plot_modes, plot_pca, plot_scree, save_figure
    from .render.plots import FIGURE_SUFFIXES

    if args.output.suffix.lower() not in FIGURE_SUFFIXES:
        raise MorphError(f"{args.output}: a figure must end in {', '.join(FIGURE_SUFFIXES)}")
    inputs = [*args.shapes, *([args.links] if args.links else [])]
    AtomicFile(args.output, inputs=inputs).discard()  # checked before any work
    faces = links = None
    if _landmark_inputs(args.shapes):
        configs, names = landmark_shapes(args.shapes)
        shapes, w = list(configs), None
        if args.links:
            links = load_links(args.links, configs.shape[1])
    else:
        if args.links:
            raise MorphError("--links: only for landmark files (.tps, .nts, .csv, .tsv)")
        items, faces, names = _keyframe_inputs(args.shapes, args.shape_keys)
        shapes, faces = load_keyframes(items, faces)
        w = vertex_weights(shapes, faces, args.weights)
    if args.kind in ("pca", "scree", "modes") and len(shapes) < 3:
        raise MorphError(f"{args.kind} needs at least 3 shapes, got {len(shapes)}")
    if args.kind == "distances":
        fig = plot_distances(shapes, labels=names, weights=w)
    elif args.kind == "mds":
        fig = plot_mds(shapes, labels=names, weights=w)
    elif args.kind == "scree":
        fig = plot_scree(shapes, weights=w)
    elif args.kind == "modes":
        fig = plot_modes(shapes, n_modes=args.modes, weights=w, faces=faces, links=links)
    else:
        curve = None
        if args.curve:
            morph = (LandmarkMorph(np.stack(shapes)) if faces is None
                     else MeshMorph(shapes, faces, weights=w, pose="fixed"))
            curve = morph.frames(morph.sample_times(CURVE_SAMPLES))
        fig = plot_pca(shapes, components=args.components, labels=names, weights=w,
                       curve=curve)
    path = save_figure(fig, args.output, inputs=inputs)
    print(f"wrote {path} ({args.kind}, {len(shapes)} shapes)")
    return 0


#: Samples of the morph curve drawn by ``plot pca --curve``.
CURVE_SAMPLES = 200


def cmd_demo(args) -> int:
    from .mesh import example_keyframes

    keyframes = example_keyframes(DEMO_SET)
    out = args.output
    if out is None:  # the default, relative to the current folder
        out = Path("renders") / "demo.gif"
        out.parent.mkdir(exist_ok=True)
    ns = argparse.Namespace(
        keyframes=keyframes, output=out, times=None, method="optimal", closed=True,
        pose="interpolate", weights="area", fps=20.0, duration=None, frames=args.frames,
        size=args.size, compare="linear", background="white", color="#d8a47f", flat=False,
        edges=False, azimuth=30.0, elevation=35.0, zoom=1.1, up="y", camera_position=None,
        links=None, quiet=args.quiet, force=False, jobs=None, scheduler=None, colors=255,
        crf=15, floor=False, show_time=False)
    return _animate(ns, keyframes)


def cmd_figures(args) -> int:
    from .paper.figures import write_figures

    for path in write_figures(args.output, force=args.force):
        print(f"wrote {path}")
    return 0


EXAMPLES = {
    "animate": """examples:
  morph animate meshes/tube/tube-*.ply -o tube.gif
  morph animate a.obj b.obj c.obj -o morph.mp4 --frames 120 --size 1280x720
  morph animate meshes/starfish/*.ply -o cmp.gif --compare linear --closed --size 960x480
  morph animate a.obj b.obj -o frames/ --times 0,2 --method alpha --pose fixed""",
    "export": """examples:
  morph export meshes/tube/tube-*.ply -o tube.glb
  morph export a.obj b.obj c.obj -o walk.glb --space deformation --tolerance 1e-5
  morph export meshes/limb/limb-*.ply -o limb.usdc --fps 30
  morph export meshes/tube/tube-*.ply -o tube-frames --frames 30
  morph export a.obj b.obj -o out --format obj --method geodesic""",
    "view": """examples:
  morph view meshes/starfish/*.ply --compare linear --closed
  morph view meshes/limb/*.ply --space deformation --compare kendall""",
    "procrustes": """examples:
  morph procrustes meshes/fish/fish.tps -o aligned.tps
  morph procrustes a.tps b.tps -o aligned.csv --scaling full --tangent""",
    "plot": """examples:
  morph plot distances meshes/tube/tube-*.ply -o distances.png
  morph plot pca specimens.tps -o pca.svg --curve
  morph plot modes specimens.tps -o modes.pdf --links links.txt""",
    "info": """examples:
  morph info meshes/tube/tube-*.ply""",
    "modes": """examples:
  morph modes ../shared/data/poses/cheburashka/*.obj -o modes.gif --modes 3 --size 960x320
  morph modes shapes/*.ply -o modes.mp4 --sigma 3 --frames 96""",
    "demo": """examples:
  morph demo                      # writes renders/demo.gif
  morph demo -o starfish.gif --frames 60""",
    "figures": """examples:
  morph figures                   # the paper's examples into renders/figures/""",
}


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="morph", formatter_class=_Formatter,
        description="Morph keyframe meshes along C1 curves in Kendall shape space and render "
                    "the result as GIF/MP4.",
        epilog="run 'morph COMMAND --help' for the options of a command")
    parser.add_argument("--version", action="version", version=f"morph {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                parser_class=_Parser)

    def add(name, func, help_text):
        p = sub.add_parser(name, help=help_text, description=help_text, epilog=EXAMPLES[name],
                           formatter_class=_Formatter)
        p.set_defaults(func=func)
        return p

    p = add("animate", cmd_animate, "render a morph between keyframe meshes to GIF/MP4/PNGs")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="KEYFRAME",
                   help="keyframe meshes (OBJ/PLY/OFF) sharing connectivity, in order")
    _add_morph_options(p)
    _add_render_options(p)

    p = add("export", cmd_export,
            "write the morph for other tools: a glTF morph-target animation (.glb/.gltf), a "
            "USD point cache (.usd/.usda/.usdc) or a folder of mesh files")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="KEYFRAME",
                   help="keyframe meshes sharing connectivity, or one glTF with shape keys")
    p.add_argument("-o", "--output", required=True, type=Path, metavar="OUT",
                   help="a .glb/.gltf/.usd/.usda/.usdc file, or a folder for a mesh sequence "
                        "(a new one, or a previous export of the same format)")
    _add_force_option(p)
    length = p.add_mutually_exclusive_group()
    length.add_argument("--frames", type=_positive(int, MAX_FRAMES), metavar="N",
                        help="number of frames (default: 60 for a mesh sequence; for an "
                             "animation file, --duration times --fps)")
    length.add_argument("--duration", type=_positive(float, 86400.0), metavar="S",
                        help="animation length in seconds (default: 1 s per keyframe interval)")
    p.add_argument("--fps", type=_number(float, 0.1, 240.0), default=24.0,
                   help="animation samples per second")
    p.add_argument("--targets", choices=TARGET_KINDS,
                   help="glTF morph targets: auto (exact when the morph allows it, else "
                        "compressed), span, blend, compressed, or frames (one per sample: at "
                        "most two active at a time)")
    p.add_argument("--tolerance", type=_positive(float, 1.0), metavar="REL",
                   help="compressed glTF targets: largest vertex error relative to the "
                        f"bounding-box diagonal (default {DEFAULT_TOLERANCE:g})")
    p.add_argument("--format", default="ply", choices=("ply", "obj"),
                   help="mesh file format of a sequence")
    _add_morph_options(p)

    p = add("info", cmd_info, "vertex/face counts, connectivity check, pairwise shape distances")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="KEYFRAME",
                   help="meshes sharing connectivity, or landmark files (.tps, .nts, .csv, "
                        ".tsv: every specimen)")
    _add_weights_option(p)
    _add_shape_keys_option(p)
    table = p.add_mutually_exclusive_group()
    table.add_argument("--json", action="store_true",
                       help="print everything as one JSON object (for scripts, R, pandas)")
    table.add_argument("--csv", action="store_true",
                       help="print a CSV table: the distance matrix, the distance to the mean "
                            "and the centroid size of each shape")

    p = add("modes", cmd_modes, "animate the first modes of variation of a shape set (tangent PCA)")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="SHAPE",
                   help="meshes sharing connectivity (at least 3)")
    g = p.add_argument_group("modes")
    _add_output_options(g)
    g.add_argument("--modes", type=_positive(int, 16), default=2,
                   help="number of modes, side by side")
    g.add_argument("--sigma", type=_positive(float, 100.0), default=2.0,
                   help="amplitude, in standard deviations along each mode")
    g.add_argument("--grid", type=Path, metavar="STILL",
                   help="also write a still: modes as rows, -2 sigma .. +2 sigma as columns "
                        "(.png, .svg or .pdf)")
    g.add_argument("--frames", type=_positive(int, MAX_FRAMES), default=48, metavar="N",
                   help="frames of one oscillation")
    _add_weights_option(g)
    _add_shape_keys_option(g)
    _add_look_options(p)
    _add_parallel_options(p)

    p = add("view", cmd_view, "open an interactive preview: a time slider, play/pause "
                              "(space), frame steps (left/right arrows)")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="KEYFRAME",
                   help="keyframe meshes sharing connectivity, or one glTF with shape keys")
    _add_morph_options(p)
    g = p.add_argument_group("preview")
    g.add_argument("--compare", choices=BLENDS + SPACES,
                   help="show side by side: a vertex blend, or the morph in another space")
    g.add_argument("--frames", type=_positive(int, MAX_FRAMES), default=96, metavar="N",
                   help="frames of one pass when playing")
    g.add_argument("--fps", type=_number(float, 0.1, 240.0), default=24.0,
                   help="frames per second when playing")
    g.add_argument("--size", type=_size, default=(960, 540), metavar="WxH",
                   help="window size")
    _add_look_options(p)

    p = add("procrustes", cmd_procrustes,
            "generalised Procrustes analysis of landmark files: write the aligned coordinates")
    p.add_argument("shapes", nargs="+", type=Path, metavar="LANDMARKS",
                   help="landmark files (.tps, .nts, .csv, .tsv: every specimen)")
    p.add_argument("-o", "--output", required=True, type=Path, metavar="OUT",
                   help="the aligned coordinates: .tps, .csv or .tsv")
    p.add_argument("--scaling", default="partial", choices=("partial", "full"),
                   help="partial (unit centroid size, as geomorph's gpagen) or full "
                        "(each scaled onto the consensus, as shapes::procGPA)")
    p.add_argument("--tangent", action="store_true",
                   help="write the Procrustes tangent coordinates (projected onto the "
                        "tangent space at the consensus, plus the consensus)")

    p = add("plot", cmd_plot, "pictures of a shape set: distance heatmap, MDS, PCA scores, "
                              "scree plot, modes of variation")
    p.add_argument("kind", choices=PLOT_KINDS, help="what to draw")
    p.add_argument("shapes", nargs="+", type=Path, metavar="SHAPE",
                   help="meshes sharing connectivity, or landmark files (every specimen)")
    p.add_argument("-o", "--output", required=True, type=Path, metavar="OUT",
                   help="the figure: .png, .svg or .pdf")
    p.add_argument("--components", type=_pair, default="1,2", metavar="I,J",
                   help="pca: the two components to plot, from 1")
    p.add_argument("--curve", action="store_true",
                   help="pca: draw the C1 morph through the shapes, in their order")
    p.add_argument("--modes", type=_positive(int, 16), default=3,
                   help="modes: how many rows (at most n - 1 for n shapes)")
    p.add_argument("--links", type=Path, metavar="FILE",
                   help="landmarks: pairs of landmark numbers (from 1) to draw as lines")
    _add_weights_option(p)
    _add_shape_keys_option(p)

    p = add("demo", cmd_demo, "morph the bundled starfish keyframes next to a linear blend")
    p.add_argument("-o", "--output", type=Path, metavar="OUT",
                   help="output .gif/.mp4/folder (default: renders/demo.gif)")
    p.add_argument("--frames", type=_positive(int, MAX_FRAMES), default=100, metavar="N",
                   help="number of frames")
    p.add_argument("--size", type=_size, default=(960, 480), metavar="WxH", help="frame size")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")

    p = add("figures", cmd_figures, "reproduce the 2014 paper's examples as pictures")
    p.add_argument("-o", "--output", type=Path, default=Path("renders") / "figures",
                   metavar="DIR", help="output folder")
    _add_force_option(p)
    return parser


def _one_line(text: str) -> str:
    """Messages are one line, whatever a file name contains."""
    return text.replace("\r", "\\r").replace("\n", "\\n")


def _raise_terminated(signum, frame):
    note_signal(signum)  # kept even if the exception below lands where Python drops it
    raise Terminated(signum)


def _raise_interrupt(signum, frame):
    note_signal(signum)
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    # Library log records (e.g. matplotlib's font cache) would reach stderr through logging's
    # last-resort handler: a successful run prints only its result.
    logging.getLogger().addHandler(logging.NullHandler())
    parser = build_parser()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        args = parser.parse_args(argv)
    previous = {}
    clear_signals()
    handlers = {signal.SIGTERM: _raise_terminated, signal.SIGHUP: _raise_terminated}
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:  # not if ignored
        handlers[signal.SIGINT] = _raise_interrupt
    for sig, handler in handlers.items():
        try:
            previous[sig] = signal.signal(sig, handler)
        except ValueError:  # not the main thread: leave the signals alone
            pass
    try:
        with warnings.catch_warnings():
            # A successful run prints only its result: numerical or library warnings are
            # either handled (and reported by the command) or noise. morph's own warnings
            # about suspicious input are one line each.
            warnings.simplefilter("ignore")
            warnings.simplefilter("always", InputWarning)
            warnings.showwarning = functools.partial(_show_warning, args)
            return args.func(args)
    except MorphError as exc:
        return _fail(args, str(exc))
    except OSError as exc:
        if isinstance(exc, BrokenPipeError):
            return _broken_pipe()
        return _fail(args, f"{exc.filename or ''}: {exc.strerror or exc}")
    except MemoryError:
        return _fail(args, f"out of memory; {OUT_OF_MEMORY_HINTS.get(args.command, '')}"
                     .rstrip("; "))
    except KeyboardInterrupt:
        return _fail(args, "interrupted, no output written", EXIT_INTERRUPTED)
    except Terminated as exc:
        name = signal.Signals(exc.signum).name
        return _fail(args, f"terminated by {name}, no output written", 128 + exc.signum)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


#: What to try after running out of memory, by command.
OUT_OF_MEMORY_HINTS = {
    "animate": "ask for fewer frames or a smaller --size",
    "modes": "ask for fewer frames or a smaller --size",
    "view": "ask for fewer frames",
    "demo": "ask for fewer frames or a smaller --size",
    "export": "ask for fewer frames (--frames) or fewer targets (--targets)",
    "info": "use fewer shapes",
    "procrustes": "use fewer shapes",
    "plot": "use fewer shapes",
}


def _show_warning(args, message, category, filename, lineno, file=None, line=None) -> None:
    try:
        print(_one_line(f"morph {args.command}: warning: {message}"), file=sys.stderr)
    except OSError:
        pass


def _fail(args, message: str, code: int = EXIT_USAGE) -> int:
    try:
        print(_one_line(f"morph {args.command}: error: {message}"), file=sys.stderr)
    except OSError:
        pass
    return code


def _broken_pipe() -> int:
    """The reader of stdout went away (``morph info | head -1``): stop quietly, like ``cat``."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 128 + signal.SIGPIPE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
