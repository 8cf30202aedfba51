"""Pieces shared by the subcommands: the parser, the option vocabulary (positions, limits,
counts), the parameter file, and the failures to read or write a file."""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
from collections.abc import Callable, Iterator

from ..robot.errors import ParameterError
from ..robot.limits import limit_triple
from ..robot.params import Params


class CommandError(Exception):
    """A failure the command line reports as its one line, with the exit status ``code``."""

    def __init__(self, message: str, code: int = 2) -> None:
        super().__init__(message)
        self.code = code


class Parser(argparse.ArgumentParser):
    """argparse's parser with the command line's conventions: an option's value may start
    with a minus (``--at -0.1525,0,0.32``, ``--start -0.05,-0.08,0.36``: no option of asymbot is
    spelled like a number), and a usage error is one line that points to ``--help``."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        # argparse takes an argument for an option unless it looks like a negative number
        # (its default: a single one, so not "-0.1525,0,0.32", nor "-inf")
        self._negative_number_matcher = re.compile(r"^-(\d|\.\d|inf)", re.IGNORECASE)

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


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


@contextlib.contextmanager
def _fails_as(what: str) -> Iterator[None]:
    """Run the block; an ``OSError`` in it ends the command with the one line
    ``{what}: {reason}`` and exit status 1. A closed pipe passes through: the command line ends
    quietly on it."""
    try:
        yield
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise CommandError(f"{what}: {exc.strerror or exc}", 1) from exc


def reading(path: str) -> contextlib.AbstractContextManager[None]:
    """The block reads ``path``: an ``OSError`` ends the command with "cannot read PATH: why"."""
    return _fails_as(f"cannot read {path}")


def writing(path: str) -> contextlib.AbstractContextManager[None]:
    """The block writes the file ``path``: an ``OSError`` ends the command with "cannot write
    PATH: why"."""
    return _fails_as(f"cannot write {path}")


@contextlib.contextmanager
def writing_to(directory: str) -> Iterator[None]:
    """The block writes into ``directory``, made first if missing: an ``OSError`` ends the
    command with "cannot write to DIRECTORY: why"."""
    with _fails_as(f"cannot write to {directory}"):
        os.makedirs(directory, exist_ok=True)
        yield


def refuse(args: argparse.Namespace, why: str, *names: str) -> None:
    """An option that does nothing is an error: raise naming the first of ``names`` (the
    options' attributes) given on the command line, ``--NAME does nothing {why}``."""
    for name in names:
        if getattr(args, name) not in (None, False):
            raise CommandError(f"--{name.replace('_', '-')} does nothing {why}")


def _numbers(text: str, expected: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None


def position(text: str) -> tuple[float, float, float]:
    """``X1,X2,X3``: a point, exactly three finite numbers (an option's ``type``)."""
    expected = "three numbers X1,X2,X3 separated by commas"
    values = _numbers(text, expected)
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected {expected} (finite, in m), got {text!r}")
    return (values[0], values[1], values[2])


def limit(text: str) -> tuple[float, float, float]:
    """``V`` for all three actuators or ``V1,V2,V3`` one per actuator, each > 0, ``inf`` for
    no limit on that actuator (an option's ``type``)."""
    expected = "one limit for all three actuators or three separated by commas"
    values = _numbers(text, expected)
    if len(values) == 1:
        values *= 3
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
    try:
        return limit_triple("tau_max", values)
    except ParameterError:
        raise argparse.ArgumentTypeError(f"a limit must be > 0 (inf for none), got {text!r}") from None


def option_text(v) -> str:
    """A vector as the options take it: ``V1,V2,V3``."""
    return ",".join(f"{x:g}" for x in v)


def positive(text: str) -> float:
    """A finite number > 0 (an option's ``type``)."""
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v > 0.0):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return v


def count(least: int, odd: bool = False) -> Callable[[str], int]:
    """The ``type`` of an option that takes a whole number >= ``least`` (odd if ``odd``)."""
    kind = f"an odd whole number >= {least}" if odd else f"a whole number >= {least}"

    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            n = least - 1
        if n < least or (odd and n % 2 == 0):
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r}")
        return n

    return parse


def read_trajectory(path: str, mech):
    """The samples of the trajectory file ``path`` (:func:`asymbot.trajectory_csv.parse`)
    and their checked joint-space trajectory for ``mech``."""
    from ..motion.trajectory_csv import parse

    with reading(path):
        samples = parse(path)
    return samples, samples.trajectory(mech)
