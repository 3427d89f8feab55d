"""The ``morph`` command line: animate, export, info, modes, view, procrustes, plot, demo,
figures (see :mod:`.main`)."""

from .main import main

__all__ = ["main"]
