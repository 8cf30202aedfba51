"""Exceptions raised by asymbot. All derive from ``ValueError``."""


class AsymbotError(ValueError):
    """Base class of every error asymbot raises on bad input.

    In a batched call, ``index`` is the index of the first offending sample (else None).
    """

    index: int | None = None


class ParameterError(AsymbotError):
    """A parameter is non-finite, out of range, or the geometry cannot be assembled."""


class WorkspaceError(AsymbotError):
    """A configuration has no real solution (outside the workspace)."""


class SingularityError(AsymbotError):
    """A configuration is at or too near a singularity: det Jx, a flat parallelogram, coincident
    circles of eq. 1, or a mass matrix that is not positive definite."""
