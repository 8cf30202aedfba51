"""Type aliases shared by the package."""

from __future__ import annotations

from typing import Literal, cast, get_args

import asymbot_rs

#: A mass model: "lumped" (point masses at the bar midpoints, eq. 3–6) or "distributed" (the
#: same plus the bars' rotational inertias, section 3.2).
Model = Literal["lumped", "distributed"]

#: Both mass models, as the compiled core names them (the one home of the names).
MODELS = cast(tuple[Model, Model], tuple(asymbot_rs.MODELS))
if MODELS != get_args(Model):  # the type above must follow the core
    raise ImportError(f"asymbot.types.Model {get_args(Model)} does not match the core's models {MODELS}")


#: The three actuator efforts: (symbol, SI unit), τ1 a force, τ2 and τ3 torques.
TAU_LABELS = (("τ1", "N"), ("τ2", "N·m"), ("τ3", "N·m"))


def check_model(model: object) -> Model:
    """``model`` itself if it names a mass model, else ``ValueError``."""
    if not isinstance(model, str) or model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    return cast(Model, model)
