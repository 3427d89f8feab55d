"""Rendering: the scene and camera (:mod:`.scene`), the streaming writers (:mod:`.writers`) and
the plots of a shape set (:mod:`.plots`)."""

from .framing import fit_view, view_axes
from .plots import (
    FIGURE_SUFFIXES,
    PLOT_KINDS,
    classical_mds,
    plot_distances,
    plot_mds,
    plot_modes,
    plot_pca,
    plot_scree,
    save_figure,
)
from .scene import (
    UP_AXES,
    Camera,
    RenderInfo,
    frame_bounds,
    render_frames,
    render_landmarks,
    render_morph,
    render_still,
)
from .style import RenderStyle, check_color
from .writers import GifWriter, Mp4Writer, PngWriter, open_writer, output_kind

__all__ = ["UP_AXES", "Camera", "RenderStyle", "RenderInfo", "render_frames", "render_morph",
           "render_still", "frame_bounds", "check_color", "output_kind", "open_writer",
           "GifWriter", "Mp4Writer", "PngWriter", "render_landmarks", "plot_distances",
           "plot_mds", "plot_pca", "plot_scree", "plot_modes", "save_figure", "classical_mds",
           "PLOT_KINDS", "FIGURE_SUFFIXES", "fit_view", "view_axes"]
