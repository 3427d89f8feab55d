r"""Framing: the camera (:class:`Camera`) and the steady view that fits every frame of a render.

For a view direction d (from the focal point towards the eye), screen axes r and u, and the
half view angles h_v (vertical) and h_h = atan(tan h_v · aspect), a point p is inside the
picture, with a margin, when

    |(p - c)·r| <= f tan h_h (D - (p - c)·d)   and   |(p - c)·u| <= f tan h_v (D - (p - c)·d),

f = 1 - 2 · MARGIN, c the focal point and D the eye's distance. Each condition is linear in p,
so over all points of all frames it needs only the support values s(w) = max_p p·w along eight
directions w (± r, ± u, and d ± r / (f tan h_h), d ± u / (f tan h_v)): one (N × 3) @ (3 × 14)
product per frame, with the box bounds in the same pass. The focal point is the centre of the
points' extent across the screen; the eye is at the smallest D that keeps every point in:
D = max_w (s(w) - c·w). The silhouette of the whole morph then spans the picture's limiting
dimension, less the margins, and nothing is ever clipped; ``zoom`` scales D from that fit.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError

__all__ = ["Camera", "UP_AXES", "fit_view", "TITLE_BAND", "TITLE_HEIGHT", "view_axes",
           "support_values", "MARGIN"]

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


#: A panel's title, as a fraction of its height (17 points at 240 pixels, unless a title
#: would not fit its panel's width).
TITLE_HEIGHT = 1 / 14
#: The fraction of a panel's height kept free at the top for its title: the text and half as
#: much again for its margins.
TITLE_BAND = 1.5 * TITLE_HEIGHT


def fit_view(frames: Iterable[np.ndarray], camera: Camera, aspect: float,
             used: np.ndarray | None = None, top: float = 0.0) -> tuple[Camera, np.ndarray]:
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
    top : float, default: 0
        The fraction of the panel's height to keep free at the top (a title's band): the
        view is backed off by 1 / (1 - top) and moved so that the frames fill the rest.

    Returns
    -------
    camera : Camera
        With ``position`` set.
    bounds : ndarray, shape (2, 3)
    """
    d, r, u = view_axes(camera)
    half_v = np.deg2rad(camera.view_angle) / 2
    tan_v = (1 - 2 * MARGIN) * np.tan(half_v)
    tan_h = (1 - 2 * MARGIN) * np.tan(half_v) * aspect
    fits = np.stack([d + r / tan_h, d - r / tan_h, d + u / tan_v, d - u / tan_v])
    axes = np.concatenate([np.eye(3), -np.eye(3), [r, -r, u, -u, d, -d], fits])  # (16, 3)
    support = support_values(frames, axes, used)
    bounds = np.stack([-support[3:6], support[:3]])
    if camera.position is not None:
        return camera, bounds
    s_r, s_mr, s_u, s_mu, s_d, s_md = support[6:12]
    centre = (s_r - s_mr) / 2 * r + (s_u - s_mu) / 2 * u + (s_d - s_md) / 2 * d
    dist = float(np.max(support[12:] - fits @ centre))
    # At least a little beyond the nearest point (a flat picture seen face-on has none).
    dist = max(dist, float(s_d - centre @ d) + 1e-9 * max(np.ptp(bounds), 1e-300))
    dist /= camera.zoom
    if 0 < top < 0.5:
        dist /= 1 - top
        # Raise the view by half the band: the frames then sit centred below the title.
        centre = centre + u * (top / 2) * 2 * dist * np.tan(half_v)
    eye = centre + d * dist
    position = (tuple(map(float, eye)), tuple(map(float, centre)), tuple(map(float, u)))
    return Camera(position=position, view_angle=camera.view_angle, up=camera.up), bounds
