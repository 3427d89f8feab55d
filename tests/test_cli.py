"""The command line and the renderer: outputs, camera, errors, no partial files."""

from __future__ import annotations

import subprocess
import sys
import tracemalloc
from pathlib import Path

import imageio
import imageio.v3 as iio
import numpy as np
import pytest
from conftest import bundled_paths

from morph.cli import main

TUBE = [str(p) for p in bundled_paths("tube")]
STAR = [str(p) for p in bundled_paths("starfish")]
SMALL = ["--size", "96x64", "--quiet"]


def run(args: list[str]) -> int:
    try:
        return main([str(a) for a in args])
    except SystemExit as exc:  # argparse
        return exc.code


def leftovers(folder: Path) -> list[Path]:
    return [p for p in folder.iterdir() if p.name.startswith(".morph-tmp-")]


def test_animate_gif_has_requested_frames_and_size(tmp_path):
    out = tmp_path / "a.gif"
    assert run(["animate", *TUBE, "-o", out, "--frames", 7, *SMALL]) == 0
    frames = iio.imread(out)
    assert frames.shape == (7, 64, 96, 3)
    assert iio.immeta(out)["loop"] == 0
    assert not leftovers(tmp_path)


def test_animate_mp4_reads_back(tmp_path):
    out = tmp_path / "a.mp4"
    assert run(["animate", *TUBE, "-o", out, "--frames", 9, "--fps", 12, *SMALL]) == 0
    reader = imageio.get_reader(out)
    assert reader.count_frames() == 9
    assert tuple(reader.get_meta_data()["size"]) == (96, 64)
    reader.close()


def test_duration_sets_frame_count(tmp_path):
    out = tmp_path / "frames"
    assert run(["animate", *TUBE[:2], "-o", out, "--duration", 0.5, "--fps", 10, *SMALL]) == 0
    assert len(list(out.glob("frame-*.png"))) == 5


def test_first_frame_is_the_first_keyframe_and_camera_is_steady(tmp_path):
    from morph import MeshMorph
    from morph.render import Camera, RenderStyle, frame_bounds, render_morph, render_still

    morph = MeshMorph.from_files(STAR)
    camera, style = Camera(azimuth=50, elevation=30), RenderStyle(size=(120, 90))
    info = render_morph(morph, tmp_path / "png", n_frames=6, camera=camera, style=style,
                        quiet=True)
    assert info.n_frames == 6
    assert len(info.cameras) == 1 and len(info.cameras[0]) == 3  # one steady camera
    bounds = frame_bounds(morph.iter_frames(morph.sample_times(6)))
    still = render_still(morph.keyframes[0], morph.faces, bounds=bounds,
                         camera=Camera(position=info.cameras[0]), style=style)
    first = iio.imread(tmp_path / "png" / "frame-0000.png")
    assert np.abs(first.astype(int) - still.astype(int)).max() <= 1
    # and a GIF's first frame is the same picture up to its palette
    gif = render_morph(morph, tmp_path / "a.gif", n_frames=6, camera=camera, style=style,
                       quiet=True)
    assert gif.cameras == info.cameras
    gif0 = iio.imread(tmp_path / "a.gif")[0]
    assert np.abs(gif0.astype(int) - still.astype(int)).mean() < 2.0
    # the picture is not empty: the mesh is in it
    assert (still.astype(int).sum(axis=2) < 600).mean() > 0.005


def test_compare_renders_side_by_side(tmp_path):
    out = tmp_path / "c.gif"
    assert run(["animate", *STAR, "-o", out, "--frames", 3, "--compare", "linear",
                "--size", "160x64", "--quiet"]) == 0
    frames = iio.imread(out)
    assert frames.shape == (3, 64, 160, 3)
    left, right = frames[0][20:, :80], frames[0][20:, 80:]
    # below the labels, the first frame is the same keyframe in both panels
    assert np.abs(left.astype(int) - right.astype(int)).mean() < 3.0


ERRORS = [
    (["animate", *TUBE, "-o", "{tmp}/x.txt"], "unsupported output type"),
    (["animate", TUBE[0], STAR[0], "-o", "{tmp}/x.gif"], "vertices, expected"),
    (["animate", TUBE[0], "{tmp}/missing.ply", "-o", "{tmp}/x.gif"], "missing.ply: no such file"),
    (["animate", TUBE[0], "-o", "{tmp}/x.gif"], "at least two keyframes"),
    (["animate", *TUBE, "-o", "{tmp}/x.gif", "--size", "12"], "--size"),
    (["animate", *TUBE, "-o", "{tmp}/x.gif", "--times", "0,1"], "times"),
    (["animate", *TUBE, "-o", "{tmp}/x.gif", "--times", "0,2,1,3"], "strictly increasing"),
    (["animate", *TUBE, "-o", "{tmp}/nope/x.gif"], "does not exist"),
    (["animate", *TUBE, "-o", "{tmp}/x.mp4", "--size", "95x64"], "even width"),
    (["animate", *TUBE, "-o", "{tmp}/x.gif", "--method", "cubic"], "--method"),
    (["animate", *TUBE, "-o", "{tmp}/x.gif", "--fps", "-3"], "--fps"),
    (["animate", *TUBE, "-o", "{tmp}/x.gif", "--frames", "0"], "--frames"),
    (["animate", *TUBE, "-o", "{tmp}/x.gif", "--frames", "3", "--duration", "2"], "not allowed"),
    (["animate", TUBE[0], "{tmp}/junk.ply", "-o", "{tmp}/x.gif"], "junk.ply"),
    (["export", *TUBE, "-o", "{tmp}/file.gif"], "unknown output format .gif"),
    (["info", TUBE[0], "{tmp}/missing.obj"], "missing.obj"),
    (["animate", *TUBE], "-o/--output"),
    (["frobnicate"], "invalid choice"),
]


@pytest.mark.parametrize(("args", "expected"), ERRORS, ids=[e[1] for e in ERRORS])
def test_error_paths_exit_2_with_one_line(tmp_path, capsys, args, expected):
    (tmp_path / "junk.ply").write_bytes(b"ply\nformat nonsense\n")
    (tmp_path / "file.gif").write_bytes(b"GIF89a")
    before = set(tmp_path.iterdir())
    code = run([a.format(tmp=tmp_path) for a in args])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert expected in err
    assert "Traceback" not in err
    assert set(tmp_path.iterdir()) == before  # no output, no partial file


def test_errors_print_no_traceback_from_the_console_script(tmp_path):
    exe = Path(sys.executable).with_name("morph")
    result = subprocess.run([str(exe), "animate", TUBE[0], STAR[0], "-o", str(tmp_path / "x.gif")],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and "Traceback" not in result.stderr
    assert not list(tmp_path.iterdir())


def test_interrupt_leaves_no_partial_output(tmp_path, monkeypatch, capsys):
    from morph.render import scene

    calls = {"n": 0}
    original = scene.Scene.render

    def interrupted(self, points, *rest):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return original(self, points, *rest)

    monkeypatch.setattr(scene.Scene, "render", interrupted)
    for name in ("a.gif", "a.mp4", "frames"):
        calls["n"] = 0
        assert run(["animate", *TUBE, "-o", tmp_path / name, "--frames", 6, *SMALL]) == 130
        assert "interrupted" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_existing_output_is_only_replaced_on_success(tmp_path):
    out = tmp_path / "a.gif"
    out.write_bytes(b"old")
    assert run(["animate", TUBE[0], STAR[0], "-o", out, *SMALL]) == 2
    assert out.read_bytes() == b"old"


def test_export_and_info(tmp_path, capsys):
    assert run(["export", *TUBE, "-o", tmp_path / "seq", "--frames", 4, "--format", "obj"]) == 0
    assert len(list((tmp_path / "seq").glob("frame-*.obj"))) == 4
    assert run(["info", *TUBE]) == 0
    out = capsys.readouterr().out
    assert "4 keyframes, 3074 vertices, 6144 faces" in out
    assert "tube-1.ply  0.0000" in out


def test_help_and_version(capsys):
    from morph.cli.parser import EXAMPLES

    for cmd in EXAMPLES:
        assert run([cmd, *(["pca"] if cmd == "plot" else []), "--help"]) == 0
        text = capsys.readouterr().out
        assert "examples:" in text or cmd == "plot"
        # Only what a user has after an install: the bundled sets by name, their own files.
        assert "meshes/" not in text and "shared" not in text, cmd
    assert run(["--version"]) == 0
    assert capsys.readouterr().out.startswith("morph ")


def test_progress_bar_only_on_a_terminal(tmp_path, capsys):
    assert run(["animate", *TUBE[:2], "-o", tmp_path / "a.gif", "--frames", 3,
                "--size", "64x64"]) == 0
    captured = capsys.readouterr()
    assert "rendering [" not in captured.err  # stderr is not a terminal here
    assert "wrote" in captured.out


@pytest.mark.slow
def test_demo_from_the_installed_command(tmp_path):
    exe = Path(sys.executable).with_name("morph")
    out = tmp_path / "demo.gif"
    result = subprocess.run([str(exe), "demo", "-o", str(out), "--frames", "4", "--quiet"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert iio.imread(out).shape[0] == 4


def test_figures_command(tmp_path):
    assert run(["figures", "-o", tmp_path]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [".morph-output.json", "r2.png", "shapes.png", "so3.gif", "sphere.png"]


def test_gif_writer_memory_does_not_grow_with_frames(tmp_path):
    from morph.render import GifWriter

    rng = np.random.default_rng(0)
    img = rng.integers(0, 255, size=(64, 64, 3), dtype=np.uint8)
    warm = GifWriter(tmp_path / "warm.gif", fps=10)  # imports and caches outside the trace
    warm.append(img)
    warm.commit()
    peaks = []
    for n in (5, 100):
        tracemalloc.start()
        w = GifWriter(tmp_path / f"{n}.gif", fps=10)
        for i in range(n):
            w.append(np.roll(img, i, axis=0))
        w.commit()
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
        assert iio.imread(tmp_path / f"{n}.gif").shape[0] == n
    assert peaks[1] < 2 * peaks[0]


@pytest.mark.parametrize(("scale", "shift"), [(1.0, 0.0), (0.01, 0.0), (0.05, 100.0), (50, -7)])
def test_mesh_is_visible_at_any_scale_and_position(scale, shift):
    """Regression: the clipping range must come from the frames' bounds, not the empty mesh."""
    from morph import load_keyframes
    from morph.render import RenderStyle, render_still

    v, f = load_keyframes(bundled_paths("tube")[:2])
    img = render_still(v[0] * scale + shift, f, style=RenderStyle(size=(80, 60)))
    assert (img.astype(int).sum(axis=2) < 600).mean() > 0.02


def test_modes_command(tmp_path, capsys):
    out = tmp_path / "modes.gif"
    assert run(["modes", *STAR, "-o", out, "--modes", 2, "--frames", 6, "--size", "128x64",
                "--quiet"]) == 0
    frames = iio.imread(out)
    assert frames.shape == (6, 64, 128, 3)
    assert (frames[1].astype(int).sum(axis=2) < 600).mean() > 0.01
    assert run(["modes", *STAR[:2], "-o", tmp_path / "x.gif"]) == 2
    assert "at least 3 shapes" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()


def test_info_reports_mean_distances(capsys):
    assert run(["info", *STAR]) == 0
    out = capsys.readouterr().out
    assert "to mean" in out and "Frechet mean: converged" in out


def test_progress_bar_on_a_terminal(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert run(["animate", *TUBE[:2], "-o", tmp_path / "a.gif", "--frames", 3,
                "--size", "64x64"]) == 0
    err = capsys.readouterr().err
    assert "rendering [" in err and "3/3" in err
    assert run(["animate", *TUBE[:2], "-o", tmp_path / "b.gif", "--frames", 3,
                "--size", "64x64", "--quiet"]) == 0
    assert "rendering [" not in capsys.readouterr().err


def test_help_shows_each_default_once_from_the_library(capsys):
    from morph.render import Camera

    assert run(["animate", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "(default: 640x480)" in text and "(640, 480)" not in text
    assert "(default: None)" not in text and "(default: False)" not in text
    assert "--closed) (default" not in text and "interval) (default" not in text
    assert f"camera elevation, degrees (default: {Camera().elevation})" in text


def test_a_folder_of_keyframes_is_its_files_in_natural_order(tmp_path, capsys):
    """`morph animate FOLDER` takes the folder's mesh files in natural order (frame-2 before
    frame-10): the same frames as the files listed in that order."""
    import shutil

    from morph.io import keyframe_files

    src = sorted((Path(__file__).resolve().parents[1] / "meshes" / "tube").glob("*.ply"))
    folder = tmp_path / "keys"
    folder.mkdir()
    order = []
    for j, path in zip((1, 2, 10, 11), src, strict=False):
        shutil.copy(path, folder / f"frame-{j}.ply")
        order.append(folder / f"frame-{j}.ply")
    (folder / "notes.txt").write_text("not a mesh")
    assert keyframe_files(folder) == order  # 10 after 2: natural, not lexical
    assert main(["export", str(folder), "-o", str(tmp_path / "a.glb"), "--frames", "5"]) == 0
    assert main(["export", *map(str, order), "-o", str(tmp_path / "b.glb"), "--frames",
                 "5"]) == 0
    assert (tmp_path / "a.glb").read_bytes() == (tmp_path / "b.glb").read_bytes()
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["animate", str(empty), "-o", str(tmp_path / "x.gif")]) == 2
    assert "no keyframe files" in capsys.readouterr().err


def test_test_command_by_file_and_by_groups_table(tmp_path, capsys):
    """`morph test`: two files as two groups, or one file with an id,group table; the printed
    statistics are the library's; an unknown specimen or a bad table is a one-line error."""
    from morph.analysis import mean_shape_test
    from morph.io import write_tps

    rng = np.random.default_rng(0)
    base = rng.normal(size=(6, 2))
    a = base + 0.05 * rng.normal(size=(12, 6, 2))
    b = base + [[0.2, 0]] * (np.arange(6) == 0)[:, None] + 0.05 * rng.normal(size=(12, 6, 2))
    write_tps(tmp_path / "a.tps", a, [f"a{i}" for i in range(12)])
    write_tps(tmp_path / "b.tps", b, [f"b{i}" for i in range(12)])
    assert run(["test", tmp_path / "a.tps", tmp_path / "b.tps", "--by-file",
                "--permutations", "49"]) == 0
    out = capsys.readouterr().out
    expected = mean_shape_test(a, b, permutations=49)
    assert f"Hotelling F {expected.H:<11.6g}" in out and "Procrustes ANOVA" in out
    write_tps(tmp_path / "all.tps", np.concatenate([a, b]),
              [f"a{i}" for i in range(12)] + [f"b{i}" for i in range(12)])
    table = tmp_path / "groups.csv"
    table.write_text("id,group\n" + "".join(f"a{i},f\n" for i in range(12))
                     + "".join(f"b{i},m\n" for i in range(12)))
    assert run(["test", tmp_path / "all.tps", "--groups", table, "--permutations", "49"]) == 0
    assert f"Hotelling F {expected.H:<11.6g}" in capsys.readouterr().out
    table.write_text("a0,f\n")
    assert run(["test", tmp_path / "all.tps", "--groups", table]) == 2
    err = capsys.readouterr().err
    assert "no group for specimen 'a1'" in err and len(err.strip().splitlines()) == 1
    table.write_text("a0,f,extra\n")
    assert run(["test", tmp_path / "all.tps", "--groups", table]) == 2
    assert "line 1" in capsys.readouterr().err


def test_groups_from_a_csv_column_and_from_an_id_pattern(tmp_path, capsys):
    """A landmark CSV's 'group' column and a regular expression on TPS IDs give the same
    groups as an id,group table; a pattern that misses an ID is a one-line error."""
    from morph.io import load_landmarks, write_tps

    rng = np.random.default_rng(5)
    base = rng.normal(size=(5, 2))
    coords = np.concatenate([base + 0.05 * rng.normal(size=(6, 5, 2)),
                             base + [[0.3, 0]] * (np.arange(5) == 0)[:, None]
                             + 0.05 * rng.normal(size=(6, 5, 2))])
    ids = [f"gor_{i}" for i in range(6)] + [f"pan_{i}" for i in range(6)]
    write_tps(tmp_path / "x.tps", coords, ids)
    flat = coords.reshape(12, -1)
    header = "id,group," + ",".join(f"{a}{j + 1}" for j in range(5) for a in "xy")
    rows = [f"{i},{i[:3]}," + ",".join(repr(float(v)) for v in r)
            for i, r in zip(ids, flat, strict=True)]
    (tmp_path / "x.csv").write_text(header + "\n" + "\n".join(rows) + "\n")
    lm = load_landmarks(tmp_path / "x.csv")
    assert lm.groups == tuple(i[:3] for i in ids)
    np.testing.assert_array_equal(lm.coords, coords)
    (tmp_path / "g.csv").write_text("".join(f"{i},{i[:3]}\n" for i in ids))
    outputs = []
    for args in (["x.tps", "--groups", "g.csv"], ["x.csv"], ["x.tps", "--group-pattern",
                                                              "^([a-z]+)_"]):
        assert run(["test", *[tmp_path / a if a.startswith("x.") or a == "g.csv" else a
                              for a in args], "--permutations", "19"]) == 0
        outputs.append(capsys.readouterr().out)
    assert outputs[0] == outputs[1] == outputs[2]
    assert run(["test", tmp_path / "x.tps", "--group-pattern", "^gor"]) == 2
    assert "'pan_0' does not match" in capsys.readouterr().err
    assert run(["test", tmp_path / "x.tps"]) == 2
    assert "no groups" in capsys.readouterr().err


def test_modes_says_when_fewer_modes_exist_than_asked(tmp_path, capsys):
    """4 shapes carry 3 modes: --modes 5 shows 3 and says so in one warning line."""
    out = tmp_path / "m.gif"
    assert run(["modes", *STAR[:4], "-o", out, "--modes", 5, "--frames", 4, "--size",
                "160x48"]) == 0
    err = capsys.readouterr().err
    assert "--modes 5: 4 shapes carry 3 modes of variation; showing 3" in err
    assert len([line for line in err.splitlines() if "warning" in line]) == 1


def test_still_renders_one_frame_at_a_time(tmp_path, capsys):
    """`morph still` writes the frame at --at (default half-way) as a PNG of --size, equal to
    the library's render of that frame; times outside the keyframes and other suffixes are
    one-line errors with nothing written; a symlinked output is replaced, not followed."""
    from morph import MeshMorph
    from morph.render import Camera, RenderStyle, render_still

    out = tmp_path / "still.png"
    assert run(["still", *TUBE, "-t", "0.75", "-o", out, "--size", "160x120"]) == 0
    img = iio.imread(out)
    assert img.shape[:2] == (120, 160)
    m = MeshMorph.from_files(TUBE)
    expected = render_still(m.frame(0.75), m.faces, style=RenderStyle(size=(160, 120)),
                            camera=Camera())
    assert np.abs(img[..., :3].astype(int) - expected).max() <= 1
    assert "t = 0.75" in capsys.readouterr().out
    for bad, message in ((["-t", "99"], "outside the keyframe times"),
                         (["-o", tmp_path / "x.gif"], "written as .png")):
        args = ["still", *TUBE, "-o", tmp_path / "y.png", *bad]
        assert run(args) == 2
        err = capsys.readouterr().err.strip()
        assert message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "y.png").exists() and not (tmp_path / "x.gif").exists()
    target = tmp_path / "elsewhere.png"
    target.write_bytes(b"keep me")
    link = tmp_path / "link.png"
    link.symlink_to(target)
    assert run(["still", *TUBE, "-o", link, "--size", "64x48"]) == 0
    assert target.read_bytes() == b"keep me" and not link.is_symlink()


def test_bundled_sets_by_name_from_any_folder(tmp_path, capsys, monkeypatch):
    """`morph examples` lists the bundled sets; their names stand for their files from any
    folder; a real file or folder of that name wins."""
    from morph import example_keyframes

    monkeypatch.chdir(tmp_path)
    assert run(["examples"]) == 0
    listing = capsys.readouterr().out
    assert all(name in listing for name in ("tube", "starfish", "limb", "fish"))
    assert run(["info", "tube"]) == 0
    assert "4 keyframes" in capsys.readouterr().out
    assert run(["animate", "starfish", "-o", "s.gif", "--frames", "3", *SMALL]) == 0
    assert (tmp_path / "s.gif").is_file()
    assert run(["info", "fish"]) == 0
    capsys.readouterr()
    own = tmp_path / "tube"
    own.mkdir()
    for p in example_keyframes("tube")[:2]:
        (own / p.name).write_bytes(p.read_bytes())
    assert run(["info", "tube"]) == 0
    assert "2 keyframes" in capsys.readouterr().out
