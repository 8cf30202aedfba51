"""``asymbot.Mechanism``: the Rust core (``asymbot_rs.Mechanism``) with asymbot's defaults.

All methods run in Rust; they accept one sample of shape (3,) or a batch (N, 3), in any
memory order and dtype, and return float64 arrays shaped alike.
"""

from __future__ import annotations

import asymbot_rs

MODELS = ("lumped", "distributed")


class Mechanism(asymbot_rs.Mechanism):
    """Kinematics and dynamics of the mechanism for one ``Params`` (Table 1 by default).

    ``Mechanism(params=None, singular_tol=1e-6)``; see ``asymbot_rs.Mechanism`` for the
    methods: ``forward_kinematics``, ``inverse_kinematics``, ``jacobians``,
    ``inverse_dynamics``, ``mass_matrix``, ``bias_forces``, ``forward_dynamics``.
    """

    __slots__ = ()
