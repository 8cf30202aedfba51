"""Write tests/data/adept_cycle.json: the Adept cycle of README.md sampled for the planner, for
the Rust tests and the benchmark (which cannot build paths, a Python job).

Run from the repository root:  PYTHONPATH=python python tests/data/make_adept_cycle.py

The cycle from (-0.1525, 0, 0.32) m along x1 (25 mm up, 305 mm across, corners of 10 mm
radius), on the 1000-point grid of asymbot.paths.Path.grid: s, x, x', x'' and the points per
stroke, with the limits of README.md. Floats are written with repr precision;
tests/test_plan.py checks that the file is what this script writes.
"""

from __future__ import annotations

import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

from asymbot import paths  # noqa: E402

OUT = pathlib.Path(__file__).with_name("adept_cycle.json")
AT, AXIS, RADIUS, GRID = (-0.1525, 0.0, 0.32), "x1", 0.01, 1000
TAU_MAX = (60.0, 15.0, 15.0)


def fixture() -> dict:
    g = paths.adept_cycle(AT, AXIS, radius=RADIUS).grid(GRID)
    return {
        "note": f"Adept cycle from {AT} m along {AXIS}, radius {RADIUS} m, {GRID} grid points",
        "tau_max": list(TAU_MAX),
        "pieces": list(g.pieces),
        "s": g.s.tolist(),
        "x": g.x.ravel().tolist(),
        "xp": g.xp.ravel().tolist(),
        "xpp": g.xpp.ravel().tolist(),
    }


def text() -> str:
    return json.dumps(fixture()) + "\n"


if __name__ == "__main__":
    OUT.write_text(text(), encoding="utf-8")
    print(f"wrote {OUT}")
