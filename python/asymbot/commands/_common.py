"""Pieces shared by the subcommands."""

from __future__ import annotations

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
