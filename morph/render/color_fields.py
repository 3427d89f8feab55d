r"""Colour by a per-vertex quantity: strain, speed, or the distance between two panels' morphs.

Each field is computed from the frames as they are drawn, chunk by chunk (one frame of halo on
each side for the speed), and shown on one :class:`ColorScale` fixed over the whole animation
and shared by every panel (up to the 99th percentile of the values over all frames and panels;
beyond it, the end colours), with a colour bar under the picture (:func:`stamp_color_bar`).

- ``strain`` (%): for each edge e, :math:`\ell_e(t) / \bar\ell_e(t) - 1`, where
  :math:`\bar\ell_e(t)` is the keyframes' own lengths of e blended linearly in time between
  the two keyframes around t; at each vertex, the incident edge's value of largest magnitude,
  with its sign (compressed < 0 < stretched). Every morph passes through its keyframes, so the
  strain is 0 there; between them it is how much the morph stretches the surface beyond what
  the keyframes themselves do. Landmarks: the same over their links, or over all pairs of
  landmarks without links.
- ``speed`` (% of the keyframes' bounding-box diagonal per second of the animation): the
  central difference of consecutive frames (one-sided at the ends of an open morph; a closed
  one wraps around) times the frame rate.
- ``distance`` (% of the diagonal): each vertex's distance to the same vertex of the other
  panel's morph at the same time (a comparison only); both panels show it.

Reference for the edge measure: the per-edge length ratio is the discrete stretch of, e.g.,
Sorkine & Alexa, *As-rigid-as-possible surface modeling*, SGP 2007.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..geometry.edges import unique_edges

__all__ = ["COLOR_FIELDS", "ColorScale", "VertexField", "check_cmap", "stamp_color_bar",
           "vertex_incidence", "DEFAULT_CMAPS", "COLOR_BAR_BAND", "RANGE_PERCENTILE"]

#: The quantities a render can be coloured by.
COLOR_FIELDS = ("strain", "speed", "distance")
#: Each field's colour map unless ``cmap`` is given: diverging for a signed strain.
DEFAULT_CMAPS = {"strain": "coolwarm", "speed": "viridis", "distance": "viridis"}
#: Titles of the colour bar, with the units.
FIELD_TITLES = {"strain": "strain (%)", "speed": "speed (% of diagonal / s)",
                "distance": "distance (% of diagonal)"}
#: The colour scale ends at this percentile of the values over the whole animation.
RANGE_PERCENTILE = 99.0
#: ... and reaches at least this far (in the fields' units, %): rounding noise stays neutral.
RANGE_FLOOR = 1e-6
#: The fraction of the picture's height kept free at the bottom for the colour bar.
COLOR_BAR_BAND = 0.13


def check_cmap(name: object) -> str:
    """The name of a matplotlib colour map, or :class:`InvalidInputError` naming a few.

    Parameters
    ----------
    name : str

    Returns
    -------
    str
    """
    import matplotlib

    if not isinstance(name, str) or name not in matplotlib.colormaps:
        raise InvalidInputError(f"`cmap`: {name!r} is not a matplotlib colour map (e.g. "
                                "viridis, coolwarm, magma, RdBu_r)")
    return name


@dataclass(frozen=True)
class ColorScale:
    """Values to colours: a matplotlib colour map over the fixed range [lo, hi].

    Attributes
    ----------
    cmap : str
    lo, hi : float
        lo < hi; values outside are drawn at the ends.
    title : str
        What the colour bar says, with the units.
    """

    cmap: str
    lo: float
    hi: float
    title: str = ""

    def __post_init__(self):
        check_cmap(self.cmap)
        if not (np.isfinite(self.lo) and np.isfinite(self.hi) and self.lo < self.hi):
            raise InvalidInputError(f"ColorScale: need finite lo < hi, got {self.lo}, {self.hi}")

    def rgb(self, values: np.ndarray) -> np.ndarray:
        """The colours of ``values``, uint8 (..., 3), as the colour bar draws them."""
        import matplotlib

        u = np.clip((np.asarray(values, float) - self.lo) / (self.hi - self.lo), 0, 1)
        lut = matplotlib.colormaps[self.cmap].resampled(256)
        return (np.asarray(lut(u))[..., :3] * 255 + 0.5).astype(np.uint8)


def vertex_incidence(pairs: np.ndarray, n_vertices: int) -> tuple[np.ndarray, np.ndarray,
                                                                   np.ndarray]:
    """The edges around each vertex, grouped for :func:`numpy.ufunc.reduceat`.

    Returns
    -------
    order : ndarray of int
        Edge indices sorted by vertex (each edge twice, once per end).
    starts : ndarray of int
        Where each vertex that has an edge starts in ``order``.
    vertices : ndarray of int
        Those vertices.
    """
    ends = np.concatenate([pairs[:, 0], pairs[:, 1]])
    edge_ids = np.tile(np.arange(len(pairs)), 2)
    sort = np.argsort(ends, kind="stable")
    vertices, starts = np.unique(ends[sort], return_index=True)
    return edge_ids[sort], starts, vertices


class VertexField:
    """A per-vertex quantity of the frames of one or two morphs (see the module docstring).

    Parameters
    ----------
    name : {"strain", "speed", "distance"}
    keyframes : ndarray, shape (K, N, 3)
        The keyframes as drawn (strain's reference lengths; the diagonal of their bounds).
    cells : ndarray of int, shape (M, 3) or (L, 2)
        Triangles, or the links between landmarks ((0, 2): every pair).
    times : ndarray
        Keyframe times (K + 1 of them when closed).
    closed : bool
    fps : float
    panels : int
        ``distance`` needs two.
    """

    def __init__(self, name: str, keyframes: np.ndarray, cells: np.ndarray, times: np.ndarray,
                 closed: bool, fps: float, panels: int):
        if name not in COLOR_FIELDS:
            raise InvalidInputError(f"`color_by` must be one of {', '.join(COLOR_FIELDS)}, "
                                    f"got {name!r}")
        if name == "distance" and panels != 2:
            raise InvalidInputError("colour by distance needs a comparison (`compare`): the "
                                    "distance is to the other panel's morph")
        self.name, self.closed, self.fps = name, bool(closed), float(fps)
        keyframes = np.asarray(keyframes, float)
        n = keyframes.shape[1]
        lo, hi = keyframes.min(axis=(0, 1)), keyframes.max(axis=(0, 1))
        self.diagonal = max(float(np.linalg.norm(hi - lo)), 1e-300)
        cells = np.asarray(cells)
        if cells.ndim == 2 and cells.shape[1] == 3:
            pairs = unique_edges(cells)
        elif len(cells):
            pairs = np.unique(np.sort(cells, axis=1), axis=0)
        else:  # landmarks without links: every pair
            pairs = np.argwhere(np.triu(np.ones((n, n), bool), 1))
        self.pairs = pairs
        self.n_vertices = n
        self.order, self.starts, self.with_edges = vertex_incidence(pairs, n)
        k = len(keyframes)
        lengths = self._lengths(keyframes)  # (K, E)
        self.knots = np.asarray(times, float)
        self.knot_lengths = np.concatenate([lengths, lengths[:1]]) if closed else lengths
        if len(self.knots) != len(self.knot_lengths):
            raise InvalidInputError(f"{len(self.knots)} keyframe times for {k} keyframes")

    @property
    def title(self) -> str:
        return FIELD_TITLES[self.name]

    def _lengths(self, x: np.ndarray) -> np.ndarray:
        d = x[..., self.pairs[:, 0], :] - x[..., self.pairs[:, 1], :]
        return np.sqrt(np.einsum("...ij,...ij->...i", d, d))

    def reference_lengths(self, ts: np.ndarray) -> np.ndarray:
        """The keyframes' edge lengths blended linearly in time, shape (F, E)."""
        j = np.clip(np.searchsorted(self.knots, ts, side="right") - 1, 0, len(self.knots) - 2)
        u = np.clip((ts - self.knots[j]) / (self.knots[j + 1] - self.knots[j]), 0.0, 1.0)
        return ((1 - u)[:, None] * self.knot_lengths[j] + u[:, None] * self.knot_lengths[j + 1])

    def strain(self, ts: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Signed largest relative edge-length change at each vertex, %, shape (F, N)."""
        ref = self.reference_lengths(ts)
        tiny = 1e-12 * self.diagonal
        ratio = np.where(ref > tiny, self._lengths(x) / np.maximum(ref, tiny) - 1.0, 0.0)
        out = np.zeros((len(x), self.n_vertices))
        if len(self.order):
            around = ratio[:, self.order]
            most = np.maximum.reduceat(around, self.starts, axis=1)
            least = np.minimum.reduceat(around, self.starts, axis=1)
            out[:, self.with_edges] = np.where(most >= -least, most, least)
        return 100.0 * out

    def speed(self, before: np.ndarray, after: np.ndarray, seconds: np.ndarray) -> np.ndarray:
        """Each vertex's speed, % of the diagonal per second, between frames (f, N, 3) that
        are ``seconds`` (f,) apart (0 where they are the same frame)."""
        d = after - before
        speed = np.sqrt(np.einsum("fij,fij->fi", d, d))
        seconds = np.asarray(seconds, dtype=float)
        return np.where(seconds[:, None] > 0, 100.0 / self.diagonal * speed
                        / np.maximum(seconds, 1e-300)[:, None], 0.0)

    def values(self, ts: np.ndarray, index: np.ndarray, frames_at: Callable[[np.ndarray],
               Sequence[np.ndarray]], count: int) -> list[np.ndarray]:
        """The field at the frames ``index`` (consecutive sample numbers of ``count``), one
        (f, N) float32 array per panel.

        Parameters
        ----------
        ts : ndarray
            Every sample time of the render.
        index : ndarray of int
            The frames of this chunk.
        frames_at : callable
            Sample numbers -> one (len, N, 3) stack per panel.
        count : int
            The number of samples.
        """
        if self.name == "speed":
            before, after = index - 1, index + 1
            if self.closed:
                before, after = before % count, after % count
                steps = np.full(len(index), 2.0)
            else:
                before, after = np.maximum(before, 0), np.minimum(after, count - 1)
                steps = (after - before).astype(float)
            halo = np.concatenate([before, after])
            seconds = steps / self.fps
            return [self.speed(x[: len(index)], x[len(index):], seconds).astype(np.float32)
                    for x in frames_at(halo)]
        stacks = frames_at(index)
        if self.name == "strain":
            return [self.strain(ts[index], x).astype(np.float32) for x in stacks]
        d = stacks[0] - stacks[1]
        dist = (100.0 / self.diagonal * np.sqrt(np.einsum("fij,fij->fi", d, d)))
        return [dist.astype(np.float32)] * 2

    def scale(self, seen: np.ndarray, cmap: str | None = None) -> ColorScale:
        """The colour scale for the values ``seen`` (all of them, or an even subsample): up to
        their :data:`RANGE_PERCENTILE`-th percentile (of the magnitudes, symmetric about 0,
        for the strain; from 0 for the others), so that a few extreme vertices do not wash
        out the rest, and at least to RANGE_FLOOR; values beyond are drawn at the ends."""
        seen = np.abs(seen) if self.name == "strain" else np.asarray(seen)
        top = float(np.percentile(seen, RANGE_PERCENTILE)) if seen.size else 0.0
        if not top > 0:  # nothing moves (or everything at the ends): the largest, or 1
            top = float(seen.max()) if seen.size and seen.max() > 0 else 1.0
        # Values at rounding level (frames on the keyframes: strain ~1e-11 %) are drawn as
        # the zero they are, not stretched over the whole map.
        top = max(top, RANGE_FLOOR)
        return ColorScale(cmap or DEFAULT_CMAPS[self.name], -top if self.name == "strain"
                          else 0.0, top, self.title)


def stamp_color_bar(img: np.ndarray, scale: ColorScale, color: str) -> np.ndarray:
    """The picture with the colour bar in its bottom band (:data:`COLOR_BAR_BAND` of its
    height): the title, then the range's ends around a gradient (with a mark at 0 when
    the range spans it), centred across the whole picture (every panel shares the scale).

    Parameters
    ----------
    img : ndarray, shape (H, W, C) uint8
    scale : ColorScale
    color : str
        The text colour.

    Returns
    -------
    ndarray, shape (H, W, C) uint8
    """
    from PIL import Image, ImageDraw, ImageFont

    h, w = img.shape[:2]
    band = max(10, int(round(COLOR_BAR_BAND * h)))
    mode = "RGBA" if img.shape[2] == 4 else "RGB"
    pic = Image.fromarray(np.ascontiguousarray(img), mode)
    draw = ImageDraw.Draw(pic)
    fill = color if mode == "RGB" else (*_rgb(color), 255)
    y_mid = h - band / 2
    lo_text, hi_text = _tick(scale.lo), _tick(scale.hi)

    def layout(title: str, smallest: int = 6):
        """The largest text (up to half the band) at which the title, the ends and a bar of
        a fifth of the width fit: (font, title, widths, room for the bar), or None."""
        for px in range(max(9, int(round(band * 0.5))), smallest - 1, -1):
            font = ImageFont.load_default(size=px)
            widths = [draw.textlength(title + "  ", font=font) if title else 0.0,
                      draw.textlength(lo_text + " ", font=font),
                      draw.textlength(" " + hi_text, font=font)]
            room = w - 4 - sum(widths)
            if room >= 0.2 * w or px == smallest and not title:
                return font, title, widths, room
        return None

    # On a small picture without the title if need be.
    font, title, (title_w, lo_w, hi_w), room = layout(scale.title) or layout("")
    bar_w = int(max(4, min(0.45 * w, room)))
    total = title_w + lo_w + bar_w + hi_w
    x = max(2.0, (w - total) / 2)
    draw.text((x, y_mid), title, fill=fill, anchor="lm", font=font)
    x += title_w
    draw.text((x, y_mid), lo_text, fill=fill, anchor="lm", font=font)
    x0 = int(round(x + lo_w))
    bar_h = max(4, int(round(band * 0.45)))
    y0 = int(round(y_mid - bar_h / 2))
    ramp = scale.rgb(np.linspace(scale.lo, scale.hi, bar_w))  # (bar_w, 3)
    out = np.array(pic)
    out[y0 : y0 + bar_h, x0 : x0 + bar_w, :3] = ramp[None]
    if out.shape[2] == 4:
        out[y0 : y0 + bar_h, x0 : x0 + bar_w, 3] = 255
    pic = Image.fromarray(out, mode)
    draw = ImageDraw.Draw(pic)
    draw.text((x0 + bar_w, y_mid), " " + hi_text, fill=fill, anchor="lm", font=font)
    if scale.lo < 0 < scale.hi:  # a mark at 0, across the bar
        xz = x0 + bar_w * (-scale.lo) / (scale.hi - scale.lo)
        draw.line([(xz, y0 - 2), (xz, y0 + bar_h + 1)], fill=fill)
    return np.asarray(pic)


def _tick(value: float) -> str:
    return f"{value:.3g}"


def _rgb(color: str) -> tuple[int, int, int]:
    from PIL import ImageColor

    return ImageColor.getrgb(color)[:3]
