"""Write tests/data/vectors.json: shared test vectors for the Rust core and pytest.

Run from the repository root:  PYTHONPATH=python python tests/data/make_vectors.py

Each case holds every Params field (inertias resolved), a state (q, qd, qdd) inside the
workspace and away from singularities, and what the numpy reference (asymbot.reference)
computes there: x, xd, xdd, Jx, Jq (row-major nested lists), tau_lumped, tau_distributed.
Cases 0-9 use Table 1 (case 0: home pose at rest; case 1: home pose in motion), the others
random mechanisms; about half of those use a g other than 9.81 and explicit inertias, and
the last 6 have actuator friction (fv, fc; v_eps = 0 or > 0).
Deterministic (fixed seed); floats are written with repr precision.
"""

from __future__ import annotations

import json
import math
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

from asymbot import reference as ref  # noqa: E402
from asymbot.errors import AsymbotError  # noqa: E402
from asymbot.params import Params  # noqa: E402

SEED = 20240611
N_CASES = 50
OUT = pathlib.Path(__file__).with_name("vectors.json")


def random_params(
    rng: np.random.Generator, explicit_inertias: bool, vary_g: bool, with_friction: bool = False
) -> Params:
    u = rng.uniform
    L = u(0.1, 0.4)
    l = L * u(0.2, 0.8)  # noqa: E741
    a1 = L * u(0.6, 1.5)
    a2 = (L - l + a1 * math.sqrt(0.5)) * u(1.2, 2.2)
    a5 = a2 * u(0.6, 1.5)
    m = [u(0.05, 2.0) for _ in range(6)]
    kw = dict(
        L=L, l=l, a1=a1, a2=a2, a4=u(0.05, 0.2), a5=a5, a6=u(0.05, 0.2),
        m1=m[0], m2=m[1], m3=m[2], m4=m[3], m5=m[4], m6=m[5], M=u(0.0, 1.0),
        g=u(1.0, 20.0) if vary_g else 9.81,
    )  # fmt: skip
    if with_friction:
        kw.update({f: u(0.0, 2.0) for f in ("fv1", "fv2", "fv3", "fc1", "fc2", "fc3")})
        kw["v_eps"] = u(0.05, 1.0) if rng.uniform() < 0.5 else 0.0
    if explicit_inertias:
        kw.update(
            I_AC=m[0] * a1**2 / 12 * u(0.0, 3.0),
            I_CE=m[1] * a2**2 / 12 * u(0.0, 3.0),
            I_par=m[4] * a5**2 / 12 * u(0.0, 3.0),
        )
    return Params(**kw)


def good(p: Params, q: np.ndarray) -> bool:
    try:
        Jx, Jq = ref.jacobians(p, q)
        x = ref.forward_kinematics(p, q)
        ref.inverse_dynamics(p, q, q * 0, q * 0)
    except AsymbotError:
        return False
    return bool(
        np.linalg.det(Jx) / p.a2**2 > 0.05
        and Jq[1, 1] / (p.a1 * p.a2) > 0.05
        and Jq[2, 2] / (p.a1 * p.a2) > 0.05
        and math.sqrt(max(p.a5**2 - x[1] ** 2, 0.0)) / p.a5 > 0.15
        and np.allclose(ref.inverse_kinematics(p, x), q, rtol=0, atol=1e-11)
    )


def random_state(rng: np.random.Generator, p: Params):
    home = np.array(ref.HOME_Q)
    while True:
        q = home + rng.uniform(-1, 1, 3) * [0.35 * p.a2, 0.5, 0.5]
        if good(p, q):
            break
    qd = rng.uniform(-3, 3, 3) * [p.a2, 1, 1]
    qdd = rng.uniform(-60, 60, 3) * [p.a2, 1, 1]
    return q, qd, qdd


def case(p: Params, q, qd, qdd, note: str) -> dict:
    x, xd, xdd = ref.forward_kinematics(p, q, qd, qdd)
    Jx, Jq = ref.jacobians(p, q)

    def fl(a):
        return [float(v) for v in np.asarray(a).ravel()] if np.ndim(a) == 1 else [fl(r) for r in a]

    return {
        "note": note,
        "params": p.as_dict(),
        "q": fl(q),
        "qd": fl(qd),
        "qdd": fl(qdd),
        "x": fl(x),
        "xd": fl(xd),
        "xdd": fl(xdd),
        "Jx": fl(Jx),
        "Jq": fl(Jq),
        "tau_lumped": fl(ref.inverse_dynamics(p, q, qd, qdd, model="lumped")),
        "tau_distributed": fl(ref.inverse_dynamics(p, q, qd, qdd, model="distributed")),
    }


def main() -> None:
    rng = np.random.default_rng(SEED)
    p0 = Params.paper()
    home = np.array(ref.HOME_Q)
    cases = [
        case(p0, home, np.zeros(3), np.zeros(3), "Table 1, home pose at rest (gravity only)"),
        case(p0, home, np.array([0.2, 1.3, -0.9]), np.array([4.0, -30.0, 25.0]), "Table 1, home pose in motion"),
    ]
    while len(cases) < 10:
        cases.append(case(p0, *random_state(rng, p0), "Table 1, random state"))
    while len(cases) < N_CASES:
        i = len(cases)
        p = random_params(rng, explicit_inertias=i % 2 == 0, vary_g=i % 4 < 2, with_friction=i >= N_CASES - 6)
        if not good(p, home):
            continue
        note = "random mechanism with actuator friction" if p.fv1 > 0 else "random mechanism"
        cases.append(case(p, *random_state(rng, p), note + ", random state"))
    doc = {
        "description": (
            "Shared test vectors for asymbot (SI units: m, kg, rad, s; x3 down, gravity +g along x3). "
            "Written by tests/data/make_vectors.py from the numpy reference asymbot.reference; "
            "tau = [tau1 N, tau2 N m, tau3 N m]; matrices are row-major nested lists; "
            "Jq33 with erratum 2 fixed; m5 is the total parallelogram mass; tau includes the actuator "
            "friction fv*qd + fc*sign(qd) (tanh(qd/v_eps) if v_eps > 0), zero unless the fields are set."
        ),
        "seed": SEED,
        "fields": ["params", "q", "qd", "qdd", "x", "xd", "xdd", "Jx", "Jq", "tau_lumped", "tau_distributed"],
        "cases": cases,
    }
    OUT.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {len(cases)} cases to {OUT} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
