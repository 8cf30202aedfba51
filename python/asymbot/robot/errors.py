"""Exceptions raised by asymbot. All derive from ``ValueError``.

They are defined by the compiled core and re-exported here, so that
``asymbot.errors.WorkspaceError is asymbot_rs.WorkspaceError``:

* ``AsymbotError`` -- the base class; in a batched call its ``index`` is the first offending
  sample (else None);
* ``ParameterError`` -- a parameter is non-finite, out of range, unknown, or the geometry
  cannot be assembled;
* ``WorkspaceError`` -- a configuration has no real solution (outside the workspace), or is
  reachable only in the other assembly mode;
* ``SingularityError`` -- a configuration is at or too near a singularity: det Jx, a flat
  parallelogram, coincident circles of eq. 1, or a mass matrix that is not positive definite.
"""

from asymbot_rs import AsymbotError, ParameterError, SingularityError, WorkspaceError

__all__ = ["AsymbotError", "ParameterError", "SingularityError", "WorkspaceError"]
