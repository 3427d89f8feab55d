"""The rotation group SO(3) with its bi-invariant metric."""

from __future__ import annotations

import numpy as np

from ..errors import CutLocusError, NotOnManifoldError
from .base import Manifold

__all__ = ["SO3", "rotvec_to_matrix", "matrix_to_rotvec", "matrix_to_quat",
           "quat_to_matrix", "quat_components_to_matrix", "rotation_defects",
           "det3", "det_of_entries", "blockwise", "matmul3", "rotvec_to_quat_components",
           "quat_product_components", "BLOCK"]

#: Rotations whose relative angle is closer than this to pi have no unique Log.
HALF_TURN_TOL = 1e-9
#: Tolerance on ||R^T R - I|| for a matrix to be accepted by `check_point`.
POINT_TOL = 1e-8


def rotvec_to_matrix(w: np.ndarray) -> np.ndarray:
    r"""Rodrigues' formula :math:`I + \operatorname{sinc}\theta\,[w] + \tfrac12
    \operatorname{sinc}^2(\theta/2)\,[w]^2`, stable at theta = 0. Shape (..., 3) -> (..., 3, 3).

    Evaluated by scipy's ``Rotation`` (compiled, with its own small-angle series).
    """
    from scipy.spatial.transform import Rotation

    w = np.asarray(w, dtype=float)
    flat = w.reshape(-1, 3)
    if len(flat) == 0:
        return np.zeros(w.shape[:-1] + (3, 3))
    return Rotation.from_rotvec(flat).as_matrix().reshape(w.shape[:-1] + (3, 3))


#: Matrices per block of the closed forms on batches of 3x3 matrices (:func:`blockwise`):
#: their rows of temporaries stay in cache (fresh megabyte-sized temporaries cost more in
#: page faults than the arithmetic).
BLOCK = 4096


def blockwise(m: np.ndarray, func, block: int = BLOCK):
    """``func`` on cache-sized blocks of 3x3 matrices m (..., 3, 3), each block given as its
    entries x (9, b), row-major: ``func`` returns an array, or a tuple of arrays, whose last
    axis runs over the block's matrices. Returned with the batch shape in front, (..., *rest).

    Examples
    --------
    >>> blockwise(np.eye(3)[None].repeat(2, 0), lambda x: x[0] + x[4]).tolist()
    [2.0, 2.0]
    """
    m = np.asarray(m, dtype=float)
    flat = m.reshape(-1, 9)
    outs, single = None, True
    for start in range(0, max(len(flat), 1), block):  # once at least: the shapes of none
        got = func(np.ascontiguousarray(flat[start : start + block].T))
        single = not isinstance(got, tuple)
        got = (got,) if single else got
        if outs is None:
            outs = [np.empty((len(flat),) + g.shape[:-1], g.dtype) for g in got]
        for out, g in zip(outs, got, strict=True):
            out[start : start + block] = np.moveaxis(g, -1, 0)
    shaped = tuple(out.reshape(m.shape[:-2] + out.shape[1:]) for out in outs)
    return shaped[0] if single else shaped


def det_of_entries(x: np.ndarray) -> np.ndarray:
    """Determinants (n,) of 3x3 matrices given by their entries x (9, n), row-major (the rule
    of Sarrus)."""
    a, b, c, d, e, f, g, h, i = x
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


def matrix_to_quat(r: np.ndarray) -> np.ndarray:
    """Shepperd's method: quaternions (x, y, z, w) with w >= 0, from the largest pivot.

    The four candidates (one per pivot: w, x, y or z largest) are formed for every matrix on
    component-major arrays and the chosen one picked by index: no boolean masks (three times
    faster on large batches than selecting the matrices of each pivot); in cache-sized blocks
    (:func:`blockwise`).
    """
    return blockwise(r, _quat_block)


def _quat_block(x: np.ndarray) -> np.ndarray:
    """:func:`matrix_to_quat` of the entries x (9, n) (row-major): components (4, n)."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = x
    tr = r00 + r11 + r22
    cand = np.empty((4, 4) + tr.shape)  # candidate, component (x, y, z, w), ...
    cand[0] = (1 + 2 * r00 - tr, r10 + r01, r20 + r02, r21 - r12)
    cand[1] = (r10 + r01, 1 + 2 * r11 - tr, r21 + r12, r02 - r20)
    cand[2] = (r20 + r02, r21 + r12, 1 + 2 * r22 - tr, r10 - r01)
    cand[3] = (r21 - r12, r02 - r20, r10 - r01, 1 + tr)
    choice = np.argmax(np.stack([r00, r11, r22, tr]), axis=0)
    q = np.take_along_axis(cand, choice[None, None], axis=0)[0]
    q /= np.sqrt(np.einsum("ij,ij->j", q, q))
    q *= np.where(q[3] < 0, -1.0, 1.0)
    return q


def rotation_defects(r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """||R^T R - I||_F and det R of 3x3 matrices (..., 3, 3), in closed form on the nine
    entries, in one pass of cache-sized blocks (:func:`blockwise`): what a rotation check
    needs.

    Returns
    -------
    err, det : ndarray, shape (...)
    """
    return blockwise(r, _defects_block)


def _defects_block(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    rows = x.reshape(3, 3, -1)  # rows i, columns j
    gram = np.einsum("kin,kjn->ijn", rows, rows) - np.eye(3)[:, :, None]  # R^T R - I
    return np.sqrt(np.einsum("ijn,ijn->n", gram, gram)), det_of_entries(x)


def det3(m: np.ndarray) -> np.ndarray:
    """Determinants of 3x3 matrices (..., 3, 3) by the rule of Sarrus on the entries, in
    cache-sized blocks (:func:`blockwise`): several times faster than LAPACK's per-matrix LU
    on large batches.

    Examples
    --------
    >>> float(det3(np.diag([2.0, 3.0, 4.0])))
    24.0
    """
    return blockwise(m, det_of_entries)


#: Entry of A^T at row-major position 3 i + j: entry 3 j + i of A.
_TRANSPOSED = np.array([0, 3, 6, 1, 4, 7, 2, 5, 8])


def matmul3(a: np.ndarray, b: np.ndarray, transpose_a: bool = False) -> np.ndarray:
    """a @ b (or a^T @ b) for batches of 3x3 matrices (..., 3, 3), broadcast: each entry a
    sum of three products of contiguous entry slabs, in cache-sized blocks. numpy's matmul
    runs a small matrix product per pair: 2-3 times slower on batches of 10^4 and more
    (the same results to rounding; small batches go to numpy).

    Examples
    --------
    >>> a = np.arange(9.0).reshape(3, 3)
    >>> bool(np.array_equal(matmul3(a, a, transpose_a=True), a.T @ a))
    True
    """
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    if a.size < 9 * 256:
        return (np.swapaxes(a, -1, -2) if transpose_a else a) @ b
    x, y = a.reshape(-1, 9), b.reshape(-1, 9)
    out = np.empty(x.shape)
    for start in range(0, len(x), BLOCK):
        p = np.ascontiguousarray(x[start : start + BLOCK].T)
        q = np.ascontiguousarray(y[start : start + BLOCK].T)
        p = p[_TRANSPOSED] if transpose_a else p
        r = np.empty_like(q)
        for i in range(3):
            for k in range(3):
                r[3 * i + k] = p[3 * i] * q[k] + p[3 * i + 1] * q[3 + k] + p[3 * i + 2] * q[6 + k]
        out[start : start + BLOCK] = r.T
    return out.reshape(a.shape)


def rotvec_to_quat_components(v: np.ndarray) -> np.ndarray:
    r"""Unit quaternions (4, ...) (x, y, z, w) of rotation vectors given component-first,
    v (3, ...): :math:`(\tfrac12 \operatorname{sinc}(\theta/2)\, v, \cos(\theta/2))`,
    θ = |v|, stable at θ = 0 (w >= 0 for θ <= π)."""
    theta = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    half = 0.5 * np.sinc(theta / (2 * np.pi))  # sin(θ/2) / θ
    return np.stack([half * v[0], half * v[1], half * v[2], np.cos(theta / 2)])


def quat_product_components(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products a b of quaternions given component-first (4, ...) (x, y, z, w): the
    quaternion of the rotation matrix product R_a R_b."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.stack([aw * bx + bw * ax + ay * bz - az * by,
                     aw * by + bw * ay + az * bx - ax * bz,
                     aw * bz + bw * az + ax * by - ay * bx,
                     aw * bw - ax * bx - ay * by - az * bz])


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of quaternions (x, y, z, w), shape (..., 4) -> (..., 3, 3), normalised
    on the way (as scipy's ``Rotation.from_quat``; a closed form, without its per-call cost)."""
    q = np.asarray(q, dtype=float)
    return quat_components_to_matrix(q[..., 0], q[..., 1], q[..., 2], q[..., 3])


def quat_components_to_matrix(x: np.ndarray, y: np.ndarray, z: np.ndarray,
                              w: np.ndarray) -> np.ndarray:
    r"""Rotation matrices (..., 3, 3) of quaternions given by their components (each (...)),
    normalised: :math:`R = I + \frac{2}{|q|^2}\,(w [v]_\times + [v]_\times^2)`, v = (x, y, z)."""
    k = 2.0 / (x * x + y * y + z * z + w * w)
    out = np.empty(np.shape(x) + (3, 3))
    xx, yy, zz = k * x * x, k * y * y, k * z * z
    xy, xz, yz = k * x * y, k * x * z, k * y * z
    wx, wy, wz = k * w * x, k * w * y, k * w * z
    out[..., 0, 0], out[..., 0, 1], out[..., 0, 2] = 1 - yy - zz, xy - wz, xz + wy
    out[..., 1, 0], out[..., 1, 1], out[..., 1, 2] = xy + wz, 1 - xx - zz, yz - wx
    out[..., 2, 0], out[..., 2, 1], out[..., 2, 2] = xz - wy, yz + wx, 1 - xx - yy
    return out


def matrix_to_rotvec(r: np.ndarray) -> np.ndarray:
    """Rotation vectors of rotation matrices, angle in [0, pi], via a quaternion and ``atan2``.

    Accurate at every angle (no ``arccos`` of the trace). Shape (..., 3, 3) -> (..., 3); in
    cache-sized blocks (:func:`blockwise`).
    """
    return blockwise(r, _rotvec_block)


def _rotvec_block(x: np.ndarray) -> np.ndarray:
    """:func:`matrix_to_rotvec` of the entries x (9, n): components (3, n)."""
    q = _quat_block(x)
    qv, qw = q[:3], q[3]
    nv = np.sqrt(qv[0] * qv[0] + qv[1] * qv[1] + qv[2] * qv[2])
    theta = 2.0 * np.arctan2(nv, qw)
    # theta / |qv| -> 2 / qw (1 - |qv|^2 / (3 qw^2)) as |qv| -> 0.
    small = nv < 1e-6
    safe_w = np.where(small, qw, 1.0)  # the series is only used where |qv| is tiny (qw ~ 1)
    series = 2.0 / safe_w * (1.0 - nv**2 / (3.0 * safe_w**2))
    return np.where(small, series, theta / np.where(small, 1, nv)) * qv


class SO3(Manifold):
    r"""Rotations of R^3 as 3×3 matrices, with the bi-invariant metric (distance = angle).

    **Tangent vectors are body-frame angular velocities** ω ∈ R^3: the vector ω at R stands for
    the matrix tangent vector :math:`R[\omega]_\times`, so that

    .. math::

        \operatorname{Exp}_R \omega = R \exp([\omega]_\times), \qquad
        \operatorname{Log}_R S = \operatorname{rotvec}(R^\top S),

    which in scipy's terms is ``R * Rotation.from_rotvec(ω)`` and ``(R.inv() * S).as_rotvec()``.
    The inner product is the dot product of the ω's. ``log`` raises
    :class:`~morph.errors.CutLocusError` when R^T S is a half-turn.
    """

    point_shape = (3, 3)
    tangent_shape = (3,)
    dim = 3
    has_transport_matrices = True

    def __repr__(self) -> str:
        return "SO3()"

    def exp(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        return matmul3(x, rotvec_to_matrix(v))

    def log(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        w = matrix_to_rotvec(matmul3(x, y, transpose_a=True))
        if np.any(np.pi - np.sqrt(np.einsum("...i,...i->...", w, w)) < HALF_TURN_TOL):
            raise CutLocusError("SO3.log: the rotations differ by a half-turn, Log is not defined")
        return w

    def dist(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        rel = matmul3(x, y, transpose_a=True)
        return np.linalg.norm(matrix_to_rotvec(rel), axis=-1)

    def transport(self, x: np.ndarray, y: np.ndarray, v: np.ndarray,
                  direction: np.ndarray | None = None) -> np.ndarray:
        r"""Parallel transport along the geodesic from R to S, in body coordinates:
        :math:`\omega \mapsto \exp(-[\eta]_\times/2)\,\omega`, with
        :math:`\eta = \operatorname{Log}_R S` (``direction`` when given).

        Rodrigues' formula on the vector, with a = -eta/2 and theta = |a|:
        :math:`\omega + \operatorname{sinc}\theta\, a \times \omega
        + \tfrac12 \operatorname{sinc}^2(\theta/2)\, a \times (a \times \omega)`,
        stable at theta = 0 (no 3×3 matrices built)."""
        eta = self.log(x, y) if direction is None else np.asarray(direction, dtype=float)
        v = np.asarray(v, dtype=float)
        a = -0.5 * eta
        theta = np.linalg.norm(a, axis=-1, keepdims=True)
        av = np.cross(a, v)
        return (v + np.sinc(theta / np.pi) * av
                + 0.5 * np.sinc(theta / (2 * np.pi)) ** 2 * np.cross(a, av))

    def transport_matrices(self, x: np.ndarray, direction: np.ndarray) -> np.ndarray:
        """The transport along the geodesic from R in direction eta, as the rotation
        matrices exp(-[eta]_x / 2) acting on body angular velocities."""
        return rotvec_to_matrix(-0.5 * np.asarray(direction, dtype=float))

    def check_point(self, x: np.ndarray, name: str = "x") -> np.ndarray:
        """x as float64 rotation matrices; raise :class:`NotOnManifoldError` if not orthogonal
        (within 1e-8, ~1e-5 for float32 input, which is then re-orthonormalised) or a reflection."""
        tol = self._point_tol(x, POINT_TOL)
        x = self._check_shape(x, self.point_shape, name)
        err, det = rotation_defects(x)
        if np.any(err > tol):
            raise NotOnManifoldError(
                f"`{name}` is not a rotation matrix: ||R^T R - I|| = {err.max():.3g}"
            )
        if np.any(det < 0):
            raise NotOnManifoldError(f"`{name}` is a reflection (det = -1), not a rotation")
        if tol > POINT_TOL:
            u, _, vt = np.linalg.svd(x)
            x = u @ vt
        return x
