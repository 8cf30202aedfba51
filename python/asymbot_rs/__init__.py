"""The compiled core of asymbot (Rust): ``Mechanism`` with scalar and batched calls, the
``ComputedTorque`` and ``Mpc`` controllers, ``Path`` (task-space paths and their grid for the
planner), ``TimeLaw`` (the time law of a plan, which samples it), the exceptions, the
constants of the core, the checks of the actuators' limits (``check_limit``,
``check_limits``) and of the singularity margins (``margins_below``), and the SIMD level of
the batched calls (``simd_level()``, ``simd_levels()``). It stands on its own: nothing here
imports the ``asymbot`` package."""

from ._core import (
    DEFAULT_MARGINS,
    DEFAULT_SINGULAR_TOL,
    ERROR_CODES,
    FIELD_NAMES,
    MODELS,
    PI_NAMES,
    AsymbotError,
    ComputedTorque,
    Mechanism,
    Mpc,
    ParameterError,
    Path,
    SingularityError,
    TimeLaw,
    WorkspaceError,
    __version__,
    check_limit,
    check_limits,
    complete_params,
    margins_below,
    rk4_step,
    simd_level,
    simd_levels,
)

__all__ = [
    "DEFAULT_MARGINS",
    "DEFAULT_SINGULAR_TOL",
    "ERROR_CODES",
    "FIELD_NAMES",
    "MODELS",
    "PI_NAMES",
    "AsymbotError",
    "ComputedTorque",
    "Mechanism",
    "Mpc",
    "ParameterError",
    "Path",
    "SingularityError",
    "TimeLaw",
    "WorkspaceError",
    "__version__",
    "check_limit",
    "check_limits",
    "complete_params",
    "margins_below",
    "rk4_step",
    "simd_level",
    "simd_levels",
]
