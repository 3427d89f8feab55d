"""The examples of the 2014 slides, reproduced with this code and drawn with pyvista.

``write_figures(folder)`` writes:

- ``r2.png``: a C1 interpolating curve in R^2 with its control points and control polygon;
- ``sphere.png``: "optimal", "alpha" and "geodesic" on S^2 (the comparison figure), drawn on the
  sphere, with each method's acceleration energy in the legend;
- ``so3.gif``: a rigid body turning along the C1 SO(3) curve, with the data attitudes as ghosts;
- ``shapes.png``: a morph between planar shapes in Kendall's shape space, as a film strip.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import render  # noqa: F401 - sets the EGL window before pyvista is imported
from ..curves import acceleration_energy, interpolate
from ..output import OutputFolder
from .data import paper_examples

__all__ = ["write_figures"]

COLORS = {"optimal": "#d62728", "alpha": "#1f77b4", "geodesic": "#7f7f7f"}


def _polyline(points: np.ndarray):
    import pyvista as pv

    pts = np.asarray(points, dtype=float)
    if pts.shape[1] == 2:
        pts = np.c_[pts, np.zeros(len(pts))]
    return pv.lines_from_points(pts)


def _plotter(size=(800, 600)):
    import pyvista as pv

    from ..render.plotter import window_kind

    with window_kind(off_screen=True):  # EGL: no display needed, and no warning about one
        pl = pv.Plotter(off_screen=True, window_size=size)
    pl.set_background("white")
    return pl


def figure_r2(path: Path) -> Path:
    m, p = paper_examples()["R2"]
    curve = interpolate(m, p)
    pl = _plotter()
    pl.add_mesh(_polyline(curve(np.linspace(0, len(p) - 1, 400))), color=COLORS["optimal"],
                line_width=4, label="C1 curve (optimal)")
    ctrl = np.concatenate([s for s in curve.segments])
    pl.add_mesh(_polyline(ctrl), color="#999999", line_width=1, label="control polygon")
    inner = np.concatenate([s[1:-1] for s in curve.segments])
    pl.add_points(np.c_[inner, np.zeros(len(inner))], color="#1f77b4", point_size=12,
                  render_points_as_spheres=True, label="control points")
    pl.add_points(np.c_[p, np.zeros(len(p))], color="black", point_size=16,
                  render_points_as_spheres=True, label="data")
    pl.add_legend(bcolor="white", face="circle", size=(0.3, 0.2), loc="upper left")
    pl.view_xy()
    pl.enable_parallel_projection()
    pl.camera.zoom(0.9)
    pl.screenshot(path)
    pl.close()
    return path


def figure_sphere(path: Path) -> Path:
    import pyvista as pv

    m, p = paper_examples()["S2"]
    pl = _plotter((800, 800))
    pl.add_mesh(pv.Sphere(radius=0.995, theta_resolution=90, phi_resolution=90), color="#f2efe6",
                smooth_shading=True, specular=0.2)
    ts = np.linspace(0, len(p) - 1, 600)
    for method in ("geodesic", "alpha", "optimal"):
        curve = interpolate(m, p, method=method)
        e = acceleration_energy(curve)
        pl.add_mesh(_polyline(curve(ts) * 1.004).tube(radius=0.012), color=COLORS[method],
                    smooth_shading=True, label=f"{method}: energy {e:.1f}")
        if method == "optimal":
            inner = np.concatenate([s[1:-1] for s in curve.segments])
            pl.add_points(inner * 1.004, color=COLORS[method], point_size=10,
                          render_points_as_spheres=True)
    pl.add_points(p * 1.004, color="black", point_size=18, render_points_as_spheres=True,
                  label="data")
    pl.add_legend(bcolor="white", face="circle", size=(0.4, 0.18), loc="lower left")
    pl.camera_position = [(-2.6, -3.2, 1.4), (0, 0, 0), (0, 0, 1)]
    pl.screenshot(path)
    pl.close()
    return path


def figure_so3(path: Path, n_frames: int = 40) -> Path:
    import pyvista as pv

    from ..render import GifWriter

    m, rots = paper_examples()["SO3"]
    curve = interpolate(m, rots)
    body = pv.Box(bounds=(-1, 1, -0.5, 0.5, -0.15, 0.15)).triangulate()
    nose = pv.Cone(center=(1.25, 0, 0), direction=(1, 0, 0), height=0.5, radius=0.25).triangulate()
    base_body, base_nose = np.array(body.points), np.array(nose.points)
    pl = _plotter((320, 320))
    for r in rots:  # the data attitudes, as ghosts
        ghost = body.copy()
        ghost.points = base_body @ r.T
        pl.add_mesh(ghost, color="#bbbbbb", opacity=0.15)
    b_actor, n_actor = body.copy(), nose.copy()
    pl.add_mesh(b_actor, color="#d8a47f", smooth_shading=False)
    pl.add_mesh(n_actor, color="#d62728")
    pl.camera_position = [(4.5, -4.5, 3.5), (0, 0, 0), (0, 0, 1)]
    writer = GifWriter(path, fps=20)
    try:
        for t in np.linspace(0, len(rots) - 1, n_frames):
            r = curve(t)
            b_actor.points = base_body @ r.T
            n_actor.points = base_nose @ r.T
            pl.render()
            writer.append(pl.screenshot(return_img=True))
        writer.commit()
    except BaseException:
        writer.discard()
        raise
    finally:
        pl.close()
    return path


def figure_shapes(path: Path, n_between: int = 2) -> Path:
    m, shapes = paper_examples()["shapes"]
    curve = interpolate(m, shapes)
    ts = np.linspace(0, len(shapes) - 1, (len(shapes) - 1) * (n_between + 1) + 1)
    z = curve(ts)
    # Turn every frame onto the previous one, so the strip shows shape, not rotation.
    for i in range(1, len(z)):
        z[i] = m.align(z[i], z[i - 1])
    size = (1400, 240)
    pl = _plotter(size)
    step = 1.3 * np.ptp(z[..., 0], axis=1).max()
    for i, (t, zi) in enumerate(zip(ts, z, strict=True)):
        is_data = abs(t - round(t)) < 1e-9
        loop = np.vstack([zi, zi[:1]]) + [i * step, 0]
        pl.add_mesh(_polyline(loop), color="black" if is_data else COLORS["optimal"],
                    line_width=5 if is_data else 3)
    pl.view_xy()
    pl.enable_parallel_projection()
    pl.reset_camera()
    width = step * len(z)
    pl.camera.focal_point = (step * (len(z) - 1) / 2, 0, 0)
    pl.camera.position = (step * (len(z) - 1) / 2, 0, 10)
    pl.camera.parallel_scale = width / (size[0] / size[1]) / 2
    pl.screenshot(path)
    pl.close()
    return path


#: The file names `write_figures` writes (and the only ones it may replace in its folder).
FIGURE_PATTERN = r"(r2|sphere|shapes)\.png|so3\.gif"


def write_figures(folder: str | Path, *, force: bool = False) -> list[Path]:
    """Write all figures into folder (created if needed, see :class:`morph.output.OutputFolder`
    for what is refused); return their paths."""
    out = OutputFolder(folder, kind="figures", pattern=FIGURE_PATTERN, force=force)
    with out:
        figure_r2(out.path("r2.png"))
        figure_sphere(out.path("sphere.png"))
        figure_so3(out.path("so3.gif"))
        figure_shapes(out.path("shapes.png"))
    return [Path(folder) / name for name in out.names]
