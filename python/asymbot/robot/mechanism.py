"""``asymbot.Mechanism``: the Rust core (``asymbot_rs.Mechanism``) built from a
:class:`~asymbot.params.Params`.

All methods run in Rust; they accept one sample of shape (3,) or a batch (N, 3), in any
memory order and dtype, and return float64 arrays shaped alike. The only difference from
``asymbot_rs.Mechanism`` is ``params``, which is the :class:`Params` it was built from
rather than a dict of values.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import asymbot_rs

from .params import Params
from .types import MODELS

__all__ = ["MODELS", "Mechanism"]


class Mechanism(asymbot_rs.Mechanism):
    """Kinematics and dynamics of the mechanism for one ``Params`` (Table 1 by default).

    ``Mechanism(params=None, singular_tol=1e-06)``: ``params`` is a :class:`Params` or a
    mapping of its fields (the values are copied). ``singular_tol`` is the singularity
    threshold: every call that needs velocities or dynamics raises
    :class:`~asymbot.errors.SingularityError` where |det Jx|/a2² or the parallelogram's
    sin θ_H falls below it (exact zero is refused even at 0), and the task-space maps also
    where |J_q22| or |J_q33|/(a1 a2) does; ``margins(q)`` gives those measures.

    Methods (see ``asymbot_rs.Mechanism``): ``forward_kinematics``, ``inverse_kinematics``
    (``branch=`` per limb), ``branches``, ``jacobians``, ``margins``, ``constraint_residuals``
    (eq. 1 at any (q, x)), ``task_jacobian``, ``joint_rates``, ``joint_accelerations``,
    ``inverse_dynamics``, ``mass_matrix``, ``bias_forces``, ``dynamics_terms``,
    ``gravity_forces``, ``forward_dynamics``,
    ``simulate``, and the exact derivatives ``inverse_dynamics_derivatives``,
    ``forward_dynamics_derivatives`` and ``kinematics_derivatives``. A Mechanism pickles (to
    itself, with its ``Params``), copies, and compares equal to one built from equal values.
    """

    __slots__ = ("_params",)
    _params: Params

    def __new__(
        cls, params: Params | Mapping[str, Any] | None = None, singular_tol: float = asymbot_rs.DEFAULT_SINGULAR_TOL
    ) -> Mechanism:
        """A mechanism of ``params`` (Table 1 if None) with the singularity threshold
        ``singular_tol`` (see the class)."""
        p = Params.coerce(params)
        self = super().__new__(cls, p, singular_tol)
        self._params = p
        return self

    @property
    def params(self) -> Params:  # type: ignore[override]  # the core's is a dict of values
        """The :class:`Params` this mechanism was built from."""
        return self._params

    def __repr__(self) -> str:
        return f"Mechanism({self._params!r}, singular_tol={self.singular_tol:g})"
