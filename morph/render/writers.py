"""Streaming writers for rendered frames: GIF, MP4 (H.264) and a folder of PNGs.

Each writer is opened on the target path, takes RGB frames one at a time (memory does not grow
with their number), and ends with :meth:`commit` (check the result, move it into place) or
:meth:`discard` (remove what it wrote, leave the target as it was). The safety rules are those of
:mod:`morph.output`.
"""

from __future__ import annotations

import contextlib
import os
import signal
import struct
import subprocess
import tempfile
from collections.abc import Iterable
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..errors import EncoderError, InvalidInputError
from ..output import AtomicFile, OutputFolder, check_signals

__all__ = ["BackgroundWriter", "output_kind", "open_writer", "Writer", "GifWriter", "Mp4Writer",
           "PngWriter",
           "check_mp4", "check_gif", "FRAME_PATTERN"]

#: File names of a PNG frame sequence.
FRAME_PATTERN = r"frame-\d{4,}\.png"


def output_kind(path: str | os.PathLike) -> str:
    """'gif', 'mp4' or 'png' (a folder) from the output path; raise on anything else.

    Parameters
    ----------
    path : path

    Returns
    -------
    {"gif", "mp4", "png"}
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".gif", ".mp4"):
        return suffix[1:]
    if suffix == "" or path.is_dir():
        return "png"
    raise InvalidInputError(
        f"{path.name}: unsupported output type {suffix!r}; use .gif, .mp4 or a folder")


def check_gif(path: Path) -> None:
    """Raise :class:`EncoderError` unless the file is a complete GIF (header and trailer)."""
    with open(path, "rb") as fp:
        head = fp.read(6)
        fp.seek(-1, os.SEEK_END)
        tail = fp.read(1)
    if head not in (b"GIF87a", b"GIF89a") or tail != b";":
        raise EncoderError(f"{path.name}: the GIF written is incomplete")


def check_mp4(path: Path) -> None:
    """Raise :class:`EncoderError` unless the file's top-level MP4 boxes tile it exactly and
    include ``ftyp``, ``moov`` and ``mdat`` (a truncated file lacks the final ``moov``)."""
    size = path.stat().st_size
    seen = set()
    with open(path, "rb") as fp:
        pos = 0
        while pos < size:
            fp.seek(pos)
            head = fp.read(8)
            if len(head) < 8:
                break
            length, kind = struct.unpack(">I4s", head)
            if length == 1:
                length = struct.unpack(">Q", fp.read(8))[0]
            elif length == 0:
                length = size - pos
            if length < 8:
                break
            seen.add(kind)
            pos += length
    if pos != size or not {b"ftyp", b"moov", b"mdat"} <= seen:
        raise EncoderError(f"{path.name}: the MP4 written is incomplete (no index); "
                           "is the disk full?")


#: The signals that stop a run (held where an interrupt must not land).
_HELD = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}


@contextlib.contextmanager
def _signals_held():
    """SIGINT, SIGTERM and SIGHUP wait (at the OS) until the block ends, then are handled."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)

class Writer:
    """The interface of the writers: frames in with :meth:`append`, then :meth:`commit` or
    :meth:`discard`."""

    def append(self, rgb: np.ndarray) -> None:  # pragma: no cover - interface
        """Encode one (H, W, 3) uint8 frame (an alpha channel is dropped)."""
        raise NotImplementedError

    def commit(self) -> Path:  # pragma: no cover - interface
        """Finish, check the output and move it into place; return its path. On a failed check
        the temporary output is removed and the error raised."""
        raise NotImplementedError

    def discard(self) -> None:  # pragma: no cover - interface
        """Remove what was written (ours only); the target is left as it was. Idempotent."""
        raise NotImplementedError


class GifWriter(Writer):
    """Looping GIF, each frame quantised and encoded as it comes with Pillow's per-frame GIF
    encoder (Pillow's own multi-frame save keeps every frame in memory until the end).

    Each frame's palette is Pillow's median cut of every PALETTE_STEP-th pixel in each
    direction, and the whole frame is mapped onto it (no dithering). Measured on 640×480
    frames of the starfish (``benchmarks/RESULTS.md``): 2.4× faster than the median cut of
    every pixel, files 28% smaller, and no banding to see. Pillow's fast octree was 3.3× faster
    but bands visibly on smooth shading (69 colours used of 255).

    Parameters
    ----------
    path : path
    fps : float
    inputs : iterable of paths, optional
        Files never to overwrite.
    colors : int, default: 255
        Palette size, 2..256 (fewer: smaller files, coarser shading).
    """

    #: The palette is built from every PALETTE_STEP-th pixel in each direction.
    PALETTE_STEP = 4

    def __init__(self, path: str | os.PathLike, fps: float, *, inputs: Iterable = (),
                 colors: int = 255):
        if isinstance(colors, bool) or not isinstance(colors, int) or not 2 <= colors <= 256:
            raise InvalidInputError(f"`colors` must be an integer in 2..256, got {colors!r}")
        self.colors = colors
        self.out = AtomicFile(path, inputs=inputs, check=check_gif)
        self.fp = open(self.out.tmp, "wb")  # noqa: SIM115 - closed in commit/discard
        self.duration = max(1, round(100.0 / fps)) * 10  # GIF stores 10 ms steps
        self.started = False

    def append(self, rgb: np.ndarray) -> None:
        from PIL import GifImagePlugin, Image

        rgb = np.ascontiguousarray(rgb[..., :3])
        step = self.PALETTE_STEP if min(rgb.shape[:2]) >= 16 * self.PALETTE_STEP else 1
        sample = np.ascontiguousarray(rgb[::step, ::step])
        # The frame's most frequent colour (the background) goes into every palette exactly,
        # so that it does not flicker between neighbouring shades from frame to frame; the
        # median cut chooses the others.
        codes = sample.reshape(-1, 3).astype(np.uint32) @ np.array([65536, 256, 1], np.uint32)
        values, counts = np.unique(codes, return_counts=True)
        top = int(values[np.argmax(counts)])
        background = [(top >> 16) & 255, (top >> 8) & 255, top & 255]
        cut = Image.fromarray(sample).quantize(colors=max(1, self.colors - 1),
                                               method=Image.Quantize.MEDIANCUT,
                                               dither=Image.Dither.NONE)
        used = len(cut.getcolors(256) or []) or max(1, self.colors - 1)
        entries = cut.getpalette()[: 3 * used]
        palette = Image.new("P", (1, 1))
        palette.putpalette(background + entries)
        im = Image.fromarray(rgb).quantize(palette=palette, dither=Image.Dither.NONE)
        # Pillow maps colours through a reduced-precision lookup (exact white can land on
        # 250): the background's pixels are set to its entry by hand.
        index = np.asarray(im).copy()
        index[(rgb == np.array(background, np.uint8)).all(axis=-1)] = 0
        im = Image.fromarray(index, "P")
        im.putpalette(background + entries)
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

    def commit(self) -> Path:
        if not self.started:
            raise InvalidInputError("no frames to write")
        self.fp.write(b";")
        self.fp.close()  # flushes: a full disk raises here
        return self.out.commit()

    def discard(self) -> None:
        try:
            self.fp.close()  # may fail again (its buffer cannot be flushed to a full disk)
        except OSError:
            pass
        finally:
            self.out.discard()


class Mp4Writer(Writer):
    """H.264 MP4 (yuv420p, CRF 15) through the ffmpeg binary of imageio-ffmpeg, fed raw frames
    on a pipe. The encoder's exit status and the finished file's structure are checked before
    the file is moved into place.

    Parameters
    ----------
    path : path
    fps : float
    inputs : iterable of paths, optional
    crf : int, default: 15
        x264's constant rate factor (lower: better and larger).
    """

    def __init__(self, path: str | os.PathLike, fps: float, *, inputs: Iterable = (),
                 crf: int = 15):
        self.out = AtomicFile(path, inputs=inputs, check=check_mp4)
        self.fps, self.crf = fps, crf
        self.proc: subprocess.Popen | None = None
        self.log = None

    def _start(self, w: int, h: int) -> None:
        import imageio_ffmpeg

        fps = str(Fraction(self.fps).limit_denominator(1001))
        cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-nostdin", "-loglevel", "error",
               "-f", "rawvideo", "-vcodec", "rawvideo", "-s", f"{w}x{h}", "-pix_fmt", "rgb24",
               "-r", fps, "-i", "-", "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p",
               "-crf", str(self.crf), "-f", "mp4", str(self.out.tmp)]
        self.log = tempfile.TemporaryFile()  # noqa: SIM115 - closed in commit/discard
        # Hold SIGTERM/SIGHUP/SIGINT until the encoder is ours to kill: an interrupt inside
        # Popen would leave it running, and it would write the temporary file again.
        old = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
        try:
            self.proc = subprocess.Popen(
                cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=self.log,
                preexec_fn=lambda: signal.pthread_sigmask(signal.SIG_SETMASK, old))
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def _encoder_message(self) -> str:
        self.log.seek(0)
        lines = [ln.strip() for ln in self.log.read().decode(errors="replace").splitlines()]
        lines = [ln for ln in lines if ln]
        code = self.proc.returncode
        if code is not None and code < 0:
            why = {signal.SIGXFSZ: " (file size limit: is the disk full?)"}.get(-code, "")
            return f"killed by {signal.Signals(-code).name}{why}"
        return lines[-1] if lines else f"exit status {code}"

    def append(self, rgb: np.ndarray) -> None:
        rgb = np.ascontiguousarray(rgb[..., :3])
        if self.proc is None:
            self._start(rgb.shape[1], rgb.shape[0])
        try:
            self.proc.stdin.write(rgb.tobytes())
        except (BrokenPipeError, OSError):
            self.proc.wait()
            raise EncoderError(f"{self.out.target}: the video encoder failed: "
                               f"{self._encoder_message()}") from None

    def commit(self) -> Path:
        if self.proc is None:
            raise InvalidInputError("no frames to write")
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        code = self.proc.wait()
        if code != 0:
            msg = self._encoder_message()
            self.discard()
            raise EncoderError(f"{self.out.target}: the video encoder failed: {msg}")
        self.log.close()
        return self.out.commit()

    def discard(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        if self.log is not None:
            self.log.close()
        self.out.discard()


class PngWriter(Writer):
    """A folder of ``frame-0000.png``, ... (see :class:`morph.output.OutputFolder`); RGBA
    frames keep their alpha.

    Parameters
    ----------
    path : path
    fps : float
        Unused (a folder has no frame rate); for a uniform interface.
    inputs : iterable of paths, optional
    force : bool, default: False
    """

    def __init__(self, path: str | os.PathLike, fps: float, *, inputs: Iterable = (),
                 force: bool = False):
        self.out = OutputFolder(path, kind="png", pattern=FRAME_PATTERN, inputs=inputs,
                                force=force)
        self.count = 0

    def append(self, rgb: np.ndarray) -> None:
        # Pillow directly: an interrupt inside imageio's plugin constructor leaves a half-made
        # object whose destructor prints a traceback.
        from PIL import Image

        path = self.out.path(f"frame-{self.count:04d}.png")
        # RGBA kept: a transparent background (RenderStyle.transparent) stays transparent.
        rgb = rgb if rgb.shape[2] == 4 else rgb[..., :3]
        Image.fromarray(np.ascontiguousarray(rgb)).save(path, format="PNG")
        self.count += 1

    def commit(self) -> Path:
        if self.count == 0:
            raise InvalidInputError("no frames to write")
        self.out.commit()
        return self.out.target

    def discard(self) -> None:
        self.out.discard()


class BackgroundWriter:
    """A writer that encodes in a thread of its own, so that encoding (GIF quantisation, PNG
    compression, the pipe to ffmpeg: all release the GIL) overlaps with rendering. Frames are
    written in order through a short queue; the file is the same as without the thread.

    The first frame is written in the caller's thread, before the thread exists: the encoder
    process starts there (``Popen`` with a ``preexec_fn`` is unsafe while other threads run),
    and render workers are forked before it (a fork copies only the forking thread).

    Parameters
    ----------
    writer : Writer
    depth : int, default: 4
        Frames waiting at most (memory: depth pictures).
    """

    #: Seconds to wait for the thread to finish its frame when discarding, before the writer is
    #: discarded under it (which ends a write blocked on the encoder's pipe).
    STOP_WAIT = 2.0

    def __init__(self, writer: Writer, depth: int = 4):
        import queue

        self.writer = writer
        self.queue: queue.Queue = queue.Queue(maxsize=depth)
        self.error: BaseException | None = None
        self.stopped = False
        self.thread = None

    def _run(self) -> None:
        # Signals go to the main thread: there Python handles them, and a wait of the main
        # thread is woken by them (delivered here, they would leave it asleep).
        signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
        while True:
            img = self.queue.get()
            if img is None or self.stopped:
                return
            try:
                self.writer.append(img)
            except BaseException as exc:  # handed to the caller at its next call
                self.error = exc
                return

    def _raise(self) -> None:
        if self.error is not None:
            raise self.error

    def append(self, rgb: np.ndarray) -> None:
        import queue
        import threading

        check_signals()  # a stop whose exception was lost still stops the run
        if self.thread is None:
            self.writer.append(rgb)
            thread = threading.Thread(target=self._run, name="morph-writer", daemon=True)
            # Held: a signal taken inside start() (it waits for the thread to run) would leave
            # a thread that discard() cannot tell from one never started.
            with _signals_held():
                thread.start()
            self.thread = thread
            return
        self._raise()
        while True:  # a bounded wait, so that a failed writer thread cannot block us
            # An interrupt is taken between attempts, never inside the queue's locking.
            with _signals_held():
                try:
                    self.queue.put(rgb, timeout=0.1)
                    return
                except queue.Full:
                    pass
            self._raise()

    def commit(self) -> Path:
        if self.thread is not None:
            self.queue.put(None)
            self.thread.join()
        self._raise()
        return self.writer.commit()

    def discard(self) -> None:
        import queue

        self.stopped = True
        if self.thread is not None:
            with _signals_held():  # the clean-up of an interrupt is not interrupted
                while True:  # make room for the stop signal, then wait for the thread
                    try:
                        self.queue.get_nowait()
                    except queue.Empty:
                        break
                self.queue.put(None)
                self.thread.join(self.STOP_WAIT)
            if self.thread.is_alive():  # blocked on the encoder: ending it frees the thread
                self.writer.discard()
                self.thread.join()
        self.writer.discard()


def open_writer(path: str | os.PathLike, fps: float, *, inputs: Iterable = (),
                force: bool = False, colors: int = 255, crf: int = 15) -> Writer:
    """The writer for ``path`` by its extension: ``.gif``, ``.mp4``, else a PNG folder.

    Opening it checks the target (and creates the temporary file or folder), so call it before
    any expensive work.

    Parameters
    ----------
    path : path
    fps : float
    inputs : iterable of paths, optional
    force : bool, default: False
    colors : int, default: 255
        GIF palette size.
    crf : int, default: 15
        MP4 quality: x264's constant rate factor, 0..51 (lower: better and larger).

    Returns
    -------
    Writer
    """
    if isinstance(crf, bool) or not isinstance(crf, int) or not 0 <= crf <= 51:
        raise InvalidInputError(f"`crf` must be an integer in 0..51, got {crf!r}")
    kind = output_kind(path)
    if kind == "png":
        return PngWriter(path, fps, inputs=inputs, force=force)
    if kind == "gif":
        return GifWriter(path, fps, inputs=inputs, colors=colors)
    return Mp4Writer(path, fps, inputs=inputs, crf=crf)
