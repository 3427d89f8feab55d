"""An interactive preview: a pyvista window on a morph, with a time slider and play/pause.

The window shows the morph (and, side by side, a comparison morph) with the steady camera of
:func:`~morph.render.framing.fit_view`. Drag the slider to scrub through time; the space bar or
the button at the lower left plays and pauses; the left and right arrow keys step one frame;
``q`` closes. Frames are evaluated when shown (``frame(t)``), so scrubbing is as fine as the
slider. A window needs a display: without one, :class:`Preview` raises a one-line error (use
``off_screen=True``, as the tests do, to drive it without one).
"""

from __future__ import annotations

import dataclasses
import os
import socket
import struct
import sys
from collections.abc import Sequence

import numpy as np

from ..errors import MorphError
from ..morphs.base import KeyframeMorph
from .color_fields import COLOR_BAR_BAND, VertexField
from .framing import TITLE_BAND, Camera, fit_view
from .plotter import Scene, label_color
from .scene import morph_label
from .style import RenderStyle

__all__ = ["Preview", "has_display", "display_problem"]


#: Seconds to wait for the X server of $DISPLAY to answer.
DISPLAY_TIMEOUT = 2.0


def _x_server_answers(display: str, timeout: float) -> str | None:
    """None if an X server answers the connection set-up at ``display`` (``[host]:N[.S]``),
    else why not. VTK's X window crashes the process (SIGSEGV) when no server answers."""
    host, colon, rest = display.rpartition(":")
    number = rest.split(".", 1)[0]
    if not colon or not number.isdigit():
        return f"$DISPLAY={display!r} is not of the form [host]:N"
    try:
        if host in ("", "unix"):
            sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            sock.settimeout(timeout)
            path = f"/tmp/.X11-unix/X{number}"
            try:
                sock.connect(path)
            except OSError:  # Linux's abstract namespace, as Xorg also listens there
                sock.close()
                sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                sock.settimeout(timeout)
                sock.connect("\0" + path)
        else:
            sock = socket.create_connection((host, 6000 + int(number)), timeout=timeout)
    except OSError as exc:
        return f"no X server at $DISPLAY={display!r} ({exc.strerror or exc})"
    with sock:
        try:
            # The X11 connection set-up: little-endian, protocol 11.0, no authorisation. Any
            # server answers with Failed (0), Success (1) or Authenticate (2).
            sock.sendall(struct.pack("<cxHHHHxx", b"l", 11, 0, 0, 0))
            first = sock.recv(1)
        except OSError as exc:
            return f"the X server at $DISPLAY={display!r} does not answer ({exc.strerror or exc})"
    if first not in (b"\x00", b"\x01", b"\x02"):
        return f"what listens at $DISPLAY={display!r} is not an X server"
    return None


def display_problem(timeout: float = DISPLAY_TIMEOUT) -> str | None:
    """Why no window can be opened, or None if one can: on Linux an X server must answer at
    ``$DISPLAY`` (the window is VTK's X window; Wayland sessions provide one through
    XWayland). Elsewhere a display is assumed.

    Parameters
    ----------
    timeout : float, default: DISPLAY_TIMEOUT

    Returns
    -------
    str or None
    """
    if not sys.platform.startswith("linux"):
        return None
    display = os.environ.get("DISPLAY")
    if not display:
        return "$DISPLAY is not set"
    return _x_server_answers(display, timeout)


def has_display() -> bool:
    """Whether a window can be opened (see :func:`display_problem`)."""
    return display_problem() is None


class Preview:
    """A window on ``morphs`` (one panel each) with a time slider, play/pause and stepping.

    Parameters
    ----------
    morphs : sequence of KeyframeMorph
        The morph, then any to compare (same keyframes and times).
    n_frames : int, default: 96
        Frames of one pass when playing (and the step of the arrow keys).
    fps : float, default: 24.0
    camera : Camera, optional
    style : RenderStyle, optional
    off_screen : bool, default: False
        Render without a window (for tests and scripts): the callbacks work the same.
    color_by : {"strain", "speed", "distance"}, optional
        Colour by a per-vertex value (:mod:`morph.render.color_fields`), on one scale fixed
        from the ``n_frames`` samples and shared by the panels, with a colour bar; the speed
        is per second at ``fps`` over one pass of ``n_frames``.
    cmap : str, optional

    Attributes
    ----------
    times : ndarray
        The frame times (playing and stepping go through them).
    index : int
        The frame shown.
    playing : bool
    """

    def __init__(self, morphs: Sequence[KeyframeMorph], *, n_frames: int = 96,
                 fps: float = 24.0, camera: Camera | None = None,
                 style: RenderStyle | None = None, off_screen: bool = False,
                 color_by: str | None = None, cmap: str | None = None):
        problem = None if off_screen else display_problem()
        if problem is not None:
            raise MorphError(f"morph view needs a display: {problem}; write an animation with "
                             "morph animate instead")
        self.morphs = list(morphs)
        style = style or RenderStyle(size=(960, 540) if len(self.morphs) > 1 else (720, 540))
        if not style.labels:
            style = dataclasses.replace(style, labels=tuple(map(morph_label, self.morphs)))
        self.times = self.morphs[0].sample_times(n_frames)
        self.fps = float(fps)
        used = np.unique(self.morphs[0].faces)
        w, h = style.size
        camera, bounds = fit_view((x for m in self.morphs for x in m.iter_frames(self.times)),
                                  camera or Camera(), w / len(self.morphs) / h, used, TITLE_BAND,
                                  COLOR_BAR_BAND if color_by else 0.0)
        self.field = None
        if color_by is not None:
            first = self.morphs[0]
            self.field = VertexField(color_by, first.keyframes, first.faces, first.times,
                                     first.closed, fps, len(self.morphs))
            seen = np.concatenate([v.ravel() for v in self.values_at(self.times)])
            style = dataclasses.replace(style, color_scale=self.field.scale(seen, cmap))
        self.scene = Scene(self.morphs[0].faces, self.morphs[0].n_vertices, len(self.morphs),
                           bounds, camera, style, off_screen=off_screen)
        if self.field is not None:  # one bar for the panels' shared scale, in the last one
            scale = style.color_scale
            self.scene.plotter.subplot(0, len(self.morphs) - 1)
            self.scene.plotter.add_scalar_bar(
                title=scale.title, n_labels=3, fmt="%.3g", vertical=False, position_x=0.15,
                position_y=0.02, width=0.7, height=0.08, color=label_color(style.background))
        self.off_screen = off_screen
        self.index, self.playing, self.t = 0, False, float(self.times[0])
        pl = self.scene.plotter
        pl.subplot(0, 0)
        self.slider = pl.add_slider_widget(
            self.set_time, [float(self.times[0]), float(self.times[-1])],
            value=float(self.times[0]), title="t", pointa=(0.1, 0.08), pointb=(0.9, 0.08),
            style="modern", interaction_event="always")
        self.button = pl.add_checkbox_button_widget(self.set_playing, value=False, size=28,
                                                    position=(8, 8))
        pl.add_key_event("space", self.toggle)
        pl.add_key_event("Right", lambda: self.step(1))
        pl.add_key_event("Left", lambda: self.step(-1))
        self.set_time(self.t)

    def set_time(self, t: float) -> None:
        """Show the morphs at time t (the slider's callback)."""
        t = float(np.clip(t, self.times[0], self.times[-1]))
        self.t = t
        self.index = int(np.argmin(np.abs(self.times - t)))
        values = None
        if self.field is not None:
            values = [v[0] for v in self.values_at(np.array([t]))]
        self.scene.update([m.frame(t) for m in self.morphs], values)

    def values_at(self, ts: np.ndarray) -> list[np.ndarray]:
        """The colour field at times ts, one (len(ts), N) array per panel (the speed by a
        central difference of one frame step, at ``fps``)."""
        ts = np.asarray(ts, dtype=float)
        if self.field.name != "speed":  # the frames at ts themselves
            stacks = [m.frames(ts) for m in self.morphs]
            return self.field.values(ts, np.arange(len(ts)), lambda i: [x[i] for x in stacks],
                                     len(ts))
        step = float(self.times[1] - self.times[0]) if len(self.times) > 1 else 1.0
        around = np.concatenate([ts - step, ts + step])
        lo, hi = float(self.times[0]), float(self.times[-1])
        if not self.morphs[0].closed:
            around = np.clip(around, lo, hi)
            gap = around[len(ts) :] - around[: len(ts)]
        else:  # a loop: times wrap around its period
            period = float(self.morphs[0].times[-1] - self.morphs[0].times[0])
            around = lo + np.mod(around - lo, period)
            gap = np.full(len(ts), 2 * step)
        seconds = gap / (step * self.fps)  # morph time to seconds: a step is one frame
        n = len(ts)
        return [self.field.speed(x[:n], x[n:], seconds)
                for x in (m.frames(around) for m in self.morphs)]

    def step(self, k: int) -> None:
        """Move k frames (wrapping around) and move the slider with it."""
        self.index = (self.index + k) % len(self.times)
        t = float(self.times[self.index])
        self.slider.GetRepresentation().SetValue(t)
        self.set_time(t)

    def set_playing(self, playing: bool) -> None:
        """Play or pause (the button's callback)."""
        self.playing = bool(playing)

    def toggle(self) -> None:
        """Play if paused, pause if playing (the space bar)."""
        self.set_playing(not self.playing)
        self.button.GetRepresentation().SetState(int(self.playing))

    def tick(self) -> None:
        """One timer tick: the next frame when playing."""
        if self.playing:
            self.step(1)

    def screenshot(self) -> np.ndarray:
        """The picture shown now, RGB uint8."""
        return self.scene.plotter.screenshot(return_img=True)

    def show(self) -> None:
        """Open the window and run it until it is closed."""
        pl = self.scene.plotter
        pl.add_timer_event(max_steps=10**9, duration=max(1, round(1000 / self.fps)),
                           callback=lambda step: self.tick())
        pl.show(title="morph view")

    def close(self) -> None:
        self.scene.close()
