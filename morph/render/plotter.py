"""The offscreen plotter: one pyvista mesh per panel, a fixed camera, updated frame by frame."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..mesh import VertexNormals

if TYPE_CHECKING:
    from .scene import Camera, RenderStyle

# Without a display VTK would first try X and warn; go straight to EGL (Mesa, on the CPU).
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

__all__ = ["Scene"]


class Scene:
    """A pyvista plotter with one mesh per panel, a fixed camera, updated frame by frame."""

    def __init__(self, faces: np.ndarray, n_vertices: int, panels: int, bounds: np.ndarray,
                 camera: Camera, style: RenderStyle):
        import pyvista as pv
        w, h = style.size
        self.faces = faces
        self.plotter = pv.Plotter(off_screen=True, shape=(1, panels), window_size=(w, h),
                                  border=False)
        self.plotter.set_background(style.background)
        # Faces (M, 3) make a surface; pairs (L, 2) are links between points (landmarks).
        self.points_only = faces.ndim == 2 and faces.shape[1] == 2
        cells = np.c_[np.full(len(faces), faces.shape[1]), faces].ravel()
        self.smooth = style.smooth and not self.points_only
        self.normals = VertexNormals(faces, n_vertices) if self.smooth else None
        self.meshes = []
        position = camera.resolve(bounds, aspect=(w / panels) / h)
        for i in range(panels):
            self.plotter.subplot(0, i)
            if self.points_only:
                mesh = self._add_landmarks(n_vertices, cells, style, w / panels)
            else:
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

    def _add_landmarks(self, n: int, cells: np.ndarray, style: RenderStyle, width: float):
        """Points as shaded spheres and links as lines, sized with the panel."""
        import pyvista as pv

        mesh = pv.PolyData(np.zeros((n, 3)), lines=cells if len(cells) else None)
        if len(cells):
            self.plotter.add_mesh(mesh, color="#555555", line_width=max(1.0, width / 320),
                                  reset_camera=False)
        self.plotter.add_mesh(mesh, color=style.color, style="points",
                              render_points_as_spheres=True, point_size=max(5.0, width / 45),
                              reset_camera=False)
        return mesh

    def render(self, points: Sequence[np.ndarray]) -> np.ndarray:
        for mesh, x in zip(self.meshes, points, strict=True):
            mesh.points = x
            if self.smooth:
                mesh.point_data["Normals"] = self.normals(x)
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
