"""Cross-validation of the closed-form inverse dynamics against Pinocchio.

The paper checked its closed form against ADAMS; here the same mechanism is rebuilt in
`Pinocchio <https://github.com/stack-of-tasks/pinocchio>`_ as a *general* multibody model
from the same :class:`~asymbot.params.Params`, and the actuator forces come from Pinocchio's
own dynamics. No formula of the closed form is reused:

* the mechanism is an open kinematic tree whose loops are closed by constraints
  (x3 points down, gravity ``(0, 0, +g)``; the origin is the centre of the base):

  - chain 1: revolute at A = (0, -L, 0) about -x1 (angle q2, so that
    C = (0, -L - a1 cos q2, a1 sin q2)) -> bar AC -> spherical joint at C -> bar CE;
    cut at E: the end of bar CE coincides with the platform point x + (0, -l, 0);
  - chain 2: revolute at B = (0, +L, 0) about +x1 (angle q3) -> bar BD -> spherical at D
    -> bar DF; cut at F: the end of DF coincides with x + (0, +l, 0);
  - chain 3 (PPaP): prismatic along x1 (q1, slider H) -> revolute about x1 (the
    parallelogram, represented by one bar with the total mass m5 at its midpoint and the
    total inertia I_par) -> revolute about x1 (body I) -> prismatic along x3 (the platform,
    mass m3 + M). The parallelogram keeps I translating: the absolute rotation of I about
    x1 is constrained to zero (one constraint row).

  The bars carry their mass at their midpoints; in the distributed model they also carry
  the rotational inertias I_AC (about x1), I_CE (transverse, zero about the bar's own axis,
  so the unconstrained spin of the spherical joints is dynamically irrelevant) and I_par.
* positions: Newton iterations on the 7 loop-closure residuals computed from Pinocchio frame
  placements, with the actuated coordinates held fixed (working mode: platform below the
  base, parallelogram pointing down; both are checked geometrically after convergence);
* velocities: the constraint Jacobian J_c from Pinocchio frame Jacobians, J_c v = 0 solved
  for the passive rates with the actuated rates given;
* accelerations: J_c a = -gamma, where gamma is the constraint drift (classical
  acceleration of the cut points, and angular acceleration of I, computed by Pinocchio
  with a = 0);
* forces: tau_tree = RNEA(q, v, a), then tau_tree = S^T tau_act + J_c^T lambda solved for
  tau_act and lambda in least squares (the residual is reported).

Pinocchio is an optional dependency: this module always imports, but its functions raise
:class:`PinocchioMissingError` (an ``ImportError``) when Pinocchio is not installed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .errors import SingularityError, WorkspaceError
from .params import Params

MODELS = ("lumped", "distributed")

#: Eq. 16-18 of the paper: q1 = K1 sin(k1 t), q2 = pi/4 + K2 sin(k2 t), q3 = pi/4 + K3 sin(k3 t).
K_AMPLITUDE = (0.1, math.pi / 12.0, math.pi / 12.0)
#: (frequencies k1, k2, k3 in rad/s, duration in s) of the paper's simulations 1 and 2.
SIMULATIONS = {1: ((2.0, 5.0, 5.0), 5.0), 2: ((10.0, 25.0, 35.0), 1.0)}

#: height of the first slider H; no result depends on it.
_H0 = 0.0


class PinocchioMissingError(ImportError):
    """Pinocchio (PyPI package ``pin``) is needed for cross-validation."""


def _pin():
    try:
        import pinocchio
    except ImportError as exc:  # pragma: no cover - exercised only without pinocchio
        raise PinocchioMissingError(
            "asymbot.validate needs Pinocchio, which is not installed; "
            "install it with: pip install 'asymbot[validate]'"
        ) from exc
    return pinocchio


def engine_version() -> str:
    """``"pinocchio <version>"`` of the installed Pinocchio."""
    return f"pinocchio {_pin().__version__}"


# --------------------------------------------------------------------------------------------
# the Pinocchio model
# --------------------------------------------------------------------------------------------


class PinocchioMechanism:
    """The 2RSS+PPaP mechanism as a Pinocchio tree with loop-closure constraints.

    One kinematic model (the inertias do not matter for kinematics) and one dynamic model per
    mass model ("lumped": rotational inertias about the centres all zero; "distributed":
    I_AC, I_CE and I_par from ``p``).
    """

    def __init__(self, p: Params):
        pin = _pin()
        self.p = p
        self.pin = pin
        self.models = {name: self._build(p, name == "distributed") for name in MODELS}
        self.datas = {name: m.createData() for name, m in self.models.items()}
        self.model = self.models["lumped"]
        self.data = self.model.createData()
        m = self.model
        self.jA, self.jC = m.getJointId("A"), m.getJointId("C")
        self.jB, self.jD = m.getJointId("B"), m.getJointId("D")
        self.jH, self.jP = m.getJointId("H"), m.getJointId("P")
        self.jI, self.jX = m.getJointId("I"), m.getJointId("X")
        self.fE_bar, self.fE_plat = m.getFrameId("E_bar"), m.getFrameId("E_plat")
        self.fF_bar, self.fF_plat = m.getFrameId("F_bar"), m.getFrameId("F_plat")
        self.fI = m.getFrameId("I_body")
        # actuated velocity / configuration indices, in the order (q1, q2, q3)
        self.act_v = np.array([m.joints[j].idx_v for j in (self.jH, self.jA, self.jB)])
        self.act_q = np.array([m.joints[j].idx_q for j in (self.jH, self.jA, self.jB)])
        self.pas_v = np.array([i for i in range(m.nv) if i not in set(self.act_v)])
        self.S = np.zeros((3, m.nv))
        self.S[np.arange(3), self.act_v] = 1.0
        self._scale = p.a1 + p.a2 + p.a5 + p.L + p.l

    # -- construction -------------------------------------------------------------------------

    def _build(self, p: Params, distributed: bool):
        pin = self.pin
        I3 = np.eye(3)
        z = np.zeros(3)

        def se3(t):
            return pin.SE3(I3, np.asarray(t, dtype=float))

        def inertia(mass, com, diag):
            return pin.Inertia(mass, np.asarray(com, dtype=float), np.diag(diag) if distributed else np.zeros((3, 3)))

        model = pin.Model()
        model.name = "asymbot-2RSS+PPaP"
        model.gravity = pin.Motion(np.array([0.0, 0.0, p.g]), z)  # x3 points down

        # chain 1: A (revolute about -x1, angle q2) -> AC -> spherical C -> CE
        jA = model.addJoint(0, pin.JointModelRevoluteUnaligned(-1.0, 0.0, 0.0), se3([0, -p.L, 0]), "A")
        model.appendBodyToJoint(jA, inertia(p.m1, [0, -p.a1 / 2, 0], [p.I_AC, 0, 0]), pin.SE3.Identity())
        jC = model.addJoint(jA, pin.JointModelSpherical(), se3([0, -p.a1, 0]), "C")
        model.appendBodyToJoint(jC, inertia(p.m2, [0, 0, p.a2 / 2], [p.I_CE, p.I_CE, 0]), pin.SE3.Identity())
        model.addFrame(pin.Frame("E_bar", jC, se3([0, 0, p.a2]), pin.FrameType.OP_FRAME))

        # chain 2: B (revolute about +x1, angle q3) -> BD -> spherical D -> DF
        jB = model.addJoint(0, pin.JointModelRX(), se3([0, p.L, 0]), "B")
        model.appendBodyToJoint(jB, inertia(p.m1, [0, p.a1 / 2, 0], [p.I_AC, 0, 0]), pin.SE3.Identity())
        jD = model.addJoint(jB, pin.JointModelSpherical(), se3([0, p.a1, 0]), "D")
        model.appendBodyToJoint(jD, inertia(p.m2, [0, 0, p.a2 / 2], [p.I_CE, p.I_CE, 0]), pin.SE3.Identity())
        model.addFrame(pin.Frame("F_bar", jD, se3([0, 0, p.a2]), pin.FrameType.OP_FRAME))

        # chain 3: prismatic x1 (q1) -> H -> revolute x1 -> parallelogram -> revolute x1 -> I
        #          -> prismatic x3 -> platform
        jH = model.addJoint(0, pin.JointModelPX(), se3([0, 0, _H0]), "H")
        model.appendBodyToJoint(jH, pin.Inertia(p.m4, z, np.zeros((3, 3))), pin.SE3.Identity())
        jP = model.addJoint(jH, pin.JointModelRX(), pin.SE3.Identity(), "P")
        model.appendBodyToJoint(jP, inertia(p.m5, [0, 0, p.a5 / 2], [p.I_par, 0, 0]), pin.SE3.Identity())
        jI = model.addJoint(jP, pin.JointModelRX(), se3([0, 0, p.a5]), "I")
        model.appendBodyToJoint(jI, pin.Inertia(p.m6, z, np.zeros((3, 3))), pin.SE3.Identity())
        model.addFrame(pin.Frame("I_body", jI, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
        jX = model.addJoint(jI, pin.JointModelPZ(), pin.SE3.Identity(), "X")
        model.appendBodyToJoint(jX, pin.Inertia(p.m3 + p.M, z, np.zeros((3, 3))), pin.SE3.Identity())
        model.addFrame(pin.Frame("E_plat", jX, se3([0, -p.l, 0]), pin.FrameType.OP_FRAME))
        model.addFrame(pin.Frame("F_plat", jX, se3([0, p.l, 0]), pin.FrameType.OP_FRAME))
        return model

    # -- constraints --------------------------------------------------------------------------

    def _residual(self, q: np.ndarray) -> np.ndarray:
        """Loop-closure residuals (7): E_bar - E_plat, F_bar - F_plat, rotation of I about x1."""
        pin, m, d = self.pin, self.model, self.data
        pin.forwardKinematics(m, d, q)
        pin.updateFramePlacements(m, d)
        of = d.oMf
        r = np.empty(7)
        r[0:3] = of[self.fE_bar].translation - of[self.fE_plat].translation
        r[3:6] = of[self.fF_bar].translation - of[self.fF_plat].translation
        r[6] = pin.log3(of[self.fI].rotation)[0]
        return r

    def _jacobian(self, q: np.ndarray) -> np.ndarray:
        """Constraint Jacobian J_c (7 x nv) from Pinocchio frame Jacobians (world-aligned)."""
        pin, m, d = self.pin, self.model, self.data
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        W = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

        def J(f):
            return pin.getFrameJacobian(m, d, f, W)

        Jc = np.empty((7, m.nv))
        Jc[0:3] = J(self.fE_bar)[:3] - J(self.fE_plat)[:3]
        Jc[3:6] = J(self.fF_bar)[:3] - J(self.fF_plat)[:3]
        Jc[6] = J(self.fI)[3]
        return Jc

    def _drift(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Constraint drift gamma: the constraint accelerations with all joint accelerations 0."""
        pin, m, d = self.pin, self.model, self.data
        pin.forwardKinematics(m, d, q, v, np.zeros(m.nv))
        pin.updateFramePlacements(m, d)
        W = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

        def acc(f):
            return pin.getFrameClassicalAcceleration(m, d, f, W).linear

        g = np.empty(7)
        g[0:3] = acc(self.fE_bar) - acc(self.fE_plat)
        g[3:6] = acc(self.fF_bar) - acc(self.fF_plat)
        g[6] = pin.getFrameAcceleration(m, d, self.fI, W).angular[0]
        return g

    # -- kinematics ---------------------------------------------------------------------------

    def initial_guess(self, qa) -> np.ndarray:
        """Distal bars and parallelogram hanging straight down, platform a2 below C and D."""
        pin, m, d, p = self.pin, self.model, self.data, self.p
        q = pin.neutral(m)
        q[self.act_q] = qa
        pin.forwardKinematics(m, d, q)
        for jp, jc in ((self.jA, self.jC), (self.jB, self.jD)):
            R = d.oMi[jp].rotation  # spherical orientation relative to its parent: R^T
            q[m.joints[jc].idx_q : m.joints[jc].idx_q + 4] = pin.Quaternion(R.T).coeffs()
        depth = 0.5 * (d.oMi[self.jC].translation[2] + d.oMi[self.jD].translation[2]) + p.a2
        q[m.joints[self.jX].idx_q] = depth - _H0 - p.a5
        return q

    def solve_position(self, qa, q0: np.ndarray | None = None, max_iter: int = 60) -> np.ndarray:
        """Tree configuration (nq,) closing the loops for actuated coordinates ``qa``.

        Newton on the loop-closure residuals, minimum-norm steps in the passive tangent
        space. Raises ``WorkspaceError`` if it does not converge or lands off the working
        mode (platform below the line C'D', parallelogram pointing down).
        """
        pin, m = self.pin, self.model
        qa = np.asarray(qa, dtype=float)
        q = self.initial_guess(qa) if q0 is None else np.array(q0, dtype=float)
        q[self.act_q] = qa
        tol = 1e-13 * self._scale
        converged = False
        for _ in range(max_iter):
            r = self._residual(q)
            rn = np.linalg.norm(r)
            if converged or rn == 0.0:
                converged = True
                break
            # once within tolerance take one more (polishing) step: the torques are sensitive
            # enough to the positions that a residual of 1e-15 m still shows at 1e-11 relative
            converged = rn <= tol
            Jp = self._jacobian(q)[:, self.pas_v]
            step = np.linalg.lstsq(Jp, -r, rcond=None)[0]
            sn = np.linalg.norm(step)
            if sn > 0.3:  # keep Newton steps moderate (radians / metres)
                step *= 0.3 / sn
            dv = np.zeros(m.nv)
            dv[self.pas_v] = step
            q = pin.integrate(m, q, dv)
        if not converged:
            raise WorkspaceError(f"Pinocchio loop closure did not converge for q = {qa.tolist()}")
        self._check_mode(q, qa)
        return q

    def _check_mode(self, q: np.ndarray, qa) -> None:
        """Working mode: platform on the lower (+x3) side of the line C'D', parallelogram down."""
        d, p = self.data, self.p
        self._residual(q)  # placements at q
        C = d.oMi[self.jC].translation
        D = d.oMi[self.jD].translation
        X = d.oMi[self.jX].translation
        H = d.oMi[self.jP].translation
        I = d.oMi[self.jI].translation
        # the other root of the two RSS loops is the mirror image of X about the line through
        # C' = C + (0, l, 0) and D' = D - (0, l, 0) in the x2-x3 plane
        c = np.array([C[1] + p.l, C[2]])
        e = np.array([D[1] - p.l, D[2]]) - c
        w = np.array([X[1], X[2]]) - c
        mirror = c + 2.0 * (w @ e) / (e @ e) * e - w
        if not (X[2] >= mirror[1] and I[2] > H[2]):
            raise WorkspaceError(f"Pinocchio loop closure left the working mode for q = {list(qa)}")

    def solve_state(self, qa, qda, qdda, q0: np.ndarray | None = None):
        """Tree (q, v, a) of the closed mechanism for actuated positions, rates, accelerations."""
        q = self.solve_position(qa, q0)
        Jc = self._jacobian(q)
        Jp, Ja = Jc[:, self.pas_v], Jc[:, self.act_v]
        sv = np.linalg.svd(Jp, compute_uv=False)
        if sv[-1] <= 1e-10 * sv[0]:
            raise SingularityError(f"constraint Jacobian is singular for q = {list(qa)}")
        v = np.zeros(self.model.nv)
        v[self.act_v] = qda
        v[self.pas_v] = np.linalg.lstsq(Jp, -Ja @ np.asarray(qda, float), rcond=None)[0]
        gamma = self._drift(q, v)
        a = np.zeros(self.model.nv)
        a[self.act_v] = qdda
        a[self.pas_v] = np.linalg.lstsq(Jp, -gamma - Ja @ np.asarray(qdda, float), rcond=None)[0]
        return q, v, a, Jc

    def platform_position(self, q: np.ndarray) -> np.ndarray:
        """End-effector position x (the platform frame origin) of a tree configuration."""
        self.pin.forwardKinematics(self.model, self.data, q)
        return self.data.oMi[self.jX].translation.copy()

    # -- dynamics -----------------------------------------------------------------------------

    def actuator_forces(self, q, v, a, Jc, model: str = "lumped"):
        """(tau_act (3,), lambda (7,), relative residual) from tau_tree = S^T tau + J_c^T lambda."""
        m, d = self.models[model], self.datas[model]
        tau_tree = self.pin.rnea(m, d, q, v, a)
        A = np.hstack([self.S.T, Jc.T])
        sol = np.linalg.lstsq(A, tau_tree, rcond=None)[0]
        res = np.linalg.norm(A @ sol - tau_tree) / max(np.linalg.norm(tau_tree), 1e-300)
        return sol[:3], sol[3:], res

    def energy(self, q, v, model: str = "lumped") -> float:
        """Kinetic plus potential energy from Pinocchio (potential zero at x3 = 0)."""
        m, d = self.models[model], self.datas[model]
        return float(self.pin.computeKineticEnergy(m, d, q, v) + self.pin.computePotentialEnergy(m, d, q))


_CACHE: dict[Params, PinocchioMechanism] = {}


def pinocchio_mechanism(p: Params) -> PinocchioMechanism:
    """The (cached) Pinocchio model of ``p``."""
    mech = _CACHE.get(p)
    if mech is None:
        if len(_CACHE) > 64:
            _CACHE.clear()
        mech = _CACHE[p] = PinocchioMechanism(p)
    return mech


# --------------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------------


@dataclass
class Solution:
    """Result of :func:`solve`: per model the torques (N, 3) and least-squares residuals (N,)."""

    tau: dict[str, np.ndarray]
    residual: dict[str, np.ndarray]
    x: np.ndarray  # end-effector positions (N, 3)


def _as_samples(q, qd, qdd):
    q, qd, qdd = (np.asarray(a, dtype=float) for a in (q, qd, qdd))
    single = q.ndim == 1
    q, qd, qdd = (np.atleast_2d(a) for a in (q, qd, qdd))
    if not (q.shape == qd.shape == qdd.shape) or q.shape[-1] != 3 or q.ndim != 2:
        raise ValueError(f"q, qd, qdd must have the same shape (3,) or (N, 3), got {q.shape}, {qd.shape}, {qdd.shape}")
    return q, qd, qdd, single


def _check_model(model: str) -> None:
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")


def solve(p: Params, q, qd, qdd, models=MODELS) -> Solution:
    """Pinocchio inverse dynamics of ``models`` for samples (N, 3); kinematics solved once.

    Consecutive samples warm-start the loop closure (falling back to the cold start).
    """
    for name in models:
        _check_model(name)
    q, qd, qdd, _ = _as_samples(q, qd, qdd)
    mech = pinocchio_mechanism(p)
    n = len(q)
    tau = {name: np.empty((n, 3)) for name in models}
    res = {name: np.empty(n) for name in models}
    x = np.empty((n, 3))
    prev = None
    for i in range(n):
        try:
            state = mech.solve_state(q[i], qd[i], qdd[i], prev)
        except WorkspaceError:
            if prev is None:
                raise
            state = mech.solve_state(q[i], qd[i], qdd[i], None)
        qt, vt, at, Jc = state
        prev = qt
        x[i] = mech.platform_position(qt)
        for name in models:
            tau[name][i], _, res[name][i] = mech.actuator_forces(qt, vt, at, Jc, name)
    return Solution(tau, res, x)


def inverse_dynamics(p: Params, q, qd, qdd, model: str = "lumped") -> np.ndarray:
    """Actuator forces (tau1 [N], tau2, tau3 [N m]) from Pinocchio; shape (3,) or (N, 3)."""
    _check_model(model)
    single = np.asarray(q).ndim == 1
    tau = solve(p, q, qd, qdd, (model,)).tau[model]
    return tau[0] if single else tau


def forward_kinematics(p: Params, q) -> np.ndarray:
    """End-effector position x from Pinocchio's loop closure; shape (3,) or (N, 3)."""
    qa = np.asarray(q, dtype=float)
    single = qa.ndim == 1
    qa = np.atleast_2d(qa)
    mech = pinocchio_mechanism(p)
    x = np.array([mech.platform_position(mech.solve_position(qi)) for qi in qa])
    return x[0] if single else x


def ours_name() -> str:
    """Which implementation :func:`compare` checks by default."""
    return "asymbot.Mechanism (Rust core)"


def default_ours(p: Params, q, qd, qdd, model: str) -> np.ndarray:
    """Our closed form: ``asymbot.Mechanism`` (the Rust core)."""
    from .mechanism import Mechanism

    return np.asarray(Mechanism(p).inverse_dynamics(q, qd, qdd, model=model), dtype=float)


def relative_errors(tau: np.ndarray, tau_engine: np.ndarray) -> np.ndarray:
    """Per sample: max over the actuators of |tau - tau_engine| / max |tau_engine|."""
    tau, ref = np.atleast_2d(tau), np.atleast_2d(tau_engine)
    scale = np.max(np.abs(ref), axis=-1)
    return np.max(np.abs(tau - ref), axis=-1) / np.where(scale > 0, scale, 1.0)


def compare(
    p: Params,
    q,
    qd,
    qdd,
    model: str = "lumped",
    ours: np.ndarray | Callable[..., Any] | None = None,
) -> np.ndarray:
    """Per-sample relative errors of our torques against Pinocchio's.

    ``ours`` is an array of torques of the same shape as ``q``, or a callable
    ``ours(p, q, qd, qdd, model)`` returning them; ``None`` uses :func:`default_ours`.
    Returns shape (N,) for (N, 3) input, a 0-d array for (3,) input.
    """
    _check_model(model)
    single = np.asarray(q).ndim == 1
    if ours is None:
        ours = default_ours
    tau_ours = ours(p, q, qd, qdd, model) if callable(ours) else ours
    tau_engine = inverse_dynamics(p, q, qd, qdd, model)
    err = relative_errors(np.asarray(tau_ours, dtype=float), tau_engine)
    return err[0] if single else err


# --------------------------------------------------------------------------------------------
# sample sets
# --------------------------------------------------------------------------------------------


def paper_trajectory(sim: int, dt: float = 0.01):
    """Times and (q, qd, qdd), each (N, 3), of the paper's simulation 1 or 2 (eq. 16-18)."""
    k, duration = SIMULATIONS[sim]
    t = np.linspace(0.0, duration, int(round(duration / dt)) + 1)
    K = np.array(K_AMPLITUDE)
    k = np.array(k)
    arg = np.outer(t, k)
    q = K * np.sin(arg) + np.array([0.0, math.pi / 4, math.pi / 4])
    qd = K * k * np.cos(arg)
    qdd = -K * k * k * np.sin(arg)
    return t, q, qd, qdd


def random_params(rng: np.random.Generator) -> Params:
    """Table 1 with every length, mass and inertia scaled by a random factor."""
    base = Params.paper()
    while True:
        v = {f: getattr(base, f) * rng.uniform(0.6, 1.4) for f in ("L", "l", "a1", "a2", "a5")}
        v.update({f: getattr(base, f) * rng.uniform(0.3, 3.0) for f in ("m1", "m2", "m3", "m4", "m5", "m6")})
        v["M"] = rng.choice([0.0, rng.uniform(0.0, 2.0)])
        v["I_AC"] = v["m1"] * v["a1"] ** 2 / 12 * rng.uniform(0.0, 3.0)
        v["I_CE"] = v["m2"] * v["a2"] ** 2 / 12 * rng.uniform(0.0, 3.0)
        v["I_par"] = v["m5"] * v["a5"] ** 2 / 12 * rng.uniform(0.0, 3.0)
        v["g"] = base.g * rng.uniform(0.5, 1.5)
        try:
            return base.replace(**v)
        except ValueError:
            continue


def random_state(rng: np.random.Generator, p: Params):
    """A random actuated state around the home pose (positions, rates, accelerations)."""
    q = np.array([rng.uniform(-0.5, 0.5) * p.a2, math.pi / 4 + rng.uniform(-0.5, 0.5), math.pi / 4 + rng.uniform(-0.5, 0.5)])
    qd = rng.normal(0.0, 2.0, 3)
    qdd = rng.normal(0.0, 40.0, 3)
    return q, qd, qdd


def _well_conditioned(mech: PinocchioMechanism, qt: np.ndarray, p: Params) -> bool:
    """Keep random samples away from singularities, where the torques blow up and round-off
    with them: the constraint Jacobian must be well conditioned, the passive rates per unit
    actuated rate bounded (the paper's simulations stay below 8), and the parallelogram away
    from its stretched position."""
    Jc = mech._jacobian(qt)
    Jp, Ja = Jc[:, mech.pas_v], Jc[:, mech.act_v]
    sv = np.linalg.svd(Jp, compute_uv=False)
    if sv[-1] <= 1e-3 * sv[0]:
        return False
    gain = np.linalg.norm(np.linalg.lstsq(Jp, Ja, rcond=None)[0], 2)
    x = mech.platform_position(qt)
    return gain < 25.0 and abs(x[1]) < 0.9 * p.a5


def iter_random_cases(seed: int = 0):
    """Endless random (params, q, qd, qdd) that Pinocchio can assemble in the working mode,
    well away from singularities."""
    rng = np.random.default_rng(seed)
    while True:
        p = random_params(rng)
        q, qd, qdd = random_state(rng, p)
        mech = pinocchio_mechanism(p)
        try:
            qt = mech.solve_position(q)
        except (WorkspaceError, SingularityError):
            continue
        if _well_conditioned(mech, qt, p):
            yield p, q, qd, qdd


def random_cases(n: int, seed: int = 0) -> list:
    """The first ``n`` cases of :func:`iter_random_cases`."""
    it = iter_random_cases(seed)
    return [next(it) for _ in range(n)]


def _max_err(errs: list[np.ndarray]) -> tuple[float, int]:
    e = np.concatenate([np.atleast_1d(x) for x in errs]) if errs else np.zeros(0)
    return (float(np.max(e)) if e.size else float("nan")), int(e.size)


def run_validation(samples: int = 1000, seed: int = 0, dt: float = 0.01, ours=None) -> dict:
    """Both mass models against Pinocchio over the paper's simulations 1 and 2 (sampled every
    ``dt``) and ``samples`` random parameter sets and states.

    Returns ``{"engine": "pinocchio <version>", "lumped": {"max_rel_err", "samples"},
    "distributed": {...}}`` where ``samples`` counts all compared samples of that model.
    """
    ours = default_ours if ours is None else ours
    p = Params.paper()
    errs: dict[str, list[np.ndarray]] = {name: [] for name in MODELS}
    for sim in SIMULATIONS:
        _, q, qd, qdd = paper_trajectory(sim, dt)
        sol = solve(p, q, qd, qdd)
        for name in MODELS:
            errs[name].append(relative_errors(ours(p, q, qd, qdd, name), sol.tau[name]))
    done = 0
    for pr, q, qd, qdd in iter_random_cases(seed):
        if done >= samples:
            break
        try:  # a state our implementation refuses (its own singularity margins) is replaced
            tau_ours = {name: ours(pr, q, qd, qdd, name) for name in MODELS}
        except ValueError:
            continue
        sol = solve(pr, q, qd, qdd)
        for name in MODELS:
            errs[name].append(relative_errors(tau_ours[name], sol.tau[name]))
        done += 1
    out: dict[str, Any] = {"engine": engine_version()}
    for name in MODELS:
        e, n = _max_err(errs[name])
        out[name] = {"max_rel_err": e, "samples": n}
    return out
