"""The compiled core of asymbot (Rust): ``Mechanism`` with scalar and batched calls, and the
``ComputedTorque`` controller."""

from ._core import DEFAULT_SINGULAR_TOL, FIELD_NAMES, ComputedTorque, Mechanism, __version__

__all__ = ["DEFAULT_SINGULAR_TOL", "FIELD_NAMES", "ComputedTorque", "Mechanism", "__version__"]
