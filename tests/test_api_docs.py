"""Signatures, help and the API reference: every public callable of asymbot_rs has its real
``__text_signature__``, ``help(asymbot.Mechanism)`` shows the signature and what
singular_tol means, and docs/api.py builds the reference (pdoc, warnings as errors) with the
pages of docs/ reachable from it."""

from __future__ import annotations

import html
import inspect
import pathlib
import pydoc
import re
import subprocess
import sys

import pytest

import asymbot
import asymbot_rs

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _public_callables():
    for name in asymbot_rs.__all__:
        obj = getattr(asymbot_rs, name)
        if isinstance(obj, type) and issubclass(obj, BaseException):
            continue
        if isinstance(obj, type):
            yield name, obj
            for attr, member in vars(obj).items():
                member = getattr(member, "__func__", member)  # a staticmethod's function
                if not attr.startswith("_") and callable(member):
                    yield f"{name}.{attr}", member
        elif callable(obj):
            yield name, obj


@pytest.mark.parametrize(("name", "obj"), list(_public_callables()), ids=lambda v: v if isinstance(v, str) else "")
def test_every_public_callable_has_its_real_signature(name: str, obj) -> None:
    sig = obj.__text_signature__
    assert sig and "*args" not in sig and "**kwargs" not in sig, (name, sig)
    params = inspect.signature(obj).parameters
    assert "args" not in params and "kwargs" not in params, (name, params)
    assert obj.__doc__ and len(obj.__doc__) > 20, name


def test_the_signatures_users_reach_for() -> None:
    assert asymbot_rs.Mechanism.__text_signature__ == "(params=None, singular_tol=1e-06)"
    assert str(inspect.signature(asymbot_rs.Mechanism.inverse_kinematics)) == (
        "(self, /, x, *, branch='out', assembly='working', errors='raise', out=None)")
    assert str(inspect.signature(asymbot_rs.ComputedTorque)) == "(mechanism, model=None, kp=None, kd=None)"


def test_help_of_the_python_mechanism_shows_the_signature_and_singular_tol() -> None:
    text = pydoc.render_doc(asymbot.Mechanism, renderer=pydoc.plaintext)
    assert "Mechanism(params: 'Params | Mapping[str, Any] | None' = None, singular_tol: 'float' = 1e-06)" in text
    assert "singular_tol`` is the singularity\n |  threshold" in text and "SingularityError" in text
    assert str(inspect.signature(asymbot.Mechanism)).startswith("(params: 'Params | Mapping[str, Any] | None' = None")


def test_the_api_reference_builds_without_warnings_and_reaches_the_docs_pages(tmp_path) -> None:
    pytest.importorskip("pdoc")
    out = tmp_path / "api"
    run = subprocess.run([sys.executable, "-W", "error", str(ROOT / "docs" / "api.py"), str(out)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    pages = sorted(p.stem for p in (ROOT / "docs").glob("*.md"))
    assert pages and all((out / "docs" / f"{p}.html").is_file() for p in pages)
    index = (out / "index.html").read_text(encoding="utf-8")
    layers = ("asymbot.motion.trajectories", "asymbot.motion.trajectory_csv", "asymbot.robot.params")
    for module in ("asymbot", *layers, "asymbot_rs", *(f"docs.{p}" for p in pages)):
        assert f">{module}<" in index, module
    home = (out / "asymbot.html").read_text(encoding="utf-8")
    assert all(f'href="docs/{p}.html"' in home for p in pages)  # the package page links every page
    assert 'href="../docs/conventions.html"' in (out / "asymbot" / "reference.html").read_text(encoding="utf-8")
    core = html.unescape(re.sub(r"<[^>]+>", "", (out / "asymbot_rs.html").read_text(encoding="utf-8")))
    # pdoc breaks a long signature into lines
    assert "inverse_kinematics(self,/,x,*,branch='out',assembly='working',errors='raise',out=None)" in re.sub(
        r"\s", "", core)
