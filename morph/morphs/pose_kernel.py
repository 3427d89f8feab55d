"""The pose of Kendall frames (size, orientation, centroid) compiled (numba), for the calls
that also multiply out through :mod:`morph.morphs.basis_kernel`.

The same curves as
:meth:`MeshMorph.pose_at <morph.morphs.mesh_morph.MeshMorph.pose_at>`'s closed forms
(:mod:`morph.curves.evaluators`): the log-size and the centroid as Bernstein sums of their
(degree-raised) control points, the orientation by slerp de Casteljau on its control
quaternions (consecutive ones on one hemisphere), each slerp

    θ = atan2(||q_1 − c q_0||, c),  c = q_0 · q_1,
    slerp(q_0, q_1; s) = (cos sθ − cos θ w_1) q_0 + w_1 q_1,
    w_1 = sin sθ / sin θ  (s where sin θ = 0),

then the unit quaternion's matrix. On one frame vectorised numpy spends ~0.2 ms in a few dozen
calls on arrays of four numbers; this takes a few microseconds.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from ..curves import BernsteinCurve, QuaternionCurve
from .basis_kernel import compiled

__all__ = ["PoseTables", "evaluate_pose"]


class PoseTables:
    """A morph's pose curves as padded arrays, segment by segment.

    Attributes
    ----------
    log_size : ndarray, shape (S, D + 1, 1)
    centroid : ndarray, shape (S, D' + 1, 3)
        Control points, each curve's raised to one degree
        (:class:`~morph.curves.evaluators.BernsteinCurve`).
    quaternions : ndarray, shape (S, 4, 4)
        Segment k's control quaternions (x, y, z, w) in rows 0..d_k.
    degrees : ndarray of int, shape (S,)
        The orientation segments' degrees.
    """

    def __init__(self, log_size: BernsteinCurve, orientation: QuaternionCurve,
                 centroid: BernsteinCurve):
        self.log_size, self.centroid = log_size.controls, centroid.controls
        self.degrees = orientation.degrees.astype(np.int64)
        self.quaternions = np.zeros((len(self.degrees), 4, 4))
        for k, d in enumerate(self.degrees):
            self.quaternions[k, : d + 1] = orientation.quats[int(d)][orientation.slot[k]]


def _slerp(q0, q1, s, out):  # pragma: no cover - compiled by numba
    c = q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3]
    sq = 0.0
    for j in range(4):
        sq += (q1[j] - c * q0[j]) ** 2
    theta = np.arctan2(np.sqrt(sq), c)
    sin_theta, cos_theta = np.sin(theta), np.cos(theta)
    w1 = np.sin(s * theta) / sin_theta if sin_theta >= 1e-300 else s
    w0 = np.cos(s * theta) - cos_theta * w1
    for j in range(4):
        out[j] = w0 * q0[j] + w1 * q1[j]


def _bernstein_sum(controls, k, t, out):  # pragma: no cover - compiled by numba
    """out = sum_j C(D, j) t^j (1 - t)^(D - j) controls[k, j]."""
    top = controls.shape[1] - 1
    out[:] = 0.0
    binom = 1.0
    for j in range(top + 1):
        weight = binom * t**j * (1.0 - t) ** (top - j)
        binom = binom * (top - j) / (j + 1)
        for a in range(controls.shape[2]):
            out[a] += weight * controls[k, j, a]


def _pose(log_size, centroid, quaternions, degrees, idx, s, size, rot,
          centre):  # pragma: no cover - compiled by numba
    b = np.empty((4, 4))
    ls = np.empty(1)
    for f in range(idx.shape[0]):
        k, t = idx[f], s[f]
        _bernstein_sum(log_size, k, t, ls)
        size[f] = np.exp(ls[0])
        _bernstein_sum(centroid, k, t, centre[f])
        d = degrees[k]
        b[:] = quaternions[k]
        for m in range(d, 0, -1):  # slerp de Casteljau
            for c in range(m):
                _slerp(b[c], b[c + 1], t, b[c])
        x, y, z, w = b[0, 0], b[0, 1], b[0, 2], b[0, 3]
        n = 2.0 / (x * x + y * y + z * z + w * w)  # normalised, as quat_to_matrix
        xx, yy, zz, xy, xz, yz = n * x * x, n * y * y, n * z * z, n * x * y, n * x * z, n * y * z
        wx, wy, wz = n * w * x, n * w * y, n * w * z
        rot[f, 0, 0], rot[f, 0, 1], rot[f, 0, 2] = 1 - yy - zz, xy - wz, xz + wy
        rot[f, 1, 0], rot[f, 1, 1], rot[f, 1, 2] = xy + wz, 1 - xx - zz, yz - wx
        rot[f, 2, 0], rot[f, 2, 1], rot[f, 2, 2] = xz - wy, yz + wx, 1 - xx - yy


@cache
def _kernel():
    return compiled(_pose, _slerp, _bernstein_sum)


def evaluate_pose(tables: PoseTables, idx: np.ndarray,
         s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Size (F,), orientation (F, 3, 3) and centroid (F, 3) at segments idx and local parameters
    s; None where numba is missing."""
    kernel = _kernel()
    if kernel is None:  # pragma: no cover - numba is a dependency
        return None
    f = len(s)
    size, rot, centre = np.empty(f), np.empty((f, 3, 3)), np.empty((f, 3))
    kernel(tables.log_size, tables.centroid, tables.quaternions, tables.degrees,
           np.ascontiguousarray(idx, dtype=np.int64), np.ascontiguousarray(s, dtype=float),
           size, rot, centre)
    return size, rot, centre
