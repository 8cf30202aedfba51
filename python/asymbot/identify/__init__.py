"""Identification of a real robot's masses, inertias and friction from measured motion and
torque.

* :func:`regressor` — Y(q, q̇, q̈) with τ = Y·π, π the 16 standard parameters
  (:data:`PARAMETERS`), from the compiled core, for either model.
* :func:`base_parameters` — the identifiable combinations β = C·π (:class:`Base`), computed
  numerically and checked against the regrouping rules of ``docs/identification.md``.
* :func:`fit` — IDIM-LS: filtered derivatives, the parallel filter and decimation, ordinary,
  weighted and physically bounded least squares (:class:`Identification`: β̂ ± σ, condition
  number, residuals, ``params(prior=...)``, ``predict``).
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

__all__ = [
    "COND_LIMIT",
    "HOME",
    "PARAMETERS",
    "Base",
    "Excitation",
    "ExcitationLimits",
    "Identification",
    "base_parameters",
    "excitation",
    "fit",
    "regressor",
]
