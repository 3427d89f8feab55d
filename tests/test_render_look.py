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


# -- output options ------------------------------------------------------------------------------
def test_gif_colors_crf_time_and_floor(tmp_path, capsys):
    from PIL import Image

    from morph.cli import main

    keys = [str(p) for p in bundled_paths("tube")]
    base = ["animate", *keys, "--frames", "6", "--size", "160x120"]
    assert main([*base, "-o", str(tmp_path / "a.gif"), "--colors", "16"]) == 0
    assert " KB, " in capsys.readouterr().out  # the size is reported
    with Image.open(tmp_path / "a.gif") as im:
        for i in range(im.n_frames):
            im.seek(i)
            assert len(im.convert("RGB").getcolors(4096)) <= 16
    assert main([*base, "-o", str(tmp_path / "hi.mp4"), "--crf", "10"]) == 0
    assert main([*base, "-o", str(tmp_path / "lo.mp4"), "--crf", "40"]) == 0
    assert (tmp_path / "lo.mp4").stat().st_size < (tmp_path / "hi.mp4").stat().st_size
    assert main([*base, "-o", str(tmp_path / "plain")]) == 0
    assert main([*base, "-o", str(tmp_path / "timed"), "--show-time"]) == 0
    assert main([*base, "-o", str(tmp_path / "floor"), "--floor"]) == 0
    plain, timed, floor = (_frames(tmp_path / n) for n in ("plain", "timed", "floor"))
    corner = (slice(None), slice(100, 120), slice(0, 80))
    assert np.abs(plain[corner].astype(int) - timed[corner]).max() > 100  # the caption
    assert not np.array_equal(timed[0][corner[1:]], timed[-1][corner[1:]])  # it changes
    assert np.array_equal(plain[:, :90], timed[:, :90])  # and nothing else does
    assert _ink(floor).mean() > _ink(plain).mean() + 0.05  # the floor covers the bottom
    capsys.readouterr()
    for bad in (["-o", str(tmp_path / "x.gif"), "--colors", "1"],
                ["-o", str(tmp_path / "x.mp4"), "--crf", "60"]):
        with pytest.raises(SystemExit) as exc:  # argparse: usage error, exit 2
            main([*base, *bad])
        assert exc.value.code == 2
    assert not (tmp_path / "x.gif").exists() and not (tmp_path / "x.mp4").exists()


def test_fixed_pose_comparison_uses_the_same_convention(tmp_path):
    """With --pose fixed the blend runs through the keyframes put in the first one's pose, so at
    the last keyframe both panels show the same picture."""
    from morph.cli import main

    keys = [str(p) for p in bundled_paths("starfish")]
    assert main(["animate", *keys, "-o", str(tmp_path / "f"), "--pose", "fixed", "--compare",
                 "linear", "--frames", "5", "--size", "240x120", "-q"]) == 0
    last = _frames(tmp_path / "f")[-1].astype(int)
    left, right = last[20:, :120], last[20:, 120:]  # below the titles
    assert np.abs(left - right).mean() < 1.0


def test_labels_name_the_space_and_method():
    from morph.render.scene import morph_label

    keys = bundled_paths("tube")
    assert morph_label(MeshMorph.from_files(keys, space="kendall")) == (
        "Kendall shape space (optimal)")
    assert morph_label(MeshMorph.from_files(keys)) == "deformation space (optimal)"  # auto
    assert morph_label(MeshMorph.from_files(keys, space="deformation", method="geodesic")) == (
        "deformation space (geodesic)")
    assert morph_label(VertexBlend.from_files(keys, method="vertex-spline")) == (
        "vertex blend (vertex-spline)")


def test_modes_grid_still_and_info_turn_warning(tmp_path, capsys):
    from scipy.spatial.transform import Rotation

    from morph.cli import main

    keys = [str(p) for p in bundled_paths("tube")]
    assert main(["modes", *keys, "-o", str(tmp_path / "m.gif"), "--grid",
                 str(tmp_path / "g.png"), "--frames", "4", "--size", "96x64", "-q"]) == 0
    assert (tmp_path / "g.png").stat().st_size > 1000
    assert main(["modes", *keys, "-o", str(tmp_path / "n.gif"), "--grid",
                 str(tmp_path / "g.jpg")]) == 2
    assert not (tmp_path / "n.gif").exists()
    import trimesh

    from morph.io import load_mesh

    v, f = load_mesh(keys[0])
    turned = Rotation.from_rotvec([0, np.radians(165), 0]).apply(v - v.mean(0))
    paths = []
    for j, x in enumerate([v - v.mean(0), turned]):
        paths.append(tmp_path / f"t{j}.ply")
        trimesh.Trimesh(x, f, process=False).export(paths[-1])
    capsys.readouterr()
    assert main(["info", *map(str, paths)]) == 0
    out = capsys.readouterr().out
    assert "t0.ply -> t1.ply turns by 165 degrees" in out


# -- the interactive preview --------------------------------------------------------------------
def test_preview_slider_steps_and_play(tmp_path):
    from morph.render.preview import Preview

    keys = bundled_paths("starfish")
    p = Preview([MeshMorph.from_files(keys), VertexBlend.from_files(keys)], n_frames=12,
                off_screen=True)
    try:
        first = p.screenshot().astype(int)
        p.set_time(2.2)  # what dragging the slider calls
        moved = p.screenshot().astype(int)
        assert np.abs(moved - first).mean() > 1.0 and p.index == 6
        p.step(-7)  # wraps round
        assert p.index == 11 and p.t == pytest.approx(p.times[11])
        assert p.slider.GetRepresentation().GetValue() == pytest.approx(p.times[11])
        p.tick()
        assert p.index == 11  # paused: ticks do nothing
        p.toggle()
        assert p.playing and p.button.GetRepresentation().GetState() == 1
        p.tick()
        assert p.index == 0  # playing: the next frame, wrapping
        p.set_playing(False)
        assert not p.playing
    finally:
        p.close()


def test_view_without_a_display_is_a_one_line_error(monkeypatch, capsys):
    from morph.cli import main

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", *map(str, bundled_paths("tube"))]) == 2
    err = capsys.readouterr().err
    assert "needs a display" in err and len(err.strip().splitlines()) == 1


def test_background_writer_keeps_order_and_hands_back_errors():
    from morph.render.writers import BackgroundWriter

    class Fake:
        def __init__(self, fail_at=None):
            self.got, self.fail_at, self.state = [], fail_at, "open"

        def append(self, img):
            if len(self.got) == self.fail_at:
                raise OSError(28, "No space left on device")
            self.got.append(int(img[0, 0, 0]))

        def commit(self):
            self.state = "committed"

        def discard(self):
            self.state = "discarded"

    ok = Fake()
    w = BackgroundWriter(ok, depth=2)
    for i in range(50):
        w.append(np.full((2, 2, 3), i, np.uint8))
    w.commit()
    assert ok.got == list(range(50)) and ok.state == "committed"
    bad = Fake(fail_at=3)
    w = BackgroundWriter(bad, depth=2)
    with pytest.raises(OSError, match="No space"):
        for i in range(1000):
            w.append(np.full((2, 2, 3), i, np.uint8))
    w.discard()
    assert bad.state == "discarded" and not w.thread.is_alive()


def test_background_writer_discard_ends_a_blocked_write(monkeypatch):
    """A write blocked on the encoder (a full pipe) does not hang discard: after STOP_WAIT the
    writer is discarded under it, which ends the write."""
    import threading

    from morph.render.writers import BackgroundWriter

    class Stuck:
        def __init__(self):
            self.release, self.calls, self.discards = threading.Event(), 0, 0

        def append(self, img):
            self.calls += 1
            if self.calls > 1:
                self.release.wait()  # like a write to an encoder that stopped reading
                raise BrokenPipeError(32, "Broken pipe")

        def discard(self):
            self.discards += 1
            self.release.set()

    monkeypatch.setattr(BackgroundWriter, "STOP_WAIT", 0.2)
    stuck = Stuck()
    w = BackgroundWriter(stuck)
    w.append(np.zeros((2, 2, 3), np.uint8))  # the first frame: in this thread
    w.append(np.zeros((2, 2, 3), np.uint8))  # the second: blocks the writer thread
    w.discard()
    assert not w.thread.is_alive() and stuck.discards >= 1


def test_background_writer_discards_after_a_stop_inside_thread_start(monkeypatch):
    """A stopping signal taken while Thread.start() waits for the new thread (seen under load:
    Ctrl-C on the second frame) leaves a thread not yet started; discard() must still remove
    the output, not fail with "cannot join thread before it is started"."""
    import threading

    from morph.render.writers import BackgroundWriter

    class Fake:
        def __init__(self):
            self.state = "open"

        def append(self, img):
            pass

        def discard(self):
            self.state = "discarded"

    def interrupted_start(self):
        raise KeyboardInterrupt  # as the handler raises it from inside start()'s wait

    monkeypatch.setattr(threading.Thread, "start", interrupted_start)
    fake = Fake()
    w = BackgroundWriter(fake)
    with pytest.raises(KeyboardInterrupt):
        w.append(np.zeros((2, 2, 3), np.uint8))
    w.discard()
    assert fake.state == "discarded"


@pytest.mark.parametrize("background, rgb", [("white", (255, 255, 255)),
                                             ("#203040", (0x20, 0x30, 0x40))])
def test_gif_background_is_exact_in_every_frame(tmp_path, background, rgb):
    """Every frame's palette holds the background colour exactly: the corners of every frame
    of the limb GIF (one panel, and a comparison) are that colour, with no flicker."""
    from morph.cli import main

    for extra in ([], ["--compare", "kendall", "--space", "deformation"]):
        out = tmp_path / f"limb{len(extra)}.gif"
        assert main(["animate", *map(str, bundled_paths("limb")), "-o", str(out), "--frames",
                     "12", "--size", "480x240", "--background", background, "--quiet",
                     *extra]) == 0
        frames = iio.imread(out)[..., :3]
        corners = frames[:, [0, 0, -1, -1], [0, -1, 0, -1]]  # (F, 4, 3)
        assert (corners == np.array(rgb, np.uint8)).all()


def test_titles_are_12px_the_same_in_every_panel_and_above_the_subject(tmp_path):
    """At 240 px panel height, both panels' titles are at least 12 px tall and equally tall,
    and no frame draws the subject into the title band."""
    from morph.cli import main
    from morph.render.framing import TITLE_BAND

    out = tmp_path / "frames"
    assert main(["animate", *map(str, bundled_paths("limb")), "-o", str(out), "--frames", "6",
                 "--size", "480x240", "--space", "deformation", "--compare", "kendall",
                 "--quiet"]) == 0
    band = int(TITLE_BAND * 240)
    for png in sorted(out.glob("*.png")):
        img = iio.imread(png)[..., :3].astype(int)
        heights = []
        for panel in (img[:, :240], img[:, 240:]):
            text = np.flatnonzero((panel[:band].mean(axis=-1) < 128).any(axis=1))
            heights.append(text.max() - text.min() + 1)
            subject = np.abs(panel - [0xd8, 0xa4, 0x7f]).sum(axis=-1) < 60
            assert not subject[:band].any()
        assert heights[0] == heights[1] >= 12


def test_demo_never_clips_the_subject(tmp_path):
    """Every frame of the demo (both panels) leaves the subject inside the picture: no
    non-background pixel on a panel's border (it used a 1.1 zoom, which cut an arm off)."""
    from morph.cli import main
    from morph.render.color_fields import COLOR_BAR_BAND

    out = tmp_path / "demo"
    assert main(["demo", "-o", str(out), "--frames", "100", "--size", "320x160",
                 "--quiet"]) == 0
    frames = sorted(out.glob("*.png"))
    assert len(frames) == 100
    band = int(np.ceil(COLOR_BAR_BAND * 160))  # the demo's strain colour bar, across both
    for png in frames:
        bg = (iio.imread(png)[..., :3] == 255).all(axis=-1)[:-band]
        for panel in (bg[:, :160], bg[:, 160:]):
            assert panel[0].all() and panel[-1].all() and panel[:, 0].all() and panel[:, -1].all()


def test_progress_line_shows_the_time_left_and_taken():
    from morph.render.scene import progress_line

    assert progress_line("rendering", 1, 10, 3.0).endswith("1/10")  # too early to tell
    assert progress_line("rendering", 4, 10, 8.0).endswith("4/10  ETA 0:12")
    assert progress_line("rendering", 10, 10, 75.4).endswith("10/10  in 1:15")
    assert progress_line("x", 1, 1000, 0.0) == "x [" + "." * 30 + "] 1/1000"
    assert progress_line("x", 2, 2000, 7200.0).endswith("ETA 1998:00:00")  # hours
