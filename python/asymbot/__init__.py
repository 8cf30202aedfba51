"""asymbot: kinematics and inverse dynamics of the 2RSS+PPaP asymmetric parallel robot.

The compiled core is ``asymbot_rs``; this package adds parameters, the pure-numpy reference
(``asymbot.reference``), trajectories, validation, plots and the ``asymbot`` command.
"""

from .errors import AsymbotError, ParameterError, SingularityError, WorkspaceError
from .params import Params
from .mechanism import Mechanism

# the submodules that import neither matplotlib nor pinocchio at import time
from . import control, limits, paper, reference, trajectories, validate, workspace

__all__ = [
    "AsymbotError",
    "control",
    "limits",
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
