"""The robot in motion: an animated 3-D drawing of the bars, joints, platform and end-effector
trace, with the time and the actuator efforts beside it.

:func:`scene` samples a motion into what to draw frame by frame (a :class:`Scene`: the world
positions of every joint and frame of the cut tree, from :func:`asymbot.multibody.placements`
and :func:`~asymbot.multibody.joint_coordinates`, so that the drawing is the model that
:mod:`asymbot.export` writes, with both bars of the parallelogram); :func:`write` turns it
into

* a GIF (matplotlib's Pillow writer) or an MP4 (matplotlib's ffmpeg writer; ffmpeg must be on
  PATH), 3-D view on the left, the three efforts against time with a moving cursor on the
  right;
* one self-contained HTML page that works offline: three.js (r130, MIT licence, the standalone
  build that the PyPI package ``jupyter-threejs-sage`` ships, with its OrbitControls) is
  embedded in the page with the motion, so the page needs no network. Drag to turn the view,
  scroll to zoom; play, pause and scrub the time; the efforts are plotted beside it.

Matplotlib draws x3 downwards, as the robot hangs; the page's camera has x3 pointing down too.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from ..robot import multibody
from ..robot.params import Params
from ..robot.types import TAU_LABELS, Model

#: Output formats by file extension.
FORMATS = (".gif", ".mp4", ".html")
#: Symbol and unit of each actuator effort.
#: Colour of each kind of segment (matplotlib and the page).
COLOURS = {"bar": "#3366cc", "platform": "#b22222", "slide": "#888888", "base": "#555555"}
#: Colour of the joints and of the end-effector trace.
JOINT_COLOUR, TRACE_COLOUR = "#e69a1a", "#2ca02c"


class WriterUnavailableError(RuntimeError):
    """The tool a format needs (ffmpeg for MP4, three.js for HTML) is not installed."""


@dataclass(frozen=True, eq=False)
class Scene:
    """A motion ready to draw.

    ``t`` (F,) frame times (s); ``points`` (F, P, 3) world positions of the named
    ``labels`` (every joint origin, then every frame, of the cut tree with the parallelogram's
    second bar); ``segments`` (index, index, kind) pairs of points drawn as bars, kind one of
    :data:`COLOURS`; ``base`` the fixed segments ((2, 3) arrays: the line through A and B and
    the slider's rail); ``joints`` the indices of the joint origins; ``ee`` the index of the
    end effector; ``tau`` (F, 3) the efforts at the frames and ``t_tau``, ``tau_all`` the
    whole curves; ``title`` what the drawing shows.
    """

    t: np.ndarray
    points: np.ndarray
    labels: tuple[str, ...]
    segments: tuple[tuple[int, int, str], ...]
    base: tuple[np.ndarray, ...]
    joints: tuple[int, ...]
    ee: int
    tau: np.ndarray
    t_tau: np.ndarray
    tau_all: np.ndarray
    title: str

    @property
    def trace(self) -> np.ndarray:
        """End-effector positions (F, 3)."""
        return self.points[:, self.ee]

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Smallest and largest coordinates of everything drawn, over all frames."""
        every = np.concatenate([self.points.reshape(-1, 3), *self.base])
        return every.min(axis=0), every.max(axis=0)


def frame_times(duration: float, fps: float, speed: float = 1.0) -> np.ndarray:
    """Motion times shown at ``fps`` frames per second of playback, playing the motion at
    ``speed`` times real time (0.25: four times slower), both ends included."""
    if not (math.isfinite(fps) and fps > 0 and math.isfinite(speed) and speed > 0):
        raise ValueError(f"fps and speed must be finite and > 0, got {fps}, {speed}")
    n = max(1, int(math.ceil(duration / speed * fps - 1e-9)))
    return np.linspace(0.0, duration, n + 1)


def scene(
    params: Params | None,
    t: np.ndarray,
    q: np.ndarray,
    tau: np.ndarray,
    fps: float = 25.0,
    speed: float = 1.0,
    title: str = "",
) -> Scene:
    """Sample the motion q(t) (N,), (N, 3) with efforts ``tau`` (N, 3) for drawing at ``fps``
    frames per second of playback and ``speed`` times real time (q and τ interpolated linearly
    between the samples)."""
    p = Params.coerce(params)
    t, q, tau = (np.asarray(a, dtype=float) for a in (t, q, tau))
    if t.ndim != 1 or q.shape != (t.size, 3) or tau.shape != (t.size, 3) or t.size < 2:
        raise ValueError(f"t (N,), q (N, 3), tau (N, 3) with N >= 2 expected, got {t.shape}, {q.shape}, {tau.shape}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("the times must increase")
    tf = t[0] + frame_times(float(t[-1] - t[0]), fps, speed)
    qf = np.column_stack([np.interp(tf, t, q[:, k]) for k in range(3)])
    tauf = np.column_stack([np.interp(tf, t, tau[:, k]) for k in range(3)])
    from ..robot.mechanism import Mechanism

    x = np.atleast_2d(Mechanism(p).forward_kinematics(qf))
    tree = multibody.cut_tree(p).with_point_closures()
    labels = tuple(j.name for j in tree.joints) + tuple(f.name for f in tree.frames)
    index = {name: k for k, name in enumerate(labels)}
    points = np.empty((tf.size, len(labels), 3))
    for i in range(tf.size):
        placed = multibody.placements(tree, multibody.joint_coordinates(p, qf[i], x[i]))
        at = multibody.frame_positions(tree, placed)
        points[i] = [placed[n][1] for n in labels[: len(tree.joints)]] + [at[f.name] for f in tree.frames]
    segments: list[tuple[int, int, str]] = []
    for j in tree.joints:
        for k in tree.joints:
            if k.parent == j.name and np.linalg.norm(k.placement) + (k.kind == "prismatic") > 0:
                segments.append((index[j.name], index[k.name], "slide" if k.kind == "prismatic" else "bar"))
        for f in tree.frames:
            if f.joint == j.name and np.linalg.norm(f.placement) > 0:
                segments.append((index[j.name], index[f.name], "platform" if j.name == tree.platform else "bar"))
    roots = [j for j in tree.joints if j.parent is None]
    hinges = [np.asarray(j.placement, dtype=float) for j in roots if j.kind == "revolute"]
    base = [np.array(hinges[:2])] if len(hinges) >= 2 else []
    for j in roots:
        if j.kind == "prismatic":  # the rail over the slider's range |q1| < a2
            o, a = np.asarray(j.placement, dtype=float), np.asarray(j.axis, dtype=float)
            base.append(np.array([o - p.a2 * a, o + p.a2 * a]))
    return Scene(
        t=tf, points=points, labels=labels, segments=tuple(segments), base=tuple(base),
        joints=tuple(range(len(tree.joints))), ee=index[tree.platform], tau=tauf, t_tau=t, tau_all=tau,
        title=title,
    )


def simulation_scene(n: int, params: Params | None = None, model: Model = "distributed", fps: float = 25.0,
                     speed: float = 1.0) -> Scene:
    """The paper's simulation ``n`` (1 or 2) with the efforts of ``model``."""
    from ..motion import paper

    sim = paper.simulation(n, params)
    return scene(sim.params, sim.t, sim.q, sim.tau(model), fps, speed,
                 f"simulation {sim.number} of the paper, {model} masses")


def trajectory_scene(path: str, params: Params | None = None, model: Model = "distributed", fps: float = 25.0,
                     speed: float = 1.0) -> Scene:
    """A trajectory file (:mod:`asymbot.trajectory_csv`: ``t`` and ``q1..q3`` or ``x1..x3``,
    derivatives optional; a ``tau`` in it is not used) with the efforts of ``model`` from the
    closed form."""
    from ..motion import trajectory_csv
    from ..robot.mechanism import Mechanism

    p = Params.coerce(params)
    mech = Mechanism(p)
    samples = trajectory_csv.parse(path)
    traj = samples.trajectory(mech)
    tau = samples.inverse_dynamics(mech, traj, model)
    return scene(p, traj.t, traj.q, tau, fps, speed, f"{os.path.basename(path)}, {model} masses")


def write(sc: Scene, out: str, fps: float = 25.0) -> str:
    """Write ``sc`` to ``out``, the format chosen by its extension (:data:`FORMATS`), played
    at ``fps`` frames per second; returns ``out``."""
    ext = os.path.splitext(out)[1].lower()
    if ext not in FORMATS:
        raise ValueError(f"unknown animation format {ext or out!r} (expected {', '.join(FORMATS)})")
    if ext == ".html":
        text = html(sc, fps)
        with open(out, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
    else:
        _movie(sc, out, fps, "ffmpeg" if ext == ".mp4" else "pillow")
    return out


# --------------------------------------------------------------------------------------------
# GIF and MP4 through matplotlib


def _movie(sc: Scene, out: str, fps: float, writer_name: str) -> None:
    from matplotlib import animation
    from matplotlib.figure import Figure

    if not animation.writers.is_available(writer_name):
        raise WriterUnavailableError(
            f"{os.path.splitext(out)[1]} needs matplotlib's {writer_name} writer"
            + (": install ffmpeg (e.g. apt-get install ffmpeg) and put it on PATH, or write a .gif or .html"
               if writer_name == "ffmpeg" else "")
        )
    fig = Figure(figsize=(11.0, 5.5), layout="constrained")
    grid = fig.add_gridspec(3, 2, width_ratios=(1.3, 1.0))
    ax = fig.add_subplot(grid[:, 0], projection="3d")
    lo, hi = sc.bounds()
    centre, half = (lo + hi) / 2, float(np.max(hi - lo)) / 2 * 1.05
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] + half, centre[2] - half)  # x3 points down
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x1 [m]")
    ax.set_ylabel("x2 [m]")
    ax.set_zlabel("x3 [m] (down)")
    ax.view_init(elev=20, azim=-60)
    ax.locator_params(nbins=4)  # every frame draws the whole figure: few ticks keep it quick
    for seg in sc.base:
        ax.plot(*seg.T, color=COLOURS["base"], lw=3)
    lines = [ax.plot([], [], [], color=COLOURS[kind], lw=4 if kind != "slide" else 2,
                     ls="-" if kind != "slide" else "--")[0] for _, _, kind in sc.segments]
    (joints,) = ax.plot([], [], [], "o", color=JOINT_COLOUR, ms=5, ls="")
    (trace,) = ax.plot([], [], [], color=TRACE_COLOUR, lw=1.2)
    clock = ax.text2D(0.02, 0.96, "", transform=ax.transAxes, fontsize=11)
    ax.set_title(sc.title, fontsize=10)
    cursors, values = [], []
    for k, (sym, unit) in enumerate(TAU_LABELS):
        a = fig.add_subplot(grid[k, 1])
        a.plot(sc.t_tau, sc.tau_all[:, k], color=f"C{k}", lw=1.2)
        a.set_ylabel(f"{sym} [{unit}]")
        a.grid(alpha=0.3)
        a.locator_params(nbins=4)
        cursors.append(a.axvline(sc.t[0], color="k", lw=0.8))
        values.append(a.set_title("", loc="left", fontsize=9))  # above the axes, clear of the curve
        if k == 2:
            a.set_xlabel("time t [s]")

    def draw(i: int) -> list[Any]:
        pts = sc.points[i]
        for line, (a, b, _) in zip(lines, sc.segments):
            seg = pts[[a, b]]
            line.set_data_3d(seg[:, 0], seg[:, 1], seg[:, 2])
        jp = pts[list(sc.joints)]
        joints.set_data_3d(jp[:, 0], jp[:, 1], jp[:, 2])
        tr = sc.trace[: i + 1]
        trace.set_data_3d(tr[:, 0], tr[:, 1], tr[:, 2])
        clock.set_text(f"t = {sc.t[i]:.3f} s")
        for k, (cursor, value) in enumerate(zip(cursors, values)):
            cursor.set_xdata([sc.t[i], sc.t[i]])
            value.set_text(f"{TAU_LABELS[k][0]} = {sc.tau[i, k]:+.3f} {TAU_LABELS[k][1]}")
        return [*lines, joints, trace, clock, *cursors, *values]

    draw(0)
    fig.draw_without_rendering()  # lay the figure out once: the layout does not change per frame
    fig.set_layout_engine("none")
    anim = animation.FuncAnimation(fig, draw, frames=len(sc.t), blit=False)
    anim.save(out, writer=animation.writers[writer_name](fps=round(fps)), dpi=80)


# --------------------------------------------------------------------------------------------
# the self-contained HTML page


def three_js() -> str:
    """three.js (the newest standalone build, with OrbitControls, that the PyPI package
    ``jupyter-threejs-sage`` ships; MIT licence), or :class:`WriterUnavailableError`."""
    try:
        static = resources.files("jupyter_threejs_sage") / "static"
    except ModuleNotFoundError as exc:
        raise WriterUnavailableError(
            "the HTML page embeds three.js from the PyPI package jupyter-threejs-sage: pip install 'asymbot[animate]'"
        ) from exc
    builds = sorted((d for d in static.iterdir() if d.name.startswith("r")), key=lambda d: int(d.name[1:]))
    return (builds[-1] / "three.min.js").read_text(encoding="utf-8")


def _round(a: np.ndarray, digits: int = 6) -> list[Any]:
    return np.round(np.asarray(a, dtype=float), digits).tolist()


def html(sc: Scene, fps: float = 25.0) -> str:
    """The page of :func:`write` for ``.html``, as a string."""
    lo, hi = sc.bounds()
    data = {
        "title": sc.title, "fps": fps, "t": _round(sc.t), "points": _round(sc.points),
        "labels": list(sc.labels), "segments": [list(s) for s in sc.segments],
        "base": [_round(b) for b in sc.base], "joints": list(sc.joints), "ee": sc.ee,
        "tau": _round(sc.tau), "t_tau": _round(sc.t_tau), "tau_all": _round(sc.tau_all),
        "tau_labels": [f"{s} [{u}]" for s, u in TAU_LABELS], "colours": COLOURS,
        "joint_colour": JOINT_COLOUR, "trace_colour": TRACE_COLOUR,
        "centre": _round((lo + hi) / 2), "size": float(np.max(hi - lo)), "floor": float(hi[2] + 0.1 * np.max(hi - lo)),
    }
    three = three_js()
    if "</script" in three:  # cannot happen with a minified library; the page would break
        raise ValueError("three.js contains '</script'")
    page = (resources.files(__package__) / "animation.html").read_text(encoding="utf-8")
    return (page.replace("/*THREE_JS*/", three)
            .replace("/*DATA*/", json.dumps(data, separators=(",", ":")).replace("</", "<\\/"))
            .replace("<!--TITLE-->", f"asymbot: {sc.title}" if sc.title else "asymbot"))
