"""The compiled core of asymbot (Rust): ``Mechanism`` with scalar and batched calls."""

from ._core import DEFAULT_SINGULAR_TOL, FIELD_NAMES, Mechanism, __version__

__all__ = ["DEFAULT_SINGULAR_TOL", "FIELD_NAMES", "Mechanism", "__version__"]
