"""Argument handling and error reporting of the reference, and its thresholds."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any, ParamSpec, TypeVar

import numpy as np

from ..robot.errors import AsymbotError
from ..robot.params import Params
from ..robot.types import MODELS as CORE_MODELS
from ..robot.types import check_model

#: |det Jx| / a2² below which a configuration counts as singular (same default as the core).
DET_TOL = 1e-6
#: sin θ_H = s / a5 below which the parallelogram counts as singular (flat).
PAR_TOL = 1e-6
#: FK refuses circle centres closer than this times a2 (the Rust core's COINCIDENT_TOL)
COINCIDENT_TOL = 1e-9
#: The two mass models (the names are the core's; the mathematics here is independent).
MODELS = CORE_MODELS
#: Home pose q = (0 m, π/4 rad, π/4 rad).
HOME_Q = (0.0, math.pi / 4.0, math.pi / 4.0)

E3 = np.array([0.0, 0.0, 1.0])


# --------------------------------------------------------------------------------------------
# argument handling and error reporting
# --------------------------------------------------------------------------------------------


def check_params(p: Any) -> Params:
    if not isinstance(p, Params):
        raise TypeError(f"p must be an asymbot.Params, got {type(p).__name__}")
    return p


def states(name: str, v: Any, like: tuple[int, ...] | None = None) -> tuple[np.ndarray, bool]:
    """``v`` as a C-contiguous float64 (N, 3) array and whether it was a single (3,) vector."""
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of real numbers: {exc}") from None
    if like is not None and a.shape != like:
        raise ValueError(f"{name} must have the same shape as q, {like}, got {a.shape}")
    if a.ndim == 1 and a.shape[0] == 3:
        single = True
    elif a.ndim == 2 and a.shape[1] == 3:
        single = False
    else:
        raise ValueError(f"{name} must have shape (3,) or (N, 3), got {a.shape}")
    a2 = np.ascontiguousarray(a.reshape(-1, 3))
    bad = ~np.isfinite(a2).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        prefix = "" if single else f"sample {i}: "
        err = AsymbotError(f"{prefix}{name} = {a2[i].tolist()} is not finite")
        err.nonfinite_input = True  # type: ignore[attr-defined]  # see validated
        if not single:
            err.index = i
        raise err
    return a2, single


def _head(v: Any, i: int) -> Any:
    """The first i samples of a batched argument; anything else unchanged."""
    if isinstance(v, (np.ndarray, list, tuple)):
        a = np.asarray(v, dtype=float)
        if a.ndim == 2:
            return a[:i]
    return v


_P = ParamSpec("_P")
_R = TypeVar("_R")


def validated(fn: Callable[_P, _R]) -> Callable[_P, _R]:
    """Makes a public function report the first offending sample of a batch, whatever the
    check (input NaNs are found before the per-sample checks, so a batch is re-run on the
    samples before the first NaN), and refuse non-finite results (overflow from huge finite
    inputs). The wrapper has ``fn``'s signature, for type checkers and ``inspect.signature``."""

    @functools.wraps(fn)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        try:
            out = fn(*args, **kwargs)
        except AsymbotError as exc:
            i = exc.index
            if getattr(exc, "nonfinite_input", False) and i:  # an earlier sample may fail otherwise
                rerun: Callable[..., object] = wrapper  # on the samples before i (p passes unchanged)
                try:
                    rerun(*[_head(a, i) for a in args], **{k: _head(v, i) for k, v in kwargs.items()})
                except AsymbotError as earlier:
                    raise earlier from None
            raise
        parts = out if isinstance(out, tuple) else (out,)
        for part in parts:
            a = np.asarray(part)
            if a.dtype.kind == "f" and not np.isfinite(a).all():
                flat = a.reshape(a.shape[0], -1) if a.ndim >= 2 else a.reshape(1, -1)
                i = int(np.flatnonzero(~np.isfinite(flat).all(axis=1))[0]) if a.ndim >= 2 else None
                err = AsymbotError(
                    ("" if i is None else f"sample {i}: ")
                    + f"{fn.__name__}: the result is not finite: the inputs are too large for double precision"
                )
                err.index = i
                raise err
        return out

    return wrapper


def model_name(model: Any) -> str:
    return "lumped" if model is None else check_model(model)  # None: the default, as in the Rust core


class Checks:
    """Collects per-sample failure masks and raises for the first offending sample."""

    def __init__(self, single: bool) -> None:
        self.single = single
        self.items: list[tuple[np.ndarray, type, Callable[[int], str]]] = []

    def add(self, bad: np.ndarray, exc: type, message: Callable[[int], str]) -> None:
        self.items.append((np.asarray(bad, dtype=bool), exc, message))

    def raise_first(self) -> None:
        first = None
        for bad, _, _ in self.items:
            idx = np.flatnonzero(bad)
            if idx.size and (first is None or idx[0] < first):
                first = int(idx[0])
        if first is None:
            return
        for bad, exc, message in self.items:  # the first check, in order, that this sample fails
            if bad[first]:
                prefix = "" if self.single else f"sample {first}: "
                err = exc(prefix + message(first))
                if not self.single:
                    err.index = first
                raise err


def shaped(a: np.ndarray, single: bool) -> np.ndarray:
    return a[0] if single else a
