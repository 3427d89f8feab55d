"""Files and settings an attacker or a careless user gives (issue 20): nothing outside a glTF's
folder is read, no declared count allocates before it is checked, no traceback, no hang, no
silent change of meaning, nothing lost.

Every CLI case asserts exit code 2 (or the expected one), one line on stderr and no output.
"""

from __future__ import annotations

import json
import os
import resource
import signal
import socket
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import write_keyframes

from morph import LandmarkMorph, MeshMorph, tangent_pca
from morph.cli import main
from morph.errors import (
    InputWarning,
    InvalidInputError,
    KeyframeError,
    LandmarkFileError,
    ResourceError,
)
from morph.io.gltf import load_shape_keys, read_gltf
from morph.io.landmarks import load_landmarks, write_tps
from morph.machine import physical_memory
from morph.output import TMP_PREFIX

EXE = str(Path(sys.executable).with_name("morph"))
SECRET = "root:x:0:0:secret-marker"


def cli(capsys, args, code: int = 2) -> str:
    """Run the CLI in-process; check the exit code and a one-line, traceback-free stderr."""
    try:
        got = main([str(a) for a in args])
    except SystemExit as exc:
        got = int(exc.code)
    err = capsys.readouterr().err
    assert got == code, err
    if code == 2:
        assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    return err


@pytest.fixture(scope="module")
def shape_key_file(tmp_path_factory) -> tuple[dict, bytes]:
    """The JSON and the buffer of a glTF with shape keys, written by morph."""
    folder = tmp_path_factory.mktemp("gltf")
    keys = write_keyframes(folder)
    out = folder / "keys.glb"
    assert main(["export", *map(str, keys), "-o", str(out), "--frames", "4"]) == 0
    doc, buffers = read_gltf(out)
    return doc, buffers[0]


def external(folder: Path, doc: dict, blob: bytes, uri: str, name: str | None = None,
             gltf: str = "evil.gltf") -> Path:
    """A .gltf in ``folder`` whose buffer is ``uri``; ``name``: write the blob there."""
    doc = json.loads(json.dumps(doc))
    doc["buffers"] = [{"byteLength": len(blob), "uri": uri}]
    if name is not None:
        (folder / name).write_bytes(blob)
    path = folder / gltf
    path.write_text(json.dumps(doc))
    return path


# -- 1. a glTF reads nothing outside its folder -----------------------------------------------
@pytest.mark.parametrize("uri", ["/etc/passwd", "../outside.bin", "..%2Foutside.bin",
                                 "file:///etc/passwd", "/dev/zero", "/dev/stdin",
                                 "sub/../../outside.bin", "link.bin", "fifo.bin",
                                 "http://127.0.0.1:1/x.bin", "short.bin", "folder"])
def test_gltf_buffers_outside_the_folder_or_special_are_refused(tmp_path, capsys,
                                                                shape_key_file, uri):
    doc, blob = shape_key_file
    (tmp_path / "outside.bin").write_text(SECRET * 1000)
    inner = tmp_path / "in"
    inner.mkdir()
    (inner / "link.bin").symlink_to(tmp_path / "outside.bin")
    os.mkfifo(inner / "fifo.bin")
    (inner / "short.bin").write_bytes(blob[:10])
    (inner / "folder").mkdir()
    path = external(inner, doc, blob, uri)
    out = tmp_path / "out.glb"
    for command in (["info", path], ["export", path, "-o", out]):
        err = cli(capsys, command)
        assert "evil.gltf" in err
    assert not out.exists()
    assert not list(tmp_path.rglob(f"{TMP_PREFIX}*"))


def test_gltf_keyframes_read_by_trimesh_are_checked_too(tmp_path, capsys, shape_key_file):
    doc, blob = shape_key_file
    good = tmp_path / "good.gltf"
    plain = json.loads(json.dumps(doc))
    plain["meshes"][0]["primitives"][0].pop("targets")
    plain["meshes"][0].pop("weights", None)
    plain.pop("animations", None)
    external(tmp_path, plain, blob, "data.bin", "data.bin", gltf="good.gltf")
    evil = external(tmp_path, plain, blob, "/etc/passwd", gltf="evil.gltf")
    err = cli(capsys, ["animate", good, evil, "-o", tmp_path / "x.gif", "--size", "32x32"])
    assert "evil.gltf" in err and "/etc/passwd" in err
    assert not (tmp_path / "x.gif").exists()


def test_percent_encoded_buffer_names_are_decoded(tmp_path, capsys, shape_key_file):
    doc, blob = shape_key_file
    path = external(tmp_path, doc, blob, "my%20buffer.bin", "my buffer.bin", gltf="ok.gltf")
    keys, _, names = load_shape_keys(path)
    assert len(keys) == len(doc["meshes"][0]["primitives"][0]["targets"]) + 1
    out = tmp_path / "copy.glb"
    cli(capsys, ["export", path, "-o", out], code=0)
    assert SECRET.encode() not in out.read_bytes()


# -- 2. declared counts are checked before anything is allocated ------------------------------
def _limited_memory(limit: int):
    def preexec():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    return preexec


@pytest.mark.parametrize(("name", "content", "expected"), [
    ("huge.nts", "1 1000000000 16 0", "declares 1000000000 × 16 values"),
    ("huge.tps", "LM=1000000000\n1 2\n", "1000000000 landmarks declared"),
    ("labels.nts", "1 100000000L 6 0\na b c\n", "fields), the file holds"),
    ("curve.tps", "LM=3\n1 2\n3 4\n5 6\nPOINTS=999999999\n", "curve points declared"),
])
@pytest.mark.slow
def test_tiny_files_declaring_huge_counts_fail_fast(tmp_path, name, content, expected):
    path = tmp_path / name
    path.write_text(content)
    proc = subprocess.run([EXE, "info", str(path)], capture_output=True, text=True, timeout=60,
                          preexec_fn=_limited_memory(1 << 30))
    assert proc.returncode == 2, proc.stderr
    assert expected in proc.stderr and "memory" not in proc.stderr


def _gltf_with_accessor(tmp_path: Path, shape_key_file, change) -> Path:
    doc, blob = shape_key_file
    doc = json.loads(json.dumps(doc))
    change(doc)
    path = tmp_path / "bad.gltf"
    external(tmp_path, doc, blob, "data.bin", "data.bin", gltf="bad.gltf")
    return path


@pytest.mark.parametrize("case", ["no view, huge count", "count past the view", "index -1",
                                  "index past the end", "signed sparse indices",
                                  "sparse past the count", "string count", "bool index",
                                  "view past the buffer", "stride below an element"])
def test_gltf_accessors_are_checked_before_allocation(tmp_path, capsys, shape_key_file, case):
    def change(doc):
        prim = doc["meshes"][0]["primitives"][0]
        target = prim["targets"][0]["POSITION"]
        acc = doc["accessors"][target]
        if case == "no view, huge count":
            acc.pop("bufferView")
            acc["count"] = 300_000_000
        elif case == "count past the view":
            acc["count"] = 300_000_000
        elif case == "index -1":
            prim["targets"][0]["POSITION"] = -1
        elif case == "index past the end":
            prim["attributes"]["POSITION"] = 10**6
        elif case in ("signed sparse indices", "sparse past the count"):
            acc["sparse"] = {"count": 1 if case == "signed sparse indices" else 10**9,
                             "indices": {"bufferView": 0,
                                         "componentType": 5122 if case ==
                                         "signed sparse indices" else 5125},
                             "values": {"bufferView": 0}}
        elif case == "string count":
            acc["count"] = "7"
        elif case == "bool index":
            prim["attributes"]["POSITION"] = True
        elif case == "view past the buffer":
            doc["bufferViews"][acc["bufferView"]]["byteLength"] = 10**9
        elif case == "stride below an element":
            doc["bufferViews"][acc["bufferView"]]["byteStride"] = 4

    path = _gltf_with_accessor(tmp_path, shape_key_file, change)
    with pytest.raises(KeyframeError, match="bad.gltf: not a valid glTF file"):
        load_shape_keys(path)
    cli(capsys, ["info", path])


def test_distance_matrix_beyond_the_memory_is_refused_with_its_estimate(tmp_path, capsys):
    n = int(np.sqrt(physical_memory() / 24)) + 2000  # half the memory at 24 bytes a pair
    rng = np.random.default_rng(0)
    path = tmp_path / "many.tps"
    write_tps(path, rng.normal(size=(n, 3, 2)) + [[0, 0], [1, 0], [0, 1]])
    err = cli(capsys, ["info", path, "--json"])
    assert f"all pairwise distances of {n:,} shapes" in err and "GB of memory" in err


def test_frame_targets_beyond_the_memory_are_refused_before_any_work(tmp_path, capsys):
    keys = write_keyframes(tmp_path)
    err = cli(capsys, ["export", *keys, "-o", tmp_path / "x.glb", "--targets", "frames",
                       "--frames", "90000"])
    assert "90,000 frame targets" in err and "GB of memory" in err
    assert not (tmp_path / "x.glb").exists()


def test_frame_targets_are_exact_and_their_normals_need_no_fit(tmp_path):
    from morph.export.targets import morph_targets

    m = MeshMorph.from_files(write_keyframes(tmp_path))
    ts = m.sample_times(30)
    mt = morph_targets(m, ts, 24, kind="frames")
    np.testing.assert_array_equal(mt.weights, np.eye(30))
    np.testing.assert_allclose(mt.base + mt.targets, m.frames(ts), atol=1e-12)
    assert mt.error < 1e-6 and mt.normal_error < 1e-6  # float32 rounding of the file


def test_landmark_frames_beyond_the_memory_raise_resource_error():
    m = LandmarkMorph(np.random.default_rng(1).normal(size=(3, 6, 2)))
    with pytest.raises(ResourceError, match="frames of 6 landmarks would need about"):
        m.frames(np.zeros(int(physical_memory() // (6 * 2 * 8 * 2)) + 10))


# -- 3. no traceback ------------------------------------------------------------------------
CORRUPT = {
    "empty.tps": "", "comment.tps": "COMMENT=nothing here\n\n",
    "long-header.csv": "specimen,landmark,x,y\n", "wide-header.csv": "id,x1,y1,x2,y2,x3,y3\n",
    "short-row.tps": "LM=3\n1\n3 4\n5 6\n",
    "short-row.csv": "id,x1,y1,x2,y2,x3,y3\na,1,2,3,4,5,6\nb,1,2,3,4,5\n",
    "short-long.csv": "specimen,landmark,x,y\na,1,0\n",
    "lm-inf.tps": "LM=inf\n1 2\n", "lm-neg.tps": "LM=-3\n1 2\n",
    "six.nts": "1 six 6 0\n", "dim-two.nts": "1 2 6 0 DIM=two\n1 2 3 4 5 6\n1 2 3 4 5 7\n",
    "negative.nts": "1 -2 6 0\n", "no-code.nts": "1 2 6 1\n",
    "dim4.nts": "1 2 8 0 DIM=4\n1 2 3 4 5 6 7 8\n1 2 3 4 5 6 7 9\n",
    "header-only.nts": "1 2 6\n", "inf.tps": "LM=3\n1 2\ninf 4\n5 6\n",
    "types.gltf": json.dumps({"meshes": [{"primitives": "abc"}]}),
    "types2.gltf": json.dumps({"meshes": [{"primitives": [{"attributes": 5,
                                                           "targets": [{}]}]}]}),
    "types3.gltf": json.dumps({"buffers": [{"uri": 5, "byteLength": 3}]}),
    "types4.gltf": json.dumps({"meshes": {"a": 1}}),
    "types5.gltf": json.dumps({"buffers": [{"uri": "data:,abc", "byteLength": "3"}]}),
    "nested.gltf": "[" * 100_000 + "]" * 100_000,
    "nested2.gltf": '{"a":' * 50_000 + "1" + "}" * 50_000,
    "bad-base64.gltf": json.dumps({"buffers": [{"uri": "data:;base64,@@@@",
                                                "byteLength": 3}]}),
    "short-glb.glb": "glTF\x02\x00\x00\x00\x40\x00\x00\x00",
}


@pytest.mark.parametrize("name", sorted(CORRUPT))
def test_corrupt_files_give_one_line_in_every_command(tmp_path, capsys, name):
    path = tmp_path / name
    path.write_text(CORRUPT[name], encoding="latin-1")
    commands = [["info", path], ["plot", "mds", path, "-o", tmp_path / "p.png"],
                ["procrustes", path, "-o", tmp_path / "a.tps"],
                ["animate", path, "-o", tmp_path / "a.gif", "--size", "32x32"]]
    if name.endswith((".gltf", ".glb")):
        commands = [["info", path], ["export", path, "-o", tmp_path / "e.glb"]]
    for command in commands:
        err = cli(capsys, command)
        assert name in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


def test_plots_of_too_few_shapes_give_one_line(tmp_path, capsys):
    one = tmp_path / "one.tps"
    one.write_text("LM=3\n1 2\n3 5\n6 1\n")
    two = tmp_path / "two.tps"
    two.write_text("LM=3\n1 2\n3 5\n6 1\nLM=3\n1 2\n3 4\n5 7\n")
    assert "at least 2 shapes" in cli(capsys, ["plot", "mds", one, "-o", tmp_path / "m.png"])
    cli(capsys, ["plot", "mds", two, "-o", tmp_path / "m.png"], code=0)
    for kind in ("pca", "scree", "modes"):
        cli(capsys, ["plot", kind, one, "-o", tmp_path / f"{kind}.png"])


@pytest.mark.parametrize("address", ["ws://127.0.0.1:1", "tls://127.0.0.1:1",
                                     "ucx://127.0.0.1:1", "inproc://x", "tcp://:", "http://x"])
def test_scheduler_addresses_other_than_tcp_are_refused_at_once(tmp_path, capsys, address):
    keys = write_keyframes(tmp_path)
    start = time.monotonic()
    err = cli(capsys, ["animate", *keys, "-o", tmp_path / "a.gif", "--size", "32x32",
                       "--frames", "4", "--scheduler", address])
    assert "scheduler" in err
    assert time.monotonic() - start < 10  # no connection attempt to stall on
    assert not (tmp_path / "a.gif").exists()


def _listener(answer: bytes | None):
    """A TCP server on 127.0.0.1 that accepts and then says ``answer`` or nothing, for a bounded
    time; returns its port and a stop function."""
    server = socket.create_server(("127.0.0.1", 0))
    server.settimeout(0.2)
    stop = threading.Event()
    held = []

    def serve():
        deadline = time.monotonic() + 60
        while not stop.is_set() and time.monotonic() < deadline:
            try:
                conn, _ = server.accept()
            except OSError:
                continue
            held.append(conn)
            if answer:
                conn.sendall(answer)
        for c in held:
            c.close()
        server.close()

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()

    def close():
        stop.set()
        thread.join(5)

    return server.getsockname()[1], close


@pytest.mark.slow
@pytest.mark.parametrize("answer", [None, b"HTTP/1.0 200 OK\r\n\r\nhello\r\n"])
def test_scheduler_handshake_is_bounded_against_services_that_are_not_dask(answer):
    pytest.importorskip("distributed")
    from morph.render.parallel import connect_scheduler

    port, close = _listener(answer)
    try:
        start = time.monotonic()
        with pytest.raises(InvalidInputError, match="127.0.0.1"):
            connect_scheduler(f"tcp://127.0.0.1:{port}", timeout=3)
        assert time.monotonic() - start < 15
    finally:
        close()


def test_api_inputs_that_used_to_raise_raw_errors():
    with pytest.raises(KeyframeError, match="no faces"):
        MeshMorph([np.empty((0, 3))] * 2, faces=np.empty((0, 3), int))
    with pytest.raises(KeyframeError, match="empty"):
        MeshMorph([np.empty((0, 3))] * 2, faces=np.array([[0, 1, 2]]))
    x = np.random.default_rng(0).normal(size=(5, 6, 3))
    with pytest.raises(InvalidInputError, match="`mean` must be a FrechetMean"):
        tangent_pca(x, mean=x[0])
    with pytest.raises(InvalidInputError, match="`n_components` must be a whole number"):
        tangent_pca(x, n_components=1.5)
    with pytest.raises(InvalidInputError, match="`n_components` must be a whole number"):
        tangent_pca(x, n_components=True)
    pca = tangent_pca(x)
    with pytest.raises(InvalidInputError, match="`a` must be finite"):
        pca.mode_shape(0, np.nan)


# -- 4. no silent change of meaning ---------------------------------------------------------
GOOD = "LM=3\n1 2\n3 5\n6 1\nID=a\nLM=3\n1 2\n3 4\n5 7\nID=b\nLM=3\n0 2\n3 5\n6 2\nID=c\n"
MISREAD = {
    "extra-line.tps": ("LM=3\n1 2\n3 5\n6 1\n7 7\nID=a\nLM=3\n1 2\n3 4\n5 7\n8 8\nID=b\n",
                       "may be too small"),
    "3d-under-lm.tps": ("LM=3\n1 2 1\n3 5 2\n6 1 3\nLM=3\n1 2 1\n3 4 2\n5 7 3\n", "LM3="),
    "mirror.tps": ("LM3=4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nID=a\n"
                   "LM3=4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nSCALE=-1\nID=b\n", "must be positive"),
    "numbered.csv": ("1,0,0,1,0,0,1,1,1,5\n2,0,0,2,0,0,1,1,1,4\n3,0,0,1,0,0,2,2,2,3\n",
                     "first column counts 1, 2, 3"),
    "duplicate.csv": ("specimen,landmark,x,y\na,1,0,0\na,2,1,0\na,3,0,1\na,3,0,5\n",
                      "landmark 3 appears twice (lines 4 and 5)"),
    "odd-one.tps": ("LM=4\n1 2\n3 5\n6 1\n1 1\nID=first\nLM=3\n1 2\n3 4\n5 7\nID=b\n"
                    "LM=3\n0 2\n3 5\n6 2\nID=c\n", "specimen 'first' has 4 landmarks, 2 of "
                    "the 3 specimens have 3"),
    "ambiguous.nts": ("1 2 6 0\n0 0 1 0 0 1\n0 0 2 0 0 1\n", "could be 2-D or 3-D"),
    "extra.nts": ("1 1 6 0 DIM=2\n0 0 1 0 0 1 9\n", "1 fields more than"),
}


@pytest.mark.parametrize("name", sorted(MISREAD))
def test_inputs_that_used_to_be_misread_are_errors(tmp_path, capsys, name):
    content, expected = MISREAD[name]
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(LandmarkFileError) as info:
        load_landmarks(path)
    assert expected in str(info.value) and name in str(info.value)
    assert expected in cli(capsys, ["info", path])


def test_lm_with_spaces_reads_every_specimen(tmp_path):
    path = tmp_path / "spaces.tps"
    path.write_text(GOOD.replace("LM=", "LM = "))
    lm = load_landmarks(path)
    assert lm.ids == ("a", "b", "c") and lm.coords.shape == (3, 3, 2)


def test_identical_shapes_have_no_modes(tmp_path, capsys):
    path = tmp_path / "same.tps"
    path.write_text("LM=3\n1 2\n3 5\n6 1\n" * 3)
    with pytest.raises(InvalidInputError, match="do not differ"):
        tangent_pca(load_landmarks(path).coords)
    assert "do not differ" in cli(capsys, ["plot", "pca", path, "-o", tmp_path / "p.png"])


def test_unreachable_tolerance_is_refused(tmp_path, capsys):
    keys = write_keyframes(tmp_path)
    err = cli(capsys, ["export", *keys, "-o", tmp_path / "x.glb", "--tolerance", "1e-300"])
    assert "cannot be met" in err
    assert not (tmp_path / "x.glb").exists()


# -- 5. signals are never lost ----------------------------------------------------------------
def test_a_signal_whose_exception_was_swallowed_still_stops_the_run(tmp_path, capsys,
                                                                     monkeypatch):
    """SIGTERM landing in a weakref callback: Python prints "Exception ignored" and goes on.
    The handler's record still stops the run before anything is written."""
    from morph.output import note_signal
    from morph.render import writers

    keys = write_keyframes(tmp_path)
    original = writers.GifWriter.append
    calls = []

    def append(self, rgb):
        calls.append(1)
        if len(calls) == 3:
            note_signal(signal.SIGTERM)  # what the handler records before its lost raise
        return original(self, rgb)

    monkeypatch.setattr(writers.GifWriter, "append", append)
    out = tmp_path / "a.gif"
    err = cli(capsys, ["animate", *keys, "-o", out, "--size", "32x32", "--frames", "12",
                       "--jobs", "1"], code=128 + signal.SIGTERM)
    assert "terminated by SIGTERM" in err
    assert not out.exists() and not list(tmp_path.glob(f"{TMP_PREFIX}*"))
    cli(capsys, ["animate", *keys, "-o", out, "--size", "32x32", "--frames", "4"], code=0)


# -- 6. no crash without a display --------------------------------------------------------------
@pytest.mark.slow
def test_view_with_a_display_that_does_not_answer_gives_one_line(tmp_path, monkeypatch):
    """$DISPLAY set but no X server, not of the form [host]:N, or a listener that is not X:
    each found before VTK touches the display (which would crash the process), and
    `morph view` says so in one line (exit 2, no segfault)."""
    from morph.render.preview import display_problem

    port, close = _listener(None)
    try:
        cases = {":97": "no X server", "garbage": "not of the form",
                 f"127.0.0.1:{port - 6000}": "does not answer"}
        for display, expected in cases.items():
            monkeypatch.setenv("DISPLAY", display)
            assert expected in display_problem(timeout=1.0)
        keys = write_keyframes(tmp_path)
        env = {**os.environ, "DISPLAY": ":97", "WAYLAND_DISPLAY": "wayland-9"}
        proc = subprocess.run([EXE, "view", *map(str, keys)], capture_output=True,
                              text=True, timeout=60, env=env)
        assert proc.returncode == 2, (proc.returncode, proc.stderr)
        assert "no X server" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    finally:
        close()


# -- 8. small things --------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".tps", ".csv"])
def test_utf8_byte_order_mark_is_accepted(tmp_path, suffix):
    text = GOOD if suffix == ".tps" else (
        "id,x1,y1,x2,y2,x3,y3\na,1,2,3,5,6,1\nb,1,2,3,4,5,7\nc,0,2,3,5,6,2\n")
    plain, bom = tmp_path / f"plain{suffix}", tmp_path / f"bom{suffix}"
    plain.write_text(text)
    bom.write_text("\ufeff" + text, encoding="utf-8")
    a, b = load_landmarks(plain), load_landmarks(bom)
    np.testing.assert_array_equal(a.coords, b.coords)
    assert a.ids == b.ids == ("a", "b", "c")


def test_procrustes_ids_with_line_breaks_keep_the_tps_valid(tmp_path, capsys):
    names = []
    for j, name in enumerate(["plain", "two\nlines"]):
        p = tmp_path / f"{name}.tps"
        p.write_text(f"LM=3\n0 0\n{1 + j} 0\n0 1\n")
        names.append(p)
    out = tmp_path / "aligned.tps"
    cli(capsys, ["procrustes", *names, "-o", out], code=0)
    back = load_landmarks(out)
    assert len(back) == 2 and not any("\n" in i for i in back.ids)


def test_jobs_beyond_the_cores_are_capped_with_a_warning(tmp_path, capsys):
    from morph.machine import available_cores

    keys = write_keyframes(tmp_path)
    err = cli(capsys, ["animate", *keys, "-o", tmp_path / "a.gif", "--size", "32x32",
                       "--frames", "4", "--jobs", "1000", "--quiet"], code=0)
    assert f"warning: --jobs 1000: this machine has {available_cores()}" in err
    assert len(err.strip().splitlines()) == 1


def test_uneven_times_warn_in_one_line_naming_them(tmp_path, capsys):
    keys = write_keyframes(tmp_path)
    with pytest.warns(InputWarning, match="keyframe times 0, 0.01, 1"):
        MeshMorph.from_files(keys, times=[0, 0.01, 1])
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputWarning)
        MeshMorph.from_files(keys, times=[0, 0.4, 1])  # even enough: no warning
    err = cli(capsys, ["animate", *keys, "-o", tmp_path / "a.gif", "--size", "32x32",
                       "--frames", "4", "--times", "0,0.01,1", "--quiet"], code=0)
    lines = err.strip().splitlines()
    assert lines and all("warning: keyframe times 0, 0.01, 1" in line for line in lines)


def test_links_that_are_not_files_are_named(tmp_path, capsys):
    from morph import example_landmarks

    tps = example_landmarks("fish")[0]
    err = cli(capsys, ["animate", tps, "-o", tmp_path / "a.gif", "--links", ".",
                       "--size", "32x32"])
    assert "error: .: a folder" in err
