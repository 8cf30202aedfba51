"""The regressor and the base parameters.

τ = Y(q, q̇, q̈)·π exactly (the compiled core's ``Mechanism.regressor``), with π the 16
standard parameters (:data:`PARAMETERS`). Some columns of Y are zero (the lumped model has no
inertias) and some are combinations of others (the platform and the load always move
together; a point mass at a joint shared by two bodies can be given to either): only the
*base parameters* β = C·π can be identified, and τ = Y_β·β with Y_β the columns of Y that
:func:`base_parameters` keeps. The regrouping rules are derived by hand in
``docs/identification.md``; the tests check the numerical result against them.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..motion.trajectories import Tolerances
from ..robot.errors import AsymbotError
from ..robot.mechanism import Mechanism
from ..robot.params import PI_NAMES, Params
from ..robot.types import MODELS, Model, check_model

__all__ = ["PARAMETERS", "Base", "base_parameters", "regressor"]

#: The standard parameters in the order of the regressor's columns, for each model (the same
#: 16 in both; the lumped model's I_AC, I_CE and I_par columns are zero).
PARAMETERS: dict[Model, tuple[str, ...]] = {m: PI_NAMES for m in MODELS}

#: The friction coefficients among them.
FRICTION = PI_NAMES[PI_NAMES.index("fv1"):]

#: Relative size below which a column counts as a combination of the ones before it (on
#: unit-norm columns sampled over the workspace).
RANK_TOL = 1e-9


def regressor(mech: Mechanism, q, qd, qdd, *, model: Model = "distributed") -> np.ndarray:
    """Y(q, q̇, q̈), (3, 16) or (N, 3, 16): τ = Y @ π for ``mech``'s geometry, g and v_eps,
    whatever its masses, inertias and friction (columns in :data:`PARAMETERS` order)."""
    return np.asarray(mech.regressor(q, qd, qdd, model=model))


@dataclass(frozen=True, eq=False)
class Base:
    """The base parameters of one model: β = ``combination`` @ π.

    ``columns`` are the standard parameters kept as independent columns, in π order (base
    parameter i is standard parameter ``columns[i]`` plus the ones regrouped onto it, and is
    named after it, with an ``R`` when something is regrouped onto it); ``regrouped`` the
    standard parameters whose columns are combinations of those; ``absent`` those with a zero
    column (the lumped model's inertias; friction when it is not fitted).
    """

    mech: Mechanism
    model: Model
    friction: bool
    names: tuple[str, ...]
    combination: np.ndarray
    columns: tuple[int, ...]
    regrouped: tuple[str, ...]
    absent: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.names)

    def regressor(self, q, qd, qdd) -> np.ndarray:
        """Y_β(q, q̇, q̈), (3, B) or (N, 3, B): τ = Y_β @ β."""
        return regressor(self.mech, q, qd, qdd, model=self.model)[..., list(self.columns)]

    def beta(self, params: Params | np.ndarray) -> np.ndarray:
        """β of a parameter set (a :class:`Params` or π)."""
        pi = params.pi() if isinstance(params, Params) else np.asarray(params, dtype=float)
        return self.combination @ pi

    def terms(self, i: int) -> dict[str, float]:
        """The standard parameters in base parameter ``i``, with their coefficients."""
        return {PI_NAMES[j]: float(c) for j, c in enumerate(self.combination[i]) if c != 0.0}

    def describe(self, i: int) -> str:
        """Base parameter ``i`` written out, e.g. ``m1 + 44.44 I_CE``."""
        parts = []
        for name, c in self.terms(i).items():
            mag = "" if abs(abs(c) - 1.0) < 1e-9 else f"{abs(c):.6g} "
            parts.append(("- " if c < 0 else "+ ") + mag + name)
        text = " ".join(parts)
        return text[2:] if text.startswith("+ ") else "-" + text[1:]


def _samples(mech: Mechanism, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n random states over the workspace: q around the home pose inside the singularity
    margins of :class:`~asymbot.trajectories.Tolerances`, random rates and accelerations."""
    p = mech.params
    rng = np.random.default_rng(seed)
    limits = Tolerances().limits()
    kept: list[np.ndarray] = []
    for _ in range(50):
        q = np.column_stack([
            rng.uniform(-0.7, 0.7, 4 * n) * p.a2,
            np.pi / 4 + rng.uniform(-1.0, 1.0, 4 * n),
            np.pi / 4 + rng.uniform(-1.0, 1.0, 4 * n),
        ])
        m, ok, _ = mech.margins(q, errors="mask")
        ok &= np.all(np.nan_to_num(m) >= np.array(limits), axis=1)
        kept.append(q[ok])
        if sum(len(k) for k in kept) >= n:
            break
    q = np.concatenate(kept)[:n]
    if len(q) < n:
        raise AsymbotError(f"found only {len(q)} of {n} configurations inside the singularity margins")
    return q, rng.normal(size=(n, 3)), 30.0 * rng.normal(size=(n, 3))


@functools.lru_cache(maxsize=32)
def _structure(params: Params, model: Model, friction: bool, samples: int, seed: int):
    mech = Mechanism(params)
    q, qd, qdd = _samples(mech, samples, seed)
    y = regressor(mech, q, qd, qdd, model=model).transpose(1, 0, 2).reshape(-1, len(PI_NAMES))
    norms = np.linalg.norm(y, axis=0)
    used = [j for j, name in enumerate(PI_NAMES) if (friction or name not in FRICTION)]
    present = [j for j in used if norms[j] > 1e-12 * norms.max()]
    absent = tuple(PI_NAMES[j] for j in range(len(PI_NAMES)) if j not in present)
    w = y[:, present] / norms[present]
    # Independent columns in π order (QR of the kept columns, column by column): a column
    # that the ones before it span to RANK_TOL is regrouped onto them.
    keep: list[int] = []
    basis = np.zeros((w.shape[0], 0))
    for k in range(w.shape[1]):
        r = w[:, k] - basis @ (basis.T @ w[:, k])
        r -= basis @ (basis.T @ r)
        if np.linalg.norm(r) > RANK_TOL:
            keep.append(k)
            basis = np.column_stack([basis, r / np.linalg.norm(r)])
    # the rank that QR with column pivoting finds must agree
    rdiag = np.abs(np.diag(scipy.linalg.qr(w, mode="r", pivoting=True)[0]))
    rank = int(np.sum(rdiag > RANK_TOL * rdiag[0]))
    if rank != len(keep):
        raise AsymbotError(f"base parameters: pivoted QR finds rank {rank}, the ordered selection {len(keep)}")
    columns = [present[k] for k in keep]
    regrouped = [j for j in present if j not in columns]
    combination = np.zeros((len(columns), len(PI_NAMES)))
    combination[np.arange(len(columns)), columns] = 1.0
    if regrouped:
        # Y_dep = Y_ind K, hence Y π = Y_ind (π_ind + K π_dep)
        k, *_ = np.linalg.lstsq(y[:, columns], y[:, regrouped], rcond=None)
        scaled = k * norms[columns][:, None] / norms[regrouped][None, :]
        k[np.abs(scaled) < 1e-9] = 0.0
        # whole numbers come out of the least squares to round-off (1 for M onto m3)
        whole = np.abs(k - np.round(k)) <= 1e-11 * np.maximum(1.0, np.abs(k))
        k[whole] = np.round(k[whole])
        misfit = np.linalg.norm(y[:, columns] @ k - y[:, regrouped]) / np.linalg.norm(y[:, regrouped])
        if misfit > 1e-8:
            raise AsymbotError(f"base parameters: the regrouped columns are reproduced only to {misfit:.2g}")
        combination[:, regrouped] = k
    names = tuple(
        PI_NAMES[j] + ("R" if np.count_nonzero(combination[i]) > 1 else "") for i, j in enumerate(columns)
    )
    return names, combination, tuple(columns), tuple(PI_NAMES[j] for j in regrouped), absent


def base_parameters(
    mech: Mechanism | None = None,
    model: Model = "distributed",
    *,
    friction: bool = True,
    samples: int = 300,
    seed: int = 0,
) -> Base:
    """The base parameters of ``model`` for ``mech``'s geometry (Table 1 if ``None``).

    Computed numerically: the regressor at ``samples`` random states over the workspace
    (``seed``), columns scaled to unit norm, each column kept if the ones kept before it (in
    π order) leave more than :data:`RANK_TOL` of it unexplained, and the rank checked by QR
    with column pivoting. Each regrouped column is then written as a combination of the kept
    ones, which gives the ``combination`` matrix. Without ``friction`` the six friction
    coefficients are left out (``absent``).
    """
    model = check_model(model)
    mech = Mechanism() if mech is None else mech
    names, combination, columns, regrouped, absent = _structure(mech.params, model, bool(friction), samples, seed)
    combination = combination.copy()
    combination.setflags(write=False)
    return Base(mech, model, bool(friction), names, combination, columns, regrouped, absent)
