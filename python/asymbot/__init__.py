"""asymbot: kinematics and inverse dynamics of the 2RSS+PPaP asymmetric parallel robot.

The compiled core is ``asymbot_rs``; this package adds parameters, the pure-numpy reference
(``asymbot.reference``), trajectories, minimum-effort moves (``asymbot.optimize``), validation,
plots and the ``asymbot`` command.
"""

# the submodules that import neither matplotlib nor pinocchio at import time
from . import control, limits, optimize, paper, reference, trajectories, validate, workspace
from .errors import AsymbotError, ParameterError, SingularityError, WorkspaceError
from .mechanism import Mechanism
from .params import Params

__all__ = [
    "AsymbotError",
    "control",
    "limits",
    "optimize",
    "paper",
    "reference",
    "trajectories",
    "validate",
    "workspace",
    "Mechanism",
    "ParameterError",
    "Params",
    "SingularityError",
    "WorkspaceError",
]
