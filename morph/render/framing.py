r"""Framing: the camera (:class:`Camera`), the steady view that fits every frame of a render,
and the following view that fits each frame (:func:`follow_views`).

For a view direction d (from the focal point towards the eye), screen axes r and u, and the
half view angles h_v (vertical) and h_h = atan(tan h_v · aspect), a point p is inside the
picture, with a margin, when

    |(p - c)·r| <= f tan h_h (D - (p - c)·d)   and   |(p - c)·u| <= f tan h_v (D - (p - c)·d),

f = 1 - 2 · MARGIN, c the focal point and D the eye's distance. Each condition is linear in p,
so over all points of all frames it needs only the support values s(w) = max_p p·w along eight
directions w (± r, ± u, and d ± r / (f tan h_h), d ± u / (f tan h_v)): one (N × 3) @ (3 × 16)
product per frame, with the box bounds (± x, ± y, ± z) and ± d in the same pass. The eye is at
the smallest D that keeps every point in, D = max_w (s(w) - c·w), and the focal point c is
the one that makes that D smallest (each pair of opposite conditions balanced, see
``_centre_and_distance``).
The silhouette of the whole morph then spans the picture's limiting dimension, less the
margins, and nothing is ever clipped; ``zoom`` scales D from that fit. The same fit per frame,
smoothed without ever coming closer than a frame needs, is the following camera.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError

__all__ = ["Camera", "UP_AXES", "fit_view", "follow_views", "view_directions",
           "FOLLOW_SMOOTHING", "TITLE_BAND", "TITLE_HEIGHT", "view_axes", "support_values",
           "MARGIN", "FRAMINGS", "frame_supports", "fit_support"]

#: How the camera frames an animation: fitted to each frame and smoothed, or to all at once.
FRAMINGS = ("follow", "steady")

UP_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}

#: Space left on each side of the fitted morph, as a fraction of the picture.
MARGIN = 0.05


@dataclass(frozen=True)
class Camera:
    """A camera looking at the centre of a bounding box from azimuth/elevation (degrees).

    ``up`` is the world axis that points up on screen; ``zoom`` > 1 moves closer. The distance is
    chosen so that the bounding sphere fits the view whatever the direction. ``position``, if
    given, overrides azimuth/elevation/zoom: a pyvista camera position
    ``[(x, y, z) eye, (x, y, z) focal point, (x, y, z) view up]``.

    Parameters
    ----------
    azimuth, elevation : float, default: 30, 25
        Degrees, about and towards the up axis.
    zoom : float, default: 1.0
    up : {"x", "y", "z"}, default: "y"
    position : three (x, y, z) triples, optional
    view_angle : float, default: 30.0
        Vertical view angle, degrees.
    """

    azimuth: float = 30.0
    elevation: float = 25.0
    zoom: float = 1.0
    up: str = "y"
    position: tuple | None = None
    view_angle: float = 30.0

    def __post_init__(self):
        for name in ("azimuth", "elevation", "zoom", "view_angle"):
            value = getattr(self, name)
            if not isinstance(value, int | float) or not math.isfinite(value):
                raise InvalidInputError(f"Camera: `{name}` must be a finite number, got {value!r}")
        if self.zoom <= 0:
            raise InvalidInputError(f"Camera: `zoom` must be positive, got {self.zoom}")
        if not 0 < self.view_angle < 180:
            raise InvalidInputError(f"Camera: `view_angle` must be in (0, 180), got "
                                    f"{self.view_angle}")
        if self.up not in UP_AXES:
            raise InvalidInputError(f"Camera: `up` must be one of x, y, z, got {self.up!r}")
        if self.position is not None:
            try:
                pos = np.asarray(self.position, dtype=float)
            except (TypeError, ValueError):
                pos = np.empty(0)
            if pos.shape != (3, 3) or not np.all(np.isfinite(pos)):
                raise InvalidInputError(
                    "Camera: `position` must be three finite (x, y, z) triples: eye, focal "
                    "point, view-up")
            view = pos[1] - pos[0]
            if np.linalg.norm(view) == 0:
                raise InvalidInputError("Camera: the eye and the focal point coincide")
            if np.linalg.norm(np.cross(view, pos[2])) <= 1e-9 * np.linalg.norm(view) * max(
                    np.linalg.norm(pos[2]), 1e-300):
                raise InvalidInputError(
                    "Camera: the view-up vector is zero or parallel to the view direction")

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


def view_axes(camera: Camera) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit vectors d (towards the eye), r (screen right) and u (screen up) of a camera given
    by azimuth and elevation (see :class:`Camera`).

    Parameters
    ----------
    camera : Camera

    Returns
    -------
    d, r, u : ndarray, shape (3,)
    """
    up = np.array(UP_AXES[camera.up])
    a = np.roll(up, 1)
    b = np.cross(up, a)
    az, el = np.deg2rad(camera.azimuth), np.deg2rad(camera.elevation)
    d = np.cos(el) * (np.cos(az) * b + np.sin(az) * a) + np.sin(el) * up
    u = up - (up @ d) * d
    if np.linalg.norm(u) < 1e-9:  # looking straight along the up axis
        u = -np.sign(el) * (np.cos(az) * b + np.sin(az) * a)
    u /= np.linalg.norm(u)
    return d, np.cross(u, d), u


def support_values(frames: Iterable[np.ndarray], directions: np.ndarray,
                   used: np.ndarray | None = None) -> np.ndarray:
    """max_p p·w over the points of all frames, for each direction w (rows of ``directions``).

    Parameters
    ----------
    frames : iterable of ndarray, each (N, 3) or a stack (F, N, 3); or one such ndarray
    directions : ndarray, shape (D, 3)
    used : ndarray of int, optional
        The vertices to count (an unreferenced vertex is not drawn).

    Returns
    -------
    ndarray, shape (D,)
    """
    support = np.full(len(directions), -np.inf)
    if isinstance(frames, np.ndarray):
        frames = [frames]
    for x in frames:
        # One (N, 3) frame or a stack (F, N, 3): the used vertices, as rows of points.
        x = (x if used is None else x[..., used, :]).reshape(-1, 3)
        if len(x):
            support = np.maximum(support, (x @ directions.T).max(axis=0))
    if not np.all(np.isfinite(support)):
        raise InvalidInputError("no frames to render")
    return support


def frame_supports(stack: np.ndarray, directions: np.ndarray,
                   used: np.ndarray | None = None) -> np.ndarray:
    """max_p p·w over the points of each frame of a stack, for each direction w.

    Parameters
    ----------
    stack : ndarray, shape (F, N, 3)
    directions : ndarray, shape (D, 3)
    used : ndarray of int, optional

    Returns
    -------
    ndarray, shape (F, D)
    """
    x = stack if used is None else stack[:, used]
    return (x @ directions.T).max(axis=1)


#: A panel's title, as a fraction of its height (17 points at 240 pixels, unless a title
#: would not fit its panel's width).
TITLE_HEIGHT = 1 / 14
#: The fraction of a panel's height kept free at the top for its title: the text and half as
#: much again for its margins.
TITLE_BAND = 1.5 * TITLE_HEIGHT


def view_directions(camera: Camera, aspect: float) -> np.ndarray:
    """The 16 directions whose support values frame a view (see the module docstring): the
    box axes ±x, ±y, ±z, then ±r, ±u, ±d, then the four fit directions d ± r / (f tan h_h),
    d ± u / (f tan h_v).

    Parameters
    ----------
    camera : Camera
    aspect : float
        Width / height of a panel.

    Returns
    -------
    ndarray, shape (16, 3)
    """
    d, r, u = view_axes(camera)
    tan_v = (1 - 2 * MARGIN) * np.tan(np.deg2rad(camera.view_angle) / 2)
    tan_h = tan_v * aspect
    fits = np.stack([d + r / tan_h, d - r / tan_h, d + u / tan_v, d - u / tan_v])
    return np.concatenate([np.eye(3), -np.eye(3), [r, -r, u, -u, d, -d], fits])


def _centre_and_distance(support: np.ndarray, axes: np.ndarray,
                         centre: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The focal point (unless given) and the smallest distance that keeps every point in,
    for support values (..., 16) along :func:`view_directions`.

    With the focal point c = c0 + b r + a u (c0 the middle of the extent across the screen),
    the fit conditions along d ± r / (f tan h_h) read A_± ∓ b / (f tan h_h) <= D, A_± their
    values at c0: the smallest D is (A_+ + A_-) / 2 at b / (f tan h_h) = (A_+ - A_-) / 2, and
    likewise for u. The distance is the larger of the two; the focal point takes both shifts,
    so that a subject deep along the view (nearer parts drawn larger) is centred as drawn.
    """
    r, u, d = axes[6], axes[8], axes[10]
    fits = axes[12:]
    s = support[..., 6:12]
    if centre is None:
        c0 = ((s[..., 0:1] - s[..., 1:2]) / 2 * r + (s[..., 2:3] - s[..., 3:4]) / 2 * u
              + (s[..., 4:5] - s[..., 5:6]) / 2 * d)
        a = support[..., 12:] - c0 @ fits.T  # (..., 4): +r, -r, +u, -u
        inv_h, inv_v = float(fits[0] @ r), float(fits[2] @ u)  # 1 / (f tan h)
        centre = (c0 + ((a[..., 0:1] - a[..., 1:2]) / 2 / inv_h) * r
                  + ((a[..., 2:3] - a[..., 3:4]) / 2 / inv_v) * u)
    dist = np.max(support[..., 12:] - centre @ fits.T, axis=-1)
    # At least a little beyond the nearest point (a flat picture seen face-on has none).
    extent = np.max(support[..., :3] + support[..., 3:6], axis=-1)
    dist = np.maximum(dist, s[..., 4] - centre @ d + 1e-9 * np.maximum(extent, 1e-300))
    return centre, dist


def _position(centre: np.ndarray, dist: float, axes: np.ndarray, camera: Camera, top: float,
              bottom: float) -> tuple:
    """The pyvista camera position for a fitted centre and distance, after the zoom and the
    bands kept free at the top (a title) and the bottom (a colour bar)."""
    u, d = axes[8], axes[10]
    dist = dist / camera.zoom
    free = top + bottom
    if 0 < free < 0.6:
        dist /= 1 - free
        # Move the view by half the bands' difference: the frames then sit centred between.
        half_v = np.deg2rad(camera.view_angle) / 2
        centre = centre + u * ((top - bottom) / 2) * 2 * dist * np.tan(half_v)
    eye = centre + d * dist
    return (tuple(map(float, eye)), tuple(map(float, centre)), tuple(map(float, u)))


def fit_view(frames: Iterable[np.ndarray], camera: Camera, aspect: float,
             used: np.ndarray | None = None, top: float = 0.0,
             bottom: float = 0.0) -> tuple[Camera, np.ndarray]:
    """The camera that frames all ``frames`` (see the module docstring), and their bounds.

    Parameters
    ----------
    frames : iterable of ndarray, each (N, 3) or a stack (F, N, 3); or one such ndarray
    camera : Camera
        Its view (azimuth, elevation, up, view angle, zoom); one with an explicit
        ``position`` is returned as it is.
    aspect : float
        Width / height of a panel.
    used : ndarray of int, optional
        The vertices drawn (those on a face).
    top, bottom : float, default: 0
        The fractions of the panel's height to keep free at the top (a title's band) and the
        bottom (a colour bar): the view is backed off by 1 / (1 - top - bottom) and moved so
        that the frames fill the rest.

    Returns
    -------
    camera : Camera
        With ``position`` set.
    bounds : ndarray, shape (2, 3)
    """
    axes = view_directions(camera, aspect)
    return fit_support(support_values(frames, axes, used), camera, aspect, top, bottom)


def fit_support(support: np.ndarray, camera: Camera, aspect: float, top: float = 0.0,
                bottom: float = 0.0) -> tuple[Camera, np.ndarray]:
    """:func:`fit_view` from the frames' support values along :func:`view_directions`
    (the union's: the maximum over frames).

    Parameters
    ----------
    support : ndarray, shape (16,)
    camera : Camera
    aspect : float
    top, bottom : float, default: 0

    Returns
    -------
    camera : Camera
    bounds : ndarray, shape (2, 3)
    """
    axes = view_directions(camera, aspect)
    bounds = np.stack([-support[3:6], support[:3]])
    if camera.position is not None:
        return camera, bounds
    centre, dist = _centre_and_distance(support, axes)
    position = _position(centre, float(dist), axes, camera, top, bottom)
    return Camera(position=position, view_angle=camera.view_angle, up=camera.up), bounds


#: The follow camera's smoothing: a Hann window of this half-width, as a fraction of the
#: frames between two keyframes.
FOLLOW_SMOOTHING = 0.125


def follow_views(supports: np.ndarray, camera: Camera, aspect: float, *, radius: int,
                 closed: bool = False, top: float = 0.0, bottom: float = 0.0) -> list[tuple]:
    r"""A camera per frame that follows the subject: fitted to each frame, then smoothed.

    ``supports`` are each frame's support values along :func:`view_directions` (all panels'
    points together: every panel gets the same camera). The focal points c_i of the frames'
    own fits are smoothed by a Hann window w_j = cos²(π j / (2 (radius + 1))), |j| <= radius
    (normalised; a closed morph wraps around, an open one repeats its end frames). D_i, the
    smallest distance that frames frame i from the smoothed focal point, is smoothed by the
    same window, H(D), and lifted by H(M), M_i = max_{|j| <= radius} max(D - H(D), 0)_{i+j}:
    every term of H(M)_i is >= the shortfall at i, so the distance H(D) + H(M) is >= D_i and
    no frame is ever clipped, while the lift is zero wherever the smoothing kept above D. Each
    smoothed sequence is the samples of Σ_j x_j w((t - t_j) / h) / Σ_j w((t - t_j) / h), a C1
    curve of time (the window is C1 and compactly supported): the camera does not jitter.

    Parameters
    ----------
    supports : ndarray, shape (F, 16)
    camera : Camera
        The view direction, zoom and view angle (not ``position``).
    aspect : float
    radius : int
        The window's half-width in frames (0: each frame's own fit).
    closed : bool, default: False
    top, bottom : float, default: 0
        Bands kept free (see :func:`fit_view`).

    Returns
    -------
    list of camera positions (eye, focal point, view up), one per frame
    """
    axes = view_directions(camera, aspect)
    supports = np.asarray(supports, float)
    own, _ = _centre_and_distance(supports, axes)
    radius = int(max(0, min(radius, (len(supports) - 1) // 2 if closed else len(supports))))
    centres = _smooth(own, radius, closed)
    _, need = _centre_and_distance(supports, axes, centres)
    dist = _smooth(need, radius, closed)
    # Lifted where the smoothing dipped below a frame's need, by the smoothed running maximum
    # of the shortfall: >= the shortfall at every frame, and as smooth as the rest.
    dist = dist + _smooth(_running_max(np.maximum(need - dist, 0.0), radius, closed), radius,
                          closed)
    dist = np.maximum(dist, need)  # rounding only: the lift covers the shortfall exactly
    return [_position(c, float(s), axes, camera, top, bottom) for c, s in zip(centres, dist,
                                                                              strict=True)]


def _window(radius: int) -> np.ndarray:
    j = np.arange(-radius, radius + 1)
    w = np.cos(np.pi * j / (2 * (radius + 1))) ** 2
    return w / w.sum()


def _padded(x: np.ndarray, radius: int, closed: bool) -> np.ndarray:
    mode = "wrap" if closed else "edge"
    return np.pad(x, [(radius, radius)] + [(0, 0)] * (x.ndim - 1), mode=mode)


def _smooth(x: np.ndarray, radius: int, closed: bool) -> np.ndarray:
    """x (F, ...) convolved with the Hann window along the frames."""
    if radius == 0:
        return x.copy()
    w = _window(radius)
    p = _padded(x, radius, closed)
    return sum(w[k] * p[k : k + len(x)] for k in range(len(w)))


def _running_max(x: np.ndarray, radius: int, closed: bool) -> np.ndarray:
    if radius == 0:
        return x.copy()
    p = _padded(x, radius, closed)
    return np.max([p[k : k + len(x)] for k in range(2 * radius + 1)], axis=0)
