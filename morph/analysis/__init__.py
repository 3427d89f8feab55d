"""Shape analysis in Kendall shape space: distances, alignment, Fréchet mean, tangent PCA,
generalised Procrustes analysis.

Shapes may be point arrays (landmarks), meshes, mesh files or landmark files; see
:mod:`.inputs` for the inputs and the default weights.
"""

from .align import Similarity, align
from .distance import DISTANCE_KINDS, distance_matrix, shape_distance
from .inputs import as_shapes, landmark_shapes
from .mean import ConvergenceWarning, FrechetMean, frechet_mean
from .pca import TangentPCA, tangent_pca
from .procrustes import SCALINGS, Procrustes, procrustes

__all__ = ["shape_distance", "distance_matrix", "DISTANCE_KINDS", "align", "Similarity",
           "frechet_mean", "FrechetMean", "ConvergenceWarning", "tangent_pca", "TangentPCA",
           "as_shapes", "landmark_shapes", "procrustes", "Procrustes", "SCALINGS"]
