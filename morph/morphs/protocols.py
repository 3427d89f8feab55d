"""What an exporter may ask of a morph beyond frames: structure that makes exact morph
targets possible. A morph offers it by having the method (:func:`isinstance` checks them).

- :class:`SpanMorph`: every frame's coordinate columns lie in one fixed span (the Kendall
  morph: combinations of the keyframes turned by rotations, plus offsets), so glTF targets
  on a basis of that span are exact at any number of frames.
- :class:`BlendMorph`: every frame is a blend of the keyframes' vertex positions, so the
  keyframes' differences are exact targets (shape keys) and the blend weights their weights.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from ..types import ArrayLike

__all__ = ["SpanMorph", "BlendMorph"]


@runtime_checkable
class SpanMorph(Protocol):
    """A morph whose frames lie in the span of fixed columns.

    Attributes
    ----------
    frame_span : method
        ``frame_span()``: the columns (N, R).
    """

    def frame_span(self) -> np.ndarray:
        """Columns (N, R) whose span holds every coordinate column of every frame."""
        ...  # pragma: no cover - protocol


@runtime_checkable
class BlendMorph(Protocol):
    """A morph whose frames are blends of its keyframes' vertex positions.

    Attributes
    ----------
    blend_weights : method
        ``blend_weights(ts)``: the weights (F, K).
    """

    def blend_weights(self, ts: ArrayLike) -> np.ndarray:
        """Weights b(t) (F, K) with frame(t) = sum_j b_j(t) X_j."""
        ...  # pragma: no cover - protocol
