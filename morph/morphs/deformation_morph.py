"""Mesh morphing in the deformation space: per-face rotations and stretches, for articulated
motion (see :mod:`morph.morphs.deformation` for the space and the reconstruction).

``MeshMorph(..., space="deformation")`` makes a :class:`DeformationMorph`. The keyframes are
aligned in sequence as for the Kendall morph (their global rotation removed first, so that the
per-face rotations stay away from the half-turn), the deformation field carries shape and
size, and the frame is placed by the same C1 centroid and orientation curves.
"""

from __future__ import annotations

import numpy as np

from ..curves import segment_index
from ..curves.tension import curve_tension
from ..errors import DeformationSpaceError
from ..machine import MEMORY_SHARE, format_bytes, physical_memory
from .deformation import DeformationField
from .pose import PosedMorph

__all__ = ["DeformationMorph", "BUILD_BYTES_PER_FACE"]

#: Peak memory of the build per face and keyframe (measured: 1.34 kB on the crane capture,
#: 20,000 faces, 7 to 44 keyframes; about 1.0 kB of it kept by the morph).
BUILD_BYTES_PER_FACE = 1500

#: The order of ``tension_choices`` of the shape's curves.
CURVE_ORDER = {"shape": 0, "rotations": 1, "stretches": 2, "components": 3}


class DeformationMorph(PosedMorph):
    """A C1 morph between keyframe meshes in the deformation space.

    Parameters
    ----------
    keyframes, faces, times, method, closed, weights, pose
        As for :class:`~morph.morphs.kendall.KendallMorph`.

    Attributes
    ----------
    deformation : DeformationField
        The per-face rotation and stretch curves and their reconstruction.
    centroid_curve, orientation_curve : PiecewiseBezier
        The pose curves (pose="interpolate" only); the size is the deformation's.
    """

    space = "deformation"

    def _build_shape(self) -> None:
        need = BUILD_BYTES_PER_FACE * len(self.keyframes) * len(self.faces)
        if need > MEMORY_SHARE * physical_memory():  # refused before any work
            raise DeformationSpaceError(
                f"the deformation space would need about {format_bytes(need)} of memory for "
                f"{len(self.keyframes)} keyframes of {len(self.faces):,} faces, more than "
                f"{MEMORY_SHARE:.0%} of this machine's {format_bytes(physical_memory())}; "
                "use space='kendall' (or fewer keyframes)")
        # At the keyframes' own sizes relative to the largest (the field is equivariant under
        # scale; areas and the Poisson system then stay far from under- and overflow whatever
        # the units: coordinates of 1e-150 or 1e200 work), scaled back in the frames.
        self.unit = float(self.sizes.max())
        keyframes = self.aligned_preshapes * (self.sizes / self.unit)[:, None, None]
        curve_through = self.curve_through
        if isinstance(self.tension, str):
            # "auto": each per-face curve takes the tension that both its own values and the
            # keyframes' vertices (pose removed) ask for, the smaller of the two. Measured on
            # captures: the per-face values alone over-tension dense keyframes (their capture
            # noise, which the solve averages out), the vertices alone keyframes 8 frames
            # apart on walking (benchmarks/RESULTS.md, "Captured motion").
            choice = self.vertex_tension(keyframes)
            self.tension_choices["shape"] = choice

            def curve_through(points, manifold, method=None, name="", check_points=True):
                own = curve_tension(manifold, points, self.times, self.closed)
                self.tension_choices[name] = own
                return self.curve_through(points, manifold, method, name,
                                          min(own.tension, choice.tension), check_points)

        self.deformation = DeformationField(
            keyframes, self.faces, curve_through, closed=self.closed,
            labels=[p.name for p in self.source_paths] or None)
        # The field builds its curves in two threads: the choices in a fixed order.
        choices = sorted(self.tension_choices.items(), key=lambda item: CURVE_ORDER.get(
            item[0], len(CURVE_ORDER)))
        self.tension_choices.clear()
        self.tension_choices.update(choices)

    def _compute_frames(self, ts: np.ndarray, dtype: np.dtype) -> np.ndarray:
        idx, s = segment_index(self.times, self.closed, ts)
        _, rot, centre = self._pose(idx, s)
        local = self.deformation.vertices(ts) * self.unit
        return (centre[:, None, :] + local @ rot).astype(dtype, copy=False)
