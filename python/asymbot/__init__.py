"""asymbot: kinematics and inverse dynamics of the 2RSS+PPaP asymmetric parallel robot.

The compiled core is ``asymbot_rs``; this package adds parameters, the pure-numpy reference
(``asymbot.reference``), trajectories, time-optimal planning (``asymbot.paths``,
``asymbot.plan``), minimum-effort moves (``asymbot.optimize``), validation, plots and the
``asymbot`` command.

The API call by call is in ``docs/python.md``, the command line in ``docs/command-line.md``,
the Rust crate in ``docs/rust.md``, the errors and error codes in ``docs/errors.md``.
The conventions (frame, units, working mode, Table 1) are in ``docs/conventions.md``, the
paper's misprints and what asymbot uses instead in ``docs/errata.md``, the timings in
``docs/performance.md``, the time-optimal planner in ``docs/planning.md``, the exact
derivatives of the dynamics and the minimum-effort moves in ``docs/derivatives.md``, the robot for
MuJoCo, Pinocchio and ROS (``asymbot.export``) and in motion (``asymbot.animation``) in
``docs/export.md``, the design exploration (``asymbot.design``) in ``docs/design.md``, the
identification of a real robot's masses, inertias and friction (``asymbot.identify``, which
needs scipy: import it explicitly) in ``docs/identification.md``, model predictive control under
the effort limits (``asymbot.control.Mpc``, the study ``asymbot.mpc``) in ``docs/mpc.md``, the
trajectory files that every command writes and reads (``asymbot.trajectory_csv``) in
``docs/file-formats.md``, and the core in a C or C++ controller (the C library, the C++ header)
or a ``no_std`` Rust crate in ``docs/embedding.md``.
"""

# the submodules that import neither matplotlib nor pinocchio at import time
from . import (
    animation,
    control,
    design,
    export,
    limits,
    mpc,
    optimize,
    paper,
    paths,
    plan,
    reference,
    trajectories,
    trajectory_csv,
    validate,
    workspace,
)
from .errors import AsymbotError, ParameterError, SingularityError, WorkspaceError
from .mechanism import Mechanism
from .params import Params

__all__ = [
    "AsymbotError",
    "animation",
    "control",
    "design",
    "export",
    "limits",
    "mpc",
    "optimize",
    "paper",
    "paths",
    "plan",
    "reference",
    "trajectories",
    "trajectory_csv",
    "validate",
    "workspace",
    "Mechanism",
    "ParameterError",
    "Params",
    "SingularityError",
    "WorkspaceError",
]
