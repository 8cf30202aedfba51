"""Mechanism parameters (Table 1 of the paper, SI units).

Lengths in m, masses in kg, moments of inertia in kg·m², g in m/s² (along +x3, which points
down). ``Params`` is immutable and validated at construction, by the compiled core's rules
(``asymbot_rs.complete_params``: one home for them); ``replace`` returns a new one.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import asymbot_rs

from .errors import ParameterError

#: Fields that are lengths (must be finite and > 0).
LENGTHS = ("L", "l", "a1", "a2", "a4", "a5", "a6")
#: Fields that are bar or body masses (finite and >= 0: a massless bar is physical).
MASSES = ("m1", "m2", "m3", "m4", "m5", "m6")
#: Actuator friction (zero by default): viscous fv1..fv3 [N·s/m, N·m·s/rad], Coulomb
#: fc1..fc3 [N, N·m], and v_eps [m/s, rad/s], the velocity scale of the smooth Coulomb law
#: fc·tanh(q̇/v_eps) (0: the exact fc·sign(q̇)). All finite and >= 0.
FRICTION = ("fv1", "fv2", "fv3", "fc1", "fc2", "fc3", "v_eps")
#: Rotational inertias of the distributed model (finite and >= 0); ``None`` means a uniform
#: slender rod: I_AC = m1·a1²/12, I_CE = m2·a2²/12, I_par = m5·a5²/12.
INERTIAS = ("I_AC", "I_CE", "I_par")
#: The standard inertial parameter vector π, in its order (see :meth:`Params.pi`): τ is
#: linear in it. Gravity and the geometry are known, not part of π.
PI_NAMES: tuple[str, ...] = tuple(asymbot_rs.PI_NAMES)

#: Unit and meaning of every field, as the parameter files (:meth:`Params.to_toml`) state them.
FIELD_DOCS: dict[str, tuple[str, str]] = {
    "L": ("m", "half distance between the base revolute joints A and B"),
    "l": ("m", "half distance between the platform spherical joints E and F"),
    "a1": ("m", "proximal bars AC and BD"),
    "a2": ("m", "distal bars CE and DF"),
    "a4": ("m", "Table 1 length a4 (enters no equation)"),
    "a5": ("m", "parallelogram bars"),
    "a6": ("m", "Table 1 length a6 (enters no equation)"),
    "m1": ("kg", "each proximal bar"),
    "m2": ("kg", "each distal bar"),
    "m3": ("kg", "platform"),
    "m4": ("kg", "first slider H of the central limb"),
    "m5": ("kg", "all the parallelogram bars together"),
    "m6": ("kg", "body I of the central limb"),
    "M": ("kg", "load on the platform"),
    "g": ("m/s^2", "gravity along +x3 (x3 points down)"),
    "I_AC": ("kg m^2", "each proximal bar about its centre, axis parallel to x1"),
    "I_CE": ("kg m^2", "each distal bar about its centre, transverse"),
    "I_par": ("kg m^2", "the parallelogram bars about their centres, axis parallel to x1, summed"),
    "fv1": ("N s/m", "viscous friction of actuator 1"),
    "fv2": ("N m s/rad", "viscous friction of actuator 2"),
    "fv3": ("N m s/rad", "viscous friction of actuator 3"),
    "fc1": ("N", "Coulomb friction of actuator 1"),
    "fc2": ("N m", "Coulomb friction of actuator 2"),
    "fc3": ("N m", "Coulomb friction of actuator 3"),
    "v_eps": ("m/s or rad/s", "velocity scale of the smooth Coulomb law fc tanh(qd/v_eps); 0: fc sign(qd)"),
}

#: The sections of a parameter file: (title, fields).
_TOML_SECTIONS = (
    ("geometry", LENGTHS),
    ("masses (a massless bar is allowed)", (*MASSES, "M")),
    ("gravity", ("g",)),
    ("rotational inertias, distributed model only", INERTIAS),
    ("actuator friction, added to both models", FRICTION),
)


@dataclass(frozen=True)
class Params:
    """Geometry, masses and inertias of the 2RSS+PPaP mechanism, in SI units.

    Fields follow the paper: ``L`` half distance between the base revolute joints A and B,
    ``l`` half distance between the platform spherical joints E and F, ``a1`` proximal bars AC
    and BD, ``a2`` distal bars CE and DF, ``a5`` parallelogram bars; ``a4`` and ``a6`` are in
    Table 1 but in no equation. ``m1`` each proximal bar, ``m2`` each distal bar, ``m3`` the
    platform, ``m4`` the first slider H, ``m5`` the *total* mass of the parallelogram bars,
    ``m6`` the body I, ``M`` the load (may be 0). ``g`` gravity along +x3 (down).

    ``I_AC`` (each proximal bar, about its centre, axis ∥ x1), ``I_CE`` (transverse moment of
    each distal bar about its centre; the moment about the bar's own axis never enters since
    the bar does not spin about it) and ``I_par`` (sum over the parallelogram bars, about their
    centres, axis ∥ x1) enter only the distributed model. Left as ``None`` they default to
    uniform slender rods and follow their bar's mass and length through ``replace``.

    ``fv1..fv3``, ``fc1..fc3``, ``v_eps``: actuator friction τ_f = fv·q̇ + fc·sign(q̇) (or
    fc·tanh(q̇/v_eps) when v_eps > 0), added to both models; zero by default (the paper has
    none).
    """

    L: float = 0.2
    l: float = 0.1  # noqa: E741 - the paper's name
    a1: float = 0.2
    a2: float = 0.3
    a4: float = 0.1
    a5: float = 0.25
    a6: float = 0.1
    m1: float = 0.2
    m2: float = 0.3
    m3: float = 0.45
    m4: float = 0.1
    m5: float = 0.5
    m6: float = 0.1
    M: float = 0.0
    g: float = 9.81
    I_AC: float = None  # type: ignore[assignment]  # resolved in __post_init__
    I_CE: float = None  # type: ignore[assignment]
    I_par: float = None  # type: ignore[assignment]
    fv1: float = 0.0
    fv2: float = 0.0
    fv3: float = 0.0
    fc1: float = 0.0
    fc2: float = 0.0
    fc3: float = 0.0
    v_eps: float = 0.0
    # the inertias that follow their bars (given as None); part of equality, since two
    # Params that differ here behave differently under replace()
    _defaulted: frozenset = field(default=frozenset(), repr=False)

    def __post_init__(self) -> None:
        defaulted = set(self._defaulted)
        given: dict[str, Any] = {}
        for f in self.field_names():
            v = getattr(self, f)
            if v is None and f in INERTIAS:
                defaulted.add(f)  # a slender rod that follows its bar
                continue
            given[f] = v
        for f, v in asymbot_rs.complete_params(given).items():
            object.__setattr__(self, f, v)
        object.__setattr__(self, "_defaulted", frozenset(defaulted))

    @classmethod
    def paper(cls) -> Params:
        """Table 1 of the paper in SI units, slender-rod inertias."""
        return cls()

    @staticmethod
    def field_names() -> tuple[str, ...]:
        """Names of all public fields, in order."""
        return tuple(f.name for f in dataclasses.fields(Params) if not f.name.startswith("_"))

    def replace(self, **changes: float) -> Params:
        """A new ``Params`` with ``changes`` applied; defaulted inertias are recomputed."""
        unknown = set(changes) - set(self.field_names())
        if unknown:
            raise ParameterError(f"unknown parameter(s): {', '.join(sorted(unknown))}")
        values: dict[str, Any] = self.as_dict()
        for name in self._defaulted:
            values[name] = None
        values.update(changes)
        return Params(**values)

    def as_dict(self) -> dict[str, float]:
        """All public fields as a plain dict of values (inertias resolved), e.g. for JSON. To
        rebuild this ``Params`` use :meth:`to_dict`."""
        return {f: getattr(self, f) for f in self.field_names()}

    def to_dict(self) -> dict[str, float | None]:
        """Every field, with the inertias that follow their bars as ``None``, as the
        constructor takes them: ``Params(**p.to_dict()) == p`` and
        ``Params.from_mapping(p.to_dict())`` keeps them following their bars' masses and
        lengths through :meth:`replace` (:meth:`as_dict` fixes them at their values)."""
        return {f: None if f in self._defaulted else getattr(self, f) for f in self.field_names()}

    def to_toml(self, path: str | os.PathLike[str] | None = None, *, notes: Mapping[str, str] | None = None) -> str:
        """This ``Params`` as a commented TOML file (every field with its unit; SI units),
        written to ``path`` when given, and returned. The inertias that follow their bars are
        commented out, with their current value: :meth:`from_toml` reads the file back equal
        to this ``Params``, and uncommenting one fixes it. ``notes``: a comment line to put
        above a field (field -> text)."""
        notes = dict(notes or {})
        unknown = set(notes) - set(self.field_names())
        if unknown:
            raise ParameterError(f"notes for unknown field(s) {sorted(unknown)}")
        width = max(len(f) for f in self.field_names())
        lines = [
            "# asymbot parameters: SI units; x3 points down, gravity along +x3 (docs/conventions.md).",
            "# Edit and pass back with --params FILE.toml; a field left out takes its Table 1 value.",
        ]
        for title, names in _TOML_SECTIONS:
            lines += ["", f"# {title}"]
            if names == INERTIAS:
                lines.append("# commented out: a uniform slender rod m a^2 / 12 that follows its bar's mass and length")
            for f in names:
                unit, doc = FIELD_DOCS[f]
                if f in notes:
                    lines.append(f"# {notes[f]}")
                prefix = "# " if f in self._defaulted else ""
                lines.append(f"{prefix}{f:<{width}} = {getattr(self, f)!r}  # {unit}: {doc}")
        text = "\n".join(lines) + "\n"
        if path is not None:
            with open(path, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
        return text

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> Params:
        """Table 1 with the given fields changed; unknown keys raise ``ParameterError``."""
        return cls.paper().replace(**dict(values))

    @classmethod
    def coerce(cls, params: Params | Mapping[str, Any] | None) -> Params:
        """``params`` itself, Table 1 for ``None``, or :meth:`from_mapping` of a mapping."""
        if params is None:
            return cls.paper()
        if isinstance(params, Params):
            return params
        if isinstance(params, Mapping):
            return cls.from_mapping(params)
        kind = type(params).__name__
        raise ParameterError(f"params must be an asymbot.Params or a mapping of its fields, got {kind}")

    def pi(self) -> np.ndarray:
        """The standard inertial parameter vector π (16,), in the order of :data:`PI_NAMES`:
        m1..m6, M, I_AC, I_CE, I_par, fv1..fv3, fc1..fc3."""
        return np.array([getattr(self, n) for n in PI_NAMES])

    def with_pi(self, pi: Any) -> Params:
        """The same geometry, g and v_eps with the inertial parameters ``pi`` (16 values in
        the order of :data:`PI_NAMES`); the inertias are then explicit, no longer rods."""
        a = np.asarray(pi, dtype=float)
        if a.shape != (len(PI_NAMES),):
            raise ParameterError(f"pi must have {len(PI_NAMES)} values ({', '.join(PI_NAMES)}), got shape {a.shape}")
        return self.replace(**{n: float(v) for n, v in zip(PI_NAMES, a)})

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Params:
        """Read fields (SI units) from a TOML file, top-level keys or a ``[params]`` table
        (such as :meth:`to_toml` writes); missing fields take their Table 1 values, missing
        inertias follow their bars."""
        import tomllib

        with open(path, "rb") as fh:
            data = tomllib.load(fh)
        if set(data) == {"params"} and isinstance(data["params"], dict):
            data = data["params"]
        return cls.from_mapping(data)

