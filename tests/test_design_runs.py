"""asymbot.design run directories: a sweep written as it goes survives Ctrl-C, SIGKILL of the
calling process, a lost local or Dask worker, and resumes to the table of an uninterrupted run
with the same arguments, row for row and bit for bit (both runs on this machine: the same
code on the same CPU gives the same bits); CMA-ES resumes from its checkpoint; other
arguments, or a directory holding another run, are refused with one line.

The runs that take signals are ``python -m asymbot.cli design`` subprocesses; the tests wait
for chunk files to appear on disk, never for a time."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import pickle
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from asymbot import design
from asymbot.cli import main
from asymbot.design import store
from asymbot.design.metrics import evaluate_params

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

#: A small task whose designs take milliseconds each (the time-optimal Adept cycle is planned):
#: a sweep of a few hundred lasts seconds, long enough to be stopped in the middle.
TASK = """
name = "faults"
payload = 0.1
tau_max = [60, 15, 15]

[workspace]
lo = [-0.1, -0.05, 0.3]
hi = [0.1, 0.05, 0.34]
n = 3

[variables]
a1 = [0.15, 0.25]
a2 = [0.25, 0.35]
a5 = [0.2, 0.3]

[[motions]]
kind = "adept"
at = [-0.1525, 0.0, 0.32]
"""

N, CHUNK = 320, 16  # 20 chunks
N_CMAES = 140  # 20 generations of 7
ARGS = ["--chunk-size", str(CHUNK), "--seed", "3", "--workers", "2", "--no-progress", "--json"]


@pytest.fixture(scope="module")
def task_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("task") / "faults.toml"
    path.write_text(TASK)
    return path


@pytest.fixture(scope="module")
def small() -> design.Task:
    """A task of about a millisecond a design (no planning), for the in-process tests."""
    return design.Task.default(workspace=design.Box((-0.15, -0.1, 0.29), (0.15, 0.1, 0.35), 3), cycle_time=False)


def _reference(task_file: Path, tmp: Path, method: str = "lhs", n: int = N) -> pd.DataFrame:
    """The final table of an uninterrupted run with ARGS, as the command writes it."""
    t = design.Task.from_toml(str(task_file))
    path = tmp / f"reference-{method}.parquet"
    design.run(t, method, n, seed=3, workers=2, chunk_size=CHUNK, progress=False).write(str(path))
    return pd.read_parquet(path)


@pytest.fixture(scope="module")
def reference(task_file, tmp_path_factory) -> pd.DataFrame:
    return _reference(task_file, tmp_path_factory.mktemp("reference"))


def _command(*args: str) -> list[str]:
    return [sys.executable, "-m", "asymbot.cli", "design", *args]


def _start(out: Path, task_file: Path, *extra: str, n: int = N) -> subprocess.Popen:
    return subprocess.Popen(_command("--task", str(task_file), "--out", str(out), "-n", str(n), *ARGS, *extra),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)


def _chunks(out: Path) -> list[str]:
    try:
        return sorted(n for n in os.listdir(out / "chunks") if n.endswith(".parquet") and not n.startswith("."))
    except FileNotFoundError:
        return []


def _wait_for(out: Path, proc: subprocess.Popen | None = None, count: int = 1, name: str | None = None) -> None:
    """Until ``count`` chunk files (or the file ``name``) are in ``out``; fails if the process ends first."""
    deadline = time.monotonic() + 120  # only against a hang, never reached by a working sweep
    while (len(_chunks(out)) < count) if name is None else not (out / name).exists():
        assert proc is None or proc.poll() is None, f"the sweep ended first: {proc.communicate()}"
        assert time.monotonic() < deadline, "no chunk file appeared"
        time.sleep(0.01)


def _finish(proc: subprocess.Popen) -> tuple[int, str, str]:
    try:
        out, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    _gone(proc)
    return proc.returncode, out, err


def _gone(proc: subprocess.Popen) -> None:
    """Nothing of the run is left behind: its worker processes end once it has."""
    deadline = time.monotonic() + 60
    while True:
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return
        if time.monotonic() > deadline:
            os.killpg(proc.pid, signal.SIGKILL)
            pytest.fail("processes of the sweep outlived it")
        time.sleep(0.05)


def _resume(out: Path, task_file: Path, *extra: str, n: int = N) -> dict:
    proc = subprocess.run(_command("--task", str(task_file), "--out", str(out), "-n", str(n), *ARGS, *extra,
                                   "--resume"),
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def _same(out: Path, reference: pd.DataFrame) -> None:
    pd.testing.assert_frame_equal(pd.read_parquet(out / "designs.parquet"), reference, check_exact=True)


def _busy_worker(proc: subprocess.Popen) -> int:
    """A worker process of the sweep ``proc`` that is evaluating a chunk (running, not waiting
    for one): the pool's processes are the forkserver's children."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        assert proc.poll() is None, f"the sweep ended first: {proc.communicate()}"
        for pid in (w for c in _children(proc.pid) for w in _children(c)):
            if _state(pid) == "R":
                return pid
        time.sleep(0.01)
    pytest.fail("no worker process is busy")


def _state(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""


def _children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    ppid = int(fh.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            if ppid == pid:
                out.append(int(entry))
    return out


# --------------------------------------------------------------------------------------------
# the command line under signals


def test_sigint_keeps_the_finished_chunks_and_resume_completes_the_table(task_file, reference, tmp_path) -> None:
    out = tmp_path / "run"
    proc = _start(out, task_file)
    _wait_for(out, proc, count=2)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal does: the sweep and its workers
    code, stdout, stderr = _finish(proc)
    assert code == 130, stderr
    line, = stderr.strip().splitlines()  # one line: how many are done, how to resume; no traceback
    done = int(line.split("interrupted after ")[1].split(" ")[0])
    assert 2 * CHUNK <= done < N and done == sum(int(b) - int(a) for a, b in (n[:-8].split("-") for n in _chunks(out)))
    assert f"of {N} designs, kept in {out}" in line
    command = shlex.split(line.split("resume with: ")[1])
    assert command[:2] == ["asymbot", "design"] and command[-1] == "--resume" and "--force" not in command
    proc = subprocess.run([sys.executable, "-m", "asymbot.cli", *command[1:]], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["resumed"] == done and summary["designs"] == N
    _same(out, reference)


def test_sigkill_of_the_sweep_leaves_a_resumable_directory(task_file, reference, tmp_path) -> None:
    out = tmp_path / "run"
    proc = _start(out, task_file)
    _wait_for(out, proc, count=2)
    proc.kill()
    proc.wait()
    _gone(proc)
    assert not (out / "designs.parquet").exists()
    on_disk = len(_chunks(out))
    assert 2 <= on_disk < N // CHUNK
    summary = _resume(out, task_file)
    assert summary["resumed"] >= on_disk * CHUNK and summary["designs"] == N
    _same(out, reference)


def test_a_killed_local_worker_costs_only_its_chunk(task_file, reference, tmp_path) -> None:
    out = tmp_path / "run"
    proc = _start(out, task_file, "--local", "processes")
    _wait_for(out, proc)
    victim = _busy_worker(proc)
    os.kill(victim, signal.SIGKILL)
    code, stdout, stderr = _finish(proc)
    assert code == 0, stderr
    summary = json.loads(stdout)
    assert summary["retried_chunks"] == 1 and summary["resumed"] == 0
    _same(out, reference)


def test_cmaes_interrupted_and_resumed(task_file, tmp_path) -> None:
    ref = _reference(task_file, tmp_path, "cmaes", N_CMAES)
    out = tmp_path / "run"
    proc = _start(out, task_file, "--method", "cmaes", n=N_CMAES)
    _wait_for(out, proc, name="cmaes.pkl")  # a generation checkpointed
    os.killpg(proc.pid, signal.SIGINT)
    code, _, stderr = _finish(proc)
    assert code == 130, stderr
    state = _checkpoint(out)
    assert 0 < state["rows"] < len(ref)
    summary = _resume(out, task_file, "--method", "cmaes", n=N_CMAES)
    assert summary["resumed"] >= state["rows"]
    _same(out, ref)


# --------------------------------------------------------------------------------------------
# refusals


def test_resume_with_another_seed_or_into_another_run_is_refused(task_file, tmp_path, capsys) -> None:
    out = tmp_path / "run"
    base = ["design", "--task", str(task_file), "-n", "32", "--chunk-size", "16", "--workers", "1", "--out", str(out),
            "--no-progress"]
    assert main(base) == 0
    capsys.readouterr()
    assert main([*base, "--seed", "4", "--resume"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"asymbot design: error: {out} holds another run: seed 4 here, 0 there; resume with the arguments "
                   "of that run, or overwrite it with --force")
    assert main(base) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"asymbot design: error: {out} holds a run (task 'faults', lhs, n = 32, seed 0); continue it with "
                   "--resume, or overwrite it with --force")
    table = (out / "designs.parquet").read_bytes()
    assert main([*base, "--resume"]) == 0 and (out / "designs.parquet").read_bytes() == table  # nothing left to do
    assert main([*base, "--seed", "4", "--force"]) == 0
    assert json.loads((out / "manifest.json").read_text())["seed"] == 4
    plain = tmp_path / "plain"  # a finished run's outputs without a run directory
    plain.mkdir()
    (plain / "best.toml").write_text("")
    assert main(["design", "-n", "8", "--out", str(plain), "--no-progress"]) == 2
    assert "holds the outputs of a run (best.toml)" in capsys.readouterr().err


def test_resume_refuses_each_other_argument(small, tmp_path) -> None:
    out = str(tmp_path / "run")
    design.run(small, "lhs", 40, seed=1, workers=1, chunk_size=8, out=out, progress=False)
    for kw, what in ((dict(seed=2), "seed 2 here, 1 there"), (dict(n=41), "n 41 here, 40 there"),
                     (dict(method="random"), "method 'random' here, 'lhs' there"),
                     (dict(chunk_size=16), "chunk_size 16 here, 8 there"),
                     (dict(task=design.Task.default(workspace=small.workspace, cycle_time=False, payload=0.2)),
                      "the task's payload differs")):
        args = dict(task=small, method="lhs", n=40, seed=1) | kw
        with pytest.raises(design.RunDirError, match="holds another run: " + what.replace("(", r"\(")):
            design.run(**args, workers=1, out=out, resume=True, progress=False)
    again = design.run(small, "lhs", 40, seed=None, workers=1, out=out, resume=True, progress=False)  # the run's
    assert again.seed == 1 and again.resumed == 40


# --------------------------------------------------------------------------------------------
# the Python API


def test_the_run_directory_is_the_table_as_it_comes(small, tmp_path) -> None:
    out = tmp_path / "run"
    res = design.run(small, "lhs", 40, seed=1, workers=2, chunk_size=16, out=out, progress=False)
    assert _chunks(out) == ["000000000000-000000000016.parquet", "000000000016-000000000032.parquet",
                            "000000000032-000000000040.parquet"]
    m = json.loads((out / "manifest.json").read_text())
    assert (m["method"], m["n"], m["seed"], m["chunk_size"], m["task_name"]) == ("lhs", 40, 1, 16, "default")
    dataset = pd.read_parquet(out / "chunks").set_index("design").sort_index()
    pd.testing.assert_frame_equal(dataset, res.table, check_exact=True)
    plain = design.run(small, "lhs", 40, seed=1, workers=1, chunk_size=16, progress=False)
    pd.testing.assert_frame_equal(plain.table, res.table, check_exact=True)
    drawn = design.run(small, "lhs", 8, seed=None, workers=1, out=tmp_path / "drawn", progress=False)
    assert isinstance(drawn.seed, int)  # drawn and recorded, so that the run resumes
    assert json.loads((tmp_path / "drawn" / "manifest.json").read_text())["seed"] == drawn.seed


def test_resume_evaluates_only_what_is_missing(small, tmp_path, monkeypatch) -> None:
    out = tmp_path / "run"
    full = design.run(small, "random", 64, seed=2, workers=1, chunk_size=8, out=out, progress=False)
    names = _chunks(out)
    os.remove(out / "chunks" / names[1])  # lost
    (out / "chunks" / names[3]).write_bytes(b"PAR1 truncated")  # damaged (a crash of the machine)
    (out / "chunks" / f".{names[5]}.123.tmp").write_bytes(b"")  # being written when the process died
    from asymbot.design import execute

    evaluated = []
    real = execute.evaluate_params
    monkeypatch.setattr(execute, "evaluate_params", lambda chunk, t: evaluated.append(len(chunk)) or real(chunk, t))
    again = design.run(small, "random", 64, seed=2, workers=1, chunk_size=8, out=out, resume=True, progress=False)
    pd.testing.assert_frame_equal(again.table, full.table, check_exact=True)
    assert again.resumed == 48 and len(evaluated) == 2  # two chunks of 8 designs (those that assemble)
    assert _chunks(out) == names and not [n for n in os.listdir(out / "chunks") if n.startswith(".")]


def test_ctrl_c_keeps_the_chunks_done_and_resume_completes_them(small, tmp_path, monkeypatch) -> None:
    from asymbot.design import execute

    real = execute.evaluate_params
    calls = []
    out: Path | None = None

    def evaluate_params(chunk, t):  # Ctrl-C while the fourth chunk is being evaluated, a few chunks done
        calls.append(1)
        if len(calls) == 4:
            if out is None:
                time.sleep(0.5)
            else:
                _wait_for(out, count=2)
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.5)
        return real(chunk, t)

    monkeypatch.setattr(execute, "evaluate_params", evaluate_params)
    before = threading.active_count()
    for out in (None, tmp_path / "run"):
        calls.clear()
        with pytest.raises(design.Interrupted) as info:
            design.run(small, "lhs", 200, seed=5, workers=2, chunk_size=8, out=out, progress=False)
        assert 0 < info.value.done < info.value.total == 200
        assert info.value.out == (None if out is None else str(out))
        if out is not None:
            assert info.value.done == 8 * len(_chunks(out))
    deadline = time.monotonic() + 30
    while threading.active_count() > before and time.monotonic() < deadline:
        time.sleep(0.05)  # the pools' threads end with the chunk they were on
    assert threading.active_count() <= before
    monkeypatch.setattr(execute, "evaluate_params", real)
    again = design.run(small, "lhs", 200, seed=5, workers=2, chunk_size=8, out=out, resume=True, progress=False)
    assert again.resumed == info.value.done
    pd.testing.assert_frame_equal(again.table, design.run(small, "lhs", 200, seed=5, workers=1, progress=False).table,
                                  check_exact=True)


@dataclasses.dataclass(frozen=True, eq=False, kw_only=True)
class DiesOnce(design.Task):
    """A task whose unpickling, in a worker process, kills that process while the file
    ``marker`` is there, which the first such process removes (``...always``: none does): a
    worker lost as it takes up a chunk."""

    marker: str = ""

    def __setstate__(self, state):
        self.__dict__.update(state)
        if not self.marker:
            return
        try:
            if not self.marker.endswith("always"):
                os.remove(self.marker)  # only one of the workers gets to remove it
            elif not os.path.exists(self.marker):
                return
        except FileNotFoundError:
            return
        os.kill(os.getpid(), signal.SIGKILL)


def _dies(small: design.Task, marker: Path) -> design.Task:
    return DiesOnce(**{f: getattr(small, f) for f in small.__dataclass_fields__ if f != "marker"}, marker=str(marker))


def test_a_lost_worker_process_costs_its_chunk_and_the_table_is_the_same(small, tmp_path) -> None:
    marker = tmp_path / "die"
    marker.write_text("")
    t = _dies(small, marker)
    res = design.run(t, "lhs", 64, seed=6, workers=2, chunk_size=8, local="processes", out=tmp_path / "run",
                     progress=False)
    assert not marker.exists() and res.retried == 1
    pd.testing.assert_frame_equal(res.table, design.run(small, "lhs", 64, seed=6, workers=1, progress=False).table,
                                  check_exact=True)


def test_a_chunk_that_kills_every_worker_is_reported_after_the_others(small, tmp_path) -> None:
    marker = tmp_path / "die-always"
    t = _dies(small, marker)
    marker.write_text("")
    with pytest.raises(design.EvaluationError) as info:
        design.run(t, "lhs", 8, seed=6, workers=2, chunk_size=8, local="processes", out=tmp_path / "run",
                   progress=False)
    assert str(info.value) == ("1 of 1 chunks failed: designs 0-7: its worker process died 3 times (out of memory, or "
                               "killed?)")
    os.remove(marker)  # the cause gone: the run resumes
    res = design.run(t, "lhs", 8, seed=6, workers=2, chunk_size=8, local="processes", out=tmp_path / "run",
                     resume=True, progress=False)
    assert len(res.table) == 8 and res.resumed == 0


@dataclasses.dataclass(frozen=True)
class FailsAt:
    """``evaluate_params``, but a chunk that holds the design with L = ``bad`` raises (a bug);
    it pickles, so a Dask worker runs it too."""

    bad: float

    def __call__(self, chunk, t):
        if any(p.L == self.bad for p in chunk):
            raise ZeroDivisionError("a bug")
        return evaluate_params(chunk, t)


@pytest.mark.parametrize("where", ["threads", "dask"])
def test_a_chunk_that_fails_is_reported_with_its_first_bad_design(small, tmp_path, monkeypatch, where) -> None:
    from asymbot.design import execute

    values = design.sample(small, "lhs", 64, seed=8)
    monkeypatch.setattr(execute, "evaluate_params", FailsAt(float(values[21, 0])))  # design 21: chunk 16-23
    out = tmp_path / "run"
    with contextlib.ExitStack() as stack:
        if where == "dask":
            distributed = pytest.importorskip("dask.distributed")
            cluster = stack.enter_context(distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                                                   dashboard_address=None))
            where_kw: dict = dict(client=stack.enter_context(distributed.Client(cluster)))
        else:
            where_kw = dict(workers=2)
        with pytest.raises(design.EvaluationError) as info:
            design.run(small, "lhs", 64, seed=8, chunk_size=8, out=out, progress=False, **where_kw)
    names = ", ".join(f"{k} = {float(v)!r}" for k, v in zip(small.names, values[21]))
    assert str(info.value) == (f"1 of 8 chunks failed; the others are written to {out}: designs 16-23: "
                               f"ZeroDivisionError: a bug; the first design that fails alone: design 21 ({names})")
    assert len(_chunks(out)) == 7  # every other chunk is done and kept
    monkeypatch.undo()  # the bug fixed
    again = design.run(small, "lhs", 64, seed=8, workers=2, chunk_size=8, out=out, resume=True, progress=False)
    assert again.resumed == 56
    pd.testing.assert_frame_equal(again.table, design.run(small, "lhs", 64, seed=8, workers=1, progress=False).table,
                                  check_exact=True)


class Crash(BaseException):
    """The process dies here (SIGKILL: no handler runs)."""


@pytest.mark.parametrize("popsize, chunk, where", [
    (8, 16, ("save_checkpoint", 2)),  # generations written two at a time, and killed between rows and checkpoint
    (8, 4, ("write", 5)),  # each generation in two chunks, and killed with a generation half written
    (8, 16, ("interrupt", 5)),  # Ctrl-C: the generations done are written with their checkpoint
])
def test_cmaes_resumes_from_its_checkpoint_to_the_same_run(small, tmp_path, monkeypatch, popsize, chunk, where) -> None:
    """Stopped at a chosen point (a crash or Ctrl-C), CMA-ES resumes from the checkpoint and the
    rows on disk to the uninterrupted run's table, and its optimizer ends in the same state."""
    from asymbot.design import search

    kw = dict(popsize=popsize, chunk_size=chunk, workers=1, progress=False)
    full = design.run(small, "cmaes", 96, seed=9, **kw)
    out = tmp_path / "run"
    name, at = where
    calls = []
    if name == "interrupt":
        real_scalar = search._scalar

        def scalar(cols, t):
            calls.append(1)
            if len(calls) == at:
                raise KeyboardInterrupt
            return real_scalar(cols, t)

        monkeypatch.setattr(search, "_scalar", scalar)
        with pytest.raises(design.Interrupted):
            design.run(small, "cmaes", 96, seed=9, out=out, **kw)
        assert _checkpoint(out)["rows"] == (at - 1) * popsize
    else:
        real = getattr(store.RunDir, name)

        def stop(self, *args):
            calls.append(1)
            if len(calls) == at:
                raise Crash
            return real(self, *args)

        monkeypatch.setattr(store.RunDir, name, stop)
        with pytest.raises(Crash):
            design.run(small, "cmaes", 96, seed=9, out=out, **kw)
    monkeypatch.undo()
    again = design.run(small, "cmaes", 96, seed=9, out=out, resume=True, **kw)
    assert 0 < again.resumed < 96
    pd.testing.assert_frame_equal(again.table, full.table, check_exact=True)
    ends = [_checkpoint(d) for d in (out, _full_run(small, tmp_path, kw))]
    assert ends[0]["rows"] == ends[1]["rows"] == len(full.table)
    states = [pickle.loads(e["optimizer"]) for e in ends]  # the optimizer where the uninterrupted one ends
    assert states[0].keys() == states[1].keys()
    for k, v in states[0].items():
        w = states[1][k]
        if isinstance(v, np.random.RandomState):
            v, w = v.get_state()[1], w.get_state()[1]
        np.testing.assert_array_equal(v, w, err_msg=k)


def _checkpoint(out: Path) -> dict:
    return pickle.loads((out / "cmaes.pkl").read_bytes())


def _full_run(small: design.Task, tmp: Path, kw: dict) -> Path:
    out = tmp / "uninterrupted"
    design.run(small, "cmaes", 96, seed=9, out=out, force=True, **kw)
    return out


def test_a_killed_dask_worker_leaves_the_table_unchanged(task_file, reference, tmp_path) -> None:
    distributed = pytest.importorskip("dask.distributed")
    t = design.Task.from_toml(str(task_file))
    out = tmp_path / "run"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            pids = client.run(os.getpid)
            result: dict = {}

            def sweep_there() -> None:
                try:
                    result["r"] = design.run(t, "lhs", N, seed=3, client=client, chunk_size=CHUNK, out=out,
                                             progress=False)
                except BaseException as exc:  # noqa: BLE001 - shown by the assertion below
                    result["error"] = exc

            sweep = threading.Thread(target=sweep_there)
            sweep.start()
            try:
                _wait_for(out, count=2)
                assert len(_chunks(out)) < N // CHUNK
                os.kill(next(iter(pids.values())), signal.SIGKILL)
            finally:
                sweep.join(300)
            assert set(client.run(os.getpid).values()) != set(pids.values())  # the nanny started a new one
    assert "r" in result, result.get("error")
    path = tmp_path / "designs.parquet"
    result["r"].write(str(path))
    pd.testing.assert_frame_equal(pd.read_parquet(path), reference, check_exact=True)


def test_force_overwrites_only_the_run(small, tmp_path) -> None:
    out = tmp_path / "run"
    design.run(small, "lhs", 16, seed=1, workers=1, chunk_size=8, out=out, progress=False)
    (out / "notes.txt").write_text("mine")
    with pytest.raises(design.RunDirError, match=r"holds a run .*; continue it with resume=True, or overwrite it "
                       r"with force=True$"):
        design.run(small, "lhs", 16, seed=2, workers=1, out=out, progress=False)
    res = design.run(small, "lhs", 8, seed=2, workers=1, chunk_size=8, out=out, force=True, progress=False)
    assert _chunks(out) == ["000000000000-000000000008.parquet"] and (out / "notes.txt").read_text() == "mine"
    assert json.loads((out / "manifest.json").read_text())["n"] == 8 and len(res.table) == 8
    shutil.rmtree(out / "chunks")  # everything lost but the manifest: resume evaluates it all
    assert design.run(small, "lhs", 8, seed=2, workers=1, chunk_size=8, out=out, resume=True,
                      progress=False).resumed == 0
    np.testing.assert_array_equal(pd.read_parquet(out / "chunks")["design"], np.arange(8))
