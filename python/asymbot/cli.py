"""The ``asymbot`` command line. Each subcommand lives in its own module, which provides
``register(subparsers)``; the parser it adds sets ``func`` to a callable taking the parsed
arguments and returning an exit code.

Every failure ends in one line on stderr, ``asymbot COMMAND: error: ...``, never a traceback
(set ``ASYMBOT_TRACEBACK=1`` to see one). Exit status: 0 success; 1 a check failed (a limit
exceeded, a validation out of tolerance) or a file could not be read or written; 2 bad input
(an option, a file's content, a missing optional extra); 70 an internal error (a bug: please
report it); 130 interrupted; 141 the reader of the output went away (``| head``), quietly."""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys

#: subcommand modules, imported lazily so that ``asymbot --help`` stays fast
SUBCOMMANDS = (
    "asymbot.commands.torques",
    "asymbot.commands.validate",
    "asymbot.commands.reproduce",
    "asymbot.commands.control",
    "asymbot.commands.params",
    "asymbot.commands.export",
    "asymbot.commands.animate",
    "asymbot.commands.plan",
    "asymbot.commands.min_effort",
    "asymbot.commands.design",
    "asymbot.commands.excite",
    "asymbot.commands.identify",
    "asymbot.commands.mpc",
)

#: The optional extras of pyproject.toml (``pip install 'asymbot[EXTRA]'``) and the modules
#: each brings that a command imports.
EXTRAS = {
    "validate": ("pinocchio", "yaml"),
    "mujoco": ("mujoco",),
    "animate": ("jupyter_threejs_sage",),
    "optimize": ("scipy",),
    "design": ("pandas", "tqdm", "cmaes", "pyarrow"),
    "dask": ("pandas", "tqdm", "cmaes", "pyarrow", "dask", "distributed"),
    "identify": ("scipy",),
}
#: The extra of a command whose optional module is in several extras (else the first).
COMMAND_EXTRAS = {"min-effort": "optimize", "identify": "identify", "excite": "identify"}
#: Set to show the traceback of an unexpected error.
TRACEBACK_VARIABLE = "ASYMBOT_TRACEBACK"


def build_parser() -> argparse.ArgumentParser:
    from .commands import Parser

    parser = Parser(
        prog="asymbot",
        description="Kinematics and inverse dynamics of the 2RSS+PPaP asymmetric parallel robot.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMANDS:
        importlib.import_module(name).register(sub)
    return parser


def missing_extra(command: str, exc: BaseException) -> tuple[str, str] | None:
    """(module, extra) when ``exc``, or an exception it was raised from, is the missing
    module of an optional extra (:data:`EXTRAS`) of ``command``."""
    seen: set[int] = set()
    cur: BaseException | None = exc
    while cur is not None and id(cur) not in seen:
        seen.add(id(cur))
        if isinstance(cur, ModuleNotFoundError) and cur.name:
            module = cur.name.partition(".")[0]
            extras = [COMMAND_EXTRAS[command]] if command in COMMAND_EXTRAS else []
            for extra in extras + list(EXTRAS):
                if module in EXTRAS[extra]:
                    return module, extra
        cur = cur.__cause__ or cur.__context__
    return None


def _one_line(text: str) -> str:
    return "; ".join(line.strip() for line in text.splitlines() if line.strip())


def _failure(command: str, exc: Exception) -> tuple[int, str]:
    """The exit status and the line of a command's failure."""
    from .commands import CommandError

    missing = missing_extra(command, exc)
    if missing is not None:
        return 2, f"error: {missing[0]} is not installed: pip install 'asymbot[{missing[1]}]'"
    if isinstance(exc, CommandError):
        return exc.code, f"error: {exc}"
    if isinstance(exc, (ValueError, ImportError)):  # every asymbot error is a ValueError
        return 2, f"error: {exc}"
    if isinstance(exc, OSError):
        return 1, f"error: {exc.filename}: {exc.strerror}" if exc.filename else f"error: {exc}"
    return 70, (f"internal error: {type(exc).__name__}: {exc} (a bug in asymbot: please report it; "
                f"{TRACEBACK_VARIABLE}=1 shows the traceback)")


def _closed_pipe() -> int:
    """The reader of the output went away (``asymbot torques --out - | head``): end quietly,
    with the status of a program that SIGPIPE ended, and nothing left to flush."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout is not a file (captured)
        pass
    return 128 + int(getattr(signal, "SIGPIPE", 13))


def main(argv: list[str] | None = None) -> int:
    command, prog = "", "asymbot"
    try:
        args = build_parser().parse_args(argv)
        command, prog = args.command, f"asymbot {args.command}"
        return int(args.func(args) or 0)
    except BrokenPipeError:
        return _closed_pipe()
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if os.environ.get(TRACEBACK_VARIABLE):
            raise
        code, line = _failure(command, exc)
        print(_one_line(f"{prog}: {line}"), file=sys.stderr)
        return code


if __name__ == "__main__":
    sys.exit(main())
