"""``asymbot reproduce`` and asymbot.reproduce: figures, report.md and summary.json."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import asymbot
from asymbot import cli, paper
from asymbot import reproduce as R

EXPECTED_FIGURES = [
    "fig03_singularity_maps",
    "fig04_workspace",
    "fig05_end_effector_position",
    "fig06_lumped_tau1",
    "fig07_lumped_tau2",
    "fig08_lumped_tau3",
    "fig09_distributed_tau1",
    "fig10_distributed_tau2",
    "fig11_distributed_tau3",
    "fig12_lumped_vs_distributed_tau2",
    "fig13_lumped_vs_distributed_tau3",
    "fig14_sim2_lumped_vs_distributed_tau2",
    "fig15_sim2_lumped_vs_distributed_tau3",
    "fig16_relative_difference",
]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _env() -> dict:
    root = str(Path(asymbot.__file__).resolve().parent.parent)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [root, env.get("PYTHONPATH")]))
    return env


def _has_pinocchio() -> bool:
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    """One full run through the command line, as a user would (all simulations, PNG)."""
    out = tmp_path_factory.mktemp("reproduce")
    assert cli.main(["reproduce", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    return out, summary


def test_every_figure_is_a_valid_png(full):
    import matplotlib.image as mpimg

    out, _ = full
    assert R.figure_names((1, 2)) == [f"{n}.png" for n in EXPECTED_FIGURES]
    for stem in EXPECTED_FIGURES:
        path = out / f"{stem}.png"
        assert path.is_file(), stem
        assert path.read_bytes()[:8] == PNG_MAGIC, stem
        img = mpimg.imread(path)
        assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 300, stem
        assert np.ptp(img[..., :3]) > 0.5, f"{stem} looks blank"


def test_animation_of_simulation_2(full):
    from PIL import Image

    out, _ = full
    with Image.open(out / "anim_sim2.gif") as im:
        assert im.format == "GIF" and im.n_frames == 26  # 1 s at 25 frames per second


def test_summary_matches_paper(full):
    _, s = full
    for n in (1, 2):
        ref = paper.PAPER_REPORTS[f"sim{n}"]
        assert round(s[f"sim{n}"]["peak_speed"], 1) == ref["peak_speed"]
        assert round(s[f"sim{n}"]["peak_accel"], 1) == ref["peak_accel"]
        r = s[f"sim{n}"]["lumped_vs_distributed_max_rel"]
        assert len(r) == 3 and all(0 < v < 0.07 for v in r)
    assert max(s["sim1"]["lumped_vs_distributed_max_rel"]) < 0.05  # the paper's bound holds for sim 1


def test_summary_numbers_are_recomputable(full):
    """summary.json's definitions: peaks of the Euclidean norms over the whole interval, r_i on
    [0.1 s, end] relative to max |τ_i,distributed| there."""
    _, s = full
    for n in (1, 2):
        sim = paper.simulation(n)
        assert s[f"sim{n}"]["peak_speed"] == pytest.approx(np.linalg.norm(sim.xd, axis=1).max(), rel=1e-12)
        assert s[f"sim{n}"]["peak_accel"] == pytest.approx(np.linalg.norm(sim.xdd, axis=1).max(), rel=1e-12)
        sel = sim.t >= 0.1 - 1e-12
        d = np.abs(sim.tau_lumped[sel] - sim.tau_distributed[sel]).max(axis=0)
        np.testing.assert_allclose(s[f"sim{n}"]["lumped_vs_distributed_max_rel"],
                                   d / np.abs(sim.tau_distributed[sel]).max(axis=0), rtol=1e-12)


def test_summary_extras(full):
    _, s = full
    ws = s["workspace"]
    assert ws["volume_m3"] == pytest.approx(0.0873, rel=0.01)
    assert ws["volume_q_integral_m3"] == pytest.approx(ws["volume_m3"], rel=0.01)
    t = s["timing"]
    assert t["lumped_s_per_sample"] > 0 and t["distributed_s_per_sample"] > 0
    assert t["machine"]["cores"] >= 1 and t["machine"]["cpu"]
    assert t["engine"] in ("rust", "numpy reference")
    d = s["det_jx"]
    assert d["tangent_threshold_a1_at_x1_0"] == pytest.approx(d["predicted_threshold_a1"], abs=1e-6)
    assert d["tangent_in_workspace"]["x1=0.1"] is True
    assert s["params"]["a1"] == 0.2 and s["runtime_s"] > 0


@pytest.mark.skipif(not _has_pinocchio(), reason="Pinocchio not installed")
def test_pinocchio_agreement(full):
    _, s = full
    for n in (1, 2):
        agr = s[f"sim{n}"]["pinocchio_max_rel"]
        for model in ("lumped", "distributed"):
            assert max(agr[model]) < 1e-9, (n, model, agr[model])
    assert s["pinocchio"].startswith("pinocchio")


def test_report_tables_and_links(full):
    out, s = full
    text = (out / "report.md").read_text(encoding="utf-8")
    for heading in ("End-effector peaks", "Lumped vs distributed", "multibody model", "Cost per sample",
                    "Workspace", "det Jx = 0"):
        assert heading in text
    assert "| 1 | peak speed" in text and "| 0.6 | 0.6 |" in text and "| 97.5 | 97.5 |" in text
    assert "6.2 µs" in text and "703 µs" in text
    assert s["timing"]["machine"]["cpu"] in text
    for stem in EXPECTED_FIGURES:
        assert f"]({stem}.png)" in text  # relative link
        assert (out / f"{stem}.png").exists()


def test_python_api_subset_and_quiet(tmp_path, capsys):
    """reproduce() for one simulation without figures returns the summary, writes both files and
    prints nothing (stderr is not a terminal here, so no progress bar)."""
    s = R.reproduce(str(tmp_path), sims=(2,), plots=False, pinocchio=False)
    assert set(["sim2", "workspace", "timing"]) <= set(s) and "sim1" not in s
    assert s["timing"]["samples_per_call"] == 1001
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.md", "summary.json"]
    assert json.loads((tmp_path / "summary.json").read_text())["sim2"]["peak_speed"] == pytest.approx(
        s["sim2"]["peak_speed"])
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""
    assert R.figure_names((2,)) == [f"{n}.png" for n in EXPECTED_FIGURES if n[:5] in
                                    ("fig03", "fig04", "fig14", "fig15", "fig16")]


def test_summarize_computes_without_writing(tmp_path, monkeypatch):
    """The computing half alone, as a design sweep calls it: nothing is written, the expensive
    pieces are switched off, and the numbers follow the parameters."""
    monkeypatch.chdir(tmp_path)
    light = dict(sims=(2,), dt=0.01, pinocchio=False, workspace=False, det_jx=False, timing=False)
    a = R.summarize(**light)
    b = R.summarize(asymbot.Params.paper().replace(M=0.5), **light)
    assert list(tmp_path.iterdir()) == []
    assert a.sims == (2,) and a.workspace is None and a.det_jx is None and a.timing is None
    assert a.pinocchio == "skipped" and a.simulations[2].pinocchio is None
    d = a.as_dict()
    assert list(d) == ["sim2", "pinocchio", "params", "paper", "runtime_s"]
    assert d["sim2"]["samples"] == 101
    assert d["sim2"]["peak_speed"] == paper.reported(paper.simulation(2, dt=0.01))["peak_speed"]
    json.dumps(d, allow_nan=False)
    tau_a, tau_b = (s.as_dict()["sim2"]["max_abs_tau"]["lumped"] for s in (a, b))
    assert tau_b[1] > tau_a[1]  # a load on the platform needs more torque
    assert b.simulations[2].simulation.params.M == 0.5


def test_write_a_summary(tmp_path):
    """write() draws what the summary has: without the workspace there is no fig04 and no
    workspace section; summary.json is as_dict() plus the time spent writing."""
    s = R.summarize(sims=(2,), dt=0.01, pinocchio=False, workspace=False, timing=False)
    out = R.write(s, str(tmp_path / "o"), fmt="svg")
    names = R.figure_names((2,), "svg", workspace=False)
    assert "fig04_workspace.svg" not in names and "fig03_singularity_maps.svg" in names
    assert R.animation_names((2,)) == ["anim_sim2.gif"] and R.animation_names((1,)) == []
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == sorted(
        names + ["anim_sim2.gif", "report.md", "summary.json"])
    report = (tmp_path / "o" / "report.md").read_text(encoding="utf-8")
    assert "## Workspace" not in report and "det Jx = 0" in report and "fig14_sim2" in report
    assert "![Simulation 2 in motion" in report and "(anim_sim2.gif)" in report
    assert out == json.loads((tmp_path / "o" / "summary.json").read_text(encoding="utf-8"))
    assert out["runtime_s"] >= s.runtime_s
    computed = s.as_dict()
    assert {k: v for k, v in out.items() if k != "runtime_s"} == {k: v for k, v in computed.items() if k != "runtime_s"}


def test_progress_bar_only_when_enabled(capsys):
    bar = R.Progress(3, enabled=False)
    bar.step("a")
    bar.close()
    assert capsys.readouterr().err == ""
    bar = R.Progress(2, enabled=True)
    bar.step("a")
    bar.step("b")
    bar.close()
    err = capsys.readouterr().err
    assert "2/2 b" in err and err.endswith("\n")


def test_bad_arguments(tmp_path):
    with pytest.raises(ValueError):
        R.reproduce(str(tmp_path), fmt="jpg")
    with pytest.raises(ValueError):
        R.reproduce(str(tmp_path), sims=(3,))


def test_cli_unknown_param_key(tmp_path, capsys):
    toml = tmp_path / "bad.toml"
    toml.write_text("[params]\nL = 0.2\nfoo = 1.0\n")
    out = tmp_path / "out"
    assert cli.main(["reproduce", "--out", str(out), "--params", str(toml), "--no-plots"]) == 2
    assert "unknown parameter(s): foo" in capsys.readouterr().err
    assert not out.exists()


def test_cli_subprocess_unknown_param_key(tmp_path):
    toml = tmp_path / "bad.toml"
    toml.write_text("foo = 1.0\n")
    proc = subprocess.run(
        [sys.executable, "-m", "asymbot.cli", "reproduce", "--out", str(tmp_path / "o"), "--params", str(toml)],
        capture_output=True, text=True, env=_env(), timeout=120,
    )
    assert proc.returncode == 2
    assert "asymbot reproduce: error: unknown parameter(s): foo" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_cli_params_and_sim_options(tmp_path):
    toml = tmp_path / "p.toml"
    toml.write_text("M = 0.3\n")
    out = tmp_path / "o"
    assert cli.main(["reproduce", "--out", str(out), "--params", str(toml), "--sim", "1", "--no-plots",
                     "--dt", "0.01"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["params"]["M"] == 0.3 and "sim2" not in s and s["sim1"]["samples"] == 501
    assert "Table 1 except M = 0.3" in (out / "report.md").read_text(encoding="utf-8")
