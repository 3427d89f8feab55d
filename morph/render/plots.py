"""Pictures of a shape set (matplotlib): distances, MDS, PCA scores, scree, modes.

Each function returns a :class:`matplotlib.figure.Figure` built without pyplot (no global
state, no interactive backend: it works on a machine without a display and in threads), and
:func:`save_figure` writes it atomically (PNG, SVG or PDF by extension). Shapes are anything the
analysis functions take: meshes, mesh files, landmark files, point arrays.

- ``distances``: the Riemannian shape distance matrix as a heatmap, with a colour bar.
- ``mds``: classical (Torgerson) multidimensional scaling of those distances: the top
  eigenvectors of B = -1/2 J D^2 J (J the centring matrix), scaled by the square roots of their
  eigenvalues.
- ``pca``: tangent-PCA scores on two chosen components, optionally with the trajectory of the
  C1 morph through the shapes (in their order) projected on the same components.
- ``scree``: the explained variance of each component, and the cumulative share.
- ``modes``: each mode's shapes at -2σ .. +2σ as small multiples (meshes rendered offscreen by
  pyvista; landmarks drawn as points and links).

Reference: J. C. Gower, *Some distance properties of latent root and vector methods used in
multivariate analysis*, Biometrika 53 (1966) (classical MDS).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from ..analysis import distance_matrix, tangent_pca
from ..errors import InvalidInputError
from ..output import AtomicFile
from ..types import Shapes, Weights

__all__ = ["plot_distances", "plot_mds", "plot_pca", "plot_scree", "plot_modes", "save_figure",
           "classical_mds", "PLOT_KINDS", "FIGURE_SUFFIXES"]

PLOT_KINDS = ("distances", "mds", "pca", "scree", "modes")
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
#: Default figure size in inches, and resolution of PNGs.
FIGSIZE, DPI = (6.4, 4.8), 150


def _figure(size=FIGSIZE):
    from matplotlib.figure import Figure

    return Figure(figsize=size, layout="constrained")


def _labels(labels: Sequence[str] | None, n: int) -> list[str]:
    if labels is None:
        return [str(i) for i in range(n)]
    labels = [str(x) for x in labels]
    if len(labels) != n:
        raise InvalidInputError(f"{len(labels)} labels for {n} shapes")
    return labels


def plot_distances(shapes: Shapes | None = None, *, distances: np.ndarray | None = None,
                   labels: Sequence[str] | None = None, weights: Weights = None):
    """Heatmap of the Riemannian shape distances (radians), labelled, with a colour bar.

    Parameters
    ----------
    shapes : shapes, optional
        Or give ``distances`` (n, n) directly.
    distances : ndarray, optional
    labels : sequence of str, optional
    weights : see :mod:`morph.io.inputs`

    Returns
    -------
    matplotlib.figure.Figure
    """
    d = distance_matrix(shapes, weights=weights) if distances is None else np.asarray(distances)
    names = _labels(labels, len(d))
    fig = _figure()
    ax = fig.subplots()
    image = ax.imshow(d, cmap="viridis", vmin=0.0)
    fig.colorbar(image, ax=ax, label="shape distance (radians)")
    ticks = np.arange(len(d))
    ax.set_xticks(ticks, names, rotation=60, ha="right", fontsize=_font(len(d)))
    ax.set_yticks(ticks, names, fontsize=_font(len(d)))
    ax.set_title("Riemannian shape distances")
    return fig


def _font(n: int) -> float:
    return float(np.clip(140 / max(n, 1), 5, 10))


def classical_mds(distances: np.ndarray, n_components: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Classical MDS: coordinates (n, n_components) and the eigenvalues of B = -1/2 J D^2 J
    (all n of them, descending; negative ones mean the distances are not Euclidean).

    Parameters
    ----------
    distances : ndarray, shape (n, n)
    n_components : int, default: 2

    Returns
    -------
    coordinates : ndarray, shape (n, n_components)
    eigenvalues : ndarray, shape (n,)
    """
    d = np.asarray(distances, dtype=float)
    n = len(d)
    j = np.eye(n) - 1.0 / n
    b = -0.5 * j @ (d**2) @ j
    lam, vec = np.linalg.eigh((b + b.T) / 2)
    order = np.argsort(lam)[::-1]
    lam, vec = lam[order], vec[:, order]
    coords = vec[:, :n_components] * np.sqrt(np.maximum(lam[:n_components], 0.0))
    return coords, lam


def plot_mds(shapes: Shapes | None = None, *, distances: np.ndarray | None = None,
             labels: Sequence[str] | None = None, weights: Weights = None,
             groups: Sequence[str] | None = None, outline: str = "none",
             show_labels: bool = True):
    """Classical MDS of the shape distances in the plane, points labelled.

    Parameters
    ----------
    shapes, distances, labels, weights
        As for :func:`plot_distances`.
    groups : sequence of str, optional
        A group per shape: points coloured by group, with a legend.
    outline : {"none", "hull", "ellipse"}, default: "none"
        With groups: each group's convex hull, or its 95% normal ellipse.
    show_labels : bool, default: True
        Write each point's label.

    Returns
    -------
    matplotlib.figure.Figure
    """
    d = distance_matrix(shapes, weights=weights) if distances is None else np.asarray(distances)
    if d.ndim != 2 or d.shape[0] != d.shape[1] or len(d) < 2:
        raise InvalidInputError(f"an MDS plot needs the distances of at least 2 shapes, got "
                                f"{'shape ' + str(d.shape) if d.ndim != 2 else len(d)}")
    names = _labels(labels, len(d))
    xy, lam = classical_mds(d, 2)
    if xy.shape[1] < 2:  # two shapes: one axis carries all the distance
        xy = np.pad(xy, ((0, 0), (0, 2 - xy.shape[1])))
        lam = np.pad(lam, (0, 2 - len(lam)))
    positive = lam[lam > 0].sum()
    share = lam[:2] / positive * 100 if positive > 0 else np.zeros(2)
    fig = _figure()
    ax = fig.subplots()
    _scatter(ax, xy, names, groups, outline, show_labels)
    ax.set_xlabel(f"MDS 1 ({share[0]:.1f}%)")
    ax.set_ylabel(f"MDS 2 ({share[1]:.1f}%)")
    ax.set_title("Classical MDS of the shape distances")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    return fig


#: Colours of the groups (matplotlib's tab10 order), and the outlines they may get.
GROUP_OUTLINES = ("none", "hull", "ellipse")


def _scatter(ax, xy: np.ndarray, names: list[str], groups: Sequence[str] | None,
             outline: str, show_labels: bool) -> None:
    """The points, coloured by group with a legend and an optional outline per group (convex
    hull, or the 95% normal ellipse of its scores: the covariance ellipse at chi-square(2)
    quantile 5.99), and their labels unless turned off."""
    if outline not in GROUP_OUTLINES:
        raise InvalidInputError(f"`outline` must be one of {', '.join(GROUP_OUTLINES)}, got "
                                f"{outline!r}")
    if groups is None:
        ax.scatter(xy[:, 0], xy[:, 1], color="#b5651d", zorder=3)
    else:
        groups = [str(g) for g in groups]
        if len(groups) != len(xy):
            raise InvalidInputError(f"`groups` has {len(groups)} labels for {len(xy)} shapes")
        import matplotlib

        colours = matplotlib.colormaps["tab10"]
        for c, name in enumerate(dict.fromkeys(groups)):
            sel = np.array([g == name for g in groups])
            colour = colours(c % 10)
            pts = xy[sel]
            ax.scatter(pts[:, 0], pts[:, 1], color=colour, zorder=3,
                       label=f"{name} ({int(sel.sum())})")
            if outline == "hull" and len(pts) >= 3:
                from scipy.spatial import ConvexHull, QhullError

                try:
                    ring = pts[ConvexHull(pts).vertices]
                except QhullError:  # collinear points: no area to outline
                    continue
                ax.fill(ring[:, 0], ring[:, 1], color=colour, alpha=0.12, zorder=1)
                ax.plot(*np.r_[ring, ring[:1]].T, color=colour, lw=1, zorder=2)
            elif outline == "ellipse" and len(pts) >= 3:
                vals, vecs = np.linalg.eigh(np.cov(pts, rowvar=False))
                angle = np.linspace(0, 2 * np.pi, 121)
                circle = np.c_[np.cos(angle), np.sin(angle)] * np.sqrt(5.991 * np.maximum(
                    vals, 0))
                ring = pts.mean(axis=0) + circle @ vecs.T
                ax.plot(ring[:, 0], ring[:, 1], color=colour, lw=1, zorder=2)
        ax.legend(loc="best", fontsize=8)
    if show_labels:
        _annotate(ax, xy, names)


def _annotate(ax, xy: np.ndarray, names: list[str]) -> None:
    for (x, y), name in zip(xy, names, strict=True):
        ax.annotate(name, (x, y), textcoords="offset points", xytext=(4, 4),
                    fontsize=_font(len(names)))


def plot_pca(shapes: Shapes, *, components: tuple[int, int] = (1, 2),
             labels: Sequence[str] | None = None, weights: Weights = None,
             curve: np.ndarray | None = None, groups: Sequence[str] | None = None,
             outline: str = "none", show_labels: bool = True):
    """Tangent-PCA scores on two components (numbered from 1), points labelled, equal scales
    on both axes (distances in the picture are tangent distances); ``curve`` (configurations
    (F, k, d), e.g. a morph's frames) is drawn as a line through them.

    Parameters
    ----------
    shapes : shapes
    components : (int, int), default: (1, 2)
    labels : sequence of str, optional
    weights : see :mod:`morph.io.inputs`
    curve : ndarray, shape (F, k, d), optional
    groups, outline, show_labels
        As for :func:`plot_mds`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    pca = tangent_pca(shapes, weights=weights)
    n_comp = len(pca.components)
    try:
        i, j = (int(c) - 1 for c in components)
    except (TypeError, ValueError):
        raise InvalidInputError(f"`components` must be two numbers, got {components!r}") from None
    if not (0 <= i < n_comp and 0 <= j < n_comp) or i == j:
        raise InvalidInputError(f"`components` must be two different numbers in 1..{n_comp} "
                                f"(the components carrying variance), got {components!r}")
    names = _labels(labels, len(pca.scores))
    fig = _figure()
    ax = fig.subplots()
    if curve is not None:
        path = pca.transform(curve)
        ax.plot(path[:, i], path[:, j], color="#4a6fa5", lw=1.5, label="C1 morph", zorder=2)
        if groups is None:
            ax.legend(loc="best", fontsize=8)
    xy = pca.scores[:, [i, j]]
    _scatter(ax, xy, names, groups, outline, show_labels)
    ax.set_aspect("equal", adjustable="datalim")
    r = pca.explained_variance_ratio * 100
    ax.set_xlabel(f"PC {i + 1} ({r[i]:.1f}%)")
    ax.set_ylabel(f"PC {j + 1} ({r[j]:.1f}%)")
    ax.set_title("Tangent PCA at the Fréchet mean")
    ax.grid(alpha=0.3)
    return fig


def plot_scree(shapes: Shapes, *, weights: Weights = None):
    """Explained variance of each tangent-PCA component (bars) and the cumulative share.

    Parameters
    ----------
    shapes : shapes
    weights : see :mod:`morph.io.inputs`

    Returns
    -------
    matplotlib.figure.Figure
    """
    pca = tangent_pca(shapes, weights=weights)
    r = pca.explained_variance_ratio * 100
    x = np.arange(1, len(r) + 1)
    fig = _figure()
    ax = fig.subplots()
    ax.bar(x, r, color="#b5651d", label="component")
    ax.plot(x, np.cumsum(r), "o-", color="#4a6fa5", label="cumulative")
    ax.set_xticks(x)
    ax.set_ylim(0, 105)
    ax.set_xlabel("component")
    ax.set_ylabel("explained variance (%)")
    ax.set_title("Scree plot (tangent PCA)")
    ax.legend(loc="center right", fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    return fig


def plot_modes(shapes: Shapes, *, n_modes: int = 3, sigmas: Sequence[float] = (-2, -1, 0, 1, 2),
               weights: Weights = None, faces: np.ndarray | None = None,
               links: np.ndarray | None = None, size: tuple[int, int] = (240, 200)):
    """The shapes along each mode at ``sigmas`` standard deviations: modes as rows, sigmas as
    columns. Meshes (give ``faces``) are rendered offscreen with one steady camera; landmarks
    are drawn as points (and ``links``, pairs of indices from 0), 3-D ones in the plane of the
    mean shape's two main axes.

    Parameters
    ----------
    shapes : shapes
    n_modes : int, default: 3
        At most the number of components that carry variance (n - 1 for n shapes).
    sigmas : sequence of float, default: (-2, -1, 0, 1, 2)
    weights : see :mod:`morph.io.inputs`
    faces : ndarray, shape (M, 3), optional
    links : ndarray, shape (L, 2), optional
    size : (int, int), default: (240, 200)
        Pixels of each rendered mesh panel.

    Returns
    -------
    matplotlib.figure.Figure
    """
    pca = tangent_pca(shapes, weights=weights)
    n_modes = int(min(n_modes, len(pca.components)))
    if n_modes < 1:
        raise InvalidInputError("no mode carries variance")
    sigmas = [float(s) for s in sigmas]
    grid = np.stack([pca.mode_shape(i, np.array(sigmas)) for i in range(n_modes)])
    fig = _figure((1.6 * len(sigmas) + 0.6, 1.6 * n_modes + 0.4))
    axes = np.atleast_2d(fig.subplots(n_modes, len(sigmas), squeeze=False))
    if faces is not None:
        _draw_meshes(axes, grid, np.asarray(faces), size)
    else:
        _draw_points(axes, grid, links)
    r = pca.explained_variance_ratio * 100
    for i in range(n_modes):
        axes[i, 0].set_ylabel(f"mode {i + 1}\n({r[i]:.1f}%)", fontsize=9)
    for j, s in enumerate(sigmas):
        axes[0, j].set_title(f"{s:+g} σ" if s else "mean", fontsize=9)
    fig.suptitle("Modes of variation (tangent PCA)", fontsize=11)
    return fig


def _draw_points(axes, grid: np.ndarray, links) -> None:
    flat = grid.reshape(-1, *grid.shape[2:])
    if flat.shape[-1] == 3:  # 3-D landmarks: the plane of the mean's two main axes
        mean = flat.mean(axis=0)
        _, _, vt = np.linalg.svd(mean - mean.mean(axis=0), full_matrices=False)
        grid = grid @ vt[:2].T
    lo, hi = grid.reshape(-1, 2).min(axis=0), grid.reshape(-1, 2).max(axis=0)
    pad = 0.08 * (hi - lo).max()
    for ax, x in zip(axes.ravel(), grid.reshape(-1, *grid.shape[2:]), strict=True):
        if links is not None:
            for a, b in np.asarray(links):
                ax.plot(x[[a, b], 0], x[[a, b], 1], color="#555555", lw=0.8)
        ax.scatter(x[:, 0], x[:, 1], s=10, color="#b5651d", zorder=3)
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])


def _draw_meshes(axes, grid: np.ndarray, faces: np.ndarray, size: tuple[int, int]) -> None:
    from .framing import Camera, fit_view
    from .plotter import Scene
    from .style import RenderStyle

    flat = grid.reshape(-1, *grid.shape[2:])
    camera, bounds = fit_view(flat, Camera(), size[0] / size[1], np.unique(faces))
    scene = Scene(faces, flat.shape[1], 1, bounds, camera, RenderStyle(size=size))
    try:
        for ax, x in zip(axes.ravel(), flat, strict=True):
            ax.imshow(scene.render([x]))
            ax.set_xticks([])
            ax.set_yticks([])
            for spine in ax.spines.values():
                spine.set_visible(False)
    finally:
        scene.close()


def save_figure(fig, path: str | os.PathLike, *, inputs: Iterable = ()) -> Path:
    """Write a figure as PNG, SVG or PDF (by extension), atomically; ``inputs`` are never
    overwritten.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : path
    inputs : iterable of paths, optional

    Returns
    -------
    Path
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FIGURE_SUFFIXES:
        raise InvalidInputError(f"{path.name}: a figure must end in "
                                f"{', '.join(FIGURE_SUFFIXES)}")
    with AtomicFile(path, inputs=inputs) as tmp:
        fig.savefig(tmp, format=suffix[1:], dpi=DPI)
    return path
