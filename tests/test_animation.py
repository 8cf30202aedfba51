"""asymbot.animation and ``asymbot animate``: the scene, GIF and MP4 through matplotlib's
writers, and the self-contained HTML page in headless Chromium (console errors, the robot
visible, the robot moving)."""

from __future__ import annotations

import io
import re

import numpy as np
import pytest

from asymbot import Mechanism, animation, cli, paper
from browser import Browser, executable


@pytest.fixture(scope="module")
def sc() -> animation.Scene:
    return animation.simulation_scene(2, fps=10)


def test_scene_draws_the_model(sc):
    sim = paper.simulation(2)
    assert len(sc.t) == 11 and sc.t[0] == 0.0 and sc.t[-1] == 1.0
    assert sc.points.shape == (11, len(sc.labels), 3) and sc.tau.shape == (11, 3)
    q = np.column_stack([np.interp(sc.t, sim.t, sim.q[:, k]) for k in range(3)])
    np.testing.assert_allclose(sc.trace, Mechanism().forward_kinematics(q), atol=1e-12)
    at = {name: sc.points[:, k] for k, name in enumerate(sc.labels)}
    for c in "EFG":  # the cuts are closed in every frame
        np.testing.assert_allclose(at[f"{c}_bar"], at[f"{c}_plat"], atol=1e-14)
    # both parallelogram bars are drawn, and stay parallel
    np.testing.assert_allclose(at["I"] - at["P"], at["G_bar"] - at["P2"], atol=1e-14)
    kinds = [k for _, _, k in sc.segments]
    # AC, CE, BD, DF; the parallelogram: its two bars, the slider's and body I's sides
    assert kinds.count("bar") == 8 and kinds.count("platform") == 2 and kinds.count("slide") == 1
    assert len(sc.base) == 2
    np.testing.assert_allclose(sc.tau[-1], sim.tau("distributed")[-1], rtol=1e-12)


def test_frame_times():
    np.testing.assert_allclose(animation.frame_times(1.0, 4), [0, 0.25, 0.5, 0.75, 1.0])
    assert len(animation.frame_times(1.0, 10, speed=0.5)) == 21
    with pytest.raises(ValueError, match="fps"):
        animation.frame_times(1.0, 0)
    with pytest.raises(ValueError, match="increase"):
        animation.scene(None, [0, 0, 1], np.zeros((3, 3)), np.zeros((3, 3)))


def test_gif(tmp_path):
    from PIL import Image

    sc = animation.simulation_scene(2, fps=4)
    out = animation.write(sc, str(tmp_path / "robot.gif"), fps=4)
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == len(sc.t) == 5 and im.size[0] > 600
        frames = []
        for k in (0, 2):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), dtype=float))
    assert np.mean(np.any(frames[0] != frames[1], axis=-1)) > 0.002  # the robot moved


def test_mp4_needs_ffmpeg(sc, tmp_path, monkeypatch, capsys):
    from matplotlib import animation as mpl_animation

    if mpl_animation.writers.is_available("ffmpeg"):
        out = animation.write(animation.simulation_scene(2, fps=4), str(tmp_path / "robot.mp4"), fps=4)
        assert open(out, "rb").read(12)[4:8] == b"ftyp"
    monkeypatch.setattr(mpl_animation.writers, "is_available", lambda name: False)
    with pytest.raises(animation.WriterUnavailableError, match="install ffmpeg"):
        animation.write(sc, str(tmp_path / "robot.mp4"))
    assert cli.main(["animate", "--out", str(tmp_path / "robot.mp4"), "--fps", "5"]) == 2
    assert "ffmpeg" in capsys.readouterr().err


def test_html_is_self_contained(sc, tmp_path):
    text = animation.html(sc)
    assert "<script src" not in text and "://" not in re.sub(r"http://www\.w3\.org/2000/svg", "", text.split(
        "</head>", 1)[1])
    assert "three.js authors" in text and text.count("<script") == 3
    data = re.search(r'<script id="data" type="application/json">(.*?)</script>', text, re.S).group(1)
    import json

    d = json.loads(data)
    assert len(d["t"]) == len(sc.t) and len(d["segments"]) == len(sc.segments)


def test_html_without_three_js(sc, monkeypatch):
    def missing(name: str):
        raise ModuleNotFoundError(name)

    monkeypatch.setattr(animation.resources, "files", missing)
    with pytest.raises(animation.WriterUnavailableError, match="animate"):
        animation.html(sc)


@pytest.mark.skipif(executable() is None, reason="needs Chromium (Debian package chromium; .ci/run installs it)")
def test_html_page_in_headless_chromium(tmp_path):
    """The page loads without console errors, plays (its clock advances), shows the robot (its
    blue bars) and moves: two screenshots of the 3-D view at two times differ. The times are
    set with the page's own scrub slider, paused, so that a slow machine cannot make the two
    shots land on the same frame of the looping playback."""
    from PIL import Image

    path = animation.write(animation.simulation_scene(2, fps=25), str(tmp_path / "robot.html"))
    clock_js = "document.getElementById('clock').textContent"
    with Browser(1200, 700) as browser:
        browser.open(f"file://{path}")
        playing: list[str] = []
        # headless Chromium draws a frame when a screenshot asks for one, and a loaded machine
        # may not have run the page's frame callback by the time the clock is read: read it
        # until it moves, at most ten times
        while len(set(playing)) < 2 and len(playing) < 10:
            browser.evaluate("new Promise(r => setTimeout(r, 250))")
            browser.screenshot()
            playing.append(browser.evaluate(clock_js))
        browser.evaluate("document.getElementById('play').click()")  # pause
        shots, clocks = [], []
        for value in (200, 700):  # per mille of the duration
            scrub = "document.getElementById('scrub')"
            browser.evaluate(f"(s => {{ s.value = {value}; s.dispatchEvent(new Event('input')); }})({scrub})")
            browser.evaluate("new Promise(r => setTimeout(r, 300))")  # a few animation frames render it
            shots.append(np.asarray(Image.open(io.BytesIO(browser.screenshot())).convert("RGB"), dtype=int))
            clocks.append(browser.evaluate(clock_js))
        errors = browser.errors()
    assert errors == []
    assert all(re.fullmatch(r"t = \d\.\d{3} s", c) for c in playing + clocks)
    assert len(set(playing)) > 1, f"the clock does not advance while playing: {playing}"
    assert clocks == ["t = 0.200 s", "t = 0.700 s"]
    view = [s[:, : int(0.55 * s.shape[1])] for s in shots]
    r, g, b = (view[0][..., k] for k in range(3))
    blue = (b > r + 60) & (b > g + 30)
    assert blue.sum() > 2000, "the robot's bars are not visible"
    changed = np.any(np.abs(view[0] - view[1]) > 24, axis=-1)
    assert changed.mean() > 0.005, "the robot did not move"


@pytest.mark.skipif(executable() is None, reason="needs Chromium (Debian package chromium; .ci/run installs it)")
def test_html_effort_readouts_are_clear_of_their_curves(tmp_path):
    """Each effort plot's readout (τ2 [N·m] = ...) sits in a band above its curve, which the
    plot's scale lets reach the top of the axes."""
    path = animation.write(animation.simulation_scene(2, fps=5), str(tmp_path / "robot.html"))
    boxes = """[...document.querySelectorAll('#side svg')].map(svg => {
        const text = [...svg.querySelectorAll('text')].pop(), curve = svg.querySelector('polyline');
        const t = text.getBBox(), c = curve.getBBox();
        return [text.textContent, t.y + t.height, c.y];
    })"""
    with Browser(1200, 700) as browser:
        browser.open(f"file://{path}")
        shown = browser.evaluate(boxes)
    assert [label.split(" = ")[0] for label, _, _ in shown] == ["τ1 [N]", "τ2 [N·m]", "τ3 [N·m]"]
    for label, text_bottom, curve_top in shown:
        assert text_bottom <= curve_top, label


def test_animate_command(tmp_path, capsys):
    """--trajectory reads the trajectory files of asymbot torques (asymbot.trajectory_csv): the
    efforts are the closed form's, with the derivatives of the samples."""
    sim = paper.simulation(2)
    csv = tmp_path / "q.csv"
    rows = ["t [s],q1 [m],q2 [rad],q3 [rad]"]
    rows += [",".join(f"{v:.15g}" for v in (ti, *qi)) for ti, qi in zip(sim.t, sim.q)]
    csv.write_text("\n".join(rows) + "\n", encoding="utf-8")
    assert cli.main(["animate", "--trajectory", str(csv), "--out", str(tmp_path / "a.html"), "--fps", "5"]) == 0
    assert "frames" in capsys.readouterr().out
    sc = animation.trajectory_scene(str(csv), fps=5, model="lumped")
    np.testing.assert_allclose(sc.tau, sim.tau("lumped")[::200], rtol=1e-5, atol=1e-5)
    assert sc.title == "q.csv, lumped masses"
    (tmp_path / "bad.csv").write_text("t,y1\n0,1\n1,2\n", encoding="utf-8")
    assert cli.main(["animate", "--trajectory", str(tmp_path / "bad.csv"), "--out", str(tmp_path / "b.gif")]) == 2
    assert "unknown column" in capsys.readouterr().err
    assert cli.main(["animate", "--trajectory", str(tmp_path / "none.csv"), "--out", str(tmp_path / "b.gif")]) == 1
    assert cli.main(["animate", "--out", str(tmp_path / "robot.png")]) == 2
    with pytest.raises(SystemExit):
        cli.main(["animate", "--sim", "1", "--trajectory", str(csv), "--out", "x.gif"])
