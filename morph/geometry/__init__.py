"""Geometry of one mesh: vertex weights (lumped areas), vertex normals, texture coordinates,
edge lengths."""

from .edges import edge_length_spread, unique_edges
from .normals import VertexNormals
from .texture import TextureCoordinates
from .weights import vertex_areas, vertex_weights

__all__ = ["vertex_weights", "vertex_areas", "VertexNormals", "TextureCoordinates",
           "edge_length_spread", "unique_edges"]
