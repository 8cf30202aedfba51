"""Pieces shared by the subcommands."""

from __future__ import annotations

import argparse

from ..errors import ParameterError
from ..params import Params


def load_params(path: str | None) -> Params | None:
    """``Params.from_toml(path)``, or ``None`` (Table 1) without a path. A file that cannot be
    read raises ``ParameterError`` (a ``ValueError``: the command line reports it, exit code 2)."""
    if not path:
        return None
    import tomllib

    try:
        return Params.from_toml(path)
    except OSError as exc:
        raise ParameterError(f"cannot read parameter file {path}: {exc.strerror or exc}") from exc
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError(f"parameter file {path} is not valid TOML: {exc}") from exc


def triple(text: str) -> tuple[float, float, float]:
    """``V1,V2,V3``, or one value for all three, as three floats (an option's ``type``)."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected one number or three separated by commas, got {text!r}") from None
    if len(values) == 1:
        values *= 3
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected one number or three separated by commas, got {text!r}")
    return (values[0], values[1], values[2])
