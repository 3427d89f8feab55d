"""Shape analysis in Kendall shape space: distances, alignment, Fréchet mean, tangent PCA,
generalised Procrustes analysis, tests of mean shape between groups.

Shapes may be point arrays (landmarks), meshes, mesh files or landmark files; see
:mod:`morph.io.inputs` for the inputs and the default weights.
"""

from .align import Similarity, align, consecutive_turns
from .distance import DISTANCE_KINDS, distance_matrix, shape_distance
from .group_tests import MeanShapeTest, ProcrustesANOVA, mean_shape_test, procrustes_anova
from .mean import ConvergenceWarning, FrechetMean, frechet_mean
from .pca import TangentPCA, tangent_pca
from .procrustes import SCALINGS, Procrustes, procrustes

__all__ = ["shape_distance", "distance_matrix", "DISTANCE_KINDS", "align", "Similarity",
           "consecutive_turns", "frechet_mean", "FrechetMean", "ConvergenceWarning",
           "tangent_pca", "TangentPCA", "procrustes", "Procrustes", "SCALINGS",
           "mean_shape_test", "MeanShapeTest", "procrustes_anova", "ProcrustesANOVA"]
