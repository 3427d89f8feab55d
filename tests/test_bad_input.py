"""Hostile input and hostile output paths: one clear line, exit 2, and user files untouched.

Every CLI case asserts: the exit code, exactly one line on stderr, no traceback, no file changed
except the requested output, and no temporary file left. The sandbox holds keyframes and other
user files whose hashes are compared before and after.
"""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
from conftest import bend, default_sigint, interrupt_when_ready, small_tube, write_keyframes
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from morph import MeshMorph, export_morph, frechet_mean
from morph.cli import main
from morph.errors import InvalidInputError, MorphError
from morph.output import MARKER, TMP_PREFIX

EXE = str(Path(sys.executable).with_name("morph"))
TINY = ["--size", "32x32", "--quiet"]


# -- the sandbox ----
@pytest.fixture(scope="session")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("cache")


@pytest.fixture
def sandbox(tmp_path, monkeypatch, cache_dir):
    """A home folder with a project folder holding keyframes and unrelated files; cwd = there."""
    home = tmp_path / "home"
    work = home / "project"
    work.mkdir(parents=True)
    keys = write_keyframes(work)
    (work / "notes.txt").write_text("my notes")
    (work / "photo.png").write_bytes(b"\x89PNG not really")
    (home / "diary.txt").write_text("private")
    monkeypatch.setenv("HOME", str(home))
    # pyvista imports matplotlib, which caches fonts under HOME: keep the home folder clean.
    monkeypatch.setenv("MPLCONFIGDIR", str(cache_dir))
    monkeypatch.setenv("XDG_CACHE_HOME", str(cache_dir))
    monkeypatch.chdir(work)
    return tmp_path, work, keys


def snapshot(root: Path) -> dict[str, str]:
    out = {}
    for dirpath, _, files in os.walk(root):
        for name in files:
            p = Path(dirpath) / name
            if not p.is_file():  # a FIFO of the corpus: never read it
                continue
            out[str(p.relative_to(root))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def temporaries(root: Path) -> list[str]:
    return [str(p) for p in root.rglob(f"{TMP_PREFIX}*")]


def run(args) -> int:
    try:
        return main([str(a) for a in args])
    except SystemExit as exc:  # argparse
        return int(exc.code)


def assert_refused(capsys, root: Path, args, expected: str, code: int = 2) -> None:
    before = snapshot(root)
    assert run(args) == code
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    assert expected in err, err
    assert snapshot(root) == before
    assert not temporaries(root)


# -- data loss ----
@pytest.mark.parametrize("out", [".", "..", "{work}", "{home}", "{work}/"])
@pytest.mark.parametrize("command", ["export", "animate"])
def test_protected_folders_are_refused(sandbox, capsys, command, out):
    root, work, keys = sandbox
    out = out.format(work=work, home=root / "home")
    extra = ["--frames", 2] + (TINY if command == "animate" else [])
    assert_refused(capsys, root, [command, *keys, "-o", out, *extra], "refusing")


def test_folder_holding_an_input_is_refused(tmp_path, capsys):
    keys = write_keyframes(tmp_path)
    assert_refused(capsys, tmp_path, ["export", *keys, "-o", tmp_path, "--frames", 2],
                   "holding an input")


def test_non_empty_foreign_folder_is_refused_and_force_touches_only_own_files(sandbox, capsys):
    root, work, keys = sandbox
    out = root / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert_refused(capsys, root, ["export", *keys, "-o", out, "--frames", 3], "other files")
    before = snapshot(out)
    assert run(["export", *keys, "-o", out, "--frames", 3, "--force"]) == 0
    after = snapshot(out)
    assert after["keep.txt"] == before["keep.txt"]
    assert sorted(after) == sorted(["keep.txt", MARKER] + [f"frame-000{i}.ply" for i in range(3)])
    assert not temporaries(root)


def test_force_never_overwrites_an_input(tmp_path, capsys):
    keys = write_keyframes(tmp_path, name="frame")  # frame-0.ply ... not our 4-digit names
    renamed = [k.rename(tmp_path / f"frame-000{i}.ply") for i, k in enumerate(keys)]
    before = snapshot(tmp_path)
    assert run(["export", *renamed, "-o", tmp_path, "--frames", 4, "--force"]) == 2
    err = capsys.readouterr().err
    assert "is an input" in err and len(err.strip().splitlines()) == 1
    assert snapshot(tmp_path) == before and not temporaries(tmp_path)


def test_previous_output_is_replaced_whole_without_mixing(sandbox, capsys):
    root, work, keys = sandbox
    out = root / "seq"
    assert run(["export", *keys, "-o", out, "--frames", 6]) == 0
    assert run(["export", *keys, "-o", out, "--frames", 3]) == 0
    assert sorted(p.name for p in out.iterdir()) == [MARKER] + [f"frame-000{i}.ply"
                                                               for i in range(3)]
    assert run(["export", *keys, "-o", out, "--frames", 2]) == 0
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "frame-0000.ply", "frame-0001.ply"]
    # an output of another kind is not replaced
    assert_refused(capsys, root, ["export", *keys, "-o", out, "--frames", 2, "--format", "obj"],
                   "another kind")


def test_frames_named_like_ours_without_marker_are_foreign(sandbox, capsys):
    """A user's own frame-%04d.png sequence (ffmpeg's naming) is not a morph output: refused,
    and with --force only morph's listed names are written, nothing of the user's removed."""
    root, work, keys = sandbox
    out = root / "extracted"
    out.mkdir()
    for i in range(10):
        (out / f"frame-{i:04d}.png").write_bytes(b"user frame %d" % i)
    before = snapshot(root)
    assert_refused(capsys, root, ["animate", *keys, "-o", out, "--frames", 3, *TINY],
                   "no morph marker")
    assert snapshot(root) == before
    assert run(["animate", *keys, "-o", out, "--frames", 3, *TINY, "--force"]) == 0
    for i in range(3, 10):  # not morph's: kept as they were
        assert (out / f"frame-{i:04d}.png").read_bytes() == b"user frame %d" % i


@pytest.mark.slow
def test_concurrent_runs_into_one_folder_never_report_a_false_success(sandbox):
    """Two runs writing PNG frames into the same folder at once: every run that reports
    success left its own complete sequence (the later one fails, or ran after)."""
    root, work, keys = sandbox
    out = root / "both"
    procs = [subprocess.Popen([EXE, "animate", *map(str, keys), "-o", str(out), "--frames",
                               str(n), "--size", "32x32", "--quiet"], stderr=subprocess.PIPE,
                              text=True) for n in (40, 6)]
    codes = [p.wait(timeout=300) for p in procs]
    errs = [p.stderr.read() for p in procs]
    assert 0 in codes, errs
    names = sorted(p.name for p in out.glob("frame-*.png"))
    winners = [n for n, c in zip((40, 6), codes, strict=True) if c == 0]
    # the folder holds exactly the sequence of one run that succeeded, never a mix
    assert len(names) in winners
    assert names == [f"frame-{i:04d}.png" for i in range(len(names))]
    for c, e in zip(codes, errs, strict=True):
        assert c == 0 or (c == 2 and "another run wrote into this folder" in e), e


def test_png_folder_output_is_also_safe(sandbox, capsys):
    root, work, keys = sandbox
    out = root / "png"
    assert run(["animate", *keys, "-o", out, "--frames", 4, *TINY]) == 0
    assert run(["animate", *keys, "-o", out, "--frames", 2, *TINY]) == 0
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "frame-0000.png", "frame-0001.png"]
    # the marker makes it morph's folder: a file the user adds there is kept, never touched
    (out / "mine.txt").write_text("x")
    assert run(["animate", *keys, "-o", out, "--frames", 3, *TINY]) == 0
    assert (out / "mine.txt").read_text() == "x"
    assert len(list(out.glob("frame-*.png"))) == 3
    # without the marker, a folder with a foreign file is refused
    (out / MARKER).unlink()
    assert_refused(capsys, root, ["animate", *keys, "-o", out, "--frames", 2, *TINY],
                   "other files")


def test_library_export_does_not_mix_sequences(tmp_path):
    keys = write_keyframes(tmp_path)
    m = MeshMorph.from_files(keys)
    out = tmp_path / "frames"
    assert len(export_morph(m, out, n_frames=5)) == 5
    assert len(export_morph(m, out, n_frames=2)) == 2
    assert sorted(p.name for p in out.glob("frame-*")) == ["frame-0000.ply", "frame-0001.ply"]
    with pytest.raises(MorphError, match="holding an input"):
        export_morph(m, tmp_path, n_frames=2)


def test_output_file_equal_to_an_input_is_an_error(tmp_path):
    from morph.io.meshes import write_mesh

    keys = write_keyframes(tmp_path)
    before = snapshot(tmp_path)
    with pytest.raises(MorphError, match="is an input"):
        write_mesh(keys[0], np.zeros((3, 3)), np.array([[0, 1, 2]]), inputs=keys)
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("command", ["figures", "demo", "modes"])
def test_every_command_refuses_the_current_folder(sandbox, capsys, command):
    root, work, keys = sandbox
    args = {"modes": ["modes", *keys], "demo": ["demo", "--size", "32x32"],
            "figures": ["figures"]}[command]
    assert_refused(capsys, root, [*args, "-o", "."], "refusing")
    assert_refused(capsys, root, [*args, "-o", work / "notes.txt"],
                   "unsupported output type" if command != "figures" else "not a folder")


@pytest.mark.parametrize("name", ["a.gif", "a.mp4"])
def test_existing_file_is_replaced_only_on_success(sandbox, capsys, name):
    root, work, keys = sandbox
    out = root / name
    out.write_bytes(b"old")
    bad = work / "bad.ply"
    bad.write_bytes(b"ply\nformat nonsense\n")
    assert_refused(capsys, root, ["animate", keys[0], bad, "-o", out, *TINY], "bad.ply")
    assert run(["animate", *keys, "-o", out, "--frames", 2, *TINY]) == 0
    assert out.read_bytes() != b"old" and not temporaries(root)


@pytest.mark.parametrize("name", ["a.glb", "a.gltf", "a.usda", "a.usdc"])
def test_existing_animation_file_is_replaced_only_on_success(sandbox, capsys, name):
    root, work, keys = sandbox
    out = root / name
    out.write_bytes(b"old")
    bad = work / "bad.ply"
    bad.write_bytes(b"ply\nformat nonsense\n")
    assert_refused(capsys, root, ["export", keys[0], bad, "-o", out], "bad.ply")
    assert_refused(capsys, root, ["export", *keys, "-o", keys[0].with_suffix(".glb").parent
                                  / keys[1].name], "unknown output format")
    assert_refused(capsys, root, ["export", *keys, "-o", root / "nope" / name],
                   "does not exist")
    assert run(["export", *keys, "-o", out, "--frames", 3]) == 0
    assert out.read_bytes() != b"old" and not temporaries(root)


@pytest.mark.parametrize("name", ["a.png", "a.svg", "a.pdf"])
def test_existing_figure_is_replaced_only_on_success(sandbox, capsys, name):
    root, work, keys = sandbox
    out = root / name
    out.write_bytes(b"old")
    bad = work / "bad.ply"
    bad.write_bytes(b"ply\nformat nonsense\n")
    assert_refused(capsys, root, ["plot", "distances", keys[0], bad, "-o", out], "bad.ply")
    assert_refused(capsys, root, ["plot", "distances", *keys, "-o", root / "nope" / name],
                   "does not exist")
    tps = work / "s.tps"
    tps.write_text("LM=3\n1 2\n3 4\n5 7\nLM=3\n1 2\n3 5\n6 6\n")
    assert_refused(capsys, root, ["plot", "mds", tps, "-o", tps], "must end in")
    assert run(["plot", "distances", *keys, "-o", out]) == 0
    assert out.read_bytes() != b"old" and not temporaries(root)


def test_animation_file_equal_to_an_input_is_refused(sandbox, capsys):
    root, work, keys = sandbox
    glb = root / "keys.glb"
    assert run(["export", *keys, "-o", glb, "--frames", 3]) == 0
    capsys.readouterr()
    assert_refused(capsys, root, ["export", glb, "-o", glb], "is an input")
    assert_refused(capsys, root, ["export", glb, "--shape-keys", "0", "-o", glb], "is an input")


def test_output_checked_before_the_morph_is_built(sandbox, capsys, monkeypatch):
    root, work, keys = sandbox

    def never(*args, **kwargs):
        raise AssertionError("the morph was built before the output was checked")

    monkeypatch.setattr(MeshMorph, "from_files", never)
    assert_refused(capsys, root, ["animate", *keys, "-o", root / "nope" / "a.gif", *TINY],
                   "does not exist")
    assert_refused(capsys, root, ["animate", *keys, "-o", ".", *TINY], "refusing")
    (root / "dir.gif").mkdir()
    assert_refused(capsys, root, ["animate", *keys, "-o", root / "dir.gif", *TINY], "folder")


def test_leftover_temporary_files_are_ignored_and_kept(sandbox):
    root, work, keys = sandbox
    out = root / "seq"
    assert run(["export", *keys, "-o", out, "--frames", 2]) == 0
    stray = out / f"{TMP_PREFIX}killed-run"  # as SIGKILL would leave it
    stray.write_text("x")
    side = root / f"{TMP_PREFIX}a-xyz.gif"
    side.write_text("y")
    assert run(["export", *keys, "-o", out, "--frames", 3]) == 0
    assert run(["animate", *keys, "-o", root / "a.gif", "--frames", 2, *TINY]) == 0
    assert stray.read_text() == "x" and side.read_text() == "y"


# -- faults ----
def _limited(limit_bytes: int):
    def preexec():
        import resource

        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return preexec


@pytest.mark.slow
@pytest.mark.parametrize("name", ["a.mp4", "a.gif", "a.glb", "a.usdc"])
def test_disk_full_keeps_the_old_file(sandbox, name):
    root, work, keys = sandbox
    out = root / name
    out.write_bytes(b"old good file")
    subprocess.run([sys.executable, "-c", "import pyvista"], check=True)  # font caches, unlimited
    command = (["animate", "--size", "128x128", "--quiet"] if name[-3:] in ("mp4", "gif")
               else ["export"])
    result = subprocess.run([EXE, command[0], *map(str, keys), "-o", str(out), "--frames",
                             "60", *command[1:]], capture_output=True, text=True,
                            preexec_fn=_limited(3000), timeout=120)
    assert result.returncode == 2, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    assert out.read_bytes() == b"old good file"
    assert not temporaries(root)


@pytest.mark.slow
def test_two_concurrent_runs_do_not_clash(sandbox):
    root, work, keys = sandbox
    out = root / "same.gif"
    cmd = [EXE, "animate", *map(str, keys), "-o", str(out), "--frames", "12", *TINY]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    results = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], results
    import imageio.v3 as iio

    assert iio.imread(out).shape[0] == 12
    assert not temporaries(root)


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129),
                                           (signal.SIGINT, 130)])
@pytest.mark.parametrize("name", ["a.mp4", "frames"])
def test_signals_remove_temporary_files(sandbox, sig, code, name):
    root, work, keys = sandbox
    out = root / name
    proc = subprocess.Popen([EXE, "animate", *map(str, keys), "-o", str(out), "--frames",
                             "20000", *TINY], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=default_sigint)

    def rendering() -> bool:  # frames are being written: the temporary output has content
        for tmp in map(Path, temporaries(root)):
            if (tmp.is_dir() and any(tmp.iterdir())) or (tmp.is_file() and tmp.stat().st_size):
                return True
        return False

    interrupt_when_ready(proc, rendering, sig, code)
    assert not out.exists() and not temporaries(root)


@pytest.mark.parametrize(("stop", "code", "words"), [
    ("interrupt", 130, "interrupted"), ("terminate", 143, "terminated by SIGTERM")])
def test_a_stop_while_parsing_is_one_line(monkeypatch, capsys, stop, code, words):
    """Parsing already imports the rendering libraries (colour checks: about a second): a
    Ctrl-C or SIGTERM there is one line and the signal's exit code, not their traceback
    (seen: Ctrl-C 0.8 s after start printed matplotlib's import traceback)."""
    import importlib

    from morph.errors import Terminated

    cli_main = importlib.import_module("morph.cli.main")  # the module (morph.cli.main is
    # also the name of its function, re-exported by morph.cli)

    class Stopped:
        def parse_args(self, argv):
            if stop == "interrupt":
                raise KeyboardInterrupt
            raise Terminated(signal.SIGTERM)

    monkeypatch.setattr(cli_main, "build_parser", Stopped)
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    assert cli_main.main(["animate", "a.obj", "b.obj"]) == code
    err = capsys.readouterr().err
    assert err.strip() == f"morph: error: {words}, no output written"
    assert {s: signal.getsignal(s) for s in before} == before  # handlers restored


def test_broken_pipe_is_quiet(sandbox):
    root, work, keys = sandbox
    result = subprocess.run(f"{EXE} info {' '.join(map(str, keys))} | head -1", shell=True,
                            capture_output=True, text=True, timeout=120)
    assert result.stdout.count("\n") == 1
    assert result.stderr == ""


@pytest.mark.slow
def test_successful_run_prints_nothing_on_stderr(sandbox):
    root, work, keys = sandbox
    for args in (["animate", "-o", str(root / "a.mp4"), "--frames", "3", *TINY],
                 ["info"], ["export", "-o", str(root / "e"), "--frames", "2"]):
        result = subprocess.run([EXE, args[0], *map(str, keys), *args[1:]],
                                capture_output=True, text=True, timeout=120)
        assert result.returncode == 0 and result.stderr == "", result.stderr


# -- bad numbers and names ----
BAD_OPTIONS = [
    (["--fps", "inf"], "--fps"), (["--fps", "1e-9"], "--fps"), (["--fps", "nan"], "--fps"),
    (["--duration", "inf"], "--duration"), (["--duration", "1e9"], "--duration"),
    (["--frames", "1000000000"], "--frames"), (["--zoom", "inf"], "--zoom"),
    (["--zoom", "0"], "--zoom"), (["--azimuth", "nan"], "--azimuth"),
    (["--elevation", "1e300"], "--elevation"), (["--tension", "2"], "--tension"),
    (["--tension", "tight"], "--tension"),
    (["--camera-position", "0,0,nan,0,0,0,0,1,0"], "--camera-position"),
    (["--camera-position", "0,0,5,0,0,0,0,0,0"], "view-up"),
    (["--camera-position", "0,0,5,0,0,0,0,0,1"], "parallel"),
    (["--camera-position", "1,1,1,1,1,1,0,1,0"], "coincide"),
    (["--color", "notacolour"], "--color"), (["--background", "#12"], "--background"),
    (["--times", "0,1e-200,2e-200"], "times"), (["--times", "0,1e-12,1"], "too close"),
    (["--times", "0,0.001,1"], "too uneven"), (["--times", "0,inf,2"], "times"),
    (["--times", "0,1,x"], "--times"), (["--size", "0x0"], "--size"),
    (["--size", "100000x100000"], "--size"),
    (["--duration", "3000", "--size", "8000x8000"], "hours"),
]


@pytest.mark.parametrize(("extra", "expected"), BAD_OPTIONS, ids=[" ".join(b[0]) for b in
                                                                   BAD_OPTIONS])
def test_bad_options(sandbox, capsys, extra, expected):
    root, work, keys = sandbox
    assert_refused(capsys, root, ["animate", *keys, "-o", root / "a.gif", *TINY, *extra],
                   expected)


def test_modes_sigma_must_be_finite(sandbox, capsys):
    root, work, keys = sandbox
    assert_refused(capsys, root, ["modes", *keys, "-o", root / "m.gif", "--sigma", "inf"],
                   "--sigma")


def test_file_name_with_a_newline_gives_one_line(sandbox, capsys):
    root, work, keys = sandbox
    odd = work / "bad\nname.ply"
    odd.write_bytes(b"garbage")
    assert_refused(capsys, root, ["animate", keys[0], odd, "-o", root / "a.gif", *TINY],
                   "bad\\nname.ply")


# -- meshes that are valid but unusual ----
def test_zero_area_face_gets_zero_weight():
    v, f = small_tube(6, 5)
    f = f.copy()
    f[0] = [f[0, 0], f[0, 0], f[0, 1]]  # a repeated index, as decimation leaves
    m = MeshMorph([bend(v, 0), bend(v, 1.0)], faces=f)
    assert np.all(np.isfinite(m.weights)) and np.all(m.weights > 0)
    assert np.allclose(m.frame(1.0), bend(v, 1.0), atol=1e-12)


def test_unreferenced_vertex_follows_and_does_not_crash():
    from morph.render import RenderStyle, render_still

    v, f = small_tube(6, 5)
    far = np.array([[50.0, 50.0, 50.0]])
    keys = [np.vstack([bend(v, a), far]) for a in (0.0, 1.0)]
    m = MeshMorph(keys, faces=f)
    assert m.frames([0.0, 0.5, 1.0]).shape == (3, len(v) + 1, 3)
    assert np.allclose(m.frame(0.0), keys[0], atol=1e-12)
    img = render_still(keys[0], f, style=RenderStyle(size=(64, 64)))
    assert (img.astype(int).sum(axis=2) < 600).mean() > 0.05  # not shrunk to a dot


@pytest.mark.parametrize("space", ["deformation", "kendall"])
@pytest.mark.parametrize("scale", [1e-30, 1e-150, 1e150, 1e200])
def test_extreme_coordinate_scales(scale, space):
    import warnings

    v, f = small_tube(6, 5)
    keys = [bend(v, 0.0), bend(v, 1.0), bend(v, 2.0)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = MeshMorph([k * scale for k in keys], faces=f, space=space)
        fr = m.frames([0.0, 0.5, 1.0, 2.0])
        ref = MeshMorph(keys, faces=f, space=space).frames([0.0, 0.5, 1.0, 2.0])
    assert m.space == space
    assert np.allclose(fr / scale, ref, atol=1e-12)


# -- the API ----
@pytest.fixture(scope="module")
def tiny_morph():
    v, f = small_tube(6, 5)
    return MeshMorph([bend(v, 0.0), bend(v, 1.0)], faces=f)


def test_api_bad_arrays(tiny_morph):
    v, f = small_tube(6, 5)
    for bad in (bend(v, 0).astype(complex), np.empty((0, 3)), np.array([["a", "b", "c"]]),
                np.ones((len(v), 3), dtype=bool)):
        with pytest.raises(InvalidInputError):
            MeshMorph([bad, bend(v, 1.0)], faces=f)
    ints = np.round(bend(v, 0) * 100).astype(int)
    assert MeshMorph([ints, ints * 2], faces=f).frame(0.0).dtype == np.float64


def test_api_frames_arguments(tiny_morph):
    m = tiny_morph
    assert m.frames([]).shape == (0, m.n_vertices, 3)
    with pytest.raises(InvalidInputError, match="chunk"):
        list(m.iter_frames([0.0, 1.0], chunk=0))
    for dtype in (int, np.int32, complex, "U3"):
        with pytest.raises(InvalidInputError, match="dtype"):
            m.frames([0.5], dtype=dtype)
    assert m.frames([0.5], dtype=np.float32).dtype == np.float32
    with pytest.raises(InvalidInputError):
        m.frames([0.5 + 1j])
    with pytest.raises(InvalidInputError, match="memory"):
        m.frames(np.zeros(10**9 // 4))  # ~ 100 GiB of frames, refused before allocation
    with pytest.raises(InvalidInputError):
        m.sample_times(10**9)
    with pytest.raises(InvalidInputError):
        m.sample_times(2.5)


def test_api_frechet_mean_arguments(tiny_morph):
    shapes = list(tiny_morph.keyframes)
    for kwargs in ({"max_iter": -1}, {"max_iter": 2.5}, {"tol": 0}, {"tol": float("nan")}):
        with pytest.raises(InvalidInputError):
            frechet_mean(shapes, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zero iterations: not converged, by request
        assert frechet_mean(shapes, max_iter=0).n_iter == 0


def test_api_render_arguments(tiny_morph, tmp_path):
    from morph.render import Camera, RenderStyle, render_frames

    for kwargs in ({"size": (0, 0)}, {"size": (100000, 100000)}, {"size": (64.5, 64)},
                   {"size": "big"}, {"color": "nope"}, {"background": 3}):
        with pytest.raises(InvalidInputError):
            RenderStyle(**kwargs)
    for kwargs in ({"up": "w"}, {"zoom": 0}, {"zoom": float("inf")}, {"azimuth": float("nan")},
                   {"position": ((0, 0, 1), (0, 0, 0), (0, 0, 0))}, {"view_angle": 180}):
        with pytest.raises(InvalidInputError):
            Camera(**kwargs)
    with pytest.raises(InvalidInputError, match="no frames"):
        render_frames(iter([]), tiny_morph.faces, tmp_path / "a.gif", n_frames=0,
                      bounds=np.array([[0, 0, 0], [1, 1, 1.0]]))
    assert list(tmp_path.iterdir()) == []


# -- a generated corpus ----
@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(option=st.sampled_from(["--fps", "--zoom", "--azimuth", "--elevation", "--duration"]),
       value=st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                       st.text(max_size=8)))
def test_generated_numbers_never_crash(sandbox, option, value):
    root, work, keys = sandbox
    before = snapshot(root)
    out = root / "g.gif"
    code = run(["animate", *keys, "-o", out, "--frames", 1, "--size", "16x16", "--quiet",
                f"{option}={value}"])
    assert code in (0, 2)
    if code == 0:
        out.unlink()
    assert snapshot(root) == before and not temporaries(root)


@settings(max_examples=30, deadline=None)
@given(times=st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=3,
                      max_size=3))
def test_generated_times_never_crash(times):
    v, f = small_tube(6, 5)
    keys = [bend(v, 0.0), bend(v, 0.7), bend(v, 1.4)]
    try:
        m = MeshMorph(keys, faces=f, times=times)
    except InvalidInputError:
        return
    fr = m.frames(m.sample_times(5))
    assert np.all(np.isfinite(fr))
    assert np.allclose(m.frame(m.times[1]), keys[1], atol=1e-8)


def _corrupt_files(folder: Path, good: Path) -> list[Path]:
    data = good.read_bytes()
    rng = np.random.default_rng(3)
    out = []
    for i, blob in enumerate([data[: len(data) // 2], data[:40], b"",
                              rng.integers(0, 256, 4000, dtype=np.uint8).tobytes(),
                              b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n",
                              b"v 1 2 3\nv 4 5\nf 1 2 9\n", b"\x00" * 1000]):
        for suffix in (".ply", ".obj", ".off"):
            p = folder / f"bad{i}{suffix}"
            p.write_bytes(blob)
            out.append(p)
    fifo = folder / "fifo.ply"
    os.mkfifo(fifo)
    return [*out, fifo, Path("/dev/zero"), folder, folder / "x.stl"]


def test_malformed_keyframe_files(sandbox, capsys):
    root, work, keys = sandbox
    bad_dir = root / "bad"
    bad_dir.mkdir()
    (bad_dir / "x.stl").write_bytes(b"solid x\nendsolid x\n")
    other = write_keyframes(bad_dir, 1, name="other")[0]  # another vertex count? same mesh
    v, f = small_tube(5, 4)
    mismatched = bad_dir / "small.ply"
    trimesh.Trimesh(v, f, process=False).export(mismatched)
    for bad in [*_corrupt_files(bad_dir, keys[0]), mismatched]:
        assert_refused(capsys, root, ["animate", keys[0], bad, "-o", root / "a.gif", *TINY],
                       "error")
    assert other.exists()


def test_stopping_signals_raised_in_finalizers_print_no_traceback():
    """A signal's exception raised inside a finalizer (VTK objects' __del__) is dropped by
    Python with a printed traceback: main's unraisable hook keeps stderr to its one line (the
    signal is recorded and raised where it can land); other unraisables still reach Python's
    hook."""
    import types

    from morph.cli.main import quiet_unraisable
    from morph.errors import Terminated

    seen = []
    hook = quiet_unraisable(seen.append)
    for exc in (Terminated(15), KeyboardInterrupt(), RuntimeError("real")):
        hook(types.SimpleNamespace(exc_value=exc))
    assert [type(u.exc_value) for u in seen] == [RuntimeError]
