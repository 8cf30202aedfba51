"""The paper's appendix (K1..K6) as printed, with and without its misprints fixed
(``docs/errata.md``)."""

from __future__ import annotations

import numpy as np

from ..robot.params import Params
from .checks import check_params, shaped, states, validated
from .kinematics import configuration_pose, motion_rates

# --------------------------------------------------------------------------------------------
# the appendix of the paper
# --------------------------------------------------------------------------------------------

#: Fixes that turn the printed appendix into the correct lumped model (docs/errata.md):
#: "Jq33" erratum 2, "K1" erratum 3 (m2/2), "f2" erratum 4 (K6·J_xq32), "K3" erratum 5.
APPENDIX_FIXES = frozenset({"Jq33", "K1", "f2", "K3"})


def appendix_tau(p: Params, q, qd, qdd, fixes: frozenset = APPENDIX_FIXES) -> np.ndarray:
    """Appendix f1–f3 with the given subset of ``APPENDIX_FIXES`` applied; τ = −f (the
    paper's lumped model: no friction term).

    The motion (x, ẋ, ẍ) is the true one (correct Jq33); only the projection J_xq uses the
    printed J_q33 when "Jq33" is not fixed. Without "K3", the second definition printed as
    "K2" overwrites the first (a sequential reading), so f2 and f3 both use leg 3's term.
    """
    p = check_params(p)
    unknown = set(fixes) - APPENDIX_FIXES
    if unknown:
        raise ValueError(f"unknown appendix fixes: {sorted(unknown)}")
    q2d, single = states("q", q)
    qd2d, _ = states("qd", qd, like=np.shape(q))
    qdd2d, _ = states("qdd", qdd, like=np.shape(q))
    pose = configuration_pose(p, q2d, single)
    mo = motion_rates(p, pose, qd2d, qdd2d)
    if "Jq33" in fixes:
        jxq = mo.jxq
    else:
        jq = pose.jq.copy()
        w = pose.w
        jq[:, 2] = w[:, 1] * p.a1 * pose.s3 + w[:, 2] * p.a1 * pose.c3  # printed sign
        jxq = mo.jxi * jq[:, None, :]
    m1, m2, m3, m4, m5, m6, M, g, a1 = p.m1, p.m2, p.m3, p.m4, p.m5, p.m6, p.M, p.g, p.a1
    s2, c2, s3, c3 = pose.s2, pose.c2, pose.s3, pose.c3
    q1dd, q2dd, q3dd = mo.qdd.T
    _, q2d_, q3d_ = mo.qd.T
    x2 = pose.x[:, 1]
    x2d, x2dd = mo.xd[:, 1], mo.xdd[:, 1]
    x3dd = mo.xdd[:, 2]
    root = np.sqrt(p.a5**2 - x2**2)
    K1 = ((m2 / 2.0 if "K1" in fixes else m2 / 4.0) + m3 + m4 + m5 + m6 + M) * q1dd
    K2 = (m1 + m2) * (a1**2 * q2dd / 4.0 - g * a1 * c2 / 2.0) + m2 * a1 / 4.0 * (x2dd * s2 + x3dd * c2)
    K3 = (m1 + m2) * (a1**2 * q3dd / 4.0 - g * a1 * c3 / 2.0) + m2 * a1 / 4.0 * (-x2dd * s3 + x3dd * c3)
    if "K3" not in fixes:
        K2 = K3
    K4 = m2 * a1 / 4.0 * (q2dd * s2 + q2d_**2 * c2 - q3dd * s3 - q3d_**2 * c3) + (
        m2 / 2.0 + m3 + m5 / 4.0 + m6 + M
    ) * x2dd
    K5 = (
        (m5 / 4.0 + m6) * ((x2d**2 + x2 * x2dd) / root + (x2 * x2d) ** 2 / root**3) + (m5 / 2.0 + m6) * g
    ) * x2 / root
    K6 = m2 * a1 / 4.0 * (q2dd * c2 - q2d_**2 * s2 + q3dd * c3 - q3d_**2 * s3) + (m2 / 2.0 + m3 + M) * x3dd - (
        m2 + m3 + M
    ) * g
    J = jxq
    f1 = -K1 - (K4 + K5) * J[:, 1, 0] - K6 * J[:, 2, 0]
    f2 = -K2 - (K4 + K5) * J[:, 1, 1] - K6 * (J[:, 2, 1] if "f2" in fixes else J[:, 2, 2])
    f3 = -K3 - (K4 + K5) * J[:, 1, 2] - K6 * J[:, 2, 2]
    return shaped(-np.stack([f1, f2, f3], axis=1), single)


@validated
def inverse_dynamics_appendix_literal(p: Params, q, qd, qdd) -> np.ndarray:
    """τ = −f with the appendix's f1–f3 exactly as printed (lumped model) [N, N·m, N·m].

    As printed: K1 with m2/4, f2 ending in K6·J_xq33, J_q33 with the printed sign in
    J_xq = Jx⁻¹ Jq; the second definition printed as "K2" is read as K3 (f3 needs it). The
    motion x, ẋ, ẍ is the true one. Kept to document errata 2–4: it violates the energy
    balance (tests/test_reference.py::test_literal_appendix_breaks_energy_balance).
    """
    return appendix_tau(p, q, qd, qdd, fixes=frozenset({"K3"}))
