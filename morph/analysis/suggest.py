"""Which space suits a set of mesh keyframes: a rule of thumb from their edge lengths."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError

__all__ = ["suggest_space", "ISOMETRIC_SPREAD", "SHAPE_CHANGE"]

#: Keyframes whose edges change by less than this (mean relative change, see
#: :func:`morph.geometry.edge_length_spread`) while their shapes differ by more than
#: SHAPE_CHANGE radians move nearly isometrically: articulated motion.
ISOMETRIC_SPREAD, SHAPE_CHANGE = 0.10, 0.05


def suggest_space(spread: np.ndarray, distances: np.ndarray) -> tuple[str, str]:
    """The space to morph in, and why: ``"deformation"`` when the keyframes move nearly
    isometrically (every keyframe's edges within ISOMETRIC_SPREAD of the first's, shapes more
    than SHAPE_CHANGE apart: articulated motion, where the deformation space keeps limbs from
    shrinking), else ``"kendall"``.

    Parameters
    ----------
    spread : array_like, shape (K,)
        :func:`morph.geometry.edge_length_spread` of the keyframes.
    distances : array_like, shape (K, K)
        Their shape distances (:func:`morph.distance_matrix`).

    Returns
    -------
    space : {"kendall", "deformation"}
    reason : str

    Examples
    --------
    >>> import numpy as np
    >>> suggest_space(np.array([0.0, 0.01]), np.array([[0, 0.3], [0.3, 0]]))[0]
    'deformation'
    """
    spread, distances = np.asarray(spread, dtype=float), np.asarray(distances, dtype=float)
    if spread.ndim != 1 or distances.shape != (len(spread), len(spread)):
        raise InvalidInputError(f"`spread` (K,) and `distances` (K, K) must match, got "
                                f"{spread.shape} and {distances.shape}")
    if spread.max() < ISOMETRIC_SPREAD and distances.max() > SHAPE_CHANGE:
        return "deformation", ("edges nearly keep their lengths while the shape changes: "
                               "articulated motion; --space deformation keeps limbs from "
                               "shrinking")
    return "kendall", "the default"
