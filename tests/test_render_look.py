"""Pictures people want to look at (issue 14), checked by pixels: the morph fills the frame and
is never clipped, labels contrast with any background and fit, silhouettes are anti-aliased."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest
from conftest import BUNDLED_SETS, bundled_paths, pose_paths

from morph import MeshMorph, VertexBlend
from morph.render import RenderStyle, render_morph
from morph.render.antialias import smooth_edges
from morph.render.plotter import label_color


def _frames(folder):
    return np.stack([iio.imread(p)[..., :3] for p in sorted(folder.glob("frame-*.png"))])


def _ink(frames: np.ndarray, background=(255, 255, 255)) -> np.ndarray:
    return np.any(np.abs(frames.astype(int) - background) > 8, axis=-1)


def _check_span(frames: np.ndarray) -> float:
    ink = _ink(frames)
    assert not ink[:, 0].any() and not ink[:, -1].any(), "clipped at the top or bottom"
    assert not ink[:, :, 0].any() and not ink[:, :, -1].any(), "clipped at a side"
    union = ink.any(axis=0)
    rows, cols = np.flatnonzero(union.any(axis=1)), np.flatnonzero(union.any(axis=0))
    h, w = union.shape
    return max((rows[-1] - rows[0] + 1) / h, (cols[-1] - cols[0] + 1) / w)


@pytest.mark.parametrize("name", [*BUNDLED_SETS, "limb"])
@pytest.mark.parametrize(("azimuth", "elevation"), [(30, 25), (90, 0), (0, 80)])
def test_bundled_morphs_fill_the_frame_and_are_never_clipped(tmp_path, name, azimuth,
                                                             elevation):
    from morph.render import Camera

    m = MeshMorph.from_files(bundled_paths(name) if name != "limb" else
                             sorted((bundled_paths("tube")[0].parents[1] / "limb")
                                    .glob("limb-*.ply")))
    render_morph(m, tmp_path / "f", n_frames=8, quiet=True, style=RenderStyle(size=(160, 120)),
                 camera=Camera(azimuth=azimuth, elevation=elevation))
    assert _check_span(_frames(tmp_path / "f")) >= 0.75


@pytest.mark.parametrize("name", ["cow", "wolf", "cheburashka"])
def test_pose_sets_fill_the_frame(tmp_path, name):
    m = MeshMorph.from_files(pose_paths(name)[:3])
    render_morph(m, tmp_path / "f", n_frames=6, quiet=True, style=RenderStyle(size=(160, 120)))
    assert _check_span(_frames(tmp_path / "f")) >= 0.75


def test_side_by_side_panels_fill_and_zoom_is_relative(tmp_path):
    from morph.render import Camera

    m = MeshMorph.from_files(bundled_paths("starfish"))
    blend = VertexBlend.from_files(bundled_paths("starfish"))
    render_morph(m, tmp_path / "a", n_frames=6, compare=blend, quiet=True,
                 style=RenderStyle(size=(320, 120), labels=("", "")))
    frames = _frames(tmp_path / "a")
    for half in (frames[:, :, :160], frames[:, :, 160:]):
        assert not _ink(half)[:, :, [0, -1]].any()
    assert _check_span(frames[:, :, :160]) >= 0.75
    render_morph(m, tmp_path / "z", n_frames=6, quiet=True, style=RenderStyle(size=(160, 120)),
                 camera=Camera(zoom=0.5))
    assert 0.3 < _check_span(_frames(tmp_path / "z")) < 0.6  # half as large


@pytest.mark.parametrize("background", ["white", "#f0e8d0", "black", "#202840"])
def test_labels_contrast_and_fit_at_320x240(tmp_path, background):
    m = MeshMorph.from_files(bundled_paths("tube"))
    blend = VertexBlend.from_files(bundled_paths("tube"))
    style = RenderStyle(size=(320, 240), background=background)
    render_morph(m, tmp_path / "f", n_frames=1, compare=blend, quiet=True, style=style)
    img = _frames(tmp_path / "f")[0].astype(int)
    bg = img[-1, -1]
    band = img[:24]  # the title band
    lum = band @ [0.299, 0.587, 0.114]
    lum_bg = bg @ [0.299, 0.587, 0.114]
    assert np.abs(lum - lum_bg).max() > 120, "the label does not stand out"
    dark_text = label_color(background) == "black"
    assert (lum < lum_bg - 60).any() if dark_text else (lum > lum_bg + 60).any()
    for panel in (band[:, :160], band[:, 160:]):  # each label inside its own panel
        ink = np.any(np.abs(panel - bg) > 30, axis=-1)
        cols = np.flatnonzero(ink.any(axis=0))
        assert cols.size and cols[0] > 1 and cols[-1] < 158


def test_label_colour_follows_luminance():
    assert label_color("white") == "black" and label_color("black") == "white"
    assert label_color("#ffd700") == "black" and label_color("#003366") == "white"
    assert label_color("#777777") == "black" and label_color("#444444") == "white"


def test_silhouettes_are_anti_aliased(tmp_path):
    """Intermediate colours along the silhouette with anti-aliasing; nearly none without."""
    m = MeshMorph.from_files(bundled_paths("starfish"))
    shares = {}
    for aa in (False, True):
        render_morph(m, tmp_path / str(aa), n_frames=1, quiet=True,
                     style=RenderStyle(size=(320, 240), antialias=aa, smooth=False))
        img = _frames(tmp_path / str(aa))[0].astype(int)
        ink = _ink(img[None])[0]
        boundary = ink & ~(np.roll(ink, 1, 0) & np.roll(ink, -1, 0) & np.roll(ink, 1, 1)
                           & np.roll(ink, -1, 1))
        lum = img @ [0.299, 0.587, 0.114]
        inside = np.median(lum[ink & ~boundary])
        between = (lum > inside + 25) & (lum < 240)
        shares[aa] = (boundary & between).sum() / boundary.sum()
    assert shares[True] > 0.4 and shares[False] < 0.2, shares


def test_smooth_edges_leaves_flat_regions_alone():
    img = np.full((20, 30, 3), 200, np.uint8)
    img[5:15, 8:20] = 40
    out = smooth_edges(img)
    assert np.array_equal(out[:3], img[:3]) and np.array_equal(out[8:12, 11:17], img[8:12, 11:17])
    assert 40 < out[10, 8, 0] < 200  # the edge is softened
