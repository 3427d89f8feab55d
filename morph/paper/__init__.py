"""The examples of the 2014 paper and slides: their data (:mod:`.data`) and the figures drawn
from them (:mod:`.figures`, imported on demand: it needs pyvista)."""

from .data import paper_examples

__all__ = ["paper_examples"]
