"""How the rendered meshes look: :class:`RenderStyle` (size, colours, shading, titles)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from ..errors import InvalidInputError
from .color_fields import ColorScale

__all__ = ["RenderStyle", "check_color", "MIN_SIZE", "MAX_SIZE"]


@dataclass(frozen=True)
class RenderStyle:
    """Look of the rendered mesh: window size, colours, shading.

    Parameters
    ----------
    size : (int, int), default: (640, 480)
        Width and height in pixels, each in 16..8192.
    background, color : colour, default: "white", "#d8a47f"
        Names or hex codes that pyvista understands.
    smooth : bool, default: True
        Smooth (Gouraud) shading.
    edges : bool, default: False
    labels : sequence of str, default: ()
        One title per panel.
    antialias : bool, default: True
        Soften the silhouettes (:func:`~morph.render.antialias.smooth_edges`).
    floor : bool, default: False
        A floor under the frames' lowest point along the camera's up axis.
    show_time : bool, default: False
        Write each frame's time and number in its lower left corner.
    color_scale : ColorScale, optional
        Colour the meshes by per-vertex values on this scale (instead of ``color``), with a
        colour bar under the picture (:mod:`morph.render.color_fields`).
    transparent : bool, default: False
        A transparent background (alpha 0): pictures are RGBA, for PNG output only.
    """

    size: tuple[int, int] = (640, 480)
    background: str = "white"
    color: str = "#d8a47f"
    smooth: bool = True
    edges: bool = False
    labels: Sequence[str] = field(default_factory=tuple)
    antialias: bool = True
    floor: bool = False
    show_time: bool = False
    color_scale: ColorScale | None = None
    transparent: bool = False

    def __post_init__(self):
        try:
            w, h = (int(v) for v in self.size)
            ok = tuple(self.size) == (w, h)
        except (TypeError, ValueError):
            ok = False
        if not ok or not (MIN_SIZE <= w <= MAX_SIZE and MIN_SIZE <= h <= MAX_SIZE):
            raise InvalidInputError(
                f"RenderStyle: `size` must be (width, height) with each in {MIN_SIZE}..{MAX_SIZE},"
                f" got {self.size!r}")
        for name in ("background", "color"):
            check_color(getattr(self, name), name)


#: Frame sizes accepted (VTK aborts the process on huge offscreen windows).
MIN_SIZE, MAX_SIZE = 16, 8192


def check_color(value: object, name: str = "color") -> None:
    """Raise :class:`InvalidInputError` unless pyvista understands the colour.

    Parameters
    ----------
    value : str or sequence
    name : str, default: "color"
        The argument's name, for the message.
    """
    import pyvista as pv

    try:
        pv.Color(value)
    except Exception:  # noqa: BLE001 - pyvista raises ValueError or TypeError
        raise InvalidInputError(
            f"`{name}`: {value!r} is not a colour (use a name such as 'white' or a hex code "
            "such as '#d8a47f')") from None
