"""Type stubs of the compiled core (``asymbot_rs._core``).

Shapes: every state argument is one sample of shape (3,) or a batch of shape (N, 3), in any
memory order; lists, ints and float32 are converted to float64. Outputs are float64 arrays
shaped like the input: (3,) or (N, 3) vectors, (3, 3) or (N, 3, 3) matrices.
Units: q = (q1 m, q2 rad, q3 rad) and its rates; x in m; tau = (tau1 N, tau2 N·m, tau3 N·m).
Errors: subclasses of ValueError from ``asymbot.errors`` (WorkspaceError, SingularityError,
ParameterError, AsymbotError); in a batch the message starts with "sample i:" and the
exception has an ``index`` attribute.
"""

from typing import Any, final, overload

from typing_extensions import disjoint_base

import numpy as np
import numpy.typing as npt

__all__ = ["DEFAULT_SINGULAR_TOL", "FIELD_NAMES", "ComputedTorque", "Mechanism", "__version__"]

__version__: str
FIELD_NAMES: list[str]
DEFAULT_SINGULAR_TOL: float

_Array = npt.ArrayLike
_F64 = npt.NDArray[np.float64]
_Model = str | None  # "lumped" or "distributed" (None: the default); anything else raises ValueError

@disjoint_base
class Mechanism:
    """Kinematics and dynamics of the 2RSS+PPaP mechanism for one set of parameters."""

    def __new__(cls, params: Any | dict[str, float] | None = None, singular_tol: float = ...) -> "Mechanism": ...
    @property
    def params(self) -> Any: ...
    @property
    def singular_tol(self) -> float: ...
    @overload
    def forward_kinematics(self, q: _Array, qd: None = None, qdd: None = None) -> _F64: ...
    @overload
    def forward_kinematics(self, q: _Array, qd: _Array, qdd: _Array) -> tuple[_F64, _F64, _F64]: ...
    def inverse_kinematics(self, x: _Array) -> _F64: ...
    def jacobians(self, q: _Array) -> tuple[_F64, _F64]: ...
    def inverse_dynamics(self, q: _Array, qd: _Array, qdd: _Array, model: _Model = None) -> _F64: ...
    def mass_matrix(self, q: _Array, model: _Model = None) -> _F64: ...
    def bias_forces(self, q: _Array, qd: _Array, model: _Model = None) -> _F64: ...
    def forward_dynamics(self, q: _Array, qd: _Array, tau: _Array, model: _Model = None) -> _F64: ...
    def simulate(self, q0: _Array, qd0: _Array, tau: _Array, dt: float, model: _Model = None) -> tuple[_F64, _F64, _F64]: ...

@final
class ComputedTorque:
    """tau = M(q)(qdd_d + Kd·ė + Kp·e) + h(q, qd) on one mass model; default gains critically
    damped at 20 Hz."""

    def __new__(cls, mechanism: Mechanism, model: _Model = None, kp: float | _Array | None = None,
                kd: float | _Array | None = None) -> "ComputedTorque": ...
    @property
    def kp(self) -> list[float]: ...
    @property
    def kd(self) -> list[float]: ...
    def step(self, q: _Array, qd: _Array, q_des: _Array, qd_des: _Array, qdd_des: _Array) -> _F64: ...
    def track(self, plant: Mechanism, q_des: _Array, qd_des: _Array, qdd_des: _Array, dt: float,
              plant_model: _Model = None, q0: _Array | None = None,
              qd0: _Array | None = None) -> tuple[_F64, _F64, _F64, _F64]: ...
