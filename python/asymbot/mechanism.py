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

#: The mass models, as the core names them.
MODELS: tuple[str, ...] = tuple(asymbot_rs.MODELS)


class Mechanism(asymbot_rs.Mechanism):
    """Kinematics and dynamics of the mechanism for one ``Params`` (Table 1 by default).

    ``Mechanism(params=None, singular_tol=1e-6)``: ``params`` is a :class:`Params` or a
    mapping of its fields. See ``asymbot_rs.Mechanism`` for the methods:
    ``forward_kinematics``, ``inverse_kinematics``, ``jacobians``, ``margins``,
    ``inverse_dynamics``, ``mass_matrix``, ``bias_forces``, ``gravity_forces``,
    ``forward_dynamics``, ``simulate``, and the exact derivatives
    ``inverse_dynamics_derivatives``, ``forward_dynamics_derivatives`` and
    ``kinematics_derivatives``.
    """

    __slots__ = ("_params",)
    _params: Params

    def __new__(
        cls, params: Params | Mapping[str, Any] | None = None, singular_tol: float = asymbot_rs.DEFAULT_SINGULAR_TOL
    ) -> Mechanism:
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
