"""Frames as a segment basis times coefficients, in compiled code (numba).

A Kendall frame is ``B_k @ W_f``: segment k's basis B_k (N × 13: four control pre-shapes side by
side and a column of ones) times the frame's (13 × 3) coefficients, written into the frames'
layout (F, N, 3). No single BLAS product writes that layout with fewer than 39 rows per frame:
the flattened frames vec(B W) fill a 39-dimensional space, so a GEMM into (F, 3N) needs the
Kronecker-expanded basis (B ⊗ I_3, 26 of whose 39 entries per column are zero), three times the
multiply-adds that carry data. At 10k vertices that makes the product compute-bound at about
three times the cost of a linear blend's GEMM. Any other BLAS layout ((N, 3F) or (3F, N)) needs a
transposing copy of every frame afterwards, which in numpy costs more than the product.

This kernel does the 39 multiply-adds per vertex in registers and writes each vertex once, on
every core (threads: the kernel releases the GIL). ``fastmath={"contract"}`` lets LLVM fuse
multiply-adds (each sum is rounded at most as a BLAS dot product would be); nothing else is
relaxed, so NaNs and infinities propagate as usual.

numba is imported on the first call that uses the kernel (about 0.7 s once per process, with the
machine code from numba's on-disk cache): callers use it only for large calls
(:data:`KERNEL_MIN_VERTICES`, :data:`KERNEL_MIN_VERTEX_FRAMES`) and fall back to numpy where
numba is missing.
"""

from __future__ import annotations

import threading
from functools import cache

import numpy as np

from ..machine import available_cores

__all__ = ["ROWS", "KERNEL_MIN_VERTICES", "KERNEL_MIN_VERTEX_FRAMES", "kernel_available",
           "basis_products", "compiled", "use_kernel"]

#: Rows of a segment basis: three per control point of a cubic, then the ones of the offset.
ROWS = 13
#: A call uses the kernel when its meshes have this many vertices ...
KERNEL_MIN_VERTICES = 2**16
#: ... or it writes this many vertices in all (frames × vertices): about 24 MB of float64.
KERNEL_MIN_VERTEX_FRAMES = 2**20
#: The least work (vertices written) worth a thread of its own.
THREAD_MIN_VERTICES = 2**17


def _products(bases, idx, coef, out, f0, f1):  # pragma: no cover - compiled by numba
    """out[f, 3v + a] = sum_c bases[idx[f], c, v] coef[f, c, a] for frames f in [f0, f1).

    bases (S, ROWS, N) float64, idx (F,) int64, coef (F, ROWS, 3) float64, out (F, 3N). The
    last row of a basis is ones: its term is the offset coef[f, -1], added without reading it.
    """
    n = bases.shape[2]
    for f in range(f0, f1):
        b = bases[idx[f]]
        w = coef[f]
        o = out[f]
        w0, w1, w2 = w[ROWS - 1, 0], w[ROWS - 1, 1], w[ROWS - 1, 2]
        # range(n) from 0: numba then knows v >= 0 (no negative-index wrap-around test), and
        # with ROWS a constant LLVM unrolls the c loop and vectorises this one.
        for v in range(n):
            x, y, z = w0, w1, w2
            for c in range(ROWS - 1):
                bc = b[c, v]
                x += bc * w[c, 0]
                y += bc * w[c, 1]
                z += bc * w[c, 2]
            o[3 * v] = x
            o[3 * v + 1] = y
            o[3 * v + 2] = z


@cache
def compiled(kernel, *helpers):
    """``kernel`` compiled by numba (in nopython mode, the GIL released, machine code cached on
    disk), or None where numba cannot be imported. ``helpers``, the plain functions it calls,
    are compiled first and put in place of their names in their module, which is how numba
    finds them (and caches the kernel: a closure over them would be recompiled every time)."""
    try:
        import numba
    except ImportError:  # pragma: no cover - numba is a dependency
        return None
    jit = numba.njit(nogil=True, fastmath={"contract"}, boundscheck=False, cache=True)
    for helper in helpers:
        helper.__globals__[helper.__name__] = jit(helper)
    return jit(kernel)


def _compiled():
    return compiled(_products)


def use_kernel(n_vertices: int, n_frames: int) -> bool:
    """Whether a call on meshes of ``n_vertices`` writing ``n_frames`` frames is large enough
    for the compiled kernels (and they are available)."""
    return ((n_vertices >= KERNEL_MIN_VERTICES
             or n_vertices * n_frames >= KERNEL_MIN_VERTEX_FRAMES) and kernel_available())


def kernel_available() -> bool:
    """Whether the compiled kernel can be used (imports numba on the first call)."""
    return _compiled() is not None


def basis_products(bases: np.ndarray, idx: np.ndarray, coef: np.ndarray,
                   out: np.ndarray) -> np.ndarray:
    """``out[f] = bases[idx[f]].T @ coef[f]`` for every frame f, on all available cores.

    Parameters
    ----------
    bases : ndarray, shape (S, ROWS, N), float64, C-contiguous
        Segment bases, transposed (row c is column c of B_k).
    idx : ndarray of int, shape (F,)
        Each frame's segment.
    coef : ndarray, shape (F, ROWS, 3)
    out : ndarray, shape (F, N, 3), float64 or float32, C-contiguous
        Written in place and returned.
    """
    kernel = _compiled()
    if kernel is None:  # pragma: no cover - numba is a dependency
        raise ImportError("numba is needed for basis_products")
    n_frames, n = out.shape[0], out.shape[1]
    flat = out.reshape(n_frames, 3 * n)
    idx = np.ascontiguousarray(idx, dtype=np.int64)
    coef = np.ascontiguousarray(coef, dtype=np.float64)
    # Threads take contiguous ranges of frames (a frame is never split: see _products).
    parts = max(1, min(available_cores(), n_frames, n_frames * n // THREAD_MIN_VERTICES))
    cuts = np.linspace(0, n_frames, parts + 1).astype(int)
    if parts == 1:
        kernel(bases, idx, coef, flat, 0, n_frames)
        return out
    # Compile or load the specialisation in this thread before any other thread calls it.
    kernel(bases, idx, coef, flat, 0, 0)
    threads = [threading.Thread(target=kernel, args=(bases, idx, coef, flat, cuts[i], cuts[i + 1]),
                                daemon=True) for i in range(1, parts)]
    for t in threads:
        t.start()
    kernel(bases, idx, coef, flat, cuts[0], cuts[1])
    for t in threads:
        t.join()
    return out
