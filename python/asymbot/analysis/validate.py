"""Cross-validation of the closed-form inverse dynamics against Pinocchio.

The paper checked its closed form against ADAMS; here the same mechanism is rebuilt in
`Pinocchio <https://github.com/stack-of-tasks/pinocchio>`_ as a *general* multibody model
from the same :class:`~asymbot.params.Params`, and the actuator forces come from Pinocchio's
own dynamics. No formula of the closed form is reused:

* the mechanism is the cut tree of :func:`asymbot.multibody.cut_tree` (an open tree whose
  loops, the cut points E and F and the parallelogram's orientation, are closed by
  constraints), built by :func:`asymbot.pinocchio_model.build`;
* positions: Newton iterations on the 7 loop-closure residuals computed from Pinocchio frame
  placements, with the actuated coordinates held fixed (working mode: det Jx > 0,
  parallelogram pointing down; both are checked after convergence);
* velocities: the constraint Jacobian J_c from Pinocchio frame Jacobians, J_c v = 0 solved
  for the passive rates with the actuated rates given;
* accelerations: J_c a = -gamma, where gamma is the constraint drift (classical
  acceleration of the cut points, and angular acceleration of I, computed by Pinocchio
  with a = 0);
* forces: tau_tree = RNEA(q, v, a), then tau_tree = S^T tau_act + J_c^T lambda solved for
  tau_act and lambda in least squares (the residual is reported).

The samples are the paper's simulations (:mod:`asymbot.paper`) and random parameter sets and
states. Pinocchio is an optional dependency: this module always imports, but its functions
raise :class:`PinocchioMissingError` (an ``ImportError``) when Pinocchio is not installed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..motion import paper, trajectories
from ..robot import multibody
from ..robot.errors import SingularityError, WorkspaceError
from ..robot.params import Params
from ..robot.types import MODELS, Model, check_model
from . import pinocchio_model
from .pinocchio_model import PinocchioMissingError

__all__ = [
    "MODELS",
    "ClosedChain",
    "PinocchioMechanism",
    "PinocchioMissingError",
    "PinocchioTorques",
    "Solution",
    "compare",
    "default_ours",
    "engine_version",
    "forward_kinematics",
    "inverse_dynamics",
    "iter_random_cases",
    "ours_name",
    "pinocchio_mechanism",
    "random_cases",
    "random_params",
    "random_state",
    "relative_errors",
    "run_validation",
    "simulation_torques",
    "solve",
]

#: What :func:`compare` and :func:`run_validation` call "ours": ``ours(p, q, qd, qdd, model)``.
Ours = Callable[[Params, Any, Any, Any, Model], np.ndarray]


def engine_version() -> str:
    """``"pinocchio <version>"`` of the installed Pinocchio."""
    return pinocchio_model.version()


# --------------------------------------------------------------------------------------------
# the Pinocchio model
# --------------------------------------------------------------------------------------------


class ClosedChain:
    """A Pinocchio tree closed by loop constraints: point contacts (two frames whose origins
    coincide) and orientation constraints (a frame that does not turn about a world axis).

    ``models`` maps a mass model's name to a ``pinocchio.Model`` of the same tree (the first
    one serves the kinematics); ``points`` are pairs of frame names, ``orientations`` pairs
    (frame name, world axis); ``actuated`` the names of the joints of q1, q2, q3 in that order.
    ``rank`` is the number of independent constraint rows (all of them by default; fewer when
    a planar loop is closed by a point contact, which repeats the row along its hinge axes).
    The mechanism-independent machinery of :class:`PinocchioMechanism`, and of an exported
    URDF read back by Pinocchio's own parser (:func:`asymbot.export.load_urdf`).
    """

    def __init__(
        self,
        pin: Any,
        models: Mapping[str, Any],
        points: Sequence[tuple[str, str]],
        orientations: Sequence[tuple[str, Sequence[float]]],
        actuated: Sequence[str],
        rank: int | None = None,
    ):
        self.pin = pin
        self.models = dict(models)
        self.datas = {name: m.createData() for name, m in self.models.items()}
        self.model = m = next(iter(self.models.values()))
        self.data = m.createData()
        # the loop closures: (frame on the bar, frame on the platform) per cut point, and
        # (frame, world axis) per orientation constraint
        self.points = [(m.getFrameId(a), m.getFrameId(b)) for a, b in points]
        self.orientations = [(m.getFrameId(f), np.asarray(axis)) for f, axis in orientations]
        self.nc = 3 * len(self.points) + len(self.orientations)
        self.rank = self.nc if rank is None else rank
        # actuated velocity / configuration indices, in the order (q1, q2, q3)
        act = [m.getJointId(name) for name in actuated]
        self.act_v = np.array([m.joints[j].idx_v for j in act])
        self.act_q = np.array([m.joints[j].idx_q for j in act])
        self.pas_v = np.array([i for i in range(m.nv) if i not in set(self.act_v)])
        self.S = np.zeros((3, m.nv))
        self.S[np.arange(3), self.act_v] = 1.0

    # -- constraints --------------------------------------------------------------------------

    def _residual(self, q: np.ndarray) -> np.ndarray:
        """Loop-closure residuals: per point contact the frame positions' difference, per
        orientation constraint the frame's rotation about its axis."""
        pin, m, d = self.pin, self.model, self.data
        pin.forwardKinematics(m, d, q)
        pin.updateFramePlacements(m, d)
        of = d.oMf
        r = np.empty(self.nc)
        for k, (a, b) in enumerate(self.points):
            r[3 * k : 3 * k + 3] = of[a].translation - of[b].translation
        for k, (f, axis) in enumerate(self.orientations, start=3 * len(self.points)):
            r[k] = axis @ pin.log3(of[f].rotation)
        return r

    def _jacobian(self, q: np.ndarray) -> np.ndarray:
        """Constraint Jacobian J_c (nc x nv) from Pinocchio frame Jacobians (world-aligned)."""
        pin, m, d = self.pin, self.model, self.data
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        W = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

        def J(f):
            return pin.getFrameJacobian(m, d, f, W)

        Jc = np.empty((self.nc, m.nv))
        for k, (a, b) in enumerate(self.points):
            Jc[3 * k : 3 * k + 3] = J(a)[:3] - J(b)[:3]
        for k, (f, axis) in enumerate(self.orientations, start=3 * len(self.points)):
            Jc[k] = axis @ J(f)[3:]
        return Jc

    def _drift(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Constraint drift gamma: the constraint accelerations with all joint accelerations 0."""
        pin, m, d = self.pin, self.model, self.data
        pin.forwardKinematics(m, d, q, v, np.zeros(m.nv))
        pin.updateFramePlacements(m, d)
        W = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

        def acc(f):
            return pin.getFrameClassicalAcceleration(m, d, f, W).linear

        g = np.empty(self.nc)
        for k, (a, b) in enumerate(self.points):
            g[3 * k : 3 * k + 3] = acc(a) - acc(b)
        for k, (f, axis) in enumerate(self.orientations, start=3 * len(self.points)):
            g[k] = axis @ pin.getFrameAcceleration(m, d, f, W).angular
        return g

    # -- kinematics ---------------------------------------------------------------------------

    def close(self, qa, q: np.ndarray, tol: float, max_iter: int = 60) -> np.ndarray:
        """Tree configuration (nq,) closing the loops for actuated coordinates ``qa``, from
        the guess ``q``: Newton on the loop-closure residuals, minimum-norm steps in the
        passive tangent space, until the residual is below ``tol`` (m) and one polishing
        step more. Raises ``WorkspaceError`` if it does not converge."""
        pin, m = self.pin, self.model
        qa = np.asarray(qa, dtype=float)
        q = np.array(q, dtype=float)
        q[self.act_q] = qa
        converged = False
        for _ in range(max_iter):
            r = self._residual(q)
            rn = np.linalg.norm(r)
            if converged or rn == 0.0:
                converged = True
                break
            # once within tolerance take one more (polishing) step: the torques are sensitive
            # enough to the positions that a residual of 1e-15 m still shows at 1e-11 relative
            converged = bool(rn <= tol)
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
        return q

    def motion(self, q: np.ndarray, qa, qda, qdda):
        """Tree (v, a, J_c) of the closed configuration ``q`` for actuated rates and
        accelerations: J_c v = 0 and J_c a = -gamma solved for the passive coordinates."""
        Jc = self._jacobian(q)
        Jp, Ja = Jc[:, self.pas_v], Jc[:, self.act_v]
        sv = np.linalg.svd(Jp, compute_uv=False)
        if np.count_nonzero(sv > 1e-10 * sv[0]) < self.rank:
            raise SingularityError(f"constraint Jacobian is singular for q = {list(qa)}")
        v = np.zeros(self.model.nv)
        v[self.act_v] = qda
        v[self.pas_v] = np.linalg.lstsq(Jp, -Ja @ np.asarray(qda, float), rcond=None)[0]
        gamma = self._drift(q, v)
        a = np.zeros(self.model.nv)
        a[self.act_v] = qdda
        a[self.pas_v] = np.linalg.lstsq(Jp, -gamma - Ja @ np.asarray(qdda, float), rcond=None)[0]
        return v, a, Jc

    # -- dynamics -----------------------------------------------------------------------------

    def actuator_forces(self, q, v, a, Jc, model: str = "lumped"):
        """(tau_act (3,), lambda (nc,), relative residual) from tau_tree = S^T tau + J_c^T lambda."""
        m, d = self.models[model], self.datas[model]
        tau_tree = self.pin.rnea(m, d, q, v, a)
        A = np.hstack([self.S.T, Jc.T])
        sol = np.linalg.lstsq(A, tau_tree, rcond=None)[0]
        res = np.linalg.norm(A @ sol - tau_tree) / max(float(np.linalg.norm(tau_tree)), 1e-300)
        return sol[:3], sol[3:], res

    def energy(self, q, v, model: str = "lumped") -> float:
        """Kinetic plus potential energy from Pinocchio (potential zero at x3 = 0)."""
        m, d = self.models[model], self.datas[model]
        return float(self.pin.computeKineticEnergy(m, d, q, v) + self.pin.computePotentialEnergy(m, d, q))


class PinocchioMechanism(ClosedChain):
    """The 2RSS+PPaP mechanism as a Pinocchio tree with loop-closure constraints.

    One Pinocchio model per mass model ("lumped": rotational inertias about the centres all
    zero; "distributed": I_AC, I_CE and I_par from ``p``); the kinematics uses the lumped one
    (the inertias do not matter for kinematics).
    """

    def __init__(self, p: Params):
        pin = pinocchio_model.load()
        self.p = p
        self.tree = tree = multibody.cut_tree(p)
        super().__init__(
            pin,
            {name: pinocchio_model.build(tree, name) for name in MODELS},
            [(c.a, c.b) for c in tree.points],
            [(c.frame, c.axis) for c in tree.orientations],
            tree.actuated,
        )
        m = self.model
        # joints the initial guess and the working-mode check look at (P's origin is at H)
        self.jA, self.jC = m.getJointId("A"), m.getJointId("C")
        self.jB, self.jD = m.getJointId("B"), m.getJointId("D")
        self.jP, self.jI = m.getJointId("P"), m.getJointId("I")
        self.jX = m.getJointId(tree.platform)
        self.fE_plat, self.fF_plat = m.getFrameId("E_plat"), m.getFrameId("F_plat")
        self._scale = p.a1 + p.a2 + p.a5 + p.L + p.l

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
        # the platform joint's coordinate is 0 here: its origin is at x3 = h0 + a5
        q[m.joints[self.jX].idx_q] = depth - d.oMi[self.jX].translation[2]
        return q

    def solve_position(self, qa, q0: np.ndarray | None = None, max_iter: int = 60) -> np.ndarray:
        """Tree configuration (nq,) closing the loops for actuated coordinates ``qa``.

        :meth:`ClosedChain.close` from ``q0`` or :meth:`initial_guess`. Raises
        ``WorkspaceError`` if it does not converge or lands off the working mode (det Jx > 0,
        parallelogram pointing down).
        """
        qa = np.asarray(qa, dtype=float)
        q = self.close(qa, self.initial_guess(qa) if q0 is None else q0, 1e-13 * self._scale, max_iter)
        self._check_mode(q, qa)
        return q

    def _check_mode(self, q: np.ndarray, qa) -> None:
        """Working mode: det Jx > 0, with u = E - C and w = F - D from Pinocchio's positions
        (det Jx = u2 w3 - u3 w2), and the parallelogram pointing down (I below H)."""
        d = self.data
        self._residual(q)  # placements at q
        u = d.oMf[self.fE_plat].translation - d.oMi[self.jC].translation
        w = d.oMf[self.fF_plat].translation - d.oMi[self.jD].translation
        det_jx = u[1] * w[2] - u[2] * w[1]
        if not (det_jx > 0.0 and d.oMi[self.jI].translation[2] > d.oMi[self.jP].translation[2]):
            raise WorkspaceError(f"Pinocchio loop closure left the working mode for q = {list(qa)}")

    def solve_state(self, qa, qda, qdda, q0: np.ndarray | None = None):
        """Tree (q, v, a) of the closed mechanism for actuated positions, rates, accelerations."""
        q = self.solve_position(qa, q0)
        v, a, Jc = self.motion(q, qa, qda, qdda)
        return q, v, a, Jc

    def platform_position(self, q: np.ndarray) -> np.ndarray:
        """End-effector position x (the platform frame origin) of a tree configuration."""
        self.pin.forwardKinematics(self.model, self.data, q)
        return self.data.oMi[self.jX].translation.copy()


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

    tau: dict[Model, np.ndarray]
    residual: dict[Model, np.ndarray]
    x: np.ndarray  # end-effector positions (N, 3)


def _as_samples(q, qd, qdd):
    q, qd, qdd = (np.asarray(a, dtype=float) for a in (q, qd, qdd))
    single = q.ndim == 1
    q, qd, qdd = (np.atleast_2d(a) for a in (q, qd, qdd))
    if not (q.shape == qd.shape == qdd.shape) or q.shape[-1] != 3 or q.ndim != 2:
        raise ValueError(f"q, qd, qdd must have the same shape (3,) or (N, 3), got {q.shape}, {qd.shape}, {qdd.shape}")
    return q, qd, qdd, single


def solve(p: Params, q, qd, qdd, models: Sequence[Model] = MODELS) -> Solution:
    """Pinocchio inverse dynamics of ``models`` for samples (N, 3); kinematics solved once.

    Consecutive samples warm-start the loop closure (falling back to the cold start).
    """
    for name in models:
        check_model(name)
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


@dataclass(frozen=True, eq=False)
class PinocchioTorques:
    """Pinocchio's torques along a simulation at times ``t`` (M,): ``tau[model]`` (M, 3)."""

    t: np.ndarray
    tau: Mapping[Model, np.ndarray]
    version: str = "pinocchio"


def simulation_torques(sim: paper.Simulation, every: float = 0.01) -> PinocchioTorques:
    """Pinocchio's torques of both models along ``sim`` (with its parameters) every ``every``
    seconds, from its first sample on."""
    dt = float(sim.t[1] - sim.t[0]) if len(sim.t) > 1 else every
    idx = np.arange(0, len(sim.t), max(1, int(round(every / dt))))
    version = engine_version()
    tau = solve(sim.params, sim.q[idx], sim.qd[idx], sim.qdd[idx]).tau
    return PinocchioTorques(sim.t[idx], tau, version)


def inverse_dynamics(p: Params, q, qd, qdd, model: Model = "lumped") -> np.ndarray:
    """Actuator forces (tau1 [N], tau2, tau3 [N m]) from Pinocchio; shape (3,) or (N, 3)."""
    check_model(model)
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


def default_ours(p: Params, q, qd, qdd, model: Model) -> np.ndarray:
    """Our closed form: ``asymbot.Mechanism`` (the Rust core)."""
    from ..robot.mechanism import Mechanism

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
    model: Model = "lumped",
    ours: np.ndarray | Ours | None = None,
) -> np.ndarray:
    """Per-sample relative errors of our torques against Pinocchio's.

    ``ours`` is an array of torques of the same shape as ``q``, or a callable
    ``ours(p, q, qd, qdd, model)`` returning them; ``None`` uses :func:`default_ours`.
    Returns shape (N,) for (N, 3) input, a 0-d array for (3,) input.
    """
    check_model(model)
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


def random_state(rng: np.random.Generator, p: Params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A random actuated state around the home pose (positions, rates, accelerations)."""
    q = np.array(
        [rng.uniform(-0.5, 0.5) * p.a2, math.pi / 4 + rng.uniform(-0.5, 0.5), math.pi / 4 + rng.uniform(-0.5, 0.5)]
    )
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
    return bool(gain < 25.0 and abs(x[1]) < 0.9 * p.a5)


Case = tuple[Params, np.ndarray, np.ndarray, np.ndarray]


def iter_random_cases(seed: int = 0) -> Iterator[Case]:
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


def random_cases(n: int, seed: int = 0) -> list[Case]:
    """The first ``n`` cases of :func:`iter_random_cases`."""
    it = iter_random_cases(seed)
    return [next(it) for _ in range(n)]


def _max_err(errs: list[np.ndarray]) -> tuple[float, int]:
    e = np.concatenate([np.atleast_1d(x) for x in errs]) if errs else np.zeros(0)
    return (float(np.max(e)) if e.size else float("nan")), int(e.size)


def run_validation(samples: int = 1000, seed: int = 0, dt: float = 0.01, ours: Ours | None = None) -> dict[str, Any]:
    """Both mass models against Pinocchio over the paper's simulations 1 and 2 (eq. 16–18,
    sampled every ``dt`` from 0 to the end, both included) and ``samples`` random parameter
    sets and states.

    Returns ``{"engine": "pinocchio <version>", "lumped": {"max_rel_err", "samples"},
    "distributed": {...}}`` where ``samples`` counts all compared samples of that model.
    """
    ours = default_ours if ours is None else ours
    p = Params.paper()
    errs: dict[Model, list[np.ndarray]] = {name: [] for name in MODELS}
    for n in paper.SIMULATIONS:
        traj = trajectories.paper_trajectory(n, dt)
        q, qd, qdd = traj.q, traj.qd, traj.qdd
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
