"""Render quality against cost (issue 14): anti-aliasing and GIF quantisation, side by side.

    python benchmarks/bench_look.py

1. Anti-aliasing of 640x480 frames of the starfish (smooth shading, white background): none,
   VTK's multisampling (2, 4, 8 samples), VTK's SSAA (what FXAA falls back to on EGL), 2x
   supersampling done by hand, and morph's edge pass (``morph.render.antialias``). Quality:
   the share of silhouette pixels (edges of the picture without anti-aliasing) that get an
   intermediate tone; cost: render + readback (+ the pass) per frame.
2. GIF quantisation of the same frames: Pillow's median cut of every pixel, of every 4th pixel
   in each direction (morph's choice), fast octree, max coverage: time per frame (quantise and
   encode), bytes per frame, mean colour error, colours used.
"""

from __future__ import annotations

import io
import os
import time

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

import numpy as np  # noqa: E402

from morph import MeshMorph, example_keyframes  # noqa: E402
from morph.render.antialias import smooth_edges  # noqa: E402

SIZE = (640, 480)


def _frames():
    m = MeshMorph.from_files(example_keyframes("starfish"))
    return m, m.frames(m.sample_times(40))


def _render(m, frames, mode: str):
    import pyvista as pv

    scale = 2 if mode == "ssaa2-by-hand" else 1
    pl = pv.Plotter(off_screen=True, window_size=(SIZE[0] * scale, SIZE[1] * scale))
    pl.ren_win.SetMultiSamples(int(mode[4:]) if mode.startswith("msaa") else 0)
    pl.set_background("white")
    mesh = pv.PolyData(frames[0].copy(), np.c_[np.full(len(m.faces), 3), m.faces].ravel())
    pl.add_mesh(mesh, color="#d8a47f", smooth_shading=True)
    pl.camera_position = "xy"
    pl.reset_camera()
    if mode == "vtk-ssaa":
        pl.enable_anti_aliasing("ssaa")
    pl.render()
    imgs = []
    start = time.perf_counter()
    for x in frames:
        mesh.points = x
        pl.render()
        img = pl.screenshot(return_img=True)
        if scale > 1:
            img = img.reshape(SIZE[1], scale, SIZE[0], scale, 3).mean(axis=(1, 3)).astype(
                np.uint8)
        if mode == "edge pass":
            img = smooth_edges(img)
        imgs.append(img)
    took = (time.perf_counter() - start) / len(frames)
    pl.close()
    return took, imgs


def antialiasing() -> None:
    m, frames = _frames()
    _, plain = _render(m, frames, "none")
    print(f"Anti-aliasing, {SIZE[0]}x{SIZE[1]}, starfish, 40 frames:")
    for mode in ("none", "msaa2", "msaa4", "msaa8", "vtk-ssaa", "ssaa2-by-hand", "edge pass"):
        took, imgs = _render(m, frames, mode)
        shares = []
        for ref, img in zip(plain[::8], imgs[::8], strict=True):
            ref, img = ref.astype(int), img.astype(int)
            step = np.abs(np.diff(ref.sum(axis=2), axis=1)) > 100
            edge = np.zeros(ref.shape[:2], bool)
            edge[:, 1:] |= step
            edge[:, :-1] |= step
            lum = img.mean(axis=2)
            shares.append(((lum > 120) & (lum < 245) & edge).sum() / edge.sum())
        print(f"  {mode:14s} {took * 1e3:6.1f} ms a frame   silhouette pixels with an "
              f"intermediate tone: {np.mean(shares):.2f}")


def quantisation() -> None:
    from PIL import Image

    m, frames = _frames()
    _, imgs = _render(m, frames[::2], "edge pass")

    def sub4(f):
        pal = Image.fromarray(np.ascontiguousarray(f[::4, ::4])).quantize(
            colors=255, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        return Image.fromarray(f).quantize(palette=pal, dither=Image.Dither.NONE)

    def plain(method):
        return lambda f: Image.fromarray(f).quantize(colors=255, method=method,
                                                     dither=Image.Dither.NONE)

    print("GIF quantisation of the same frames (quantise + encode):")
    for name, q in (("median cut, every pixel", plain(Image.Quantize.MEDIANCUT)),
                    ("median cut, 1/16 of pixels", sub4),
                    ("fast octree", plain(Image.Quantize.FASTOCTREE)),
                    ("max coverage", plain(Image.Quantize.MAXCOVERAGE))):
        size, errs, used = 0, [], []
        start = time.perf_counter()
        for f in imgs:
            im = q(np.ascontiguousarray(f[..., :3]))
            buf = io.BytesIO()
            im.save(buf, format="GIF")
            size += buf.tell()
        took = (time.perf_counter() - start) / len(imgs)
        for f in imgs:
            back = np.asarray(q(np.ascontiguousarray(f[..., :3])).convert("RGB")).astype(int)
            errs.append(np.abs(back - f[..., :3]).mean())
            used.append(len(np.unique(back.reshape(-1, 3), axis=0)))
        print(f"  {name:27s} {took * 1e3:6.1f} ms  {size / len(imgs) / 1e3:6.1f} KB a frame  "
              f"mean error {np.mean(errs):.3f}/255  colours used {int(np.mean(used))}")


if __name__ == "__main__":
    antialiasing()
    quantisation()
