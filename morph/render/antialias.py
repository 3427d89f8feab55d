"""Anti-aliasing after the fact: soften the pixels along strong luminance edges.

Software GL (llvmpipe) draws hard, stair-stepped silhouettes. Multisampling (MSAA) smooths them
but made a 640×480 frame 2.4× slower here (14 → 35 ms, ``benchmarks/bench_render.py``). This
pass works on the finished picture instead, like FXAA: where the luminance changes by more
than ``threshold`` between neighbours, the pixel and its neighbour are replaced by a weighted
average of themselves and their four neighbours (weights 4, 1, 1, 1, 1). Flat regions and
soft shading are untouched, and the cost is a few vectorised passes over the image (~7 ms at
640×480).

Reference: T. Lottes, *FXAA*, NVIDIA white paper, 2009 (the idea; this is a much simpler
filter).
"""

from __future__ import annotations

import numpy as np

__all__ = ["smooth_edges", "EDGE_THRESHOLD"]

#: Luminance step (0..255) between neighbours that marks an edge to soften.
EDGE_THRESHOLD = 24.0
_LUMA = np.array([0.299, 0.587, 0.114], dtype=np.float32)


def smooth_edges(img: np.ndarray, threshold: float = EDGE_THRESHOLD) -> np.ndarray:
    """The picture (H, W, 3 or 4) uint8 with its edges softened (see the module docstring).

    Parameters
    ----------
    img : ndarray, shape (H, W, C) uint8
    threshold : float, default: EDGE_THRESHOLD

    Returns
    -------
    ndarray, same shape and dtype
    """
    f = img[..., :3].astype(np.float32)
    lum = f @ _LUMA
    gx = np.abs(np.diff(lum, axis=1)) > threshold
    gy = np.abs(np.diff(lum, axis=0)) > threshold
    edge = np.zeros(lum.shape, dtype=bool)
    edge[:, 1:] |= gx
    edge[:, :-1] |= gx
    edge[1:] |= gy
    edge[:-1] |= gy
    p = np.pad(f, ((1, 1), (1, 1), (0, 0)), mode="edge")
    blur = (p[:-2, 1:-1] + p[2:, 1:-1] + p[1:-1, :-2] + p[1:-1, 2:] + 4 * f) * 0.125
    out = img.copy()
    out[..., :3][edge] = (blur[edge] + 0.5).astype(np.uint8)
    return out
