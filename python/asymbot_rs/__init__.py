"""The compiled core of asymbot (Rust): ``Mechanism`` with scalar and batched calls, the
``ComputedTorque`` controller, the exceptions, the constants of the core, and the SIMD
level of the batched calls (``simd_level()``, ``simd_levels()``). It stands on
its own: nothing here imports the ``asymbot`` package."""

from ._core import (
    DEFAULT_SINGULAR_TOL,
    ERROR_CODES,
    FIELD_NAMES,
    MODELS,
    PI_NAMES,
    AsymbotError,
    ComputedTorque,
    Mechanism,
    ParameterError,
    SingularityError,
    WorkspaceError,
    __version__,
    complete_params,
    simd_level,
    simd_levels,
)

__all__ = [
    "DEFAULT_SINGULAR_TOL",
    "ERROR_CODES",
    "FIELD_NAMES",
    "MODELS",
    "PI_NAMES",
    "AsymbotError",
    "ComputedTorque",
    "Mechanism",
    "ParameterError",
    "SingularityError",
    "WorkspaceError",
    "__version__",
    "complete_params",
    "simd_level",
    "simd_levels",
]
