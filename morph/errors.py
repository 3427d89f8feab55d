"""Exception types raised by :mod:`morph`.

Every error that :mod:`morph` raises on purpose derives from :class:`MorphError`, so that callers
(and the command line) can catch the library's own errors without catching programming errors.
The classes that describe bad input also derive from :class:`ValueError`.
"""

from __future__ import annotations

__all__ = [
    "MorphError",
    "InvalidInputError",
    "NotOnManifoldError",
    "CutLocusError",
    "SingularShapeError",
    "KeyframeError",
    "DeformationSpaceError",
    "LandmarkFileError",
    "ConvergenceError",
    "UnsafeOutputError",
    "EncoderError",
    "ResourceError",
    "InputWarning",
    "Terminated",
]


class MorphError(Exception):
    """Base class of every error raised by :mod:`morph`."""


class InvalidInputError(MorphError, ValueError):
    """An argument has the wrong shape, type or value (NaN, non-increasing times, ...)."""


class NotOnManifoldError(InvalidInputError):
    """A point is not a point of the manifold it is used with."""


class CutLocusError(MorphError, ValueError):
    """The Riemannian logarithm is undefined: the points are (nearly) on each other's cut locus.

    Examples: antipodal points on a sphere, rotations that differ by a half-turn, two shapes whose
    optimal alignment is not unique.
    """


class SingularShapeError(MorphError, ValueError):
    """A configuration is in the singular set of the shape space (points equal or collinear)."""


class KeyframeError(InvalidInputError):
    """A keyframe mesh cannot be read or does not match the other keyframes."""


class DeformationSpaceError(KeyframeError):
    """The keyframes cannot be morphed in the deformation space: faces that turn by nearly a
    half-turn between keyframes, or collapse, over too much of the surface (``space="auto"``
    then morphs in Kendall's space)."""


class LandmarkFileError(InvalidInputError):
    """A landmark file (TPS, NTS, CSV/TSV) cannot be read, or holds something ambiguous."""


class ResourceError(InvalidInputError):
    """A request that would need more memory (or disk) than the machine has, refused before
    any work with the estimate in the message."""


class InputWarning(UserWarning):
    """Input that is legal but suspicious (the command line prints it as one line)."""


class ConvergenceError(MorphError, RuntimeError):
    """An iterative algorithm did not reach its tolerance."""


class UnsafeOutputError(InvalidInputError):
    """An output path that morph refuses to write: it would delete or overwrite files it did
    not create (the current folder, a folder holding inputs, an input file, ...)."""


class EncoderError(MorphError, OSError):
    """Writing an output failed (the video encoder's exit status, an incomplete file)."""


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived: raised so that clean-up runs as for Ctrl-C (not an
    :class:`Exception`, so that ``except Exception`` does not swallow it)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum
