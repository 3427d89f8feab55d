"""Offscreen rendering of morphs with pyvista: the scene, the camera, the render loop.

Frames are rendered with one steady camera, set once from the union of the bounds of every frame
(nothing leaves the picture, no jitter), and streamed to a writer (:mod:`morph.render.writers`):
memory does not depend on the number of frames, and the output is moved into place only when
complete, so an error or an interrupt never leaves a partial file behind.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError
from ..morphs.base import DEFAULT_FRAMES, KeyframeMorph
from ..morphs.blend import BLENDS
from ..morphs.landmark import LandmarkMorph
from ..morphs.mesh_morph import MeshMorph
from ..output import AtomicFile
from .framing import TITLE_BAND, UP_AXES, Camera, fit_view, support_values
from .parallel import SceneSpec, available_cores, render_parallel
from .plotter import Scene, label_color
from .style import RenderStyle
from .writers import BackgroundWriter, Mp4Writer, open_writer, output_kind

__all__ = ["UP_AXES", "Camera", "RenderInfo", "render_frames", "render_morph",
           "render_still", "frame_bounds", "check_jobs", "render_landmarks"]

#: Frames of one render kept in memory so that they are evaluated once (bounds pass and
#: render); beyond this they are evaluated twice, streamed.
FRAME_CACHE_BYTES = 256 * 2**20



# -- progress -----------------------------------------------------------------------------------
def progress_line(label: str, done: int, total: int, elapsed: float, width: int = 30) -> str:
    """The progress bar's text: the bar, the count, and the time left (from the mean time a
    frame has taken so far, once two frames are done) or, when done, the time it took.

    >>> progress_line("rendering", 5, 20, 10.0, width=10)
    'rendering [##........] 5/20  ETA 0:30'
    """
    filled = int(width * done / max(total, 1))
    text = f"{label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}"
    if done >= total:
        return text + f"  in {_clock(elapsed)}"
    if done >= 2:
        return text + f"  ETA {_clock(elapsed / done * (total - done))}"
    return text


def _clock(seconds: float) -> str:
    """m:ss, or h:mm:ss from an hour."""
    s = int(round(seconds))
    h, m = divmod(s // 60, 60)
    return f"{h}:{m:02d}:{s % 60:02d}" if h else f"{m}:{s % 60:02d}"


class _Progress:
    """A one-line progress bar on stderr, only when stderr is a terminal and not quiet."""

    def __init__(self, total: int, quiet: bool = False, label: str = "rendering"):
        import time

        self.total, self.label = total, label
        self.active = not quiet and sys.stderr.isatty()
        self.done = 0
        self.clock = time.monotonic
        self.start = self.clock()

    def step(self) -> None:
        self.done += 1
        if self.active:
            line = progress_line(self.label, self.done, self.total, self.clock() - self.start)
            # Padded: a shorter line (the ETA shrinking) must not leave old characters behind.
            sys.stderr.write(f"\r{line:<72}")
            if self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


# -- rendering ----------------------------------------------------------------------------------
def frame_bounds(frames: Iterable[np.ndarray], used: np.ndarray | None = None) -> np.ndarray:
    """Union of the bounding boxes of frames, shape (2, 3): [min, max].

    ``used``: indices of the vertices to count (those referenced by a face: an unreferenced
    vertex is not drawn and must not enlarge the view).

    Parameters
    ----------
    frames : iterable of ndarray, each (N, 3) or a stack (F, N, 3); or one such ndarray
    used : ndarray of int, optional

    Returns
    -------
    ndarray, shape (2, 3)
    """
    support = support_values(frames, np.concatenate([np.eye(3), -np.eye(3)]), used)
    return np.stack([-support[3:], support[:3]])


@dataclass(frozen=True)
class RenderInfo:
    """What a render wrote.

    Attributes
    ----------
    path : Path
    n_frames : int
    size : (int, int)
    cameras : tuple
        The (steady) camera of each panel, as pyvista camera positions.
    """

    path: Path
    n_frames: int
    size: tuple[int, int]
    cameras: tuple = ()


def check_jobs(jobs: object) -> int:
    """The number of render workers: a positive integer, or 0 for one per available core.

    Parameters
    ----------
    jobs : int

    Returns
    -------
    int
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 0:
        raise InvalidInputError(f"`jobs` must be 0 (one per core) or a positive integer, "
                                f"got {jobs!r}")
    return jobs or available_cores()


def _open(out, fps: float, style: RenderStyle, inputs: Iterable, force: bool):
    """The writer for ``out`` (a path, or a writer already open), with the checks that need
    no work: the output type, the frame rate, even sizes for MP4."""
    if not isinstance(out, str | os.PathLike):
        return out
    kind = output_kind(out)
    if not (isinstance(fps, int | float) and math.isfinite(fps) and fps > 0):
        raise InvalidInputError(f"`fps` must be a positive finite number, got {fps!r}")
    w, h = style.size
    if kind == "mp4" and (w % 2 or h % 2):
        raise InvalidInputError(f"MP4 needs an even width and height, got {w}x{h}")
    return open_writer(out, fps, inputs=inputs, force=force)


def render_frames(
    frames: Iterable[Sequence[np.ndarray]],
    cells: np.ndarray,
    out: str | os.PathLike,
    *,
    n_frames: int,
    bounds: np.ndarray,
    fps: float = 24.0,
    camera: Camera | None = None,
    style: RenderStyle | None = None,
    quiet: bool = False,
    inputs: Iterable = (),
    force: bool = False,
    jobs: int = 1,
    scheduler: str | None = None,
    captions: Sequence[str] | None = None,
) -> RenderInfo:
    """Render frames (each a sequence of one (N, 3) array per panel) into out (.gif/.mp4/folder).

    Written atomically (see :mod:`morph.output`): into a temporary file beside ``out``, checked
    and renamed on success, removed on any error or interrupt. ``inputs`` are never overwritten;
    ``force`` allows a folder output that would otherwise be refused. ``out`` may also be a
    writer already opened with :func:`~morph.render.writers.open_writer` (to check the output
    before expensive work); it is then committed or discarded here.

    Parameters
    ----------
    frames : iterable of sequences of ndarray, each (N, 3)
        One array per panel for every frame.
    cells : ndarray of int, shape (M, 3) or (L, 2)
        Triangles (a mesh), or links between points (landmarks: points drawn as spheres,
        links as lines; (0, 2) for none).
    out : path or writer
    n_frames : int
        For the progress bar.
    bounds : ndarray, shape (2, 3)
        The union of the frames' bounds (the camera is set from it once).
    fps : float, default: 24.0
    camera : Camera, optional
    style : RenderStyle, optional
    quiet : bool, default: False
    inputs : iterable of paths, optional
    force : bool, default: False
    jobs : int, default: 1
        Worker processes rendering chunks of frames, each with its own plotter (0: one per
        available core); the pictures are the same as with one (see
        :mod:`morph.render.parallel`).
    scheduler : str, optional
        Render on the workers of this ``dask.distributed`` scheduler instead.
    captions : sequence of str, optional
        One line per frame, written in its lower left corner (after rendering, in this
        process: the same with any number of workers).

    Returns
    -------
    RenderInfo
    """
    camera, style = camera or Camera(), style or RenderStyle()
    jobs = check_jobs(jobs)
    w, h = style.size
    writer = _open(out, fps, style, inputs, force)
    if isinstance(writer, Mp4Writer) and (w % 2 or h % 2):
        writer.discard()
        raise InvalidInputError(f"MP4 needs an even width and height, got {w}x{h}")
    writer = BackgroundWriter(writer)  # encoding overlaps with rendering
    scene = None
    count = 0
    try:
        frames = iter(frames)
        first = next(frames, None)
        if first is None:
            raise InvalidInputError("no frames to render")
        progress = _Progress(n_frames, quiet)
        color = label_color(style.background)

        def write(img: np.ndarray) -> None:
            nonlocal count
            if captions is not None:
                img = stamp_caption(img, captions[count], color)
            writer.append(img)
            count += 1
            progress.step()

        if jobs == 1 and scheduler is None:
            scene = Scene(cells, len(first[0]), len(first), bounds, camera, style)
            cameras = tuple(scene.cameras())
            for pts in itertools.chain([first], frames):
                write(scene.render(pts))
        else:
            spec = SceneSpec(np.asarray(cells), len(first[0]), len(first), np.asarray(bounds),
                             camera, style, mesa_threads=max(1, available_cores() // jobs))

            _, cams = render_parallel(itertools.chain([first], frames), spec, write,
                                      jobs=jobs, scheduler=scheduler)
            cameras = tuple(cams)
        path = writer.commit()
    except BaseException:
        # Any failure, Ctrl-C and SIGTERM included: no partial output.
        writer.discard()
        raise
    finally:
        if scene is not None:
            scene.close()
    return RenderInfo(Path(path), count, (w, h), cameras)


def stamp_caption(img: np.ndarray, text: str, color: str) -> np.ndarray:
    """The picture with one line of text in its lower left corner, sized with its height.

    Parameters
    ----------
    img : ndarray, shape (H, W, C) uint8
    text : str
    color : str

    Returns
    -------
    ndarray
    """
    from PIL import Image, ImageDraw, ImageFont

    h = img.shape[0]
    size = int(max(8, h / 28))
    pic = Image.fromarray(np.ascontiguousarray(img[..., :3]))
    ImageDraw.Draw(pic).text((size // 2, h - size // 2), text, fill=color, anchor="lb",
                             font=ImageFont.load_default(size=size))
    return np.asarray(pic)


#: What the panels of each space are called.
SPACE_NAMES = {"kendall": "Kendall shape space", "deformation": "deformation space"}


def morph_label(morph: KeyframeMorph) -> str:
    """What a panel shows: the space and method of a mesh morph, or the vertex blend."""
    if isinstance(morph, MeshMorph):
        return f"{SPACE_NAMES[morph.space]} ({morph.method})"
    return f"vertex blend ({morph.method})"


def render_morph(
    morph: KeyframeMorph,
    out: str | os.PathLike,
    *,
    n_frames: int = DEFAULT_FRAMES,
    fps: float = 24.0,
    compare: KeyframeMorph | None = None,
    camera: Camera | None = None,
    style: RenderStyle | None = None,
    quiet: bool = False,
    force: bool = False,
    jobs: int = 1,
    scheduler: str | None = None,
) -> RenderInfo:
    """Render a :class:`~morph.MeshMorph` (and, side by side, a ``compare`` morph of the same
    keyframes, e.g. the linear blend) into an animation. The morph's keyframe files are never
    overwritten.

    Parameters
    ----------
    morph : KeyframeMorph
    out : path or writer
    n_frames : int, default: 72
    fps : float, default: 24.0
    compare : KeyframeMorph, optional
    camera : Camera, optional
    style : RenderStyle, optional
    quiet : bool, default: False
    force : bool, default: False
    jobs : int, default: 1
        Render worker processes (see :func:`render_frames`).
    scheduler : str, optional
        A ``dask.distributed`` scheduler address to render on.

    Returns
    -------
    RenderInfo
    """
    style = style or RenderStyle()
    check_jobs(jobs)
    writer = _open(out, fps, style, morph.source_paths, force)
    try:
        ts = morph.sample_times(n_frames)
        morphs = [morph] + ([compare] if compare is not None else [])
        used = np.unique(morph.faces)
        if used.size == morph.n_vertices:
            used = None  # every vertex is drawn: no gather per frame
        w, h = style.size
        aspect = w / len(morphs) / h
        camera = camera or Camera()
        top = TITLE_BAND if style.labels or compare is not None else 0.0
        if len(ts) * len(morphs) * morph.n_vertices * 24 <= FRAME_CACHE_BYTES:
            # Evaluated once: the framing pass and the render share the frames.
            cached = [m.frames(ts) for m in morphs]
            camera, bounds = fit_view(cached, camera, aspect, used, top)
            frames = zip(*cached, strict=True)
        else:  # too many to keep: two passes, memory independent of the number of frames
            camera, bounds = fit_view(
                (x for m in morphs for x in m.iter_frames(ts, chunk=32)), camera, aspect, used,
                top)
            frames = zip(*(m.iter_frames(ts, chunk=16) for m in morphs), strict=True)
        if compare is not None and not style.labels:
            style = dataclasses.replace(style, labels=(morph_label(morph), morph_label(compare)))
        return render_frames(frames, morph.faces, writer, n_frames=n_frames, bounds=bounds,
                             fps=fps, camera=camera, style=style, quiet=quiet, jobs=jobs,
                             scheduler=scheduler,
                             captions=time_captions(ts, fps) if style.show_time else None)
    except BaseException:
        writer.discard()
        raise


def render_landmarks(
    morph: LandmarkMorph,
    out: str | os.PathLike,
    *,
    links: np.ndarray | None = None,
    n_frames: int = DEFAULT_FRAMES,
    fps: float = 24.0,
    compare: LandmarkMorph | None = None,
    camera: Camera | None = None,
    style: RenderStyle | None = None,
    quiet: bool = False,
    force: bool = False,
    inputs: Iterable = (),
    jobs: int = 1,
    scheduler: str | None = None,
) -> RenderInfo:
    """Render a :class:`~morph.morphs.landmark.LandmarkMorph` as points (and ``links``,
    pairs of landmark indices from 0, as lines), beside a ``compare`` morph if given. 2-D
    configurations lie in the z = 0 plane and are seen from +z unless ``camera`` says otherwise.

    Parameters
    ----------
    morph : LandmarkMorph
    out : path or writer
    links : ndarray of int, shape (L, 2), optional
    n_frames : int, default: 72
    fps : float, default: 24.0
    compare : LandmarkMorph, optional
    camera : Camera, optional
    style : RenderStyle, optional
    quiet, force : bool, default: False
    inputs : iterable of paths, optional
        Files never to overwrite.
    jobs : int, default: 1
    scheduler : str, optional

    Returns
    -------
    RenderInfo
    """
    style = style or RenderStyle()
    check_jobs(jobs)
    writer = _open(out, fps, style, inputs, force)
    try:
        ts = morph.sample_times(n_frames)
        morphs = [morph] + ([compare] if compare is not None else [])
        stacks = []
        for m in morphs:
            x = m.frames(ts)
            stacks.append(np.concatenate([x, np.zeros(x.shape[:2] + (3 - x.shape[2],))], axis=2))
        if camera is None:
            camera = Camera(azimuth=90.0, elevation=0.0, up="y") if morph.dim == 2 else Camera()
        if compare is not None and not style.labels:
            style = dataclasses.replace(style, labels=tuple(map(_landmark_label, morphs)))
        links = np.empty((0, 2), np.int64) if links is None else np.asarray(links, np.int64)
        w, h = style.size
        camera, bounds = fit_view(stacks, camera, w / len(morphs) / h,
                                  top=TITLE_BAND if style.labels else 0.0)
        return render_frames(zip(*stacks, strict=True), links, writer, n_frames=n_frames,
                             bounds=bounds, fps=fps, camera=camera, style=style,
                             quiet=quiet, jobs=jobs, scheduler=scheduler,
                             captions=time_captions(ts, fps) if style.show_time else None)
    except BaseException:
        writer.discard()
        raise


def time_captions(ts: np.ndarray, fps: float) -> list[str]:
    """``t = 1.25   frame 31/96   1.25 s``: the morph time, the frame and the video time.

    Parameters
    ----------
    ts : ndarray
        The frames' morph times.
    fps : float

    Returns
    -------
    list of str
    """
    n = len(ts)
    return [f"t = {t:.2f}   frame {i + 1}/{n}   {i / fps:.2f} s" for i, t in enumerate(ts)]


def _landmark_label(morph: LandmarkMorph) -> str:
    return (f"{morph.method} blend" if morph.method in BLENDS
            else f"Kendall shape space ({morph.method})")


def render_still(
    vertices: np.ndarray,
    faces: np.ndarray,
    out: str | os.PathLike | None = None,
    *,
    bounds: np.ndarray | None = None,
    camera: Camera | None = None,
    style: RenderStyle | None = None,
    inputs: Iterable = (),
) -> np.ndarray:
    """Render one mesh; return the RGB image and, if ``out`` is given, write it as PNG.

    Parameters
    ----------
    vertices : ndarray, shape (N, 3)
    faces : ndarray, shape (M, 3)
    out : path, optional
    bounds : ndarray, shape (2, 3), optional
    camera : Camera, optional
    style : RenderStyle, optional
    inputs : iterable of paths, optional
        Files ``out`` must never replace (the keyframes).

    Returns
    -------
    ndarray, shape (H, W, 3) uint8
    """
    style = style or RenderStyle()
    vertices = np.asarray(vertices, dtype=float)
    faces = np.asarray(faces)
    w, h = style.size
    if bounds is None:
        camera, bounds = fit_view([vertices], camera or Camera(), w / h, np.unique(faces))
    bounds = np.asarray(bounds)
    scene = Scene(np.asarray(faces), len(vertices), 1, bounds, camera or Camera(), style)
    try:
        img = scene.render([vertices])[..., :3]
    finally:
        scene.close()
    if out is not None:
        from PIL import Image

        with AtomicFile(out, inputs=inputs) as tmp:
            Image.fromarray(np.ascontiguousarray(img)).save(tmp, format="PNG")
    return img
