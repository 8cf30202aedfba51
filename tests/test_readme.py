"""The Python example of README.md runs as written."""

from __future__ import annotations

import pathlib
import re

import numpy as np

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs() -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)
    assert blocks, "README.md has no python example"
    scope: dict = {}
    for code in blocks:
        exec(compile(code, str(README), "exec"), scope)  # noqa: S102 - our own README
    np.testing.assert_allclose(scope["tau"], scope["tau_ref"], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(scope["qdd_back"], scope["qdd"], atol=1e-9)
    np.testing.assert_allclose(scope["q_back"], scope["q"], atol=1e-12)
    # the time-optimal Adept cycle and its numbers as the text gives them
    assert round(scope["best"].duration, 4) == 0.4231 and round(60 / scope["best"].duration, 1) == 141.8
    assert round(scope["smooth"].duration, 4) == 0.4429 and round(100 * scope["smooth"].gap, 1) == 4.7
    # the minimum-effort move: the saving the text gives, within the limits
    least = scope["least"]
    assert round(100 * least.saved, 1) == 27.2 and (least.move.peak <= np.array([6.0, 2.5, 2.5]) * (1 + 1e-6)).all()
    # the elbow branches are floats (the NaN rows of errors="mask" need them), and shown so
    assert scope["signs"].dtype == np.float64 and scope["signs"].tolist() == [-1.0, -1.0, 1.0]
    shown = re.search(r"signs = mech\.branches\(q_in\) +# (\[[^\]]*\])", README.read_text(encoding="utf-8"))
    assert shown is not None and shown.group(1) == "[-1., -1., 1.]"
