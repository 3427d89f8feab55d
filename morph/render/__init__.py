"""Rendering: the scene and camera (:mod:`.scene`) and the streaming writers (:mod:`.writers`)."""

from .scene import (
    UP_AXES,
    Camera,
    RenderInfo,
    RenderStyle,
    check_color,
    frame_bounds,
    render_frames,
    render_morph,
    render_still,
)
from .writers import GifWriter, Mp4Writer, PngWriter, open_writer, output_kind

__all__ = ["UP_AXES", "Camera", "RenderStyle", "RenderInfo", "render_frames", "render_morph",
           "render_still", "frame_bounds", "check_color", "output_kind", "open_writer",
           "GifWriter", "Mp4Writer", "PngWriter"]
