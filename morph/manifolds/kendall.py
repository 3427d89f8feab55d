"""Kendall's shape space: k points in R^dim modulo translation, scale and rotation."""

from __future__ import annotations

import numpy as np

from ..errors import CutLocusError, InvalidInputError, NotOnManifoldError, SingularShapeError
from ..types import ArrayLike
from .base import Manifold, sinc
from .so3 import blockwise, det_of_entries

__all__ = ["KendallShapes", "weighted_kabsch", "kabsch_from_cross", "rotation_from_cross"]

#: Relative size of the second singular value below which a configuration counts as collinear.
SINGULAR_TOL = 1e-10
#: Relative gap s_{d-1} + sign s_d below which the optimal rotation is not unique.
NON_UNIQUE_ROTATION_TOL = 1e-10
#: Tolerance of `check_point` on the centroid and on ||X||_M - 1.
POINT_TOL = 1e-8
#: From this many 3x3 matrices on, :func:`rotation_from_cross` uses the vectorised Newton
#: iteration (below it, LAPACK's per-matrix SVD is faster).
NEWTON_MIN_BATCH = 48
#: The Newton iteration is used where det C > NEWTON_MIN_DET ||C||_F^3 (well inside SO(3)'s
#: side: then s_2 s_3 > 1e-12 s_1^2, so s_2 + s_3 > 2e-6 s_1 and the rotation is unique).
NEWTON_MIN_DET = 1e-12
NEWTON_MAX_ITER = 12


def weighted_kabsch(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""Proper rotation R that best turns a onto b in the weighted norm (never a reflection).

    With :math:`C = A^\top \operatorname{diag}(w) B = U S V^\top`,
    :math:`D = \operatorname{diag}(1, \dots, 1, \operatorname{sign}\det(U V^\top))` and
    :math:`R = U D V^\top`, ``a @ R`` minimises :math:`\|A R - B\|_w` over SO(dim).
    Everywhere in morph the first argument is moved onto the second.

    Parameters
    ----------
    a, b : ndarray, shape (..., k, dim)
    w : ndarray, shape (k,)

    Returns
    -------
    r : ndarray, shape (..., dim, dim)
    s : ndarray, shape (..., dim)
        Singular values of C, the last one signed by det(U V^T): ``s.sum(-1)`` is
        :math:`\max_R \operatorname{tr}((AR)^\top W B)`.
    """
    return kabsch_from_cross(np.einsum("...ki,k,...kj->...ij", a, w, b))


def kabsch_from_cross(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""The optimal proper rotation R = U D V^T and the signed singular values, from the
    cross-covariance :math:`C = A^\top W B` (shape (..., dim, dim)): see :func:`weighted_kabsch`.

    Parameters
    ----------
    c : ndarray, shape (..., m, m)

    Returns
    -------
    r : ndarray, shape (..., m, m)
    s : ndarray, shape (..., m)
    """
    u, s, vt = np.linalg.svd(c)
    sign = np.sign(np.linalg.det(u @ vt))
    sign = np.where(sign == 0, 1.0, sign)
    u = u.copy()
    u[..., :, -1] *= sign[..., None]
    s = s.copy()
    s[..., -1] *= sign
    return u @ vt, s


def _newton_polar3(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""Orthogonal polar factor of 3x3 matrices by Higham's scaled Newton iteration,
    :math:`X \leftarrow (\gamma X + (\gamma X)^{-\top}) / 2`,
    :math:`\gamma = (\|X^{-1}\|_F / \|X\|_F)^{1/2}`, with the inverse from the cofactors.

    Elementwise on the nine entries, so that a batch of thousands costs a few dozen vector
    operations instead of one LAPACK call per matrix. Returns the factors (..., 3, 3) and a mask
    of the matrices it applies to (det C > NEWTON_MIN_DET ||C||_F^3 and converged); the polar
    factor of such a C is the Kabsch rotation U V^T (det U V^T = sign det C = +1).

    Reference: N. J. Higham, *Computing the polar decomposition, with applications*, SIAM J.
    Sci. Stat. Comput. 7 (1986); *Functions of Matrices*, SIAM 2008, section 8.6.
    """
    # In blocks that stay in cache (see so3.blockwise).
    entries, ok = blockwise(c, _newton_block, NEWTON_BLOCK)
    return entries.reshape(c.shape), ok


#: Matrices per block of the Newton iteration (its nine rows of temporaries fit in cache).
NEWTON_BLOCK = 2048


def _newton_block(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_newton_polar3` on the entries x (9, n) of n matrices (row-major): the factors'
    entries (9, n) and where the iteration applies."""
    norm = np.sqrt(np.einsum("ij,ij->j", x, x))
    ok = norm > 0
    x = x / np.where(ok, norm, 1.0)
    ok &= det_of_entries(x) > NEWTON_MIN_DET
    x = np.where(ok, x, np.eye(3).reshape(9, 1))
    # Each matrix stops once its own step is at rounding level: the iteration converges
    # quadratically, and most matrices are done iterations before the slowest.
    active = np.arange(x.shape[1])
    for _ in range(NEWTON_MAX_ITER):
        xa = x[:, active]
        a, b, cc, d, e, f, g, h, i = xa
        cof = np.stack([e * i - f * h, f * g - d * i, d * h - e * g,
                        cc * h - b * i, a * i - cc * g, b * g - a * h,
                        b * f - cc * e, cc * d - a * f, a * e - b * d])
        det = a * cof[0] + b * cof[1] + cc * cof[2]
        # X^{-T} = cof / det; gamma^4 = ||X^{-1}||^2 / ||X||^2.
        gam = (np.einsum("ij,ij->j", cof, cof) / (det * det)
               / np.einsum("ij,ij->j", xa, xa)) ** 0.25
        new = 0.5 * (gam * xa + cof / (gam * det))
        going = np.abs(new - xa).max(axis=0) >= 1e-15
        x[:, active] = new
        active = active[going]
        if not len(active):
            break
    # Converged iff X is orthogonal to rounding: X X^T = I, from the rows' inner products.
    rows = x.reshape(3, 3, -1)
    gram = np.einsum("ikn,jkn->ijn", rows, rows) - np.eye(3)[:, :, None]
    return x, ok & (np.abs(gram).max(axis=(0, 1)) < 1e-12)


def rotation_from_cross(c: np.ndarray, what: str | None = None) -> np.ndarray:
    """The Kabsch rotation R = U D V^T of cross-covariances C (shape (..., m, m)), as
    :func:`kabsch_from_cross` but without the singular values, and fast on large batches of 3x3
    matrices (:func:`_newton_polar3` where it applies, the SVD elsewhere).

    Parameters
    ----------
    c : ndarray, shape (..., m, m)
    what : str, optional
        If given, raise :class:`~morph.errors.CutLocusError` (naming ``what``) where the optimal
        rotation is not unique (s_{m-1} + sign s_m <= NON_UNIQUE_ROTATION_TOL s_1).

    Returns
    -------
    ndarray, shape (..., m, m)
    """
    c = np.asarray(c, dtype=float)
    if c.shape[-2:] == (3, 3) and c[..., 0, 0].size >= NEWTON_MIN_BATCH:
        r, ok = _newton_polar3(c)
        if not np.all(ok):  # the SVD on the few left (near-singular or reflected)
            r[~ok] = _svd_rotation(c[~ok], what)
        return r
    return _svd_rotation(c, what)


def _svd_rotation(c: np.ndarray, what: str | None) -> np.ndarray:
    r, s = kabsch_from_cross(c)
    if what is not None and np.any(s[..., -2] + s[..., -1] <= NON_UNIQUE_ROTATION_TOL * s[..., 0]):
        raise CutLocusError(f"{what}: the optimal rotation between the shapes is not unique")
    return r


class KendallShapes(Manifold):
    r"""Kendall's shape space of k points in R^m, with optional point weights.

    Points are **pre-shapes**: (k, m) arrays, centred (weighted centroid 0) and of unit weighted
    norm, :math:`\langle X, Y\rangle_M = \operatorname{tr}(X^\top \operatorname{diag}(w) Y)`. Two
    pre-shapes that differ by a rotation are the same shape. ``log`` and ``dist`` first turn y
    onto x by the optimal proper rotation (:func:`weighted_kabsch`), then use the pre-shape sphere:

    .. math::

        \rho = 2\operatorname{atan2}(\|X - Y^*\|_M, \|X + Y^*\|_M) \in [0, \pi/2], \qquad
        \operatorname{Log}_X Y = \rho\,\frac{Y^* - \langle X, Y^*\rangle X}
                                            {\|Y^* - \langle X, Y^*\rangle X\|_M}.

    The Log is horizontal: centred, orthogonal to X and with :math:`X^\top M V` symmetric.
    ``exp`` is the pre-shape sphere's; given a horizontal vector it traces a shape-space geodesic.
    Tangent vectors are (k, m) arrays; ``to_tangent`` projects any array onto the horizontal
    space. Configurations of rank <= 1 (all points equal or collinear) form the singular set:
    ``project`` raises :class:`~morph.errors.SingularShapeError` on them; ``log`` raises
    :class:`~morph.errors.CutLocusError` where the optimal rotation is not unique.

    Parameters
    ----------
    n_points : int
        Number k of points (landmarks, mesh vertices), at least 3.
    ambient_dim : int, default: 3
        Dimension m of the space the points live in (2 or more).
    weights : array_like, shape (k,), optional
        Positive point weights (e.g. lumped vertex areas); default all ones (classical Kendall).

    Attributes
    ----------
    n_points, ambient_dim : int
    dim : int
        Dimension of the shape space, k m - m - 1 - m (m - 1) / 2 (e.g. 3k - 7 for m = 3).
    weights : ndarray, shape (k,)

    References
    ----------
    D. G. Kendall, D. Barden, T. K. Carne, H. Le, *Shape and Shape Theory*, Wiley, 1999.
    """

    def __init__(self, n_points: int, ambient_dim: int = 3, *, weights: ArrayLike | None = None):
        if int(n_points) < 3 or int(ambient_dim) < 2:
            raise InvalidInputError(f"KendallShapes needs n_points >= 3 and ambient_dim >= 2, got "
                                    f"{n_points}, {ambient_dim}")
        self.n_points, self.ambient_dim = int(n_points), int(ambient_dim)
        if weights is None:
            w = np.ones(self.n_points)
        else:
            w = np.asarray(weights, dtype=float).reshape(-1)
            if w.shape != (self.n_points,):
                raise InvalidInputError(
                    f"`weights` must have shape ({self.n_points},), got {w.shape}")
            if not np.all(np.isfinite(w)) or np.any(w <= 0):
                raise InvalidInputError("`weights` must be finite and positive")
        self.weights = w
        self._flat_weights = np.repeat(w, self.ambient_dim)  # for products of flattened arrays
        self.point_shape = (self.n_points, self.ambient_dim)
        self.tangent_shape = (self.n_points, self.ambient_dim)
        m = self.ambient_dim
        self.dim = m * self.n_points - m - 1 - m * (m - 1) // 2

    def __repr__(self) -> str:
        extra = "" if np.all(self.weights == 1.0) else ", weights=..."
        return f"KendallShapes({self.n_points}, ambient_dim={self.ambient_dim}{extra})"

    # -- pre-shapes --------------------------------------------------------------------------
    def centroid(self, x: np.ndarray) -> np.ndarray:
        """Weighted centroid, shape (..., dim)."""
        return np.swapaxes(np.asarray(x), -1, -2) @ self.weights / self.weights.sum()

    # Matrix products (BLAS) rather than einsum: these are the hot loops of every build.
    def inner(self, x: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        uv = np.asarray(u) * np.asarray(v)
        return uv.reshape(uv.shape[:-2] + (-1,)) @ self._flat_weights

    def cross(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        r"""The dim×dim matrices :math:`A^\top M B`, shape (..., dim, dim).

        With ``inner`` and ``centroid``, the only place the weights enter: a subclass that
        represents points differently (e.g. :class:`morph.manifolds.KeyframeSpan`) overrides these.
        """
        return np.swapaxes(np.asarray(a), -1, -2) @ (self.weights[:, None] * np.asarray(b))

    def kabsch(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Optimal proper rotation of a onto b (``a @ r`` is closest to b) and the signed
        singular values (see :func:`weighted_kabsch`)."""
        return kabsch_from_cross(self.cross(a, b))

    def project(self, x: np.ndarray) -> np.ndarray:
        """Pre-shape of a configuration: centred by the weighted centroid, unit weighted norm.

        Raises :class:`~morph.errors.SingularShapeError` if the configuration is collinear or all
        of its points coincide (the singular set, where shapes have no unique alignment).
        """
        x = self._check_shape(x, self.point_shape, "configuration")
        xc = x - self.centroid(x)[..., None, :]
        size = self.centroid_size(xc)
        if np.any(size <= 0):
            raise SingularShapeError("the configuration is degenerate: all its points coincide")
        z = xc / size[..., None, None]  # the size is computed without squaring huge numbers
        s = np.linalg.svd(np.sqrt(self.weights)[:, None] * z, compute_uv=False)
        if np.any(s[..., 1] <= SINGULAR_TOL * s[..., 0]):
            raise SingularShapeError("the configuration is collinear (a singular shape)")
        return z

    def centroid_size(self, x: np.ndarray) -> np.ndarray:
        """Weighted norm ||X - centroid||_M, shape (...), computed without over- or underflow
        (the coordinates are scaled to at most 1 before squaring)."""
        x = np.asarray(x, dtype=float)
        xc = x - self.centroid(x)[..., None, :]
        scale = np.abs(xc).max(axis=(-2, -1))
        safe = np.where(scale > 0, scale, 1.0)[..., None, None]
        return scale * np.sqrt(self.inner(xc / safe, xc / safe, xc / safe))

    def align(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """a turned by the proper rotation that brings it closest to b (a moved onto b, as in
        :func:`morph.align`)."""
        return np.asarray(a, dtype=float) @ rotation_from_cross(self.cross(a, b))

    # -- Riemannian operations ---------------------------------------------------------------
    def exp(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        v = np.asarray(v, dtype=float)
        theta = self.norm(x, v)[..., None, None]
        y = np.cos(theta) * x + sinc(theta) * v
        return y / self.norm(y, y)[..., None, None]

    def log(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        r = rotation_from_cross(self.cross(y, x), "KendallShapes.log")
        ys = np.asarray(y, dtype=float) @ r
        c = self.inner(x, x, ys)[..., None, None]
        w = ys - c * x
        nw = self.norm(x, w)[..., None, None]
        theta = np.arctan2(nw, c)
        return np.divide(theta, nw, out=np.ones_like(nw), where=nw > 0) * w

    def dist(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        ys = self.align(y, x)
        return 2.0 * np.arctan2(self.norm(x, x - ys), self.norm(x, x + ys))

    def transport(self, x: np.ndarray, y: np.ndarray, v: np.ndarray,
                  direction: np.ndarray | None = None) -> np.ndarray:
        """Vector transport x -> y: parallel transport on the pre-shape sphere from x to y
        aligned onto x, projected onto the horizontal space there, then turned with y.

        Exact for Log_x y (it goes to -Log_y x); an isometry up to the horizontal projection.
        """
        x = np.asarray(x, dtype=float)
        v = np.asarray(v, dtype=float)
        r = rotation_from_cross(self.cross(y, x))
        ys = np.asarray(y, dtype=float) @ r
        c = 1.0 + self.inner(x, x, ys)
        u = v - (self.inner(x, ys, v) / c)[..., None, None] * (x + ys)
        return self.to_tangent(ys, u) @ np.swapaxes(r, -1, -2)

    def to_tangent(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        r"""Projection onto the horizontal space at x: centre v, remove its component along x,
        and remove the vertical part :math:`X\Omega` (Ω skew) by solving the Sylvester equation
        :math:`S\Omega + \Omega S = A - A^\top`, with :math:`S = X^\top M X`,
        :math:`A = X^\top M V`.
        """
        x = np.asarray(x, dtype=float)
        v = np.asarray(v, dtype=float)
        v = v - self.centroid(v)[..., None, :]
        v = v - self.inner(x, x, v)[..., None, None] * x
        s = self.cross(x, x)
        a = self.cross(x, v)
        lam, q = np.linalg.eigh(s)
        qt = np.swapaxes(q, -1, -2)
        b = qt @ (a - np.swapaxes(a, -1, -2)) @ q
        # A planar configuration in 3-D has one zero eigenvalue: only its diagonal term (where b
        # is 0 by skew-symmetry) has a zero denominator, so that entry of Omega is 0.
        den = lam[..., :, None] + lam[..., None, :]
        nonzero = den > SINGULAR_TOL * lam[..., -1:, None]
        ratio = np.divide(b, den, out=np.zeros_like(b), where=nonzero)
        omega = q @ ratio @ qt
        return v - x @ omega

    def check_point(self, x: np.ndarray, name: str = "x") -> np.ndarray:
        """x as float64 pre-shapes; raise :class:`NotOnManifoldError` if not centred and of unit
        norm (within 1e-8, ~1e-5 for float32 input, which is then re-projected)."""
        tol = self._point_tol(x, POINT_TOL)
        x = self._check_shape(x, self.point_shape, name)
        c = np.linalg.norm(self.centroid(x), axis=-1)
        n = np.sqrt(self.inner(x, x, x))
        if np.any(c > tol) or np.any(np.abs(n - 1.0) > tol):
            raise NotOnManifoldError(
                f"`{name}` is not a pre-shape of {self!r} (centroid {c.max():.3g}, norm "
                f"{np.max(n):.6g}); use `project` to map a configuration to its pre-shape"
            )
        return self.project(x) if tol > POINT_TOL else x
