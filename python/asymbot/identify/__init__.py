"""Identification of a real robot's masses, inertias and friction from measured motion and
torque.

* :func:`regressor` — Y(q, q̇, q̈) with τ = Y·π, π the 16 standard parameters
  (:data:`PARAMETERS`), from the compiled core, for either model.
* :func:`base_parameters` — the identifiable combinations β = C·π (:class:`Base`), computed
  numerically and checked against the regrouping rules of ``docs/identification.md``.
* :func:`fit` — IDIM-LS: filtered derivatives, the parallel filter and decimation, ordinary
  or weighted least squares for the standard parameters π within the physical bounds (every
  mass, inertia and friction coefficient ≥ 0; what the data cannot identify held at the
  prior), reported as base parameters (:class:`Identification`: β̂ ± σ, π̂, the bounds that
  hold as :class:`ActiveBound` with a note each, condition number, residuals, ``params()``,
  ``predict``). A log that cannot identify the robot (nothing moves, an actuator stands
  still, too short, base parameters it cannot tell apart) is refused naming the cause.
* :func:`excitation` — a periodic finite-Fourier-series trajectory at rest at both ends,
  optimised for the condition number of the base regressor under the singularity margins and
  the joint limits (:class:`Excitation`).

Needs scipy (``pip install 'asymbot[identify]'``).
"""

try:
    import scipy  # noqa: F401
except ImportError as exc:  # pragma: no cover - scipy is in the test extra
    raise ImportError("asymbot.identify needs scipy: pip install 'asymbot[identify]'") from exc

from ._base import PARAMETERS, Base, base_parameters, regressor
from ._estimate import COND_LIMIT, Identification, fit
from ._excitation import HOME, Excitation, ExcitationLimits, excitation
from ._files import read_log, write_params, write_report
from ._verdict import ActiveBound

__all__ = [
    "COND_LIMIT",
    "HOME",
    "PARAMETERS",
    "ActiveBound",
    "Base",
    "Excitation",
    "ExcitationLimits",
    "Identification",
    "base_parameters",
    "excitation",
    "fit",
    "read_log",
    "regressor",
    "write_params",
    "write_report",
]
