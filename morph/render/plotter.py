"""The offscreen plotter: one pyvista mesh per panel, a fixed camera, updated frame by frame."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..geometry.normals import VertexNormals
from .antialias import smooth_edges
from .framing import TITLE_HEIGHT, UP_AXES

if TYPE_CHECKING:
    from .framing import Camera
    from .style import RenderStyle

__all__ = ["Scene", "label_color", "window_kind"]


def label_color(background: str) -> str:
    """Black text on a light background, white on a dark one (by relative luminance,
    0.2126 R + 0.7152 G + 0.0722 B of the linearised sRGB colour, against 0.18).

    Parameters
    ----------
    background : colour
        A name or hex code pyvista understands.

    Returns
    -------
    str
    """
    import pyvista as pv

    c = np.asarray(pv.Color(background).float_rgb)
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return "black" if float(linear @ [0.2126, 0.7152, 0.0722]) > 0.18 else "white"


@contextlib.contextmanager
def window_kind(off_screen: bool):
    """VTK's render window class while a plotter is made: EGL (Mesa on the CPU, no display
    needed; VTK would first try X and warn) offscreen, X for a window on Linux. Only while the
    window is made, and never over the user's own ``VTK_DEFAULT_OPENGL_WINDOW``."""
    key = "VTK_DEFAULT_OPENGL_WINDOW"
    if key in os.environ or not sys.platform.startswith("linux"):
        yield
        return
    os.environ[key] = "vtkEGLRenderWindow" if off_screen else "vtkXOpenGLRenderWindow"
    try:
        yield
    finally:
        os.environ.pop(key, None)


class Scene:
    """A pyvista plotter with one mesh per panel, a fixed camera, updated frame by frame."""

    def __init__(self, cells: np.ndarray, n_vertices: int, panels: int, bounds: np.ndarray,
                 camera: Camera, style: RenderStyle, *, off_screen: bool = True):
        import pyvista as pv
        w, h = style.size
        with window_kind(off_screen):
            self.plotter = pv.Plotter(off_screen=off_screen, shape=(1, panels),
                                      window_size=(w, h), border=False)
        # No multisampling: on software GL it more than doubles the cost of a frame; the
        # edges are softened after the fact instead (morph.render.antialias).
        self.plotter.ren_win.SetMultiSamples(0)
        self.antialias = style.antialias
        self.plotter.set_background(style.background)
        # Faces (M, 3) make a surface; pairs (L, 2) are links between points (landmarks).
        self.points_only = cells.ndim == 2 and cells.shape[1] == 2
        faces = cells
        cells = np.c_[np.full(len(faces), faces.shape[1]), faces].ravel()
        self.smooth = style.smooth and not self.points_only
        self.normals = VertexNormals(faces, n_vertices) if self.smooth else None
        self.meshes = []
        position = camera.resolve(bounds, aspect=(w / panels) / h)
        label_size = self._label_size(style.labels[:panels], w / panels, h)
        self.bounds, self.floor = np.asarray(bounds, float), style.floor
        self.scale = style.color_scale
        self.transparent = style.transparent
        for i in range(panels):
            self.plotter.subplot(0, i)
            if self.points_only:
                mesh = self._add_landmarks(n_vertices, cells, style, w / panels)
            else:
                mesh = pv.PolyData(np.zeros((n_vertices, 3)), cells)
                colors = self._colors(mesh, style)
                if self.scale is not None:
                    colors["interpolate_before_map"] = True  # colours across faces, not RGB
                actor = self.plotter.add_mesh(mesh, smooth_shading=False,
                                              show_edges=style.edges, specular=0.3,
                                              specular_power=20, reset_camera=False, **colors)
                if style.smooth:
                    actor.prop.interpolation = "gouraud"
            if style.floor and not self.points_only:
                self._add_floor(bounds, camera.up)
            if i < len(style.labels):
                self._add_label(style.labels[i], w / panels, h, style.background, label_size)
            self._set_view(position)
            self.meshes.append(mesh)
        self.camera_position = position

    def _colors(self, mesh, style: RenderStyle) -> dict:
        """add_mesh's colour options: the style's colour, or (with a colour scale) the mesh's
        "values" through the scale's map and fixed range."""
        if self.scale is None:
            return {"color": style.color}
        mesh.point_data["values"] = np.zeros(mesh.n_points)
        return {"scalars": "values", "cmap": self.scale.cmap,
                "clim": (self.scale.lo, self.scale.hi), "show_scalar_bar": False}

    def _set_view(self, position) -> None:
        """Put the active panel's camera at ``position``, with near and far planes from the
        union bounds (VTK would otherwise keep the range it computed for the empty mesh and
        clip the frames)."""
        self.plotter.camera_position = position
        eye, focus = np.array(position[0]), np.array(position[1])
        dist = float(np.linalg.norm(eye - focus))
        bounds = self.bounds
        centre = (bounds[0] + bounds[1]) / 2
        radius = float(np.linalg.norm(bounds[1] - bounds[0])) / 2 + 1e-12
        if self.floor:
            radius *= 3  # the floor reaches beyond the frames
        # From the eye to the bounds' sphere, wherever the focal point is.
        gap = float(np.linalg.norm(eye - centre))
        self.plotter.camera.clipping_range = (max(gap - 1.5 * radius, 1e-3 * dist),
                                              gap + 1.5 * radius)

    def _add_floor(self, bounds: np.ndarray, up_axis: str) -> None:
        """A grey square under the frames' lowest point along the up axis, twice their
        extent across."""
        import pyvista as pv

        axis = "xyz".index(up_axis)
        up = np.array(UP_AXES[up_axis])
        centre = (bounds[0] + bounds[1]) / 2
        extent = float(np.max(np.delete(bounds[1] - bounds[0], axis)))
        centre[axis] = bounds[0][axis] - 1e-3 * extent
        plane = pv.Plane(center=centre, direction=up, i_size=2 * extent, j_size=2 * extent)
        self.plotter.add_mesh(plane, color="#d9d9d9", ambient=0.3, reset_camera=False)

    def _label_size(self, labels: Sequence[str], width: float, height: float) -> int:
        """One font size for every panel's title: the largest, up to TITLE_HEIGHT of the
        panel's height (6..48 points), at which each title's measured width fits its panel
        with margins; the same in every panel, so that two panels never differ."""
        from vtkmodules.vtkRenderingCore import vtkTextProperty, vtkTextRenderer

        size = int(max(6, min(48, round(height * TITLE_HEIGHT))))
        if not labels:
            return size
        measure, box, prop = vtkTextRenderer(), [0, 0, 0, 0], vtkTextProperty()
        dpi = self.plotter.ren_win.GetDPI()
        while size > 6:
            prop.SetFontSize(size)
            widths = []
            for text in labels:
                measure.GetBoundingBox(prop, text, box, dpi)
                widths.append(box[1] - box[0])
            if max(widths) <= 0.94 * width:
                break
            size -= 1
        return size

    def _add_label(self, text: str, width: float, height: float, background: str,
                   size: int) -> None:
        """A title at the top of the panel, at font ``size`` (:meth:`_label_size`); black on
        a light background, white on a dark one."""
        actor = self.plotter.add_text(text, position=(width / 2, height), font_size=size,
                                      color=label_color(background))
        prop = actor.GetTextProperty()
        prop.SetJustificationToCentered()
        prop.SetVerticalJustificationToTop()
        prop.SetFontSize(size)
        actor.SetPosition(width / 2, height - max(2.0, 0.3 * size))

    def _add_landmarks(self, n: int, cells: np.ndarray, style: RenderStyle, width: float):
        """Points as shaded spheres and links as lines, sized with the panel."""
        import pyvista as pv

        mesh = pv.PolyData(np.zeros((n, 3)), lines=cells if len(cells) else None)
        if len(cells):
            lines = self.plotter.add_mesh(mesh, color="#555555",
                                          line_width=max(1.0, width / 320), reset_camera=False)
            lines.mapper.scalar_visibility = False  # grey, whatever the points' values
        self.plotter.add_mesh(mesh, style="points", render_points_as_spheres=True,
                              point_size=max(5.0, width / 45), reset_camera=False,
                              **self._colors(mesh, style))
        return mesh

    def update(self, points: Sequence[np.ndarray], values: Sequence[np.ndarray] | None = None,
               view: Sequence | None = None) -> None:
        """Show these points (one (N, 3) array per panel), coloured by ``values`` (one (N,)
        array per panel, with a colour scale), seen from ``view`` (a camera position for every
        panel; default: the steady one), and render."""
        for i, (mesh, x) in enumerate(zip(self.meshes, points, strict=True)):
            mesh.points = x
            if self.smooth:
                mesh.point_data["Normals"] = self.normals(x)
                mesh.point_data.active_normals_name = "Normals"
            if self.scale is not None and values is not None:
                mesh.point_data["values"] = np.asarray(values[i], float)
            if view is not None:
                self.plotter.subplot(0, i)
                self._set_view([tuple(map(float, p)) for p in view])
        self.plotter.render()

    def render(self, points: Sequence[np.ndarray], values: Sequence[np.ndarray] | None = None,
               view: Sequence | None = None) -> np.ndarray:
        """The picture of these points (see :meth:`update`): RGB uint8, or RGBA with a
        transparent background."""
        self.update(points, values, view)
        img = self.plotter.screenshot(return_img=True,
                                      transparent_background=self.transparent)
        return smooth_edges(img) if self.antialias else img

    def cameras(self) -> list:
        out = []
        for i in range(len(self.meshes)):
            self.plotter.subplot(0, i)
            out.append(tuple(map(tuple, self.plotter.camera_position)))
        return out

    def close(self) -> None:
        self.plotter.close()
