"""asymbot: kinematics and inverse dynamics of the 2RSS+PPaP asymmetric parallel robot.

The compiled core is ``asymbot_rs``; this package is built in layers, each sub-package importing
only those above it in this list:

* :mod:`asymbot.robot` -- the parameters (``Params``), the core built from them (``Mechanism``),
  the cut tree for multibody tools, the model names, the actuators' limits and the singularity
  margins, and the errors;
* :mod:`asymbot.motion` -- the paper's simulations, trajectories, trajectory files;
* :mod:`asymbot.planning` -- paths, time-optimal plans, minimum-effort moves;
* :mod:`asymbot.analysis` -- workspace and singularity maps, cross-validation against Pinocchio;
* :mod:`asymbot.export` -- the robot for MuJoCo (MJCF), Pinocchio and ROS (URDF);
* :mod:`asymbot.controllers` -- computed-torque tracking and model predictive control (whose
  plant may be the exported MuJoCo model);
* :mod:`asymbot.identify` -- the masses, inertias and friction of a real robot (needs scipy:
  import it explicitly);
* :mod:`asymbot.reports` -- figures, the animation, the reproduction of the paper's results;
* :mod:`asymbot.design` -- design exploration (its figures drawn with the reports' helpers);
* :mod:`asymbot.commands` and :mod:`asymbot.cli` -- the ``asymbot`` command.

The pure-numpy reference :mod:`asymbot.reference` is the independent test oracle: nothing in the
package imports it. The paths the documentation gives at the top of the package (``asymbot.plan``,
``asymbot.paths``, ``asymbot.trajectories``, ``asymbot.params``, ...) import the module of
their layer itself (``asymbot.plan is asymbot.planning.plan``; the table is in
``asymbot/_aliases.py``).

The API call by call is in ``docs/python.md``, the command line in ``docs/command-line.md``,
the Rust crate in ``docs/rust.md``, the errors and error codes in ``docs/errors.md``.
The conventions (frame, units, working mode, Table 1) are in ``docs/conventions.md``, the
paper's misprints and what asymbot uses instead in ``docs/errata.md``, the timings in
``docs/performance.md``, the time-optimal planner in ``docs/planning.md``, the exact
derivatives of the dynamics and the minimum-effort moves in ``docs/derivatives.md``, the robot for
MuJoCo, Pinocchio and ROS (``asymbot.export``) and in motion (``asymbot.animation``) in
``docs/export.md``, the design exploration (``asymbot.design``) in ``docs/design.md``, the
identification of a real robot's masses, inertias and friction (``asymbot.identify``) in
``docs/identification.md``, model predictive control under the effort limits (``asymbot.mpc``) in
``docs/mpc.md``, the trajectory files that every command writes and reads
(``asymbot.trajectory_csv``) in ``docs/file-formats.md``, and the core in a C or C++ controller
(the C library, the C++ header) or a ``no_std`` Rust crate in ``docs/embedding.md``.
"""

# the submodules that import neither matplotlib nor pinocchio at import time, at their documented
# paths (``_aliases`` first: it makes ``import asymbot.plan`` and the like find the same modules)
from . import (
    _aliases,  # noqa: F401 (imported for its effect)
    design,
    export,
)
from .analysis import validate, workspace
from .controllers import computed_torque as control
from .controllers import mpc
from .motion import paper, trajectories, trajectory_csv
from .planning import optimize, paths, plan
from .reports import animation
from .robot import limits
from .robot.errors import AsymbotError, ParameterError, SingularityError, WorkspaceError
from .robot.mechanism import Mechanism
from .robot.params import Params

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
