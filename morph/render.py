"""Offscreen rendering of morphs with pyvista: GIF, MP4 or a folder of PNGs.

Frames are rendered with one steady camera, set once from the union of the bounds of every frame
(nothing leaves the picture, no jitter), and streamed to the writer: memory does not depend on the
number of frames. Output goes to a temporary file (or folder) beside the target and is renamed
into place only when complete, so an error or Ctrl-C never leaves a partial file behind.
"""

from __future__ import annotations

import itertools
import os
import shutil
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InvalidInputError

# Without a display VTK would first try X and warn; go straight to EGL (Mesa, on the CPU).
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

__all__ = ["Camera", "RenderStyle", "render_frames", "render_morph", "render_still",
           "frame_bounds", "output_kind"]

UP_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class Camera:
    """A camera looking at the centre of a bounding box from azimuth/elevation (degrees).

    ``up`` is the world axis that points up on screen; ``zoom`` > 1 moves closer. The distance is
    chosen so that the bounding sphere fits the view whatever the direction. ``position``, if
    given, overrides azimuth/elevation/zoom: a pyvista camera position
    ``[(x, y, z) eye, (x, y, z) focal point, (x, y, z) view up]``.
    """

    azimuth: float = 30.0
    elevation: float = 20.0
    zoom: float = 1.0
    up: str = "y"
    position: tuple | None = None
    view_angle: float = 30.0

    def resolve(self, bounds: np.ndarray, aspect: float = 1.0) -> list[tuple]:
        """The pyvista camera position (eye, focal point, view up) for these bounds."""
        if self.position is not None:
            return [tuple(map(float, p)) for p in self.position]
        lo, hi = bounds[0], bounds[1]
        centre = (lo + hi) / 2
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-12)
        up = np.array(UP_AXES[self.up])
        # Two axes orthogonal to `up`: azimuth turns about `up`, elevation lifts towards it.
        a = np.roll(up, 1)
        b = np.cross(up, a)
        az, el = np.deg2rad(self.azimuth), np.deg2rad(self.elevation)
        direction = np.cos(el) * (np.cos(az) * b + np.sin(az) * a) + np.sin(el) * up
        half = np.deg2rad(self.view_angle) / 2
        # The vertical view angle is fixed; a narrow picture also needs the horizontal one.
        half = min(half, np.arctan(np.tan(half) * aspect))
        dist = radius / np.sin(half) / self.zoom
        return [tuple(centre + dist * direction), tuple(centre), tuple(up)]


@dataclass(frozen=True)
class RenderStyle:
    """Look of the rendered mesh: window size, colours, shading."""

    size: tuple[int, int] = (640, 480)
    background: str = "white"
    color: str = "#d8a47f"
    smooth: bool = True
    edges: bool = False
    labels: Sequence[str] = field(default_factory=tuple)


# -- writers ------------------------------------------------------------------------------------
def output_kind(path: str | os.PathLike) -> str:
    """'gif', 'mp4' or 'png' (a folder) from the output path; raise on anything else."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".gif", ".mp4"):
        return suffix[1:]
    if suffix == "" or path.is_dir():
        return "png"
    raise InvalidInputError(
        f"{path.name}: unsupported output type {suffix!r}; use .gif, .mp4 or a folder")


class _AtomicOutput:
    """A temporary file or folder next to ``target``, moved into place by ``commit``."""

    def __init__(self, target: Path, is_dir: bool):
        self.target = target
        parent = target.parent if str(target.parent) else Path(".")
        if not parent.is_dir():
            raise InvalidInputError(f"{target}: the folder {parent} does not exist")
        suffix = "" if is_dir else target.suffix
        self.tmp = parent / f".{target.name}.part{suffix}"
        self.is_dir = is_dir
        self.discard()
        if is_dir:
            self.tmp.mkdir()

    def commit(self) -> None:
        if self.is_dir:
            if self.target.exists():
                shutil.rmtree(self.target)
            os.replace(self.tmp, self.target)
        else:
            os.replace(self.tmp, self.target)

    def discard(self) -> None:
        if self.tmp.is_dir():
            shutil.rmtree(self.tmp)
        elif self.tmp.exists():
            self.tmp.unlink()


class _GifWriter:
    """Streaming GIF: each frame is quantised and encoded as it comes, with Pillow's per-frame
    GIF encoder (Pillow's own multi-frame save keeps every frame in memory until the end)."""

    def __init__(self, path: Path, fps: float):
        self.fp = open(path, "wb")  # noqa: SIM115 - closed in close()
        self.duration = max(1, round(100.0 / fps)) * 10  # GIF stores 10 ms steps
        self.started = False

    def append(self, rgb: np.ndarray) -> None:
        from PIL import GifImagePlugin, Image

        im = Image.fromarray(rgb[..., :3]).quantize(colors=255, method=Image.Quantize.MEDIANCUT,
                                                    dither=Image.Dither.NONE)
        if not self.started:
            header, _ = GifImagePlugin.getheader(im, info={"loop": 0, "duration": self.duration})
            for chunk in header:
                self.fp.write(chunk)
            self.started = True
        params = {"duration": self.duration, "include_color_table": True, "disposal": 1}
        write_frame = getattr(GifImagePlugin, "_write_frame_data", None)
        if write_frame is not None:
            # Straight to the file. (The public `getdata` keeps its chunks on a class made per
            # call, which only the cyclic garbage collector frees: memory would grow.)
            im.encoderinfo = params
            write_frame(self.fp, im, (0, 0), params)
        else:  # pragma: no cover - older Pillow
            for chunk in GifImagePlugin.getdata(im, **params):
                self.fp.write(chunk)

    def close(self) -> None:
        if self.fp.closed:
            return
        if self.started:
            self.fp.write(b";")
        self.fp.close()


class _Mp4Writer:
    """H.264 MP4 through imageio-ffmpeg, fed frame by frame."""

    def __init__(self, path: Path, fps: float):
        import imageio_ffmpeg

        self.path, self.fps = path, fps
        self.gen = None
        self.ffmpeg = imageio_ffmpeg

    def append(self, rgb: np.ndarray) -> None:
        rgb = np.ascontiguousarray(rgb[..., :3])
        if self.gen is None:
            h, w = rgb.shape[:2]
            self.gen = self.ffmpeg.write_frames(
                str(self.path), (w, h), fps=self.fps, codec="libx264", quality=7,
                macro_block_size=1, pix_fmt_out="yuv420p", output_params=["-f", "mp4"])
            self.gen.send(None)
        self.gen.send(rgb)

    def close(self) -> None:
        if self.gen is not None:
            self.gen.close()


class _PngWriter:
    def __init__(self, folder: Path, fps: float):
        self.folder, self.count = folder, 0

    def append(self, rgb: np.ndarray) -> None:
        import imageio.v3 as iio

        iio.imwrite(self.folder / f"frame-{self.count:04d}.png", rgb[..., :3])
        self.count += 1

    def close(self) -> None:
        pass


_WRITERS = {"gif": _GifWriter, "mp4": _Mp4Writer, "png": _PngWriter}


# -- progress -----------------------------------------------------------------------------------
class _Progress:
    """A one-line progress bar on stderr, only when stderr is a terminal and not quiet."""

    def __init__(self, total: int, quiet: bool = False, label: str = "rendering"):
        self.total, self.label = total, label
        self.active = not quiet and sys.stderr.isatty()
        self.done = 0

    def step(self) -> None:
        self.done += 1
        if self.active:
            width = 30
            filled = int(width * self.done / max(self.total, 1))
            sys.stderr.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] "
                             f"{self.done}/{self.total}")
            if self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


# -- rendering ----------------------------------------------------------------------------------
def frame_bounds(frames: Iterable[np.ndarray]) -> np.ndarray:
    """Union of the bounding boxes of frames, shape (2, 3): [min, max]."""
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for x in frames:
        lo = np.minimum(lo, x.min(axis=0))
        hi = np.maximum(hi, x.max(axis=0))
    return np.stack([lo, hi])


def _vertex_normals(points: np.ndarray, faces: np.ndarray, incidence) -> np.ndarray:
    """Area-weighted vertex normals: sum of the (unnormalised) normals of the adjacent faces."""
    a, b, c = points[faces[:, 0]], points[faces[:, 1]], points[faces[:, 2]]
    n = incidence @ np.cross(b - a, c - a)
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.where(norm > 0, norm, 1.0)


class _Scene:
    """A pyvista plotter with one mesh per panel, a fixed camera, updated frame by frame."""

    def __init__(self, faces: np.ndarray, n_vertices: int, panels: int, bounds: np.ndarray,
                 camera: Camera, style: RenderStyle):
        import pyvista as pv
        import scipy.sparse as sp

        w, h = style.size
        self.faces = faces
        self.plotter = pv.Plotter(off_screen=True, shape=(1, panels), window_size=(w, h),
                                  border=False)
        self.plotter.set_background(style.background)
        cells = np.c_[np.full(len(faces), 3), faces].ravel()
        rows = faces.ravel()
        cols = np.repeat(np.arange(len(faces)), 3)
        self.incidence = sp.csr_matrix((np.ones(len(rows)), (rows, cols)),
                                       shape=(n_vertices, len(faces)))
        self.smooth = style.smooth
        self.meshes = []
        position = camera.resolve(bounds, aspect=(w / panels) / h)
        for i in range(panels):
            self.plotter.subplot(0, i)
            mesh = pv.PolyData(np.zeros((n_vertices, 3)), cells)
            actor = self.plotter.add_mesh(mesh, color=style.color, smooth_shading=False,
                                          show_edges=style.edges, specular=0.3,
                                          specular_power=20, reset_camera=False)
            if style.smooth:
                actor.prop.interpolation = "gouraud"
            if i < len(style.labels):
                font = int(np.clip(w / panels / 32, 6, 14))  # labels scale with the panel
                self.plotter.add_text(style.labels[i], position="upper_edge", font_size=font,
                                      color="black" if style.background == "white" else "white")
            self.plotter.camera_position = position
            # Near/far planes from the union bounds, once: VTK would otherwise keep the range it
            # computed for the empty mesh and clip the frames.
            eye, focus = np.array(position[0]), np.array(position[1])
            dist = float(np.linalg.norm(eye - focus))
            radius = float(np.linalg.norm(bounds[1] - bounds[0])) / 2 + 1e-12
            self.plotter.camera.clipping_range = (max(dist - 1.5 * radius, 1e-3 * dist),
                                                  dist + 1.5 * radius)
            self.meshes.append(mesh)
        self.camera_position = position

    def render(self, points: Sequence[np.ndarray]) -> np.ndarray:
        for mesh, x in zip(self.meshes, points, strict=True):
            mesh.points = x
            if self.smooth:
                mesh.point_data["Normals"] = _vertex_normals(x, self.faces, self.incidence)
                mesh.point_data.active_normals_name = "Normals"
        self.plotter.render()
        return self.plotter.screenshot(return_img=True)

    def cameras(self) -> list:
        out = []
        for i in range(len(self.meshes)):
            self.plotter.subplot(0, i)
            out.append(tuple(map(tuple, self.plotter.camera_position)))
        return out

    def close(self) -> None:
        self.plotter.close()


@dataclass
class RenderInfo:
    """What a render did: the output, frame count, size, and the camera of every frame."""

    path: Path
    n_frames: int
    size: tuple[int, int]
    cameras: list = field(default_factory=list)


def render_frames(
    frames: Iterable[Sequence[np.ndarray]],
    faces: np.ndarray,
    out: str | os.PathLike,
    *,
    n_frames: int,
    bounds: np.ndarray,
    fps: float = 24.0,
    camera: Camera | None = None,
    style: RenderStyle | None = None,
    quiet: bool = False,
) -> RenderInfo:
    """Render frames (each a sequence of one (N, 3) array per panel) into out (.gif/.mp4/folder).

    Written atomically: into a temporary file beside ``out``, renamed on success, removed on any
    error or interrupt.
    """
    camera, style = camera or Camera(), style or RenderStyle()
    kind = output_kind(out)
    out = Path(out)
    w, h = style.size
    if kind == "mp4" and (w % 2 or h % 2):
        raise InvalidInputError(f"MP4 needs an even width and height, got {w}x{h}")
    target = _AtomicOutput(out, is_dir=(kind == "png"))
    info = RenderInfo(out, 0, (w, h))
    scene = writer = None
    try:
        frames = iter(frames)
        first = next(frames)
        scene = _Scene(faces, len(first[0]), len(first), bounds, camera, style)
        writer = _WRITERS[kind](target.tmp, fps)
        progress = _Progress(n_frames, quiet)
        for pts in itertools.chain([first], frames):
            writer.append(scene.render(pts))
            info.cameras.append(scene.cameras())
            info.n_frames += 1
            progress.step()
        writer.close()
        writer = None
        target.commit()
    except BaseException:
        # Any failure, Ctrl-C included: no partial output.
        if writer is not None:
            try:
                writer.close()
            except Exception:  # noqa: BLE001 - the original error matters, not this one
                pass
        target.discard()
        raise
    finally:
        if scene is not None:
            scene.close()
    return info


def render_morph(
    morph,
    out: str | os.PathLike,
    *,
    n_frames: int = 72,
    fps: float = 24.0,
    compare=None,
    camera: Camera | None = None,
    style: RenderStyle | None = None,
    quiet: bool = False,
) -> RenderInfo:
    """Render a :class:`~morph.MeshMorph` (and, side by side, a ``compare`` morph of the same
    keyframes, e.g. the linear blend) into an animation."""
    style = style or RenderStyle()
    ts = morph.sample_times(n_frames)
    morphs = [morph] + ([compare] if compare is not None else [])
    bounds = frame_bounds(x for m in morphs for x in m.iter_frames(ts, chunk=32))
    if compare is not None and not style.labels:
        style = RenderStyle(**{**style.__dict__, "labels": (
            f"shape space ({morph.method})", f"vertex blend ({compare.method})")})
    frames = zip(*(m.iter_frames(ts, chunk=16) for m in morphs), strict=True)
    return render_frames(frames, morph.faces, out, n_frames=n_frames, bounds=bounds, fps=fps,
                         camera=camera, style=style, quiet=quiet)


def render_still(
    vertices: np.ndarray,
    faces: np.ndarray,
    out: str | os.PathLike | None = None,
    *,
    bounds: np.ndarray | None = None,
    camera: Camera | None = None,
    style: RenderStyle | None = None,
) -> np.ndarray:
    """Render one mesh; return the RGB image and, if ``out`` is given, write it as PNG."""
    style = style or RenderStyle()
    vertices = np.asarray(vertices, dtype=float)
    bounds = frame_bounds([vertices]) if bounds is None else np.asarray(bounds)
    scene = _Scene(np.asarray(faces), len(vertices), 1, bounds, camera or Camera(), style)
    try:
        img = scene.render([vertices])[..., :3]
    finally:
        scene.close()
    if out is not None:
        import imageio.v3 as iio

        iio.imwrite(out, img)
    return img
