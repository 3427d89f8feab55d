"""Scale (issue 11): many keyframes, parallel and distributed rendering, analysis on a cluster."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh
from conftest import bend, default_sigint, interrupt_when_ready, small_tube

from morph import MeshMorph, distance_matrix, frechet_mean
from morph.cli import main
from morph.curves.velocities import development_counts, spline_slope_weights
from morph.errors import InvalidInputError
from morph.output import TMP_PREFIX
from morph.render import RenderStyle, render_morph

EXE = str(Path(sys.executable).with_name("morph"))


def _walk(n_keys: int, seed: int = 0):
    """A captured-sequence-like set: a tube bending, twisting and moving a little per frame."""
    v, f = small_tube(6, 5)
    rng = np.random.default_rng(seed)
    angle = np.cumsum(rng.normal(0, 0.15, n_keys))
    twist = np.cumsum(rng.normal(0, 0.1, n_keys))
    return [bend(v, a, t) + 0.05 * j for j, (a, t) in enumerate(zip(angle, twist,
                                                                       strict=True))], f


def test_many_keyframes_are_reproduced_and_the_band_stays_bounded():
    """K = 80: every keyframe is reproduced exactly, the fast evaluation equals the full-array
    oracle, each segment's basis has at most 4 control points whatever K, and the development
    band is far narrower than K."""
    keys, faces = _walk(80)
    m = MeshMorph(keys, faces, space="kendall")
    np.testing.assert_allclose(m.frames(m.times), np.stack(keys), atol=1e-9)
    ts = np.linspace(0, 79, 37)
    np.testing.assert_allclose(m.frames(ts), m.reference_frames(ts), atol=1e-11)
    assert m.segments.bases.shape[:2] == (79, 13)  # 4 control points + ones, per segment
    wts = spline_slope_weights(m.times, False)
    nf, nb = development_counts(wts, np.ones(79), False)
    assert max(nf.max(), nb.max()) < 35


# -- parallel rendering -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def tube_morph():
    keys, faces = _walk(4)
    return MeshMorph(keys, faces)


def _digest(path: Path) -> str:
    if path.is_dir():
        return hashlib.md5(b"".join(p.read_bytes() for p in sorted(path.glob("*.png")))).hexdigest()
    return hashlib.md5(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("name", ["a.gif", "frames"])
def test_jobs_give_bit_identical_output(tmp_path, tube_morph, name):
    style = RenderStyle(size=(96, 64), show_time=True, floor=True)
    (tmp_path / "one").mkdir()
    (tmp_path / "two").mkdir()
    one = render_morph(tube_morph, tmp_path / "one" / name, n_frames=21, style=style,
                       quiet=True, jobs=1)
    two = render_morph(tube_morph, tmp_path / "two" / name, n_frames=21, style=style,
                       quiet=True, jobs=2)
    assert one.n_frames == two.n_frames == 21
    assert one.cameras == two.cameras
    assert _digest(one.path) == _digest(two.path)


def test_render_evaluates_frames_once_unless_they_do_not_fit(tmp_path, tube_morph, monkeypatch):
    """Under the cache budget the bounds pass and the render share one evaluation; above it the
    frames are streamed twice. The pictures are the same either way."""
    import morph.render.scene as scene

    calls = []
    real = tube_morph.frames
    monkeypatch.setattr(tube_morph, "frames",
                        lambda ts, dtype=np.float64: calls.append(len(ts)) or real(ts, dtype))
    style = RenderStyle(size=(96, 64))
    once = render_morph(tube_morph, tmp_path / "once.gif", n_frames=40, style=style, quiet=True)
    assert calls == [40]
    calls.clear()
    monkeypatch.setattr(scene, "FRAME_CACHE_BYTES", 0)
    twice = render_morph(tube_morph, tmp_path / "twice.gif", n_frames=40, style=style,
                         quiet=True)
    assert sum(calls) == 80 and max(calls) <= 32
    # Chunks take different (equally exact) BLAS paths: the same frames to rounding.
    np.testing.assert_allclose(np.array(once.cameras), np.array(twice.cameras), rtol=1e-12)
    a, b = (np.stack(iio.imread(p, index=None)).astype(int) for p in (once.path, twice.path))
    assert a.shape == b.shape and np.abs(a - b).max() <= 1


def test_jobs_errors(tmp_path, tube_morph, capsys, monkeypatch):
    monkeypatch.setattr("morph.render.parallel.CONNECT_TIMEOUT", 1.0)
    with pytest.raises(InvalidInputError, match="jobs"):
        render_morph(tube_morph, tmp_path / "a.gif", n_frames=3, jobs=-1)
    keys, faces = _walk(3)
    paths = []
    for j, k in enumerate(keys):
        paths.append(tmp_path / f"k{j}.ply")
        trimesh.Trimesh(k, faces, process=False).export(paths[-1])
    args = ["animate", *map(str, paths), "-o", str(tmp_path / "b.gif"), "--size", "32x32",
            "--frames", "4", "--quiet"]
    with pytest.raises(SystemExit) as exc:
        main([*args, "--jobs", "-1"])
    assert exc.value.code == 2 and "--jobs" in capsys.readouterr().err
    assert main([*args, "--jobs", "0"]) == 0 and (tmp_path / "b.gif").exists()
    # An unreachable scheduler: one line, no output, the old file untouched.
    before = (tmp_path / "b.gif").read_bytes()
    assert main([*args, "--scheduler", "tcp://127.0.0.1:1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "scheduler" in err[0]
    assert (tmp_path / "b.gif").read_bytes() == before
    # A malformed address: the same, at once.
    assert main([*args, "--scheduler", "nonsense"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "scheduler address 'nonsense'" in err[0]
    assert (tmp_path / "b.gif").read_bytes() == before
    assert not [p for p in os.listdir(tmp_path) if p.startswith(TMP_PREFIX)]


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_signals_stop_every_worker(tmp_path, sig, code):
    keys, faces = _walk(3)
    paths = []
    for j, k in enumerate(keys):
        paths.append(tmp_path / f"k{j}.ply")
        trimesh.Trimesh(k, faces, process=False).export(paths[-1])
    out = tmp_path / "a.mp4"
    env = {**os.environ, "MPLCONFIGDIR": str(tmp_path / "cache")}
    proc = subprocess.Popen([EXE, "animate", *map(str, paths), "-o", str(out), "--frames",
                             "20000", "--size", "64x64", "--quiet", "--jobs", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True, preexec_fn=default_sigint)

    def temporaries():
        return [tmp_path / p for p in os.listdir(tmp_path) if p.startswith(TMP_PREFIX)]

    interrupt_when_ready(proc, lambda: any(p.stat().st_size for p in temporaries()), sig, code)
    assert not out.exists() and not temporaries()
    # Nothing of that run is left in its session (the workers were stopped with it).
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        pytest.fail("worker processes outlived the interrupted run")


# -- Dask ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def threaded_client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        yield client


def test_distances_and_mean_on_a_cluster_equal_the_local_ones(threaded_client):
    rng = np.random.default_rng(5)
    base = rng.normal(size=(12, 3))
    shapes = [base + 0.2 * rng.normal(size=base.shape) for _ in range(11)]
    local = distance_matrix(shapes)
    remote = distance_matrix(shapes, client=threaded_client, block=3)  # 4 x 4 blocks
    np.testing.assert_allclose(remote, local, atol=1e-13)
    assert np.array_equal(remote, remote.T)
    m_local = frechet_mean(shapes)
    m_remote = frechet_mean(shapes, client=threaded_client, block=4)
    np.testing.assert_allclose(m_remote.mean, m_local.mean, atol=1e-12)
    assert m_remote.n_iter == m_local.n_iter
    np.testing.assert_allclose(m_remote.variance, m_local.variance, rtol=1e-12)
    with pytest.raises(InvalidInputError, match="client"):
        distance_matrix(shapes, client="tcp://nowhere")
    with pytest.raises(InvalidInputError, match="block"):
        frechet_mean(shapes, client=threaded_client, block=0)


@pytest.mark.slow
def test_render_on_a_dask_cluster_is_bit_identical(tmp_path, tube_morph):
    distributed = pytest.importorskip("distributed")
    style = RenderStyle(size=(96, 64))
    one = render_morph(tube_morph, tmp_path / "one.gif", n_frames=17, style=style, quiet=True)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:
        remote = render_morph(tube_morph, tmp_path / "dask.gif", n_frames=17, style=style,
                              quiet=True, scheduler=cluster.scheduler_address)
    assert remote.n_frames == 17
    assert _digest(one.path) == _digest(remote.path)


def test_default_jobs_follow_the_cores(monkeypatch):
    from morph.cli.inputs import default_jobs

    monkeypatch.setattr("morph.machine.available_cores", lambda: 2)
    assert default_jobs() == 1
    monkeypatch.setattr("morph.machine.available_cores", lambda: 16)
    assert default_jobs() == 16
