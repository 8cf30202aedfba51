"""Pure-numpy reference implementation of the kinematics and inverse dynamics: the independent
test oracle, which nothing else in the package imports.

This package is the *second formulation* against which the Rust core is checked: the core
implements the appendix (K1..K6, errata fixed), this module writes the virtual work of eq. 4
body by body,

    τ = Σ_b m_b (∂p_b/∂q)ᵀ (p̈_b − g e3)                                   (lumped, eq. 4–6)

plus the rotational-inertia terms of section 3.2 for the distributed model. Kinetic and
potential energy are written independently (Σ ½ m |v|² + rotational terms, V = −Σ m g p3) so
that the tests can check τ against Lagrange's equations and the energy balance.

Conventions (``docs/conventions.md``): SI units; x3 points down and gravity is ``+g e3``;
A = (0, −L, 0), B = (0, L, 0), C = (0, −L − a1 cos q2, a1 sin q2),
D = (0, L + a1 cos q3, a1 sin q3), E = x − (0, l, 0), F = x + (0, l, 0), x1 = q1,
H = (q1, 0, h0), I = (q1, x2, h0 + s), s = √(a5² − x2²), h0 = 0. Working mode: the assembly
mode with det Jx > 0, as at the home pose (the platform hangs below the base; this is the
larger-x3 root of eq. 1 only while the left circle's centre lies left of the right one's).
m5 is the total mass of the parallelogram bars.

Shapes: every state argument (q, q̇, q̈, x) is a 3-vector (3,) or a batch (N, 3); outputs match
(vectors (3,) or (N, 3), 3×3 matrices (3, 3) or (N, 3, 3), scalars () or (N,)).
q = (q1 [m], q2 [rad], q3 [rad]); q̇ in m/s, rad/s; q̈ in m/s², rad/s²; x in m;
τ = (τ1 [N], τ2 [N·m], τ3 [N·m]).

Errors: :class:`~asymbot.errors.WorkspaceError` (no real solution of eq. 1, or IK target not
reachable in the working mode, or |x2| ≥ a5 where the parallelogram is needed),
:class:`~asymbot.errors.SingularityError` (|det Jx|/a2² < 1e-6, or sin θ_H = s/a5 < 1e-6, or
coincident circles in FK), ``ValueError`` for non-finite values, wrong shapes or an unknown
model. In a batch the message starts with ``"sample i: "``, i the first offending sample.
Which checks apply where matches the Rust core: position FK and IK check only eq. 1;
anything that needs Jx⁻¹ or the parallelogram (FK with rates, dynamics, energies) also checks
|x2| < a5, det Jx and sin θ_H.
"""


from __future__ import annotations

from .appendix import APPENDIX_FIXES, inverse_dynamics_appendix_literal
from .checks import COINCIDENT_TOL, DET_TOL, HOME_Q, MODELS, PAR_TOL
from .dynamics import (
    bias_forces,
    friction,
    inverse_dynamics,
    kinetic_energy,
    mass_matrix,
    potential_energy,
)
from .kinematics import (
    constraint_residuals,
    distal_bar_angular_jacobians,
    distal_bar_angular_velocities,
    forward_kinematics,
    inverse_kinematics,
    jacobians,
    parallelogram_angle,
)

__all__ = [
    "APPENDIX_FIXES",
    "COINCIDENT_TOL",
    "DET_TOL",
    "PAR_TOL",
    "MODELS",
    "HOME_Q",
    "forward_kinematics",
    "inverse_kinematics",
    "jacobians",
    "constraint_residuals",
    "inverse_dynamics",
    "inverse_dynamics_appendix_literal",
    "mass_matrix",
    "bias_forces",
    "kinetic_energy",
    "potential_energy",
    "friction",
    "distal_bar_angular_velocities",
    "distal_bar_angular_jacobians",
    "parallelogram_angle",
]
