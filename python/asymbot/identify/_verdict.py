"""What a log can and cannot give, in words: the checks of :func:`asymbot.identify.fit`, each
naming its cause and what to do.

* **Nothing moves**, or **a joint stands still**: its range in the log is under
  :data:`STILL` (1 mm for q1, 0.01 rad for q2, q3); a still joint's friction cannot be
  identified.
* **Too short**: a joint that does not go back and forth (fewer than :data:`REVERSALS`
  reversals of direction; one period of the excitation trajectory has them), or too few
  samples for the filters' edges and the decimation.
* **Ill-conditioned**: the base parameters the data cannot tell apart (or do not excite).
* **Active bounds**: the standard parameter the physical bounds hold at 0, and what it means.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..robot.errors import AsymbotError
from ..robot.params import FIELD_DOCS
from ._excitation import BASE_FREQUENCY, DURATION

__all__ = ["REVERSALS", "STILL", "ActiveBound", "check_equations", "check_length", "check_motion",
           "check_conditioning", "reversals"]

#: The joints and the units of their positions.
JOINTS = ("q1", "q2", "q3")
UNITS = ("m", "rad", "rad")

#: A joint whose range in the log is below this (m, rad, rad) stands still.
STILL = (1e-3, 1e-2, 1e-2)

#: Reversals of direction each moving joint needs (to go back and forth once).
REVERSALS = 2

#: A reversal counts when the joint moves back by this share of its range in the log (at
#: least half of :data:`STILL`), so that encoder noise does not count.
HYSTERESIS = 0.05

#: An active bound is suspect when the fit without bounds puts the parameter more than this
#: many of its σ away from zero.
SUSPECT_Z = 3.0

#: What to do about a log that cannot identify the robot.
REMEDY = (f"log the robot running an excitation trajectory (asymbot excite --out traj.csv writes one: "
          f"{DURATION:g} s, {DURATION * BASE_FREQUENCY:g} periods of {1.0 / BASE_FREQUENCY:g} s; run it whole)")


def _listed(items: Sequence[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def reversals(x: np.ndarray, h: float) -> int:
    """How often the signal ``x`` (N,) reverses its direction by more than ``h`` (a zigzag
    with hysteresis: from each extreme it must come back by ``h``)."""
    level = np.round(np.asarray(x) / (0.5 * h)).astype(np.int64)
    points = level[np.r_[0, np.flatnonzero(np.diff(level)) + 1]]  # the level changes
    count, direction, extreme = 0, 0, int(points[0])
    for v in points[1:].tolist():
        if direction and (v - extreme) * direction > 0:  # further the same way
            extreme = v
        elif abs(v - extreme) >= 2:  # back (or, at first, away) by h from the extreme
            count += direction != 0
            direction, extreme = (1 if v > extreme else -1), v
    return count


def check_motion(t: np.ndarray, q: np.ndarray, friction: bool) -> tuple[int, ...]:
    """Refuse a log where nothing moves, where a joint stands still while friction is fitted
    (its friction would be fitted to encoder noise), or where a moving joint does not go back
    and forth; return the joints that stand still."""
    duration = float(t[-1] - t[0])
    span = np.ptp(q, axis=0)
    still = span < np.array(STILL)
    ranges = ", ".join(f"{JOINTS[j]} by {span[j]:.3g} {UNITS[j]}" for j in range(3))
    if still.all():
        raise AsymbotError(
            f"nothing moves in the log: over its {duration:.3g} s no joint moves by 1 mm (q1) or 0.01 rad "
            f"(q2, q3) ({ranges}), and a robot at rest shows its weight but not its inertia or friction: {REMEDY}"
        )
    idx = [j for j in range(3) if still[j]]
    if friction and idx:
        moving = [JOINTS[j] for j in range(3) if not still[j]]
        one = len(idx) == 1
        raise AsymbotError(
            f"{_listed([JOINTS[j] for j in idx])} {'stands' if one else 'stand'} still in the log ("
            + ", ".join(f"{JOINTS[j]} moves by {span[j]:.3g} {UNITS[j]}" for j in idx)
            + f" over {duration:.3g} s) while {_listed(moving)} {'moves' if len(moving) == 1 else 'move'}: "
            f"the friction of {'its actuator' if one else 'their actuators'} ("
            + ", ".join(f"fv{j + 1}, fc{j + 1}" for j in idx)
            + f") cannot be identified without {'its' if one else 'their'} motion: {REMEDY}"
        )
    moving_idx = [j for j in range(3) if not still[j]]
    counts = {j: reversals(q[:, j], max(HYSTERESIS * span[j], 0.5 * STILL[j])) for j in moving_idx}
    short = [j for j in moving_idx if counts[j] < REVERSALS]
    if short:
        told = ", ".join(f"{JOINTS[j]} {counts[j]}" for j in moving_idx)
        need = (f"each joint needs at least {REVERSALS}, as in one {1.0 / BASE_FREQUENCY:g} s period of the "
                "excitation trajectory, for its inertia and friction to show apart from its weight")
        if len(short) == len(moving_idx):
            raise AsymbotError(
                f"the log is too short: in its {duration:.3g} s no joint goes back and forth (reversals of "
                f"direction: {told}; {need}): {REMEDY}"
            )
        names = _listed([JOINTS[j] for j in short])
        raise AsymbotError(
            f"{names} {'does' if len(short) == 1 else 'do'} not go back and forth in the log's {duration:.3g} s "
            f"(reversals of direction: {told}; {need}): {REMEDY}"
        )
    return tuple(idx)


def check_length(n: int, fs: float, cutoff: float, edge: int, decimate: int, nb: int, model: str) -> None:
    """Refuse a log with too few samples for the filters' edges (``edge`` samples each end)
    and ``nb`` base parameters after decimation by ``decimate``."""
    need = 2 * edge + decimate * nb
    if n < need:
        raise AsymbotError(
            f"the log is too short for the filters: {n / fs:.3g} s ({n} samples at {fs:.4g} Hz); with the "
            f"derivative filter at {cutoff:.3g} Hz their edges take {edge / fs:.3g} s at each end, and the {nb} base "
            f"parameters of the {model} model need {nb} samples after decimation by {decimate}: at least "
            f"{need / fs:.3g} s ({need} samples): {REMEDY}"
        )


def check_equations(equations: int, nb: int, duration: float) -> None:
    """Refuse a fit with fewer than two equations per base parameter (after the edges, the
    decimation and the rows near a joint's standstill)."""
    if equations < 2 * nb:
        raise AsymbotError(
            f"the log is too short: of its {duration:.3g} s, {equations} equations remain for the {nb} base "
            f"parameters once the filters' edges and the samples near each joint's standstill are left out "
            f"(at least {2 * nb} needed): {REMEDY}"
        )


def _weak_groups(w: np.ndarray, limit: float) -> tuple[float, list[list[int]]]:
    """Condition number of ``w`` with unit-norm columns, and the groups of columns its
    directions weaker than 1/limit are made of (overlapping groups merged; a column that is
    zero, or alone in a weak direction, is a group of one)."""
    norms = np.linalg.norm(w, axis=0)
    zero = norms <= 1e-300
    groups = [[int(j)] for j in np.flatnonzero(zero)]
    cols = np.flatnonzero(~zero)
    if cols.size == 0:
        return math.inf, groups
    _, s, vt = np.linalg.svd(w[:, cols] / norms[cols], full_matrices=False)
    cond = math.inf if zero.any() or s[-1] <= 0 else float(s[0] / s[-1])
    for v in vt[s * limit < s[0]]:
        # a base parameter is in a weak direction if it carries a sizeable share of it
        members = {int(cols[k]) for k in np.flatnonzero(np.abs(v) > 0.2)}
        for g in [g for g in groups if members & set(g)]:
            members |= set(g)
            groups.remove(g)
        groups.append(sorted(members))
    return cond, sorted(groups)


def check_conditioning(w: np.ndarray, names: Sequence[str], limit: float, still: Sequence[int], model: str) -> float:
    """The condition number of the weighted base regressor ``w`` with unit-norm columns;
    above ``limit``, refuse in words: which base parameters the data cannot tell apart, which
    they do not excite at all."""
    cond, groups = _weak_groups(w, limit)
    if cond <= limit:
        return cond
    alone = [names[g[0]] for g in groups if len(g) == 1]
    together = [_listed([names[j] for j in g]) for g in groups if len(g) > 1]
    parts = [f"cannot tell {'; nor '.join(together)} apart (along its motion they act on the torques only "
             "together)"] if together else []
    parts += [f"does not excite {_listed(alone)}"] if alone else []
    because = (f": {_listed([JOINTS[j] for j in still])} {'stands' if len(still) == 1 else 'stand'} still"
               if still else "")
    size = ("the base regressor is singular" if math.isinf(cond) else
            f"the base regressor's condition number is {cond:.3g} with unit-norm columns, above the limit "
            f"{limit:.3g}: cond_limit, --cond-limit on the command line")
    raise AsymbotError(f"the log {' and '.join(parts)} in the {model} model{because} ({size}): {REMEDY}")


@dataclass(frozen=True)
class ActiveBound:
    """A standard parameter that the physical bounds hold at 0: ``parameter``, in base
    parameter ``base``; ``unbounded`` its value in the fit without bounds, and ``z`` that value
    in units of its σ there."""

    parameter: str
    base: str
    unbounded: float
    z: float

    def note(self) -> str:
        """One line: where the bound is, what the data say, what it means."""
        unit = FIELD_DOCS[self.parameter][0]
        within = f" (in {self.base})" if self.base != self.parameter else ""
        suspect = ("so the model (friction law, geometry, the prior's values of what the data cannot identify) or "
                   "the log (units, signs, timing of q and tau) is suspect")
        if abs(self.z) <= SUSPECT_Z:
            meaning = "within the noise of 0: the robot has little of it, or the log excites it little"
        elif self.z < 0:
            meaning = f"the data push it well below zero, {suspect}"
        else:
            meaning = f"well above zero without bounds, it is held at 0 by the other bounds that hold, {suspect}"
        return (f"{self.parameter}{within} is held at its bound 0 (the fit without bounds gives "
                f"{self.unbounded:.3g} {unit}, {self.z:+.2f} σ): {meaning}")
