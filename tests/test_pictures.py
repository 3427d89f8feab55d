"""Pictures that show why (issue 25): colours by value, the following camera, transparency.

Values against closed forms; pictures by their pixels, as a user would look at them."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from morph import MeshMorph, VertexBlend
from morph.cli import main
from morph.io.examples import example_keyframes, example_landmarks
from morph.render import Camera, RenderStyle, render_morph
from morph.render.color_fields import COLOR_BAR_BAND, ColorScale, VertexField
from morph.render.framing import (
    MARGIN,
    TITLE_BAND,
    fit_view,
    follow_views,
    frame_supports,
    view_directions,
)

TRIANGLE = np.array([[1.0, 0, 0], [-0.5, np.sqrt(3) / 2, 0], [-0.5, -np.sqrt(3) / 2, 0]])
ONE_FACE = np.array([[0, 1, 2]])


def _turned(x: np.ndarray, degrees: float) -> np.ndarray:
    a = np.deg2rad(degrees)
    r = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    return x @ r.T


# -- the fields, against closed forms ----------------------------------------------------------
def test_strain_of_a_blended_quarter_turn_is_cos_45_minus_1():
    """The linear blend of a triangle and its quarter turn is, half-way, the triangle shrunk
    by cos 45° (and turned by 45°): every edge at -29.29%; 0 at the keyframes."""
    keys = np.stack([TRIANGLE, _turned(TRIANGLE, 90)])
    blend = VertexBlend(keys, ONE_FACE, method="linear")
    ts = np.array([0.0, 0.5, 1.0])
    field = VertexField("strain", keys, ONE_FACE, blend.times, False, 24.0, 1)
    v = field.strain(ts, blend.frames(ts))
    np.testing.assert_allclose(v[1], 100 * (np.cos(np.pi / 4) - 1), atol=1e-9)
    np.testing.assert_allclose(v[[0, 2]], 0.0, atol=1e-9)
    # The Kendall morph turns it rigidly: no strain anywhere.
    kendall = MeshMorph(keys, ONE_FACE, weights="uniform")
    np.testing.assert_allclose(field.strain(ts, kendall.frames(ts)), 0.0, atol=1e-7)


def test_strain_is_against_the_keyframes_own_lengths_blended_in_time():
    """A keyframe twice the size of the other: growing edges are what the keyframes do, not
    strain (their lengths blended linearly in time are the reference)."""
    keys = np.stack([TRIANGLE, 2 * TRIANGLE, 3 * TRIANGLE])
    blend = VertexBlend(keys, ONE_FACE, method="linear", times=[0, 1, 3])
    ts = np.linspace(0, 3, 13)
    field = VertexField("strain", keys, ONE_FACE, blend.times, False, 24.0, 1)
    np.testing.assert_allclose(field.strain(ts, blend.frames(ts)), 0.0, atol=1e-9)


def test_strain_at_a_vertex_is_its_edge_of_largest_change_with_its_sign():
    keys = np.stack([TRIANGLE, TRIANGLE])
    field = VertexField("strain", keys, ONE_FACE, np.array([0.0, 1.0]), False, 24.0, 1)
    x = TRIANGLE.copy()
    # Edge 0-1 stretched by 10% (vertex 1 moved away from 0 along the edge), then vertex 2
    # pulled in along 0-2 so that edge 0-2 is 20% shorter.
    x[1] = x[0] + 1.1 * (TRIANGLE[1] - TRIANGLE[0])
    x[2] = x[0] + 0.8 * (TRIANGLE[2] - TRIANGLE[0])
    lengths = {e: np.linalg.norm(x[e[0]] - x[e[1]]) / np.linalg.norm(TRIANGLE[e[0]] -
                                                                     TRIANGLE[e[1]]) - 1
               for e in ((0, 1), (0, 2), (1, 2))}
    v = field.strain(np.array([0.5]), x[None])[0] / 100
    expect = []
    for i in range(3):
        around = [r for e, r in lengths.items() if i in e]
        expect.append(max(around, key=abs))
    np.testing.assert_allclose(v, expect, atol=1e-12)
    assert v[0] == pytest.approx(-0.2)


def test_speed_of_a_translation_is_its_velocity_per_second():
    """A triangle moved by 3 along x over one keyframe interval, 11 frames at 24 fps: every
    vertex moves 0.3 a frame, 7.2 a second, at every frame (the ends one-sided)."""
    keys = np.stack([TRIANGLE, TRIANGLE + [3.0, 0, 0]])
    blend = VertexBlend(keys, ONE_FACE, method="linear")
    ts = blend.sample_times(11)
    field = VertexField("speed", keys, ONE_FACE, blend.times, False, 24.0, 1)
    stack = blend.frames(ts)
    (v,) = field.values(ts, np.arange(11), lambda i: [stack[i]], 11)
    lo, hi = keys.min(axis=(0, 1)), keys.max(axis=(0, 1))
    np.testing.assert_allclose(v, 100 * 7.2 / np.linalg.norm(hi - lo), rtol=1e-6)
    # In chunks, with the halo from the neighbours: the same.
    parts = [field.values(ts, np.arange(a, min(a + 4, 11)), lambda i: [stack[i]], 11)[0]
             for a in range(0, 11, 4)]
    np.testing.assert_allclose(np.concatenate(parts), v, rtol=1e-6)


def test_speed_of_a_loop_wraps_around():
    """Closed: there and back; the first frame's neighbours are the last and the second, which
    coincide at the turn, so its central difference is 0."""
    keys = np.stack([TRIANGLE, TRIANGLE + [3.0, 0, 0]])
    blend = VertexBlend(keys, ONE_FACE, method="linear", closed=True)
    ts = blend.sample_times(10)
    stack = blend.frames(ts)
    field = VertexField("speed", keys, ONE_FACE, blend.times, True, 10.0, 1)
    (v,) = field.values(ts, np.arange(10), lambda i: [stack[i]], 10)
    np.testing.assert_allclose(v[0], 0.0, atol=1e-9)
    assert np.all(v[1:4] > 0)


def test_distance_is_between_the_panels_and_needs_two():
    keys = np.stack([TRIANGLE, _turned(TRIANGLE, 90)])
    a = VertexBlend(keys, ONE_FACE, method="linear")
    b = MeshMorph(keys, ONE_FACE, weights="uniform")
    ts = a.sample_times(5)
    xa, xb = a.frames(ts), b.frames(ts)
    field = VertexField("distance", keys, ONE_FACE, a.times, False, 24.0, 2)
    va, vb = field.values(ts, np.arange(5), lambda i: [xa[i], xb[i]], 5)
    diag = np.linalg.norm(keys.max(axis=(0, 1)) - keys.min(axis=(0, 1)))
    np.testing.assert_allclose(va, 100 * np.linalg.norm(xa - xb, axis=-1) / diag, rtol=1e-6)
    np.testing.assert_array_equal(va, vb)
    with pytest.raises(ValueError, match="comparison"):
        VertexField("distance", keys, ONE_FACE, a.times, False, 24.0, 1)


def test_scale_range_and_colours():
    field = VertexField("strain", np.stack([TRIANGLE] * 2), ONE_FACE, np.array([0.0, 1]),
                        False, 24.0, 1)
    seen = np.r_[np.linspace(-10, 5, 999), 1e6]  # one wild value does not set the range
    scale = field.scale(seen)
    assert scale.lo == -scale.hi and 9 < scale.hi < 10.1 and scale.cmap == "coolwarm"
    still = VertexField("speed", np.stack([TRIANGLE] * 2), ONE_FACE, np.array([0.0, 1]),
                        False, 24.0, 1).scale(np.zeros(10))
    assert (still.lo, still.hi, still.cmap) == (0.0, 1.0, "viridis")
    noise = field.scale(np.array([3e-11, -2e-11]))  # frames on the keyframes: rounding only
    assert noise.hi == 1e-6 and np.all(noise.rgb([3e-11]) == noise.rgb([0.0]))
    s = ColorScale("viridis", 0.0, 2.0)
    import matplotlib

    np.testing.assert_array_equal(s.rgb([0.0, 5.0]),
                                  (np.array(matplotlib.colormaps["viridis"]([0.0, 1.0]))[:, :3]
                                   * 255 + 0.5).astype(np.uint8))
    with pytest.raises(ValueError, match="not a matplotlib colour map"):
        ColorScale("no-such-map", 0, 1)


# -- colours on the pictures ----------------------------------------------------------------------
def _bent_tube(n_around: int = 24, n_along: int = 40, bend_degrees: float = 90.0):
    """A tube along y (length 4, radius 0.3) and the same tube bent about z towards +x."""
    a = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    s = np.linspace(0, 4, n_along)
    ring = np.c_[0.3 * np.cos(a), np.zeros(n_around), 0.3 * np.sin(a)]
    straight = np.concatenate([ring + [0, y, 0] for y in s])
    radius = 4 / np.deg2rad(bend_degrees)
    theta = straight[:, 1] / radius
    # Bent towards +x about the centre (radius, 0): the +x side is the inside of the bend.
    rr = radius - straight[:, 0]
    bent = np.c_[radius - rr * np.cos(theta), rr * np.sin(theta), straight[:, 2]]
    faces = []
    for i in range(n_along - 1):
        for j in range(n_around):
            p, q = i * n_around + j, i * n_around + (j + 1) % n_around
            faces += [[p, q, q + n_around], [p, q + n_around, p + n_around]]
    return np.stack([straight, bent]), np.array(faces)


def test_strain_colours_show_where_a_blended_bend_is_compressed(tmp_path):
    """Half-way through the linear blend of a straight and a bent tube the blend shortens the
    tube towards its free end (each point moves along the chord): the base keeps its lengths
    and is drawn in the map's neutral middle, the far half is compressed by up to ~28% and
    drawn blue (coolwarm); the keyframes are neutral throughout, and the colour bar under the
    picture carries the scale's colours exactly."""
    keys, faces = _bent_tube()
    blend = VertexBlend(keys, faces, method="linear")
    out = tmp_path / "frames"
    info = render_morph(blend, out, n_frames=3, color_by="strain", framing="steady",
                        camera=Camera(azimuth=0, elevation=0, up="y"),
                        style=RenderStyle(size=(240, 240), smooth=False), quiet=True)
    scale = info.color_scale
    assert scale is not None and scale.lo == -scale.hi
    field = VertexField("strain", keys, faces, blend.times, False, 24.0, 1)
    mid = field.strain(np.array([0.5]), blend.frames([0.5]))[0]
    along = keys[0][:, 1]
    assert np.abs(mid[along < 0.3]).max() < 3 and mid[along > 3].mean() < -20

    pics = [iio.imread(p)[..., :3].astype(int) for p in sorted(out.glob("frame-*.png"))]
    band = int(np.ceil(COLOR_BAR_BAND * 240))
    for k, img in enumerate(pics):
        body = img[: 240 - band]
        mesh = np.abs(body - 255).sum(axis=-1) > 30
        blue = body[..., 2] - body[..., 0]
        rows = np.flatnonzero(mesh.sum(axis=1) > 4)
        low, high = rows[-len(rows) // 5 :], rows[: len(rows) // 5]  # the base is at the bottom
        base, tip = (np.mean(blue[r][mesh[r]]) for r in (low, high))
        if k in (0, 2):  # keyframes: no strain, the map's neutral middle
            assert np.abs(blue[mesh]).mean() < 12
        else:
            assert abs(base) < 15 and tip > base + 40, (base, tip)
        bar = img[240 - band :].reshape(-1, 3)
        for value in (scale.lo, scale.hi):
            assert (bar == scale.rgb(value)).all(axis=-1).any()


def test_comparison_panels_share_one_scale_and_one_camera(tmp_path):
    keys, faces = _bent_tube(12, 16)
    blend = VertexBlend(keys, faces, method="linear")
    kendall = MeshMorph(keys, faces)
    info = render_morph(kendall, tmp_path / "c.gif", n_frames=6, compare=blend,
                        color_by="distance", style=RenderStyle(size=(240, 120)), quiet=True)
    assert info.cameras[0] == info.cameras[1] and len(info.views) == 6
    ts = kendall.sample_times(6)
    gap = np.linalg.norm(kendall.frames(ts) - blend.frames(ts), axis=-1)
    diag = np.linalg.norm(keys.max(axis=(0, 1)) - keys.min(axis=(0, 1)))
    assert info.color_scale.lo == 0 and 0 < info.color_scale.hi <= 100 * gap.max() / diag


def test_colours_and_follow_are_the_same_with_two_workers(tmp_path):
    m = MeshMorph.from_files(example_keyframes("tube"))
    style = RenderStyle(size=(160, 120))
    one = render_morph(m, tmp_path / "one", n_frames=10, color_by="speed", style=style,
                       quiet=True)
    two = render_morph(m, tmp_path / "two", n_frames=10, color_by="speed", style=style,
                       quiet=True, jobs=2)
    assert one.views == two.views and one.color_scale == two.color_scale
    for a, b in zip(sorted((tmp_path / "one").glob("*.png")),
                    sorted((tmp_path / "two").glob("*.png")), strict=True):
        np.testing.assert_array_equal(iio.imread(a), iio.imread(b))


# -- the following camera ---------------------------------------------------------------------
def _inside(support: np.ndarray, axes: np.ndarray, position) -> float:
    """The largest violation of the fit conditions (<= 0: every point inside, with margins)."""
    eye, centre = np.array(position[0]), np.array(position[1])
    dist = float(np.linalg.norm(eye - centre))
    return float(np.max(support[12:] - axes[12:] @ centre - dist))


def test_follow_never_clips_and_smooths_jitter():
    rng = np.random.default_rng(3)
    cloud = rng.normal(size=(200, 3)) * [1.0, 0.3, 0.2]
    t = np.linspace(0, 1, 60)
    frames = np.stack([_turned(cloud * (1 + 0.5 * np.sin(3 * s)), 90 * s) + [2 * s, 0, 0]
                       for s in t])
    frames += rng.normal(scale=0.05, size=frames.shape)  # jitter, frame to frame
    camera, aspect = Camera(), 4 / 3
    axes = view_directions(camera, aspect)
    supports = frame_supports(frames, axes)
    for closed in (False, True):
        views = follow_views(supports, camera, aspect, radius=4, closed=closed)
        assert max(_inside(s, axes, v) for s, v in zip(supports, views, strict=True)) < 1e-9
        own = follow_views(supports, camera, aspect, radius=0, closed=closed)
        path, raw = (np.array([v[1] for v in vs]) for vs in (views, own))
        assert np.abs(np.diff(path, 2, axis=0)).max() < 0.5 * np.abs(np.diff(raw, 2, axis=0)).max()
    # Radius 0 is each frame's own fit.
    for i in (0, 17, 59):
        fitted, _ = fit_view(frames[i], camera, aspect)
        np.testing.assert_allclose(np.array(own[i]), np.array(fitted.position), atol=1e-9)


def test_the_fit_is_tight_on_both_sides():
    """The focal point balances opposite conditions: the nearest-to-the-edge points on two
    opposite sides are at the margins (a subject deep along the view included)."""
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(500, 3)) * [0.2, 1.0, 3.0]
    camera, aspect = Camera(azimuth=20, elevation=10), 1.5
    axes = view_directions(camera, aspect)
    fitted, _ = fit_view(pts, camera, aspect)
    eye, centre = np.array(fitted.position[0]), np.array(fitted.position[1])
    dist = np.linalg.norm(eye - centre)
    slack = dist - (pts @ axes[12:].T).max(axis=0) + axes[12:] @ centre  # >= 0, per side
    assert slack.min() == pytest.approx(0, abs=1e-9)
    pairs = sorted([slack[0] + slack[1], slack[2] + slack[3]])
    assert pairs[0] == pytest.approx(0, abs=1e-9)  # the limiting pair: both sides tight


def _fills(folder, panels: int, titled: bool):
    fills, clipped = [], False
    for png in sorted(folder.glob("frame-*.png")):
        img = iio.imread(png)[..., :3].astype(int)
        h, w = img.shape[:2]
        subject = np.abs(img - img[-1, -1]).sum(axis=-1) > 12
        top = int(np.ceil(TITLE_BAND * h)) if titled else 0
        subject[:top] = False
        pw, best = w // panels, 0.0
        for p in range(panels):
            part = subject[:, p * pw : (p + 1) * pw]
            rows, cols = np.flatnonzero(part.any(axis=1)), np.flatnonzero(part.any(axis=0))
            assert len(rows), png
            clipped |= bool(rows[-1] == h - 1 or cols[0] == 0 or cols[-1] == pw - 1
                            or (top == 0 and rows[0] == 0))
            best = max(best, (rows[-1] - rows[0] + 1) / h, (cols[-1] - cols[0] + 1) / pw)
        fills.append(best)
    return np.array(fills), clipped


@pytest.mark.slow
@pytest.mark.parametrize("case", ["tube", "starfish", "limb", "fish"])
def test_follow_fills_most_of_the_picture_on_every_bundled_frame(tmp_path, case):
    """The default camera on the bundled sets as the README renders them: every frame inside
    its panels and filling at least 60% of the height or width (the steady camera: 27-74%,
    benchmarks/RESULTS.md)."""
    args = {"tube": (["tube"], 1), "starfish": (["starfish", "--closed", "--compare", "linear",
                                                 "--elevation", "35"], 2),
            "limb": (["limb", "--space", "deformation", "--compare", "kendall"], 2),
            "fish": (["fish", "--links", str(example_landmarks("fish")[1]), "--closed",
                      "--compare", "linear"], 2)}[case]
    out = tmp_path / "frames"
    size = "200x150" if args[1] == 1 else "400x200"
    assert main(["animate", *args[0], "-o", str(out), "--frames", "32", "--size", size,
                 "--quiet"]) == 0
    fills, clipped = _fills(out, args[1], args[1] > 1)
    assert not clipped
    assert fills.min() >= 0.6, fills.round(2)
    assert MARGIN > 0


# -- transparency and the command line ---------------------------------------------------------
def test_transparent_png_still_and_frames(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["still", "tube", "-o", "s.png", "--transparent", "--size", "160x120"]) == 0
    img = iio.imread("s.png")
    assert img.shape == (120, 160, 4)
    assert img[0, 0, 3] == 0 and img[60, 80, 3] == 255
    assert main(["animate", "tube", "-o", "f", "--frames", "3", "--size", "160x120",
                 "--transparent", "--quiet"]) == 0
    frame = iio.imread("f/frame-0001.png")
    assert frame.shape[2] == 4 and frame[0, 0, 3] == 0 and (frame[..., 3] == 255).any()


@pytest.mark.parametrize("argv, message", [
    (["--transparent"], "--transparent: x.gif is not PNG output"),
    (["--color-by", "distance"], "--color-by distance"),
    (["--color-by", "speed", "--cmap", "nope"], "--cmap: 'nope' is not a matplotlib"),
    (["--cmap", "viridis"], "--cmap: colours by a value; give --color-by"),
    (["--camera", "wobbly"], "invalid choice"),
])
def test_bad_picture_options_are_one_line_errors(tmp_path, monkeypatch, capsys, argv, message):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(["animate", "tube", "-o", "x.gif", "--frames", "3", *argv])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


# -- the showcase -----------------------------------------------------------------------------
ROOT = Path(__file__).resolve().parents[1]


def _showcase_script():
    spec = importlib.util.spec_from_file_location("make_showcase",
                                                  ROOT / "renders" / "make_showcase.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_readme_picture_is_made_by_the_showcase_script():
    script = _showcase_script()
    made = set(script.ANIMATIONS) | set(script.FIGURES)
    shown = set(re.findall(r"renders/showcase/([\w.-]+)", (ROOT / "README.md").read_text()))
    assert shown == made
    # The mesh comparisons are coloured by strain, as the README says.
    assert all("strain" in script.ANIMATIONS[n] for n in ("demo.gif", "limb.gif"))


@pytest.mark.slow
def test_showcase_script_runs(tmp_path):
    script = _showcase_script()
    written = script.make(tmp_path / "showcase", small=True)
    assert {p.name for p in written} == set(script.ANIMATIONS) | set(script.FIGURES)
    for name in script.ANIMATIONS:
        frames = iio.imread(tmp_path / "showcase" / name, index=None)
        assert frames.shape[1:3] == (80, 160) and len(frames) == 6
        band = frames[:, -int(np.ceil(COLOR_BAR_BAND * 80)) :, :, :3].astype(int)
        ramp = np.abs(np.diff(band, axis=2)).sum(axis=-1)  # a colour bar: colours in a row
        assert (ramp > 0).sum() > 20
    assert not any(p.name.startswith("tmp") for p in (tmp_path / "showcase").iterdir())


def test_still_by_strain_shows_the_deformation_space_keeping_lengths(tmp_path, monkeypatch):
    """The README's claim, by pixels: half-way between two keyframes of the limb the Kendall
    morph's strain colours are far from the map's neutral middle, the deformation space's
    close to it; both stills carry the colour bar."""
    monkeypatch.chdir(tmp_path)
    tone = {}
    for space in ("kendall", "deformation"):
        assert main(["still", "limb", "-t", "2.5", "-o", f"{space}.png", "--space", space,
                     "--color-by", "strain", "--size", "240x180", "--flat"]) == 0
        img = iio.imread(f"{space}.png")[..., :3].astype(int)
        band = int(np.ceil(COLOR_BAR_BAND * 180))
        body, bar = img[:-band], img[-band:]
        mesh = np.abs(body - 255).sum(axis=-1) > 30
        tone[space] = np.abs(body[..., 2] - body[..., 0])[mesh].mean()
        assert (np.abs(np.diff(bar, axis=1)).sum(axis=-1) > 0).sum() > 20  # the bar's ramp
    assert tone["kendall"] > 2 * tone["deformation"], tone


@pytest.mark.parametrize("color_by", ["speed", "strain"])
def test_streamed_frames_give_the_same_pictures(tmp_path, monkeypatch, color_by):
    """Beyond the frame cache the frames are evaluated again for the render pass (and the
    speed's neighbours with them): the same camera path, scale and pictures."""
    import morph.render.scene as scene

    m = MeshMorph.from_files(example_keyframes("tube"))
    blend = VertexBlend.from_files(example_keyframes("tube"), method="linear")
    style = RenderStyle(size=(160, 80))
    kept = render_morph(m, tmp_path / "kept", n_frames=21, compare=blend, color_by=color_by,
                        style=style, quiet=True)
    monkeypatch.setattr(scene, "FRAME_CACHE_BYTES", 0)
    monkeypatch.setattr(scene, "FRAMING_CHUNK", 4)
    streamed = render_morph(m, tmp_path / "streamed", n_frames=21, compare=blend,
                            color_by=color_by, style=style, quiet=True)
    assert kept.color_scale == streamed.color_scale
    np.testing.assert_allclose(np.array(kept.views), np.array(streamed.views), rtol=1e-12)
    for a, b in zip(sorted((tmp_path / "kept").glob("*.png")),
                    sorted((tmp_path / "streamed").glob("*.png")), strict=True):
        np.testing.assert_array_equal(iio.imread(a), iio.imread(b))


def test_one_frame_and_explicit_cameras_are_steady(tmp_path):
    m = MeshMorph.from_files(example_keyframes("tube"))
    one = render_morph(m, tmp_path / "one", n_frames=1, color_by="speed",
                       style=RenderStyle(size=(64, 48)), quiet=True)
    assert one.n_frames == 1 and one.views == ()
    fitted, _ = fit_view(m.frames(m.sample_times(4)), Camera(), 4 / 3)
    fixed = render_morph(m, tmp_path / "fixed", n_frames=4, camera=fitted,
                         style=RenderStyle(size=(64, 48)), quiet=True)
    assert fixed.views == () and fixed.cameras[0] == tuple(map(tuple, fitted.position))


@pytest.mark.parametrize("color_by", ["strain", "speed", "distance"])
def test_preview_colours_by_value_with_a_bar(color_by):
    """``morph view --color-by``: the window's panels coloured on one scale from the samples
    (the same values as a render's at the sample times), with a scalar bar."""
    from morph.render.preview import Preview

    keys = example_keyframes("limb")
    morphs = [MeshMorph.from_files(keys, space="deformation"), MeshMorph.from_files(keys)]
    p = Preview(morphs, n_frames=9, off_screen=True, color_by=color_by,
                style=RenderStyle(size=(320, 160)))
    try:
        assert len(p.scene.plotter.scalar_bars) == 1
        ts = p.times[3:6]
        stacks = [m.frames(p.times) for m in morphs]
        field = VertexField(color_by, morphs[0].keyframes, morphs[0].faces, morphs[0].times,
                            False, p.fps, 2)
        expect = field.values(p.times, np.arange(3, 6), lambda i: [x[i] for x in stacks], 9)
        got = p.values_at(ts)
        for e, g in zip(expect, got, strict=True):
            np.testing.assert_allclose(g, e, rtol=1e-6, atol=1e-9)
        p.set_time(2.5)
        img = p.screenshot().astype(int)
        mesh = np.abs(img - 255).sum(axis=-1) > 30
        assert np.abs(img[..., 2] - img[..., 0])[mesh].max() > 40  # colours, not grey
    finally:
        p.close()


def test_preview_speed_of_a_loop_wraps_around():
    from morph.render.preview import Preview

    keys = example_keyframes("starfish")
    m = MeshMorph.from_files(keys, closed=True)
    p = Preview([m], n_frames=12, off_screen=True, color_by="speed",
                style=RenderStyle(size=(160, 120)))
    try:
        stack = m.frames(p.times)
        field = VertexField("speed", m.keyframes, m.faces, m.times, True, p.fps, 1)
        (expect,) = field.values(p.times, np.arange(12), lambda i: [stack[i]], 12)
        (got,) = p.values_at(p.times)
        np.testing.assert_allclose(got, expect, rtol=1e-6, atol=1e-9)
    finally:
        p.close()


def test_showcase_script_never_replaces_files_it_did_not_make(tmp_path):
    """Into a folder of other files, with names the showcase writes (a symlink among them):
    one line, exit 2, the folder untouched; the repository's own showcase folder is its."""
    import subprocess
    import sys

    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "r2.png").write_text("my picture")
    (folder / "notes.txt").write_text("keep")
    (folder / "demo.gif").symlink_to(folder / "notes.txt")
    result = subprocess.run([sys.executable, str(ROOT / "renders" / "make_showcase.py"),
                             "--small", "-o", str(folder)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "would replace" in result.stderr
    assert sorted(p.name for p in folder.iterdir()) == ["demo.gif", "notes.txt", "r2.png"]
    assert (folder / "r2.png").read_text() == "my picture"
    assert (folder / "demo.gif").is_symlink() and (folder / "notes.txt").read_text() == "keep"
    with pytest.raises(FileExistsError):
        _showcase_script().make(folder, small=True)
