"""Option parsers and the option groups the commands share.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

from ..errors import InvalidInputError
from ..morphs.base import MAX_FRAMES, WEIGHTS
from ..morphs.blend import BLENDS
from ..morphs.factory import ALL_METHODS
from ..morphs.mesh_morph import POSES, SPACE_OPTIONS, SPACES
from ..render import UP_AXES, Camera, RenderStyle
from ..render.color_fields import COLOR_FIELDS
from ..render.framing import FRAMINGS

#: What the shared plumbing (cli.inputs) reads from every command's arguments, for the commands
#: that have no such option (filled in after parsing: every namespace then has them).
COMMAND_DEFAULTS = {"shape_keys": None, "space": "auto", "tension": None, "closed": False,
                    "floor": False, "show_time": False, "weights_given": False,
                    "negative_missing": False, "curves": "keep", "landmark_dim": None,
                    "color_by": None, "cmap": None, "camera": "steady", "transparent": False}

#: Exit codes: bad input, and Ctrl-C.
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


def _defaults(cls) -> argparse.Namespace:
    """A dataclass's field defaults (read without making one: RenderStyle checks its colours
    with pyvista, which the command line imports only when it renders)."""
    return argparse.Namespace(**{f.name: f.default for f in dataclasses.fields(cls)})


#: The library's defaults, which the command line shows and uses.
CAMERA, STYLE = _defaults(Camera), _defaults(RenderStyle)


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error (argparse's own prints the whole usage first)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


class Formatter(argparse.RawDescriptionHelpFormatter):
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
def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT such as 640x480, got {text!r}") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise argparse.ArgumentTypeError(f"width and height must be in 16..8192, got {text!r}")
    return w, h


def parse_pair(text: str) -> tuple[int, int]:
    try:
        a, b = (int(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers I,J, got {text!r}") from None
    return a, b


def _tension(text: str) -> float | str:
    if text == "auto":
        return text
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected 'auto' or a number in [0, 1], got {text!r}")
    return value


def _times(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, got {text!r}") from None


def number_parser(kind=float, lo: float = -math.inf, hi: float = math.inf, *,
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


def positive_parser(kind, hi: float = math.inf):
    return number_parser(kind, 0, hi, open_lo=True)


def _color(text: str) -> str:
    from ..render import check_color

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
    from ..render import Camera

    try:
        Camera(position=position)
    except InvalidInputError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("Camera: ")) from None
    return position


# -- options shared by the commands -------------------------------------------------------------
def add_morph_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("morph")
    g.add_argument("--method", default=ALL_METHODS[0], choices=ALL_METHODS,
                   help="curve method in shape space, or a vertex-space baseline")
    g.add_argument("--times", type=_times, metavar="T0,T1,...",
                   help="keyframe times (default 0,1,2,...; one more with --closed)")
    g.add_argument("--closed", action="store_true", help="loop back to the first keyframe")
    g.add_argument("--space", default="auto", choices=SPACE_OPTIONS,
                   help="shape space: kendall (global similarity removed), deformation "
                        "(per-face rotations and stretches: limbs keep their length), or auto "
                        "(the default: deformation wherever it accepts the keyframes, else "
                        "kendall; `morph info` says which)")
    g.add_argument("--tension", type=_tension, metavar="T|auto",
                   help="scale the velocity at every keyframe by 1 - T, T in [0, 1]: 0 (the "
                        "default) is the smooth spline, 1 stops at each keyframe (no "
                        "overshoot); auto chooses it per curve by leave-one-out prediction "
                        "of the keyframes")
    g.add_argument("--pose", default=POSES[0], choices=POSES,
                   help="interpolate position/size/orientation, or keep the first keyframe's")
    add_weights_option(g)
    add_shape_keys_option(g)
    add_landmark_file_options(p)


def add_shape_keys_option(group) -> None:
    group.add_argument("--shape-keys", type=lambda t: [x.strip() for x in t.split(",")],
                       metavar="NAME,...",
                       help="with one glTF keyframe file: the morph targets (shape keys) to "
                            "use after its base mesh, by name or index (default: all)")


class _WeightsAction(argparse.Action):
    """--weights, remembering that it was given (landmarks take only "uniform")."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)
        namespace.weights_given = True


def add_group_options(p: argparse.ArgumentParser, what: str = "") -> None:
    """Where each specimen's group comes from (``morph test``, ``plot pca|mds``)."""
    which = p.add_mutually_exclusive_group()
    which.add_argument("--groups", type=Path, metavar="FILE",
                       help=what + "a CSV/TSV of id,group rows (the specimens' IDs, or "
                                   "file:ID with several files); default: the files' own "
                                   "'group' column")
    which.add_argument("--by-file", action="store_true",
                       help=what + "each landmark file is one group")
    which.add_argument("--group-pattern", metavar="REGEX",
                       help=what + "the group is in each specimen's ID: the first "
                                   "(parenthesised) group of REGEX, e.g. '^(gor|pan|pongo)'")


def add_landmark_file_options(p: argparse.ArgumentParser) -> None:
    """The landmark reader's options (:func:`morph.io.load_landmarks`), for every command
    that reads landmark files."""
    g = p.add_argument_group("landmark files")
    g.add_argument("--negative-missing", action="store_true",
                   help="negative coordinates are missing landmarks (tpsDig's image "
                        "convention; by default they are coordinates, as geomorph's "
                        "readland.tps)")
    g.add_argument("--curves", default="keep", choices=("keep", "reject"),
                   help="TPS curve points: appended as semilandmarks, or an error")
    g.add_argument("--dim", dest="landmark_dim", type=int, choices=(2, 3),
                   help="the dimension of CSV and NTS files that do not say it")


def add_weights_option(group) -> None:
    group.add_argument("--weights", default=WEIGHTS[0], choices=WEIGHTS, action=_WeightsAction,
                       help="vertex weights of the shape metric (landmarks: uniform)")


def add_render_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("animation")
    add_output_options(g)
    length = g.add_mutually_exclusive_group()
    length.add_argument("--duration", type=positive_parser(float, 86400.0), metavar="S",
                        help="length in seconds (default: 1 s per keyframe interval)")
    length.add_argument("--frames", type=positive_parser(int, MAX_FRAMES), metavar="N",
                        help="number of frames")
    g.add_argument("--compare", choices=BLENDS + SPACES,
                   help="render side by side: a vertex blend, or the morph in another space")
    add_look_options(p)
    add_picture_options(p)
    add_parallel_options(p)


def add_picture_options(p: argparse.ArgumentParser) -> None:
    """What an animation's pictures show: colours by value, the camera, transparency."""
    v = p.add_argument_group("colours and camera")
    add_color_options(v, COLOR_FIELDS,
                      "colour by a per-vertex value on one scale for the whole animation and "
                      "both panels, with a colour bar: strain (largest relative change of the "
                      "edges around a vertex against the keyframes' own lengths blended in "
                      "time, %%), speed (%% of the diagonal per second) or distance (to the "
                      "other panel's morph, %% of the diagonal; needs --compare)",
                      "(default: coolwarm for strain, viridis otherwise)")
    v.add_argument("--camera", default=FRAMINGS[0], choices=FRAMINGS,
                   help="follow: fitted to each frame and smoothed (the subject fills the "
                        "picture); steady: one camera fitted to every frame (the motion "
                        "shows against a still view)")
    add_transparent_option(v)


def add_color_options(g, fields: tuple[str, ...], what: str, default_cmap: str) -> None:
    """``--color-by`` (one of ``fields``) and ``--cmap``, for animate, still and view."""
    g.add_argument("--color-by", choices=fields, help=what)
    g.add_argument("--cmap", metavar="NAME",
                   help=f"matplotlib colour map for --color-by {default_cmap}")


def add_transparent_option(g) -> None:
    g.add_argument("--transparent", action="store_true",
                   help="transparent background (PNG output only: a still or a folder of "
                        "PNGs)")


def add_parallel_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("parallel")
    g.add_argument("--jobs", type=number_parser(int, 0, 1024), metavar="N",
                   help="render worker processes, each rendering chunks of frames (0: one per "
                        "available core; default: 1 on up to 2 cores, else one per core)")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="render on the workers of this dask.distributed scheduler, e.g. "
                        "tcp://host:8786")


def add_output_options(g) -> None:
    g.add_argument("-o", "--output", required=True, type=Path, metavar="OUT",
                   help="output: .gif (looping), .mp4 (H.264) or a folder of PNGs")
    add_force_option(g)
    g.add_argument("--fps", type=number_parser(float, 0.1, 240.0), default=24.0,
                   help="frames per second")
    g.add_argument("--size", type=parse_size, default=STYLE.size, metavar="WxH", help="frame size")
    g.add_argument("--colors", type=number_parser(int, 2, 256), default=255, metavar="N",
                   help="GIF palette size (fewer: smaller files)")
    g.add_argument("--crf", type=number_parser(int, 0, 51), default=15, metavar="Q",
                   help="MP4 quality: x264's constant rate factor, 0 (lossless) .. 51 (lower: "
                        "better and larger; +6 about halves the file)")


def add_look_options(p: argparse.ArgumentParser) -> None:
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
    v.add_argument("--azimuth", type=number_parser(float, -360, 360), default=CAMERA.azimuth,
                   help="camera azimuth, degrees")
    v.add_argument("--elevation", type=number_parser(float, -90, 90), default=CAMERA.elevation,
                   help="camera elevation, degrees")
    v.add_argument("--zoom", type=positive_parser(float, 1000.0), default=CAMERA.zoom,
                   help="camera zoom (>1: closer)")
    v.add_argument("--up", default=CAMERA.up, choices=tuple(UP_AXES),
                   help="world axis pointing up")
    v.add_argument("--camera-position", type=_camera_position, metavar="EX,EY,EZ,FX,FY,FZ,UX,UY,UZ",
                   help="explicit camera (overrides azimuth/elevation/zoom)")
    v.add_argument("--links", type=Path, metavar="FILE",
                   help="landmark files: pairs of landmark numbers (from 1) to draw as lines, "
                        "one pair per line")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")


def add_force_option(g) -> None:
    g.add_argument("--force", action="store_true",
                   help="write a folder output even into a folder holding other files (only "
                        "morph's own file names are written there)")
