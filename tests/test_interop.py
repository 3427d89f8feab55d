"""Exports checked in the programs users open them in (issue 22): Blender (as a Python module,
``bpy``), the Khronos glTF-Validator, three.js in headless Chromium, and USD's own validation.
Our readers agreeing with our writers proves nothing: each test here asks the other program.

Each client is skipped, with the reason, only where it is not installed; ``.ci/run`` installs
all of them (``bpy`` from PyPI, ``gltf-validator`` and ``three`` from npm, Chromium from Debian).
"""

from __future__ import annotations

import base64
import contextlib
import functools
import http.server
import importlib.util
import json
import os
import shutil
import socketserver
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import numpy as np
import pytest

from morph import MeshMorph, VertexBlend, example_keyframes
from morph.cli import main
from morph.geometry import VertexNormals

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
#: Where .ci/run installs the npm packages (or $MORPH_NODE_MODULES).
NODE_MODULES = Path(os.environ.get("MORPH_NODE_MODULES", ROOT / ".ci" / "node_modules"))
FPS = 24.0
#: Largest vertex distance from morph's frames a player may show, relative to the diagonal.
PLAYER_TOLERANCE = 1e-4


def has_bpy() -> bool:
    return importlib.util.find_spec("bpy") is not None


needs_bpy = pytest.mark.skipif(not has_bpy(), reason="Blender as a Python module (pip install "
                               "'bpy==4.2.*', Python 3.11) is not installed")


def _diag(frames: np.ndarray) -> float:
    flat = frames.reshape(-1, 3)
    return float(np.linalg.norm(flat.max(axis=0) - flat.min(axis=0)))


@functools.cache
def _cases(folder: str) -> dict:
    """The default exports (space="auto": the deformation space's compressed targets on these
    sets) and the Kendall morph's span targets, each with the morph's own frames at its
    samples."""
    folder = Path(folder)
    cases = {}
    specs = {
        "tube.glb": (example_keyframes("tube"), {}, []),
        "starfish.gltf": (example_keyframes("starfish"), {"closed": True}, ["--closed"]),
        "limb.glb": (example_keyframes("limb"), {"space": "deformation"},
                     ["--space", "deformation"]),
        # the Kendall morph's exact span targets (the default before space="auto")
        "tube-kendall.glb": (example_keyframes("tube"), {"space": "kendall"},
                             ["--space", "kendall"]),
    }
    for name, (keys, options, flags) in specs.items():
        out = folder / name
        assert main(["export", *map(str, keys), "-o", str(out), *flags]) == 0
        m = MeshMorph.from_files(keys, **options)
        intervals = len(keys) - (0 if m.closed else 1)
        n = intervals * int(FPS) + (0 if m.closed else 1)
        frames = m.frames(m.sample_times(n))
        if m.closed:  # the file ends on the first frame again, so that a loop closes
            frames = np.concatenate([frames, frames[:1]])
        cases[name] = (out, frames, m.faces)
    blend = VertexBlend.from_files(example_keyframes("tube"), method="vertex-spline")
    out = folder / "blend.glb"
    assert main(["export", *map(str, example_keyframes("tube")), "-o", str(out), "--method",
                 "vertex-spline"]) == 0
    cases["blend.glb"] = (out, blend.frames(np.linspace(0, 3, 73)), blend.faces)
    return cases


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    return _cases(str(tmp_path_factory.mktemp("interop")))


# -- the files themselves, decoded with pygltflib (not morph's reader) ---------------------------
def _decode(path: Path):
    """Base, targets, normals, normal targets and weights of the file's first primitive, as
    float32 values widened, read with pygltflib."""
    pygltflib = pytest.importorskip("pygltflib")
    g = pygltflib.GLTF2().load(str(path))
    if path.suffix == ".glb":
        blob = g.binary_blob()
    else:
        blob = base64.b64decode(g.buffers[0].uri.split(",", 1)[1])

    def read(i):
        acc = g.accessors[i]
        view = g.bufferViews[acc.bufferView]
        width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[acc.type]
        stride = view.byteStride or 4 * width
        start = view.byteOffset + (acc.byteOffset or 0)
        return np.ndarray((acc.count, width), np.float32, blob, start,
                          (stride, 4)).astype(float)

    prim = g.meshes[0].primitives[0]
    targets = np.stack([read(t["POSITION"]) for t in prim.targets])
    normal_targets = np.stack([read(t["NORMAL"]) for t in prim.targets])
    sampler = g.animations[0].samplers[0]
    weights = read(sampler.output).reshape(-1, len(targets))
    return (read(prim.attributes.POSITION), targets, read(prim.attributes.NORMAL),
            normal_targets, weights)


@pytest.mark.parametrize("name", ["tube.glb", "starfish.gltf", "limb.glb", "tube-kendall.glb",
                                  "blend.glb"])
def test_weights_in_unit_interval_and_normals_as_a_player_shows_them(cases, name):
    """Every weight a file holds is in [0, 1] (Blender clamps to the first sample's range), the
    base NORMAL is unit, and the normal a player shows (float32 NORMAL plus the weighted
    normal targets, renormalised) is within 2 degrees of the frame's own vertex normal for
    99.9% of the vertices of every sample, and within 10 degrees everywhere."""
    path, frames, faces = cases[name]
    base, targets, normals, normal_targets, weights = _decode(path)
    assert weights.min() >= 0.0 and weights.max() <= 1.0
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)
    shown_x = base + np.tensordot(weights, targets, axes=1)
    assert np.linalg.norm(shown_x - frames, axis=-1).max() <= PLAYER_TOLERANCE * _diag(frames)
    shown = normals + np.tensordot(weights, normal_targets, axes=1)
    shown /= np.linalg.norm(shown, axis=-1, keepdims=True)
    truth = VertexNormals(faces, frames.shape[1])(frames)
    angles = np.degrees(np.arccos(np.clip(np.sum(shown * truth, axis=-1), -1, 1)))
    angles = angles[np.linalg.norm(truth, axis=-1) > 0]
    assert np.quantile(angles, 0.999) <= 2.0 and angles.max() <= 10.0, (
        np.quantile(angles, 0.999), angles.max())


# -- Blender -------------------------------------------------------------------------------------
BLENDER_SCRIPT = textwrap.dedent('''
    import json
    import sys
    import numpy as np
    import bpy

    jobs, fps = json.loads(sys.argv[1]), float(sys.argv[2])
    for path, out, n in jobs:  # one Blender for every file: start-up is most of the cost
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        scene.render.fps = int(round(fps))
        if path.endswith((".usd", ".usda", ".usdc")):
            bpy.ops.wm.usd_import(filepath=path)
        else:
            bpy.ops.import_scene.gltf(filepath=path)  # the default options
        obj = next(o for o in scene.objects if o.type == "MESH")
        frames = []
        for f in range(n):
            scene.frame_set(f)
            depsgraph = bpy.context.evaluated_depsgraph_get()
            evaluated = obj.evaluated_get(depsgraph)
            mesh = evaluated.to_mesh()
            co = np.empty(len(mesh.vertices) * 3)
            mesh.vertices.foreach_get("co", co)
            m = np.array(evaluated.matrix_world)
            frames.append(co.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3])
            evaluated.to_mesh_clear()
        np.save(out, np.stack(frames)[..., [0, 2, 1]] * [1, 1, -1])  # Blender Z-up -> Y-up
''')


def _blender_frames(tmp_path: Path, jobs: list[tuple[Path, int]]) -> list[np.ndarray]:
    """Each file evaluated by Blender at samples 0..n-1, all in one Blender process."""
    script = tmp_path / "evaluate.py"
    script.write_text(BLENDER_SCRIPT)
    spec = [(str(path), str(tmp_path / f"blender-{i}.npy"), n)
            for i, (path, n) in enumerate(jobs)]
    proc = subprocess.run([sys.executable, str(script), json.dumps(spec), str(FPS)],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return [np.load(out) for _, out, _ in spec]


@pytest.fixture(scope="module")
def blender_glb(cases, tmp_path_factory):
    """What Blender shows of each glTF case, at every sample."""
    names = list(cases)
    shown = _blender_frames(tmp_path_factory.mktemp("blender"),
                            [(cases[n][0], len(cases[n][1])) for n in names])
    return dict(zip(names, shown, strict=True))


@needs_bpy
@pytest.mark.parametrize("name", ["tube.glb", "starfish.gltf", "limb.glb", "tube-kendall.glb",
                                  "blend.glb"])
def test_blender_plays_the_default_exports(cases, blender_glb, name):
    """Imported with Blender's default options and evaluated through the depsgraph at every
    sample: within 1e-4 of the diagonal of morph's own frames."""
    _, frames, _ = cases[name]
    shown = blender_glb[name]
    assert shown.shape == frames.shape
    err = np.linalg.norm(shown - frames, axis=-1).max() / _diag(frames)
    assert err <= PLAYER_TOLERANCE, err


@needs_bpy
def test_blender_imports_the_usd_point_cache(tmp_path):
    """Blender's USD importer plays the point cache: time code f at frame f."""
    keys = example_keyframes("tube")
    m = MeshMorph.from_files(keys)
    frames = m.frames(m.sample_times(9))
    outs = []
    for suffix in (".usda", ".usdc"):
        outs.append(tmp_path / f"tube{suffix}")
        assert main(["export", *map(str, keys), "-o", str(outs[-1]), "--frames", "9"]) == 0
    for shown in _blender_frames(tmp_path, [(out, 9) for out in outs]):
        # the importer turns the Y-up stage to Z-up, which the script maps back
        err = np.linalg.norm(shown - frames, axis=-1).max()
        assert err <= PLAYER_TOLERANCE * _diag(frames), err


# -- USD's own validation (what usdchecker runs) ------------------------------------------------
@pytest.mark.parametrize("suffix", [".usd", ".usda", ".usdc"])
def test_usd_files_pass_usd_validation(tmp_path, suffix):
    pxr = pytest.importorskip("pxr")
    from pxr import Usd, UsdGeom, UsdValidation

    keys = example_keyframes("tube")
    out = tmp_path / f"tube{suffix}"
    assert main(["export", *map(str, keys), "-o", str(out), "--frames", "5"]) == 0
    stage = Usd.Stage.Open(str(out))
    registry = UsdValidation.ValidationRegistry()
    errors = UsdValidation.ValidationContext(registry.GetOrLoadAllValidators()).Validate(stage)
    assert not [(e.GetName(), e.GetMessage()) for e in errors]
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0 and pxr


# -- the Khronos glTF-Validator -----------------------------------------------------------------
VALIDATE_JS = textwrap.dedent('''
    const validator = require("gltf-validator");
    const fs = require("fs");
    (async () => {
      const out = {};
      for (const file of process.argv.slice(2)) {
        const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)),
                                                     {maxIssues: 100});
        out[file] = {errors: report.issues.numErrors, warnings: report.issues.numWarnings,
                     messages: report.issues.messages.map(m => m.code + " " + (m.pointer || ""))};
      }
      console.log(JSON.stringify(out));
    })();
''')


def _node_module(name: str) -> Path | None:
    if shutil.which("node") is None:
        return None
    path = NODE_MODULES / name
    return path if path.exists() else None


@pytest.mark.skipif(_node_module("gltf-validator") is None,
                    reason=f"node and gltf-validator in {NODE_MODULES} (npm install "
                           "gltf-validator) are needed")
def test_khronos_validator_reports_nothing(cases, tmp_path):
    """0 errors and 0 warnings on every kind of glTF morph writes, textured OBJ keyframes and
    frame targets included."""
    import trimesh

    extra = tmp_path / "frames.glb"
    assert main(["export", *map(str, example_keyframes("tube")), "-o", str(extra), "--targets",
                 "frames", "--frames", "12"]) == 0
    textured = []  # keyframes with texture coordinates: TEXCOORD_0 in the file
    for j, path in enumerate(example_keyframes("tube")):
        mesh = trimesh.load(path, process=False, maintain_order=True)
        uv = (mesh.vertices[:, :2] - mesh.vertices[:, :2].min(0)) / np.ptp(mesh.vertices[:, :2])
        mesh.visual = trimesh.visual.TextureVisuals(uv=uv)
        textured.append(tmp_path / f"uv-{j}.ply")
        textured[-1].write_bytes(trimesh.exchange.ply.export_ply(mesh))
    uv_out = tmp_path / "uv.gltf"
    assert main(["export", *map(str, textured), "-o", str(uv_out)]) == 0
    assert "TEXCOORD_0" in uv_out.read_text()
    files = [str(c[0]) for c in cases.values()] + [str(extra), str(uv_out)]
    script = tmp_path / "validate.js"
    script.write_text(VALIDATE_JS)
    env = {**os.environ, "NODE_PATH": str(NODE_MODULES)}
    proc = subprocess.run(["node", str(script), *files], capture_output=True, text=True,
                          timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    for file, result in report.items():
        assert result["errors"] == 0 and result["warnings"] == 0, (file, result)


# -- three.js in headless Chromium ---------------------------------------------------------------
def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


THREE_PAGE = textwrap.dedent('''
    <!doctype html><html><body style="margin:0;overflow:hidden">
    <canvas id="c" width="320" height="240"></canvas>
    <script type="importmap">{"imports": {"three": "./three/build/three.module.js",
      "three/addons/": "./three/examples/jsm/"}}</script>
    <script type="module">
    import * as THREE from "three";
    import {GLTFLoader} from "three/addons/loaders/GLTFLoader.js";
    const params = new URLSearchParams(location.search);
    const times = JSON.parse(params.get("t"));
    new GLTFLoader().load(params.get("file"), (gltf) => {
      const mesh = gltf.scene.getObjectByProperty("type", "Mesh");
      const mixer = new THREE.AnimationMixer(gltf.scene);
      const action = mixer.clipAction(gltf.animations[0]);
      action.setLoop(THREE.LoopOnce);  // at the clip's end: its last key, not the first again
      action.clampWhenFinished = true;
      action.play();
      const pos = mesh.geometry.attributes.position;
      const morphs = mesh.geometry.morphAttributes.position;
      const out = [];
      for (const t of times) {
        mixer.setTime(t);
        const w = mesh.morphTargetInfluences;
        const frame = [];
        for (let i = 0; i < pos.count; i += 97) {  // every 97th vertex
          const v = [pos.getX(i), pos.getY(i), pos.getZ(i)];
          for (let k = 0; k < morphs.length; k++) {
            v[0] += w[k] * morphs[k].getX(i); v[1] += w[k] * morphs[k].getY(i);
            v[2] += w[k] * morphs[k].getZ(i);
          }
          frame.push(v);
        }
        out.push(frame);
      }
      const renderer = new THREE.WebGLRenderer({canvas: document.getElementById("c")});
      const scene = new THREE.Scene();
      scene.background = new THREE.Color(0xffffff);
      const light = new THREE.DirectionalLight(0xffffff, 2.5);  // shading shows the normals
      light.position.set(1, 2, 3);
      scene.add(gltf.scene, new THREE.AmbientLight(0xffffff, 0.6), light);
      const box = new THREE.Box3().setFromObject(gltf.scene);
      const camera = new THREE.PerspectiveCamera(40, 320 / 240, 0.01, 1000);
      const c = box.getCenter(new THREE.Vector3()), r = box.getSize(new THREE.Vector3()).length();
      camera.position.set(c.x, c.y, c.z + 1.3 * r); camera.lookAt(c);
      renderer.render(scene, camera);
      document.title = "DONE";
      document.body.setAttribute("data-result", JSON.stringify(out));
    }, undefined, (e) => { document.title = "ERROR " + e; });
    </script></body></html>
''')


@contextlib.contextmanager
def _serve(folder: Path):
    """A static file server on 127.0.0.1 only, stopped on exit."""
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(folder))

    class Quiet(handler.func):
        def log_message(self, *args):
            pass

    with socketserver.TCPServer(("127.0.0.1", 0), functools.partial(
            Quiet, directory=str(folder))) as server:
        thread = threading.Thread(target=server.serve_forever, daemon=True)
        thread.start()
        try:
            yield server.server_address[1]
        finally:
            server.shutdown()


@pytest.mark.skipif(_chromium() is None or _node_module("three") is None,
                    reason=f"chromium (apt-get install chromium) and three in {NODE_MODULES} "
                           "(npm install three) are needed")
@pytest.mark.parametrize("name", ["tube.glb", "starfish.gltf", "limb.glb", "tube-kendall.glb"])
def test_threejs_plays_the_exports(cases, tmp_path, name):
    """GLTFLoader and AnimationMixer in headless Chromium: the morphed positions (base plus
    influences times targets) at a few sample times equal morph's frames; the screenshot of
    the scene is not blank."""
    path, frames, _ = cases[name]
    site = tmp_path / "site"
    site.mkdir()
    (site / "three").symlink_to(NODE_MODULES / "three")
    shutil.copy(path, site / path.name)
    (site / "index.html").write_text(THREE_PAGE)
    samples = [0, len(frames) // 3, len(frames) - 1]
    times = json.dumps([s / FPS for s in samples])
    with _serve(site) as port:
        url = f"http://127.0.0.1:{port}/index.html?file={path.name}&t={times}"
        dump = subprocess.run(
            [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--use-gl=swiftshader",
             "--enable-unsafe-swiftshader", "--virtual-time-budget=20000", "--dump-dom", url],
            capture_output=True, text=True, timeout=120)
        shot = tmp_path / "shot.png" if name == "tube.glb" else None  # one picture will do
        if shot is not None:
            subprocess.run(
                [_chromium(), "--headless", "--no-sandbox", "--use-gl=swiftshader",
                 "--enable-unsafe-swiftshader", "--virtual-time-budget=20000",
                 "--window-size=320,240", f"--screenshot={shot}", url],
                capture_output=True, text=True, timeout=120)
    marker = 'data-result="'
    assert marker in dump.stdout, dump.stdout[-2000:] + dump.stderr[-2000:]
    raw = dump.stdout.split(marker, 1)[1].split('"', 1)[0].replace("&quot;", '"')
    shown = np.array(json.loads(raw))
    expect = frames[samples][:, ::97]
    err = np.linalg.norm(shown - expect, axis=-1).max() / _diag(frames)
    assert err <= PLAYER_TOLERANCE, err
    if shot is not None:
        import imageio.v3 as iio

        picture = iio.imread(shot)[..., :3]
        assert (picture.astype(int).sum(axis=-1) < 700).mean() > 0.002  # drawn on white


# -- the round trip ---------------------------------------------------------------------------
def test_a_glb_with_an_animation_animates_as_its_samples(tmp_path):
    """morph's keyframes from a glTF with a weight animation are the animation's samples, not
    the base and the targets: what a player shows at each key."""
    from morph import load_keyframes

    keys = example_keyframes("tube")
    path = tmp_path / "tube.glb"
    assert main(["export", *map(str, keys), "-o", str(path), "--frames", "9"]) == 0
    m = MeshMorph.from_files(keys)
    frames = m.frames(m.sample_times(9))
    read, faces = load_keyframes([path])
    np.testing.assert_array_equal(faces, m.faces)
    assert len(read) == 9
    np.testing.assert_allclose(np.stack(read), frames, atol=PLAYER_TOLERANCE * _diag(frames))
    out = tmp_path / "again.gif"
    assert main(["animate", str(path), "-o", str(out), "--frames", "6", "--size", "48x48",
                 "--quiet"]) == 0
