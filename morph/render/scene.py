"""Offscreen rendering of morphs with pyvista: the scene, the camera, the render loop.

A render makes two passes over its frames: the first gathers each frame's support values (the
camera: one steady camera fitted to every frame, or a following one fitted to each and
smoothed, :mod:`morph.render.framing`) and the range of a colour field
(:mod:`morph.render.color_fields`); the second renders and streams the pictures to a writer
(:mod:`morph.render.writers`). Frames are kept between the passes when they fit in
FRAME_CACHE_BYTES, else evaluated again: memory does not depend on the number of frames, and
the output is moved into place only when complete, so an error or an interrupt never leaves a
partial file behind.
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
from .color_fields import COLOR_BAR_BAND, ColorScale, VertexField, check_cmap, stamp_color_bar
from .framing import (
    FOLLOW_SMOOTHING,
    FRAMINGS,
    TITLE_BAND,
    UP_AXES,
    Camera,
    fit_support,
    fit_view,
    follow_views,
    frame_supports,
    support_values,
    view_directions,
)
from .parallel import SceneSpec, available_cores, render_parallel
from .plotter import Scene, label_color
from .style import RenderStyle
from .writers import BackgroundWriter, Mp4Writer, PngWriter, open_writer, output_kind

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
        The camera of each panel (of the first frame, with a following camera), as pyvista
        camera positions.
    views : tuple
        With a following camera: its position at every frame (the same in every panel).
    color_scale : ColorScale or None
        The scale of the colours by value, shared by every panel and frame.
    """

    path: Path
    n_frames: int
    size: tuple[int, int]
    cameras: tuple = ()
    views: tuple = ()
    color_scale: ColorScale | None = None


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


def _check_transparent(out, style: RenderStyle) -> None:
    if style.transparent and not isinstance(out, PngWriter) and (
            not isinstance(out, str | os.PathLike) or output_kind(out) != "png"):
        raise InvalidInputError("a transparent background needs PNG output (a folder of "
                                "PNGs or a still); GIF and MP4 have no alpha channel")


def _check_values(values, style: RenderStyle) -> None:
    if (values is None) != (style.color_scale is None):
        raise InvalidInputError("colours by value need both `values` and `style.color_scale`")


def _open(out, fps: float, style: RenderStyle, inputs: Iterable, force: bool):
    """The writer for ``out`` (a path, or a writer already open), with the checks that need
    no work: the output type, the frame rate, even sizes for MP4."""
    _check_transparent(out, style)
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
    values: Iterable[Sequence[np.ndarray]] | None = None,
    views: Sequence | None = None,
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
    values : iterable of sequences of ndarray, optional
        With ``style.color_scale``: one (N,) array per panel for every frame, the colours'
        values; the colour bar is drawn under the picture.
    views : sequence of camera positions, optional
        One per frame (every panel the same), e.g. from
        :func:`~morph.render.framing.follow_views`; default: the steady ``camera``.

    Returns
    -------
    RenderInfo
    """
    camera, style = camera or Camera(), style or RenderStyle()
    _check_values(values, style)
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
        lift = COLOR_BAR_BAND if style.color_scale is not None else 0.0

        def write(img: np.ndarray) -> None:
            nonlocal count
            if style.color_scale is not None:
                img = stamp_color_bar(img, style.color_scale, color)
            if captions is not None:
                img = stamp_caption(img, captions[count], color, lift)
            writer.append(img)
            count += 1
            progress.step()

        value_rows = itertools.repeat(None) if values is None else iter(values)
        view_rows = itertools.repeat(None) if views is None else iter(views)
        items = zip(itertools.chain([first], frames), value_rows, view_rows, strict=False)
        if jobs == 1 and scheduler is None:
            scene = Scene(cells, len(first[0]), len(first), bounds, camera, style)
            cameras = tuple(scene.cameras())
            for pts, vals, view in items:
                write(scene.render(pts, vals, view))
        else:
            spec = SceneSpec(np.asarray(cells), len(first[0]), len(first), np.asarray(bounds),
                             camera, style, mesa_threads=max(1, available_cores() // jobs))

            _, cams = render_parallel(items, spec, write, jobs=jobs, scheduler=scheduler)
            cameras = tuple(cams)
        path = writer.commit()
    except BaseException:
        # Any failure, Ctrl-C and SIGTERM included: no partial output.
        writer.discard()
        raise
    finally:
        if scene is not None:
            scene.close()
    first_views = tuple(tuple(map(tuple, views[0])) for _ in cameras) if views else cameras
    return RenderInfo(Path(path), count, (w, h), first_views,
                      tuple(tuple(map(tuple, v)) for v in views) if views else (),
                      style.color_scale)


def stamp_caption(img: np.ndarray, text: str, color: str, lift: float = 0.0) -> np.ndarray:
    """The picture with one line of text in its lower left corner, sized with its height
    (``lift``: a fraction of the height left free below it, for a colour bar).

    Parameters
    ----------
    img : ndarray, shape (H, W, C) uint8
    text : str
    color : str
    lift : float, default: 0

    Returns
    -------
    ndarray
    """
    from PIL import Image, ImageColor, ImageDraw, ImageFont

    h = img.shape[0]
    size = int(max(8, h / 28))
    rgba = img.shape[2] == 4
    pic = Image.fromarray(np.ascontiguousarray(img if rgba else img[..., :3]),
                          "RGBA" if rgba else "RGB")
    fill = (*ImageColor.getrgb(color)[:3], 255) if rgba else color
    ImageDraw.Draw(pic).text((size // 2, h - size // 2 - int(lift * h)), text, fill=fill,
                             anchor="lb", font=ImageFont.load_default(size=size))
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
    framing: str = "follow",
    color_by: str | None = None,
    cmap: str | None = None,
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
    framing : {"follow", "steady"}, default: "follow"
        A camera fitted to each frame and smoothed (:func:`~morph.render.framing.follow_views`),
        or one steady camera fitted to every frame at once; both panels of a comparison share
        it. A camera with an explicit ``position`` is steady.
    color_by : {"strain", "speed", "distance"}, optional
        Colour the meshes by this per-vertex quantity, on one scale for the whole animation
        and both panels, with a colour bar (:mod:`morph.render.color_fields`).
    cmap : str, optional
        The matplotlib colour map for ``color_by`` (default: coolwarm for the strain, viridis
        otherwise).

    Returns
    -------
    RenderInfo
    """
    style = style or RenderStyle()
    check_jobs(jobs)
    _check_look(framing, color_by, cmap)
    writer = _open(out, fps, style, morph.source_paths, force)
    try:
        ts = morph.sample_times(n_frames)
        morphs = [morph] + ([compare] if compare is not None else [])
        used = np.unique(morph.faces)
        if used.size == morph.n_vertices:
            used = None  # every vertex is drawn: no gather per frame
        cached = len(ts) * len(morphs) * morph.n_vertices * 24 <= FRAME_CACHE_BYTES
        if cached:
            # Evaluated once: the framing pass and the render share the frames.
            stacks = [m.frames(ts) for m in morphs]

            def frames_at(index: np.ndarray) -> list[np.ndarray]:
                return [x[index] for x in stacks]
        else:  # too many to keep: two passes, memory independent of the number of frames
            def frames_at(index: np.ndarray) -> list[np.ndarray]:
                return [m.frames(ts[index]) for m in morphs]
        if compare is not None and not style.labels:
            style = dataclasses.replace(style, labels=(morph_label(morph), morph_label(compare)))
        field = None
        if color_by is not None:
            field = VertexField(color_by, morph.keyframes, morph.faces, morph.times,
                                morph.closed, fps, len(morphs))
        return _render_samples(frames_at, ts, morph.faces, writer, panels=len(morphs),
                               intervals=len(morph.times) - 1, closed=morph.closed,
                               used=used, fps=fps, camera=camera, style=style, quiet=quiet,
                               jobs=jobs, scheduler=scheduler,
                               framing=framing, field=field, cmap=cmap, cached=cached)
    except BaseException:
        writer.discard()
        raise


def _check_look(framing: str, color_by: str | None, cmap: str | None) -> None:
    if framing not in FRAMINGS:
        raise InvalidInputError(f"`framing` must be one of {', '.join(FRAMINGS)}, got "
                                f"{framing!r}")
    if cmap is not None:
        check_cmap(cmap)
        if color_by is None:
            raise InvalidInputError("`cmap` colours by a value: give `color_by` too")


#: Frames evaluated at a time by the framing pass of a render.
FRAMING_CHUNK = 32
#: Values of a colour field kept (evenly subsampled) to choose its range.
RANGE_SAMPLE = 2_000_000


def _render_samples(frames_at, ts: np.ndarray, cells: np.ndarray, writer, *, panels: int,
                    intervals: int, closed: bool, used: np.ndarray | None, fps: float,
                    camera: Camera | None, style: RenderStyle, quiet: bool, jobs: int,
                    scheduler: str | None,
                    framing: str, field: VertexField | None, cmap: str | None,
                    cached: bool) -> RenderInfo:
    """Frame, colour and render the samples ``ts`` (``frames_at(index)``: one (f, N, 3) stack
    per panel): a first pass gathers each frame's support values (the camera) and the
    colour field's range, the second renders."""
    count = len(ts)
    w, h = style.size
    aspect = w / panels / h
    camera = camera or Camera()
    top = TITLE_BAND if style.labels else 0.0
    axes = view_directions(camera, aspect)
    supports = np.empty((count, len(axes)))
    values: list = []
    seen: list = []  # a subsample of the field's values, for its range
    for start in range(0, count, FRAMING_CHUNK):
        index = np.arange(start, min(start + FRAMING_CHUNK, count))
        stacks = frames_at(index)
        supports[index] = np.max([frame_supports(x, axes, used) for x in stacks], axis=0)
        if field is not None:
            chunk = field.values(ts, index, frames_at, count)
            step = max(1, count * panels * field.n_vertices // RANGE_SAMPLE)
            seen.extend(v.ravel()[::step] for v in chunk)
            if cached:
                values.append(chunk)
    bottom = 0.0
    if field is not None:
        style = dataclasses.replace(style, color_scale=field.scale(np.concatenate(seen), cmap))
        bottom = COLOR_BAR_BAND
    views = None
    if framing == "follow" and camera.position is None and count > 1:
        radius = int(round(FOLLOW_SMOOTHING * count / intervals))
        views = follow_views(supports, camera, aspect, radius=radius, closed=closed, top=top,
                             bottom=bottom)
        bounds = np.stack([-supports[:, 3:6].max(axis=0), supports[:, :3].max(axis=0)])
        camera = Camera(position=views[0], view_angle=camera.view_angle, up=camera.up)
    else:
        camera, bounds = fit_support(supports.max(axis=0), camera, aspect, top, bottom)

    def frames() -> Iterable[list[np.ndarray]]:
        for start in range(0, count, 16):
            index = np.arange(start, min(start + 16, count))
            yield from zip(*frames_at(index), strict=True)

    def value_rows() -> Iterable[list[np.ndarray]]:
        chunks = iter(values) if cached else (
            field.values(ts, np.arange(a, min(a + 16, count)), frames_at, count)
            for a in range(0, count, 16))
        for chunk in chunks:
            yield from zip(*chunk, strict=True)

    return render_frames(frames(), cells, writer, n_frames=count, bounds=bounds, fps=fps,
                         camera=camera, style=style, quiet=quiet, jobs=jobs,
                         scheduler=scheduler,
                         captions=time_captions(ts, fps) if style.show_time else None,
                         values=value_rows() if field is not None else None, views=views)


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
    framing: str = "follow",
    color_by: str | None = None,
    cmap: str | None = None,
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
    framing, color_by, cmap : optional
        As for :func:`render_morph`; the strain of landmarks is over their links (every pair
        without links).

    Returns
    -------
    RenderInfo
    """
    style = style or RenderStyle()
    check_jobs(jobs)
    _check_look(framing, color_by, cmap)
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
        field = None
        if color_by is not None:
            keys = morph.keyframes
            keys = np.concatenate([keys, np.zeros(keys.shape[:2] + (3 - keys.shape[2],))], 2)
            field = VertexField(color_by, keys, links, morph.times, morph.closed, fps,
                                len(morphs))

        def frames_at(index: np.ndarray) -> list[np.ndarray]:
            return [x[index] for x in stacks]

        return _render_samples(frames_at, ts, links, writer, panels=len(morphs),
                               intervals=len(morph.times) - 1, closed=morph.closed,
                               used=None, fps=fps, camera=camera, style=style, quiet=quiet,
                               jobs=jobs, scheduler=scheduler,
                               framing=framing, field=field, cmap=cmap, cached=True)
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
    values: np.ndarray | None = None,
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
    values : ndarray, shape (N,), optional
        With ``style.color_scale``: the colours' values (the colour bar is drawn under the
        picture).

    Returns
    -------
    ndarray, shape (H, W, 3) uint8, or (H, W, 4) with ``style.transparent``
    """
    style = style or RenderStyle()
    _check_values(values, style)
    vertices = np.asarray(vertices, dtype=float)
    faces = np.asarray(faces)
    w, h = style.size
    if bounds is None:
        camera, bounds = fit_view([vertices], camera or Camera(), w / h, np.unique(faces),
                                  bottom=COLOR_BAR_BAND if values is not None else 0.0)
    bounds = np.asarray(bounds)
    scene = Scene(np.asarray(faces), len(vertices), 1, bounds, camera or Camera(), style)
    try:
        img = scene.render([vertices], None if values is None else [np.asarray(values)])
    finally:
        scene.close()
    img = img if style.transparent else img[..., :3]
    if values is not None:
        img = stamp_color_bar(img, style.color_scale, label_color(style.background))
    if out is not None:
        from PIL import Image

        with AtomicFile(out, inputs=inputs) as tmp:
            Image.fromarray(np.ascontiguousarray(img)).save(tmp, format="PNG")
    return img
