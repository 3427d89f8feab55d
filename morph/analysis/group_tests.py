r"""Tests of mean shape between groups: Hotelling's T², Goodall's F, James' T², and the
Procrustes ANOVA.

Two samples (:func:`mean_shape_test`), as R's ``shapes::testmeanshapes`` (Dryden & Mardia 2016,
section 9.1): the pooled sample's full Procrustes mean μ (:func:`~morph.procrustes`,
``scaling="full"``), and each specimen's tangent coordinates v_i = Log_μ(z_i) (R's partial
tangent coordinates rescaled to length ρ_i: the same vectors). With group means v̄_1, v̄_2,
sample covariances S_1, S_2, p = min(km - m(m-1)/2 - 1 - m, n - 2) and n = n_1 + n_2:

- **Hotelling** (H): S_w = ((n_1 - 1) S_1 + (n_2 - 1) S_2) / (n - 2) on its first p principal
  components (standard deviations below 1e-6 offset by 1e-6 as in R),
  F = n_1 n_2 (n - p - 1) / (n (n - 2) p) · d^T S_w^+ d with d = v̄_1 - v̄_2, against
  F(p, n - p - 1); T² = F n (n - 2) p / (n_1 n_2 (n - p - 1)).
- **Goodall** (G): F = (n - 2) / (1/n_1 + 1/n_2) · |d|² / (tr S_1 (n_1 - 1) + tr S_2 (n_2 - 1)),
  against F(p, (n - 2) p): an isotropic test, useful when n is small against the dimension.
- **James** (J): T² = d^T S^+ d with S = S_1/n_1 + S_2/n_2 (unequal covariances), and James'
  (1954) approximate table p-value as R computes it.

Permutation p-values: the specimens' tangent coordinates are shuffled between the groups
(without a new GPA, as R does) and p = (1 + #{statistic ≥ observed}) / (1 + permutations).

k groups (:func:`procrustes_anova`): geomorph's ``procD.lm(coords ~ group)`` with one factor:
sums of squared Procrustes distances (tangent coordinates at the pooled mean) between and within
groups, R² = SS_between / SS_total, F = (SS_between / (g - 1)) / (SS_within / (n - g)), and a
permutation p-value (residual randomisation under the null of one mean equals shuffling the
specimens: Collyer, Sekora & Adams 2015).

References
----------
I. L. Dryden, K. V. Mardia, *Statistical Shape Analysis*, 2nd ed., Wiley 2016, chapter 9.
C. Goodall, *Procrustes methods in the statistical analysis of shape*, JRSS B 53 (1991).
G. S. James, *Tests of linear hypotheses in univariate and multivariate analysis when the ratios
of the population variances are unknown*, Biometrika 41 (1954).
M. L. Collyer, D. J. Sekora, D. C. Adams, *A method for analysis of phenotypic change for
phenotypes described by high-dimensional data*, Heredity 115 (2015).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..io.inputs import as_shapes, shape_space
from ..types import Shapes
from .procrustes import procrustes

__all__ = ["mean_shape_test", "MeanShapeTest", "procrustes_anova", "ProcrustesANOVA"]

#: Principal standard deviations below this are offset, as in R's shapes.
SD_FLOOR = 1e-6


@dataclass(frozen=True)
class MeanShapeTest:
    """Result of :func:`mean_shape_test` (names as R's ``testmeanshapes``).

    Attributes
    ----------
    H, H_table_pvalue, H_pvalue : float
        Hotelling's F statistic, its F-table p-value and its permutation p-value (NaN without
        permutations); ``H_tsq`` the T² itself.
    G, G_table_pvalue, G_pvalue : float
        Goodall's F.
    J, J_table_pvalue, J_pvalue : float
        James' T².
    p : int
        Degrees of freedom of the shape space used.
    permutations : int
    """

    H: float
    H_tsq: float
    H_table_pvalue: float
    H_pvalue: float
    G: float
    G_table_pvalue: float
    G_pvalue: float
    J: float
    J_table_pvalue: float
    J_pvalue: float
    p: int
    permutations: int


def _tangent_coordinates(shapes: np.ndarray) -> np.ndarray:
    """Log_mu(z_i) at the pooled full Procrustes mean, flattened (n, k m)."""
    space = shape_space(shapes, None)
    gpa = procrustes(shapes, scaling="full")
    return space.log(gpa.consensus, space.project(shapes)).reshape(len(shapes), -1)


def _principal(cov: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray]:
    vals, vecs = np.linalg.eigh(cov)
    vals, vecs = vals[::-1][:p], vecs[:, ::-1][:, :p]
    sd = np.sqrt(np.abs(vals))
    if sd[-1] < SD_FLOOR:
        sd = np.sqrt(sd**2 + SD_FLOOR)
    return vecs, sd


def _statistics(v: np.ndarray, n1: int, p: int, table: bool = False):
    """(Hotelling F, Goodall F, James T², and James' table p-value if asked)."""
    a, b = v[:n1], v[n1:]
    n2 = len(b)
    n = n1 + n2
    s1, s2 = np.cov(a, rowvar=False), np.cov(b, rowvar=False)
    d = a.mean(axis=0) - b.mean(axis=0)
    vecs, sd = _principal(((n1 - 1) * s1 + (n2 - 1) * s2) / (n - 2), p)
    scores = (d @ vecs) / sd
    h = float(np.sum(scores**2) * n1 * n2 * (n - p - 1) / (n * (n - 2) * p))
    g = float((n - 2) / (1 / n1 + 1 / n2) * (d @ d)
              / (np.trace(s1) * (n1 - 1) + np.trace(s2) * (n2 - 1)))
    vecs_j, sd_j = _principal(s1 / n1 + s2 / n2, p)
    ginv = (vecs_j / sd_j**2) @ vecs_j.T
    j = float(d @ ginv @ d)
    j_p = np.nan
    if table:
        from scipy.stats import chi2

        m1, m2 = ginv @ s1 / n1, ginv @ s2 / n2
        t1, t2 = np.trace(m1), np.trace(m2)
        t1sq, t2sq = np.trace(m1 @ m1), np.trace(m2 @ m2)
        aa = 1 + 1 / (2 * p) * (t1**2 / (n1 - 1) + t2**2 / (n2 - 1))
        bb = 1 / (p * (p + 2)) * ((t1**2 / 2 + t1sq) / (n1 - 1) + (t2**2 / 2 + t2sq) / (n2 - 1))
        q = chi2.ppf(np.arange(1000) / 1000, df=p)
        kk = q * (aa + bb * q)
        below = np.flatnonzero(kk < j)
        j_p = float(1 - (below.max() + 1) / 1000) if len(below) else 1.0
    return h, g, j, j_p


def mean_shape_test(a: Shapes, b: Shapes, *, permutations: int = 1000,
                    seed: int | None = 0) -> MeanShapeTest:
    """Two-sample tests of equal mean shape (see the module docstring); R's
    ``testmeanshapes(A, B, resamples = permutations)``.

    Parameters
    ----------
    a, b : sequence of paths, meshes or (k, m) arrays
        The two samples (same number of points), at least two specimens each.
    permutations : int, default: 1000
        0 for the table p-values only.
    seed : int or None, default: 0
        Of the permutations (None: fresh entropy); the statistics do not depend on it.

    Returns
    -------
    MeanShapeTest

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> base = rng.normal(size=(6, 2))
    >>> a = base + 0.05 * rng.normal(size=(10, 6, 2))
    >>> moved = base + [[0.3, 0]] * (np.arange(6) == 0)[:, None]  # one landmark moved
    >>> b = moved + 0.05 * rng.normal(size=(10, 6, 2))
    >>> mean_shape_test(a, b, permutations=200).H_table_pvalue < 1e-3
    True
    """
    from scipy.stats import f as f_dist

    first, _ = as_shapes(a, None, "a")
    second, _ = as_shapes(b, None, "b")
    if first.shape[1:] != second.shape[1:]:
        raise InvalidInputError(f"the samples have different configurations: "
                                f"{first.shape[1:]} and {second.shape[1:]}")
    n1, n2 = len(first), len(second)
    if min(n1, n2) < 2:
        raise InvalidInputError(f"each sample needs at least 2 specimens, got {n1} and {n2}")
    if int(permutations) < 0:
        raise InvalidInputError(f"`permutations` must be >= 0, got {permutations}")
    k, m = first.shape[1:]
    n = n1 + n2
    p = int(min(k * m - m * (m - 1) // 2 - 1 - m, n - 2))
    if p < 1 or n - p - 1 < 1:
        raise InvalidInputError(f"{n} specimens of {k} landmarks leave no degrees of freedom")
    v = _tangent_coordinates(np.concatenate([first, second]))
    h, g, j, j_table = _statistics(v, n1, p, table=True)
    h_tsq = h * n * (n - 2) * p / (n1 * n2 * (n - p - 1))
    h_table = float(f_dist.sf(h, p, n - p - 1))
    g_table = float(f_dist.sf(g, p, (n - 2) * p))
    perms = int(permutations)
    pv = [np.nan, np.nan, np.nan]
    if perms:
        rng = np.random.default_rng(seed)
        counts = np.zeros(3)
        for _ in range(perms):
            hu, gu, ju, _ = _statistics(v[rng.permutation(n)], n1, p)
            counts += np.array([hu, gu, ju]) > np.array([h, g, j])
        pv = list((1 + counts) / (1 + perms))
    return MeanShapeTest(h, h_tsq, h_table, pv[0], g, g_table, pv[1], j, j_table, pv[2], p,
                         perms)


@dataclass(frozen=True)
class ProcrustesANOVA:
    """Result of :func:`procrustes_anova` (one factor; names as geomorph's ``procD.lm``).

    Attributes
    ----------
    df, ss, ms : tuple of (group, residual) values
        Degrees of freedom, sums of squared Procrustes distances, mean squares.
    ss_total : float
    r_squared, f : float
    p_value : float
        Permutation p-value (NaN without permutations).
    groups : tuple of str
    permutations : int
    """

    df: tuple[int, int]
    ss: tuple[float, float]
    ms: tuple[float, float]
    ss_total: float
    r_squared: float
    f: float
    p_value: float
    groups: tuple
    permutations: int


def procrustes_anova(shapes: Shapes, groups, *, permutations: int = 999,
                     seed: int | None = 0) -> ProcrustesANOVA:
    """Procrustes ANOVA of shape on one grouping factor (see the module docstring).

    Parameters
    ----------
    shapes : sequence of paths, meshes or (k, m) arrays
    groups : sequence
        One label per specimen; at least two groups, one of them with two specimens.
    permutations : int, default: 999
    seed : int or None, default: 0

    Returns
    -------
    ProcrustesANOVA
    """
    x, _ = as_shapes(shapes, None)
    labels = np.asarray([str(g) for g in groups])
    if len(labels) != len(x):
        raise InvalidInputError(f"`groups` has {len(labels)} labels for {len(x)} specimens")
    names, codes = np.unique(labels, return_inverse=True)
    g, n = len(names), len(x)
    if g < 2 or n - g < 1:
        raise InvalidInputError(f"needs at least two groups and more specimens than groups, "
                                f"got {g} groups of {n} specimens")
    if int(permutations) < 0:
        raise InvalidInputError(f"`permutations` must be >= 0, got {permutations}")
    v = _tangent_coordinates(x)
    v = v - v.mean(axis=0)
    ss_total = float(np.sum(v * v))

    def between(c: np.ndarray) -> float:
        sums = np.zeros((g, v.shape[1]))
        np.add.at(sums, c, v)
        counts = np.bincount(c, minlength=g)
        return float(np.sum(sums**2 / counts[:, None]))

    ss_b = between(codes)
    ss_w = ss_total - ss_b
    df = (g - 1, n - g)
    f = (ss_b / df[0]) / (ss_w / df[1])
    p_value = np.nan
    if permutations:
        rng = np.random.default_rng(seed)
        exceed = 0
        for _ in range(int(permutations)):
            sb = between(codes[rng.permutation(n)])
            exceed += (sb / df[0]) / ((ss_total - sb) / df[1]) >= f
        p_value = (1 + exceed) / (1 + int(permutations))
    return ProcrustesANOVA(df, (ss_b, ss_w), (ss_b / df[0], ss_w / df[1]), ss_total,
                           ss_b / ss_total, float(f), float(p_value), tuple(names),
                           int(permutations))
