"""The directory of a sweep (``run(..., out=DIR)``, ``asymbot design --out DIR``): what is done
so far, written as it comes, so that an interrupted run resumes to the table an uninterrupted
one gives.

``DIR/manifest.json``
    the run's arguments (task, method, n, seed, chunk size, CMA-ES population), written first;
    ``resume`` refuses a run whose arguments differ, naming what differs.
``DIR/chunks/START-STOP.parquet``
    the rows START ≤ design < STOP of the final table (a ``design`` column and every column of
    :attr:`Result.table <asymbot.design.Result.table>`), one file per finished chunk (CMA-ES
    with generations smaller than a chunk: a few generations together). Together they are a
    Parquet dataset: ``pandas.read_parquet("DIR/chunks")`` reads what is done, also mid-run.
``DIR/cmaes.pkl``
    CMA-ES only: the optimizer after its last finished generation whose rows are all on disk.

Every file is written under a temporary name (a dot file, which Parquet readers skip) and
renamed into place, so a file that is there is whole, whenever the process was stopped.
"""

from __future__ import annotations

import bisect
import dataclasses
import hashlib
import json
import os
import pickle
import re
import shutil
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["RUN_FILES", "RunDir", "RunDirError", "atomic_write", "fingerprint", "manifest"]

MANIFEST = "manifest.json"
CHUNKS = "chunks"
CHECKPOINT = "cmaes.pkl"
#: What a sweep writes into its directory (and ``force`` removes).
RUN_FILES = (MANIFEST, CHUNKS, CHECKPOINT)
#: Version of the directory's layout, in the manifest.
FORMAT = 1

_CHUNK_NAME = re.compile(r"^(\d{12})-(\d{12})\.parquet$")

Columns = dict[str, np.ndarray]


class RunDirError(ValueError):
    """The output directory cannot take this run: it holds another run (without ``resume``) or
    one with other arguments (with it). ``reason`` says which; :meth:`message` words the way
    out in the caller's option names."""

    def __init__(self, reason: str, remedy: str) -> None:
        self.reason, self.remedy = reason, remedy
        super().__init__(self.message("resume=True", "force=True"))

    def message(self, resume: str, force: str) -> str:
        """The one-line message, naming the resume and force options as ``resume``, ``force``."""
        return f"{self.reason}; {self.remedy.format(resume=resume, force=force)}"


def atomic_write(path: str, write: Callable[[str], object]) -> None:
    """``write(tmp)`` a temporary file beside ``path``, then rename it to ``path``: a reader (or
    a run resumed after a crash) sees the whole file or none."""
    head, name = os.path.split(path)
    tmp = os.path.join(head, f".{name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


# --------------------------------------------------------------------------------------------
# what identifies a run


def _canonical(v: Any) -> Any:
    """A JSON value that is equal for equal task fields (floats exact, arrays by content,
    functions by name)."""
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return {"type": type(v).__qualname__} | {f.name: _canonical(getattr(v, f.name)) for f in dataclasses.fields(v)}
    if isinstance(v, np.ndarray):
        a = np.ascontiguousarray(v)
        return {"array": a.dtype.str, "shape": list(a.shape), "sha256": hashlib.sha256(a.tobytes()).hexdigest()}
    if isinstance(v, bool | int | str) or v is None:
        return v
    if isinstance(v, float | np.floating):
        return float(v).hex()
    if isinstance(v, Mapping):
        return {str(k): _canonical(x) for k, x in sorted(v.items(), key=lambda kv: str(kv[0]))}
    if isinstance(v, frozenset | set):
        return sorted(_canonical(x) for x in v)
    if isinstance(v, Sequence):
        return [_canonical(x) for x in v]
    if callable(v):
        return f"{getattr(v, '__module__', '?')}.{getattr(v, '__qualname__', type(v).__qualname__)}"
    raise TypeError(f"cannot fingerprint a {type(v).__name__}")


def fingerprint(task: Any) -> dict[str, str]:
    """A digest of each field of a :class:`~asymbot.design.Task` that the table depends on (all
    but its name; a mass model by its name)."""
    out = {}
    for f in dataclasses.fields(task):
        if f.name == "name":
            continue
        text = json.dumps(_canonical(getattr(task, f.name)), sort_keys=True)
        out[f.name] = hashlib.sha256(text.encode()).hexdigest()[:16]
    return out


def manifest(task: Any, method: str, n: int, seed: int | None, chunk_size: int, popsize: int | None) -> dict[str, Any]:
    """What a run directory records of the run (and ``resume`` compares)."""
    return {"format": FORMAT, "method": method, "n": int(n), "seed": None if seed is None else int(seed),
            "chunk_size": int(chunk_size), "popsize": None if popsize is None else int(popsize),
            "task_name": task.name, "task": fingerprint(task)}


def _differences(there: Mapping[str, Any], here: Mapping[str, Any]) -> list[str]:
    out = [f"{k} {here.get(k)!r} here, {there.get(k)!r} there" for k in ("format", "method", "n", "seed", "chunk_size",
                                                                            "popsize") if there.get(k) != here.get(k)]
    fields = [k for k in here["task"] if there.get("task", {}).get(k) != here["task"][k]]
    if fields:
        out.append(f"the task's {', '.join(fields)} differ{'s' if len(fields) == 1 else ''}")
    return out


def _describe(m: Mapping[str, Any]) -> str:
    name = f"task {m.get('task_name')!r}, " if m.get("task_name") else ""
    return f"{name}{m.get('method')}, n = {m.get('n')}, seed {m.get('seed')}"


# --------------------------------------------------------------------------------------------
# the directory


class RunDir:
    """The run directory ``path`` of the run ``identity`` (:func:`manifest`): opened for a new
    run (refused if it holds one) or resumed (refused if the run there has other arguments; a
    directory without a run starts one); ``force`` removes the run there and starts anew."""

    def __init__(self, path: str, identity: Mapping[str, Any], resume: bool = False, force: bool = False) -> None:
        try:
            import pyarrow  # noqa: F401 - the chunks are Parquet files
        except ImportError as exc:
            raise ImportError("a run directory needs pyarrow: pip install 'asymbot[design]'") from exc
        self.path = os.fspath(path)
        self.chunks = os.path.join(self.path, CHUNKS)
        there = None if force else self.read_manifest(self.path)  # a run there is removed below
        if there is not None and not resume:
            raise RunDirError(f"{self.path} holds a run ({_describe(there)})",
                              "continue it with {resume}, or overwrite it with {force}")
        if there is not None:
            diff = _differences(there, identity)
            if diff:
                raise RunDirError(f"{self.path} holds another run: {'; '.join(diff)}",
                                  "resume with the arguments of that run, or overwrite it with {force}")
        else:
            os.makedirs(self.path, exist_ok=True)
            self.remove(self.path)  # rows without a manifest are no run's
            atomic_write(os.path.join(self.path, MANIFEST), lambda tmp: _write_json(tmp, identity))
        os.makedirs(self.chunks, exist_ok=True)
        for name in os.listdir(self.chunks):  # a file being written when the process stopped
            if name.startswith(".") and name.endswith(".tmp"):
                os.remove(os.path.join(self.chunks, name))
        self._files: dict[int, int] = dict(self._listing())  # start -> stop
        self._starts = sorted(self._files)
        self._cache: tuple[int, Columns] | None = None  # the last file read: CMA-ES reads one in pieces

    @staticmethod
    def read_manifest(path: str) -> dict[str, Any] | None:
        """The manifest of the run in ``path``; ``None`` if there is none."""
        try:
            with open(os.path.join(path, MANIFEST), encoding="utf-8") as fh:
                return json.load(fh)
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            raise RunDirError(f"{os.path.join(path, MANIFEST)} cannot be read ({exc})",
                              "overwrite the run with {force}") from exc

    @staticmethod
    def remove(path: str, names: Sequence[str] = RUN_FILES) -> None:
        """Remove the files and directories ``names`` from ``path`` (nothing else there)."""
        for name in names:
            p = os.path.join(path, name)
            if os.path.isdir(p):
                shutil.rmtree(p)
            elif os.path.lexists(p):
                os.remove(p)

    def _listing(self) -> Iterator[tuple[int, int]]:
        for name in os.listdir(self.chunks):
            m = _CHUNK_NAME.match(name)
            if m and int(m[1]) < int(m[2]):
                yield int(m[1]), int(m[2])

    def _file(self, start: int, stop: int) -> str:
        return os.path.join(self.chunks, f"{start:012d}-{stop:012d}.parquet")

    def done(self) -> int:
        """Designs on disk (from the directory's listing, whatever this process knows)."""
        return sum(b - a for a, b in self._listing())

    def write(self, start: int, stop: int, cols: Columns) -> None:
        """Rows ``start`` ≤ design < ``stop`` (``cols``, one value per row each), atomically; a
        file that overlaps them (one that did not hold this run's designs) goes."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        i = bisect.bisect_left(self._starts, start)
        for a in self._starts[max(i - 1, 0):bisect.bisect_left(self._starts, stop)]:
            b = self._files[a]
            if start < b and (a, b) != (start, stop):
                os.remove(self._file(a, b))
                del self._files[a]
                self._starts.remove(a)
        table = pa.table({"design": np.arange(start, stop, dtype=np.int64)} | cols)
        atomic_write(self._file(start, stop), lambda tmp: pq.write_table(table, tmp))
        if start not in self._files:
            bisect.insort(self._starts, start)
        self._files[start] = stop

    def read(self, start: int, stop: int) -> Columns | None:
        """Rows ``start`` ≤ design < ``stop`` from the files that hold them; ``None`` if a row is
        missing or a file cannot be read (it is then evaluated again)."""
        out: list[Columns] = []
        row = start
        while row < stop:
            i = bisect.bisect_right(self._starts, row) - 1
            if i < 0 or self._files[self._starts[i]] <= row:
                return None
            a = self._starts[i]
            cols = self._load(a)
            if cols is None:
                return None
            b = self._files[a]
            out.append({k: v[row - a:min(stop, b) - a] for k, v in cols.items()})
            row = min(stop, b)
        return {k: np.concatenate([p[k] for p in out]) for k in out[0]} if out else None

    def _load(self, start: int) -> Columns | None:
        if self._cache is not None and self._cache[0] == start:
            return self._cache[1]
        import pyarrow as pa
        import pyarrow.parquet as pq

        stop = self._files[start]
        try:
            table = pq.read_table(self._file(start, stop), use_threads=False)  # small: threads cost more
        except (OSError, pa.ArrowException):
            return None
        cols = {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}
        design = cols.pop("design", None)
        if design is None or not np.array_equal(design, np.arange(start, stop)):
            return None
        self._cache = (start, cols)
        return cols

    def save_checkpoint(self, state: Any) -> None:
        """Pickle ``state`` to ``cmaes.pkl``, atomically."""
        def dump(tmp: str) -> None:
            with open(tmp, "wb") as fh:
                pickle.dump(state, fh, protocol=pickle.HIGHEST_PROTOCOL)

        atomic_write(os.path.join(self.path, CHECKPOINT), dump)

    def load_checkpoint(self) -> Any:
        """The state :meth:`save_checkpoint` wrote; ``None`` if there is none."""
        path = os.path.join(self.path, CHECKPOINT)
        try:
            with open(path, "rb") as fh:
                return pickle.load(fh)
        except FileNotFoundError:
            return None
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError) as exc:
            raise RunDirError(f"the CMA-ES checkpoint {path} cannot be read ({exc})",
                              "overwrite the run with {force}") from exc


def _write_json(path: str, data: Mapping[str, Any]) -> None:
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        json.dump(data, fh, indent=2)
        fh.write("\n")
