"""Estimation of the base parameters from measured motion and torque (IDIM-LS).

The inverse dynamic identification model with least squares, as Gautier and Khalil practise
it:

1. q̇ and q̈ from q (unless given): a zero-phase Butterworth low-pass of q (``cutoff``,
   order 4, ``scipy.signal.sosfiltfilt``), then the derivatives of local polynomials of
   degree 6 (:func:`asymbot.trajectories.derivatives`).
2. The base regressor Y_β at every sample, from the compiled core.
3. The *parallel filter*: τ and every column of Y_β through the same zero-phase low-pass
   (order 8 Butterworth at 0.8 times the decimated Nyquist frequency), then decimation by
   ``decimate``. The same linear filter on both sides keeps τ = Y_β·β exact, whatever it
   removes (noise, the torque ripple of Coulomb friction steps).
4. The checks of :mod:`._verdict`: a log where nothing moves, a joint stands still, or that is
   too short is refused, naming the cause; so are data that cannot tell base parameters apart.
5. Least squares on the stacked rows: ordinary (``method="ols"``), or weighted by the
   per-joint noise σ_j estimated from the ordinary residuals (``"wls"``), for the standard
   parameters π: those the data cannot identify held at the prior, the others fitted,
   with the physical bounds (``bounds="physical"``: every mass, inertia and friction
   coefficient ≥ 0, by ``scipy.optimize.lsq_linear``); the base parameters β = C·π.

It reports β̂ with standard deviations σ = √diag(σ̂² (W_Fᵀ W_F)⁻¹) over the parameters F not
held at a bound, the condition number of the weighted base regressor W, and the per-joint
residual RMS.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.optimize
import scipy.signal

from ..motion.trajectories import derivatives
from ..robot.errors import AsymbotError, ParameterError
from ..robot.mechanism import Mechanism
from ..robot.params import FIELD_DOCS, PI_NAMES, Params
from ..robot.types import Model, check_model
from ._base import Base, base_parameters
from ._verdict import REMEDY, ActiveBound, check_conditioning, check_equations, check_length, check_motion

__all__ = ["COND_LIMIT", "Identification", "bandwidth", "check_samples", "fit"]

#: Default limit on the condition number of the column-scaled weighted base regressor: above
#: it, the data do not identify every base parameter (``fit(..., cond_limit=...)``).
COND_LIMIT = 1e6

#: The derivative filter's default cut-off, in multiples of the bandwidth of q (the
#: frequency below which all but :data:`BANDWIDTH_SHARE` of the power of q, less its mean and
#: trend, lies), at most 0.2 of the sampling rate.
CUTOFF_FACTOR = 4.0
BANDWIDTH_SHARE = 1e-6

#: Default ``min_speed`` as a fraction of each joint's peak speed in the log.
MIN_SPEED = 0.02

#: Largest accepted deviation of a time step from the median one (relative).
UNIFORM_TOL = 0.01

#: Order of the Butterworth filters: the derivative filter on q, the parallel filter.
DERIVATIVE_ORDER = 4
PARALLEL_ORDER = 8


def _sample(i: int) -> str:
    return f"sample {i}"


def _named(idx: np.ndarray, where: Callable[[int], str]) -> str:
    shown = ", ".join(where(int(i)) for i in idx[:10])
    return shown + (f" and {idx.size - 10} more" if idx.size > 10 else "")


def check_samples(
    t: np.ndarray, columns: Mapping[str, np.ndarray], where: Callable[[int], str] = _sample
) -> None:
    """Refuse NaN or inf in t or any of ``columns`` (each (N, k)), naming the rows
    (``where(i)`` names row i) and the columns, and a t that does not increase."""
    bad = ~np.isfinite(t)
    which = ["t"] if bad.any() else []
    for name, a in columns.items():
        b = ~np.all(np.isfinite(a), axis=1)
        if b.any():
            which.append(name)
        bad |= b
    if bad.any():
        idx = np.flatnonzero(bad)
        raise AsymbotError(
            f"{_named(idx, where)} ({idx.size} of {t.size}) hold NaN or inf in {', '.join(which)}: drop or repair them"
        )
    steps = np.diff(t)
    if steps.size and not np.all(steps > 0):
        i = int(np.flatnonzero(~(steps > 0))[0]) + 1
        raise AsymbotError(f"t is not increasing at {where(i)}: t = {t[i]:.9g} s after {t[i - 1]:.9g} s")


def _checked(t, q, tau, qd, qdd) -> tuple[np.ndarray, ...]:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t must have shape (N,), got {t.shape}")
    n = t.size
    out: dict[str, np.ndarray] = {}
    for name, a in {"q": q, "tau": tau, "qd": qd, "qdd": qdd}.items():
        if a is None:
            continue
        a = np.asarray(a, dtype=float)
        if a.shape != (n, 3):
            raise ValueError(f"{name} must have shape (N, 3) = ({n}, 3) like t, got {a.shape}")
        out[name] = a
    if (qd is None) != (qdd is None):
        raise ValueError("give both qd and qdd, or neither (then they are derived from q)")
    check_samples(t, out)
    return t, out["q"], out["tau"], out.get("qd"), out.get("qdd")  # type: ignore[return-value]


def _derivatives(t: np.ndarray, q: np.ndarray, cutoff: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Zero-phase low-pass of q, then the derivatives of local polynomials of degree 6
    (:func:`asymbot.trajectories.derivatives`): (q_f, q̇, q̈)."""
    sos = scipy.signal.butter(DERIVATIVE_ORDER, cutoff, fs=1.0 / float(np.median(np.diff(t))), output="sos")
    qf = scipy.signal.sosfiltfilt(sos, q, axis=0)
    qd, qdd = derivatives(t, qf)
    return qf, qd, qdd


def bandwidth(q: np.ndarray, dt: float) -> float:
    """The bandwidth of the joint motion q (N, 3) sampled every dt s (Hz): for each joint the
    frequency below which all but :data:`BANDWIDTH_SHARE` of its power lies (Hann window,
    mean and linear trend removed); the largest of the three."""
    k = np.arange(len(q)) - 0.5 * (len(q) - 1)
    centred = q - q.mean(axis=0)
    x = (centred - np.outer(k, k @ centred / (k @ k))) * np.hanning(len(q))[:, None]
    power = np.abs(np.fft.rfft(x, axis=0)) ** 2
    freq = np.fft.rfftfreq(len(q), dt)
    share = np.cumsum(power, axis=0)
    top = share[-1]
    edges = [freq[int(np.searchsorted(share[:, j], (1.0 - BANDWIDTH_SHARE) * top[j]))] if top[j] > 0 else 0.0
             for j in range(3)]
    return float(max(edges))


def _parallel(x: np.ndarray, factor: int) -> np.ndarray:
    """The parallel filter: zero-phase low-pass at 0.8 of the decimated Nyquist frequency,
    then every ``factor``-th sample."""
    if factor == 1:
        return x
    sos = scipy.signal.butter(PARALLEL_ORDER, 0.8 / factor, output="sos")
    return scipy.signal.sosfiltfilt(sos, x, axis=0)[::factor]


def _prior(params: Params, prior: Params | Mapping[str, float] | None) -> Params:
    """The prior as a :class:`Params`: ``params`` (the fitted mechanism's) with ``prior``'s
    standard parameters (all of them for a :class:`Params`, the given ones for a mapping)."""
    if prior is None or isinstance(prior, Params):
        return params if prior is None else params.with_pi(prior.pi())
    given = {k: float(v) for k, v in prior.items()}
    unknown = sorted(set(given) - set(PI_NAMES))
    if unknown:
        raise ParameterError(f"prior: unknown parameter(s) {', '.join(unknown)} (expected names of PI_NAMES)")
    return params.replace(**given)


def _fixed(base: Base, prior: Params) -> tuple[np.ndarray, np.ndarray]:
    """π with the standard parameters kept as base columns at 0 and the others (regrouped,
    absent) at the prior's values, and the base parameters that gives, C·π: the lowest each
    base parameter can be with its own standard parameter ≥ 0."""
    fixed = prior.pi()
    fixed[list(base.columns)] = 0.0
    return fixed, base.combination @ fixed


@dataclass(frozen=True, eq=False)
class Identification:
    """The result of :func:`fit`.

    ``beta`` (B,) the estimated base parameters (names and combinations in ``base``), ``std``
    their standard deviations (NaN for those held at a bound), ``relative_std`` in % of |β̂|;
    ``pi`` (16,) the standard parameters they come from (:data:`~asymbot.params.PI_NAMES`),
    with those the data cannot identify at the ``prior``'s values; ``active`` the physical
    bounds that hold (:class:`ActiveBound`, each with its :meth:`~ActiveBound.note`),
    ``at_bound`` their base parameters. ``condition_number`` of the weighted base regressor W
    (SI units, rows divided by the joints' noise σ), and ``scaled_condition_number`` of W with
    unit-norm columns (the one ``cond_limit`` bounds); ``rms`` the per-joint residual RMS (N,
    N·m, N·m) of the fitted, filtered torques; ``sigma`` the per-joint noise σ of the
    weighting; ``samples`` the samples of the log, ``equations`` the rows of W (one per joint
    and decimated sample, less those near a joint's standstill); ``cutoff`` (Hz) and
    ``decimate`` the filters used, ``derived`` whether q̇, q̈ were derived from q. ``t``,
    ``tau`` and ``tau_fit`` are the filtered, decimated times and torques and their fit (for
    the figures).
    """

    base: Base
    beta: np.ndarray
    std: np.ndarray
    covariance: np.ndarray
    condition_number: float
    scaled_condition_number: float
    rms: np.ndarray
    sigma: np.ndarray
    samples: int
    equations: int
    method: str
    bounds: str | None
    cutoff: float
    decimate: int
    derived: bool
    pi: np.ndarray
    active: tuple[ActiveBound, ...]
    prior: Params
    t: np.ndarray = field(repr=False)
    tau: np.ndarray = field(repr=False)
    tau_fit: np.ndarray = field(repr=False)

    @property
    def model(self) -> Model:
        return self.base.model

    @property
    def names(self) -> tuple[str, ...]:
        return self.base.names

    @property
    def at_bound(self) -> tuple[str, ...]:
        """The base parameters whose standard parameter is held at its bound 0."""
        return tuple(b.base for b in self.active)

    @property
    def relative_std(self) -> np.ndarray:
        """σ / |β̂| in % (inf where β̂ = 0, NaN at a bound)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return 100.0 * self.std / np.abs(self.beta)

    def predict(self, q, qd, qdd) -> np.ndarray:
        """τ = Y_β(q, q̇, q̈)·β̂, (3,) or (N, 3)."""
        return self.base.regressor(q, qd, qdd) @ self.beta

    def needs_prior(self) -> tuple[str, ...]:
        """The standard parameters the data cannot give: those regrouped onto others and
        those absent from the model (or from the fit)."""
        return tuple(n for n in PI_NAMES if n in self.base.regrouped or n in self.base.absent)

    def notes(self) -> list[str]:
        """One line per active bound (:meth:`ActiveBound.note`)."""
        return [b.note() for b in self.active]

    def params(self, prior: Params | Mapping[str, float] | None = None) -> Params:
        """A :class:`Params` for the other commands: the geometry, g and v_eps of the fitted
        mechanism and the standard parameters :attr:`pi`. With ``prior`` (a :class:`Params`
        or a mapping of standard parameter names), what the data cannot identify
        (:meth:`needs_prior`) is taken from it instead and the others follow from β̂
        (β = C·π), without the fit's bounds. Raises ``AsymbotError`` naming the standard
        parameter that comes out negative (a fit without bounds, or another prior)."""
        mech = self.base.mech
        pi = self.pi
        if prior is not None:
            fixed, offset = _fixed(self.base, _prior(mech.params, prior))
            kept = list(self.base.columns)
            pi = fixed.copy()
            free = self.beta - offset
            # a parameter held at its bound comes back as 0 to round-off
            free[(free < 0.0) & (free >= -1e-12 * (np.abs(self.beta) + np.abs(offset)))] = 0.0
            pi[kept] = free
        negative = [(PI_NAMES[j], pi[j]) for j in range(len(pi)) if pi[j] < 0.0]
        if negative:
            what = ", ".join(f"{n} = {v:.4g} {FIELD_DOCS[n][0]}" for n, v in negative)
            cause = (f"with this prior's {', '.join(self.needs_prior())}" if prior is not None else
                     "without the physical bounds")
            raise AsymbotError(
                f"the identified base parameters {cause} give {what} < 0, not a physical robot: fit with "
                f"bounds='physical' (without --no-bounds) and the prior, which keeps every mass, inertia and "
                f"friction coefficient >= 0, or check the prior and the log (see relative_std)"
            )
        return mech.params.with_pi(pi)

    def rows(self) -> list[dict[str, Any]]:
        """One dict per base parameter: name, combination, value, std, relative std (%)
        (std and relative std None where the parameter is held at a bound)."""
        return [
            {
                "name": name,
                "combination": self.base.terms(i),
                "value": float(self.beta[i]),
                "std": None if math.isnan(self.std[i]) else float(self.std[i]),
                "relative_std": None if math.isnan(self.std[i]) else float(self.relative_std[i]),
            }
            for i, name in enumerate(self.names)
        ]

    def as_dict(self) -> dict[str, Any]:
        """The JSON form of ``asymbot identify --json``."""
        return {
            "model": self.model,
            "samples": self.samples,
            "condition_number": self.condition_number,
            "scaled_condition_number": self.scaled_condition_number,
            "equations": self.equations,
            "base": [{k: r[k] for k in ("name", "combination", "value", "std")} for r in self.rows()],
            "rms": [float(v) for v in self.rms],
            "parameters": {n: float(v) for n, v in zip(PI_NAMES, self.pi)},
            "from_prior": list(self.needs_prior()),
            "bounds": [
                {"parameter": b.parameter, "base": b.base, "unbounded": b.unbounded, "z": b.z, "note": b.note()}
                for b in self.active
            ],
        }

    def table(self) -> str:
        """β̂ ± σ as a markdown table (a parameter held at a bound marked, its σ a dash)."""
        lines = [
            "| base parameter | = | estimate | σ | σ / \\|β̂\\| |",
            "|---|---|---|---|---|",
        ]
        for i, r in enumerate(self.rows()):
            if r["std"] is None:
                value, std, rel = f"{r['value']:.6g} (at bound)", "—", "—"
            else:
                value, std, rel = f"{r['value']:.6g}", f"{r['std']:.3g}", f"{r['relative_std']:.3g} %"
            lines.append(f"| {r['name']} | {self.base.describe(i)} | {value} | {std} | {rel} |")
        return "\n".join(lines)


def _slow(qd: np.ndarray, min_speed: np.ndarray, decimate: int) -> np.ndarray:
    """(N, 3): where joint j's Coulomb term is not trusted: |q̇_j| < min_speed_j, widened by
    the parallel filter's reach (4 decimation steps each side)."""
    slow = np.abs(qd) < min_speed
    reach = 4 * decimate
    kernel = np.ones(2 * reach + 1)
    return np.stack([np.convolve(slow[:, j], kernel, mode="same") > 0 for j in range(3)], axis=1)


def _covariance(w: np.ndarray, bw: np.ndarray, beta: np.ndarray, free: np.ndarray) -> np.ndarray:
    """σ̂² (W_Fᵀ W_F)⁻¹ on the free columns F (σ̂² the residual variance with as many degrees
    of freedom as equations less free parameters), NaN in the rows and columns of the others."""
    nb = len(beta)
    s2 = float(np.sum((bw - w @ beta) ** 2) / (len(bw) - int(free.sum())))
    cov = np.full((nb, nb), np.nan)
    cov[np.ix_(free, free)] = s2 * np.linalg.inv(w[:, free].T @ w[:, free])
    return cov


def _solve(w: np.ndarray, bw: np.ndarray, lower: np.ndarray | None,
           base: Base) -> tuple[np.ndarray, np.ndarray, dict[int, ActiveBound]]:
    """Least squares W β ≈ bw, with β >= ``lower`` if given (BVLS,
    ``scipy.optimize.lsq_linear``): β̂, its covariance (conditional on the bounds that hold)
    and those bounds by base parameter index."""
    nb = w.shape[1]
    beta = np.linalg.lstsq(w, bw, rcond=None)[0]
    everything = np.ones(nb, dtype=bool)
    cov = _covariance(w, bw, beta, everything)
    if lower is None or np.all(beta >= lower):
        return beta, cov, {}
    sol = scipy.optimize.lsq_linear(w, bw, bounds=(lower, np.full(nb, np.inf)), method="bvls")
    at = sol.active_mask < 0
    bounded = np.where(at, lower, np.maximum(sol.x, lower))
    std = np.sqrt(np.diag(cov))
    active = {
        int(i): ActiveBound(PI_NAMES[base.columns[i]], base.names[i], float(beta[i] - lower[i]),
                            float((beta[i] - lower[i]) / std[i]))
        for i in np.flatnonzero(at)
    }
    return bounded, _covariance(w, bw, bounded, ~at), active


def fit(
    t,
    q,
    tau,
    *,
    qd=None,
    qdd=None,
    mech: Mechanism | Params | Mapping[str, Any] | None = None,
    model: Model = "distributed",
    friction: bool = True,
    method: str = "wls",
    bounds: str | None = "physical",
    cutoff: float | None = None,
    decimate: int | None = None,
    min_speed: float | tuple[float, float, float] | None = None,
    cond_limit: float = COND_LIMIT,
    prior: Params | Mapping[str, float] | None = None,
) -> Identification:
    """Identify the base parameters of ``model`` from a log: times ``t`` (N,) in s, uniformly
    sampled; joint positions ``q`` (N, 3) and actuator efforts ``tau`` (N, 3) in SI units;
    optionally the rates and accelerations ``qd``, ``qdd`` (else derived from q).

    ``mech`` gives the geometry, g and v_eps (a :class:`Mechanism`, :class:`Params` or mapping;
    Table 1 if ``None``); its masses, inertias and friction are not used. ``friction=False``
    fits no friction. ``method`` "ols" or "wls"; ``bounds`` "physical" or None. ``cutoff``
    (Hz) of the derivative filter (default :data:`CUTOFF_FACTOR` times the bandwidth of q, see
    :func:`bandwidth`, at most 0.2 of the sampling rate);
    ``decimate`` the decimation factor of the parallel filter (default: the sampling rate over
    5 cut-offs, so that the parallel filter passes twice the cut-off). Samples within 2/cutoff
    s of either end are left out (the filters' edge effects).

    What the data cannot identify (:meth:`Identification.needs_prior`: M, and I_CE, I_par in
    the distributed model) is held at ``prior``'s values: a :class:`Params`, or a mapping of
    standard parameter names completing ``mech``'s parameters; by default ``mech``'s own
    (Table 1 for ``mech=None``). The others are fitted: with ``bounds="physical"`` each is
    >= 0 (masses, inertias, friction coefficients), so that :attr:`Identification.pi` is a
    physical robot; a bound that holds is reported (:attr:`Identification.active`).

    Raises ``AsymbotError`` (a ``ValueError``), naming the cause and what to do, for NaN rows
    (named), a t that does not increase or is not uniform, a log where nothing moves or a
    joint stands still (:func:`~asymbot.identify._verdict.check_motion`), one too short
    (a joint that does not go back and forth, too few samples for the filters, too few
    equations), and data that cannot identify some base parameter: the condition number of
    the column-scaled weighted base regressor above ``cond_limit`` (default
    :data:`COND_LIMIT`), naming the base parameters it cannot tell apart.
    """
    model = check_model(model)
    if method not in ("ols", "wls"):
        raise ValueError(f"method must be 'ols' or 'wls', got {method!r}")
    if bounds not in ("physical", None):
        raise ValueError(f"bounds must be 'physical' or None, got {bounds!r}")
    if not (cond_limit > 1.0):
        raise ValueError(f"cond_limit must be > 1, got {cond_limit}")
    if mech is None or not isinstance(mech, Mechanism):
        mech = Mechanism(Params.coerce(mech))
    prior_params = _prior(mech.params, prior)
    t, q, tau, qd, qdd = _checked(t, q, tau, qd, qdd)
    base = base_parameters(mech, model, friction=friction)
    n, nb = t.size, len(base)
    if n < 2:
        raise AsymbotError(f"the log has {n} sample(s): too short for the {nb} base parameters of the {model} "
                           f"model: {REMEDY}")
    steps = np.diff(t)
    dt = float(np.median(steps))
    jitter = np.abs(steps - dt) / dt
    if jitter.max() > UNIFORM_TOL:
        i = int(np.argmax(jitter)) + 1
        err = AsymbotError(
            f"t is not uniformly sampled: the step before sample {i} is {steps[i - 1]:.6g} s, the median "
            f"{dt:.6g} s (more than {100 * UNIFORM_TOL:g} % apart): resample the log onto a uniform grid"
        )
        err.index = i  # a file's reader names its line
        raise err
    still = check_motion(t, q, friction)
    fs = 1.0 / dt
    derive = qd is None
    if cutoff is None:
        cutoff = min(CUTOFF_FACTOR * max(bandwidth(q, dt), 1.0 / (t[-1] - t[0])), 0.2 * fs)
    if not (0.0 < cutoff < 0.5 * fs):
        raise ValueError(f"cutoff must be in (0, {0.5 * fs:g}) Hz (half the sampling rate), got {cutoff}")
    if decimate is None:
        decimate = max(1, int(fs / (5.0 * cutoff)))
    if not (isinstance(decimate, int | np.integer) and decimate >= 1):
        raise ValueError(f"decimate must be an integer >= 1, got {decimate!r}")
    decimate = int(decimate)
    edge = int(math.ceil(2.0 / cutoff * fs))
    check_length(n, fs, cutoff, edge, decimate, nb, model)
    if derive:
        q, qd, qdd = _derivatives(t, q, cutoff)
    slow = MIN_SPEED * np.max(np.abs(qd), axis=0) if min_speed is None else np.asarray(min_speed, dtype=float)
    slow = np.broadcast_to(slow, (3,))
    if not np.all(slow >= 0.0):
        raise ValueError(f"min_speed must be >= 0, got {slow.tolist()}")
    y = base.regressor(q, qd, qdd)  # (N, 3, B); names the sample outside the workspace
    yf = _parallel(y, decimate)
    tauf = _parallel(tau, decimate)
    tf = t[::decimate]
    keep = slice(int(math.ceil(edge / decimate)), len(tf) - int(math.ceil(edge / decimate)))
    yf, tauf, tf = yf[keep], tauf[keep], tf[keep]
    rows = len(tf)
    use = np.ones((rows, 3), dtype=bool)
    if friction:
        use = ~_slow(qd, slow, decimate)[::decimate][keep]
    a = yf[use]
    b = tauf[use]
    joint = np.nonzero(use)[1]
    check_equations(b.size, nb, float(t[-1] - t[0]))
    # noise per joint from the ordinary residuals
    beta = np.linalg.lstsq(a, b, rcond=None)[0]
    res = b - a @ beta
    dof = b.size - nb
    # the residual's degrees of freedom shared out over the joints by their rows
    counts = np.bincount(joint, minlength=3)
    sigma = np.sqrt(np.bincount(joint, res**2, minlength=3) / np.maximum(counts * dof / b.size, 1.0))
    if method == "wls":
        floor = 1e-12 * max(float(np.max(np.abs(tauf))), 1e-300)
        weights = 1.0 / np.maximum(sigma, floor)[joint]
    else:
        weights = np.ones_like(b)
    w = a * weights[:, None]
    bw = b * weights
    scaled_cond = check_conditioning(w, base.names, cond_limit, still, model)
    # π: the kept standard parameters fitted, the others at the prior (β = C π); with bounds,
    # every kept one >= 0, i.e. β >= C π_fixed
    fixed, lower = _fixed(base, prior_params)
    beta, cov, active = _solve(w, bw, lower if bounds == "physical" else None, base)
    pi = fixed.copy()
    pi[list(base.columns)] = beta - lower
    if active:
        pi[[base.columns[i] for i in active]] = 0.0  # exactly at the bound
    tau_fit = yf @ beta
    rms = np.sqrt(np.bincount(joint, (b - a @ beta) ** 2, minlength=3) / np.maximum(counts, 1))
    s = np.linalg.svd(w, compute_uv=False)
    std = np.sqrt(np.diag(cov))
    for arr in (beta, cov, std, rms, sigma, tf, tauf, tau_fit, pi):
        arr.setflags(write=False)
    return Identification(
        base=base, beta=beta, std=std, covariance=cov, condition_number=float(s[0] / s[-1]),
        scaled_condition_number=scaled_cond, rms=rms, sigma=sigma, samples=n, equations=int(b.size), method=method,
        bounds=bounds, cutoff=cutoff, decimate=decimate, derived=derive, pi=pi,
        active=tuple(active.values()), prior=prior_params, t=tf, tau=tauf, tau_fit=tau_fit,
    )
